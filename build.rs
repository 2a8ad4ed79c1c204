//! The commit `shovel --version` names: `git rev-parse --short=12 HEAD` of the checkout being
//! built, or `unknown` where there is no checkout (a source tarball, a vendored copy) or no git.
//! The script reruns only when HEAD or the branch it points to moves, not on every edit.

use std::path::Path;
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let manifest = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let manifest = Path::new(&manifest);
    // Only this crate's own checkout: a tarball unpacked inside another repository must not
    // take that repository's commit.
    let commit = if manifest.join(".git").exists() {
        watch_head(manifest);
        git(manifest, &["rev-parse", "--short=12", "HEAD"])
    } else {
        None
    };
    println!(
        "cargo:rustc-env=SHOVEL_COMMIT={}",
        commit.as_deref().unwrap_or("unknown")
    );
}

/// Asks cargo to rerun this script when HEAD changes (another branch checked out) or when the
/// branch HEAD names gets a new commit (its loose ref, or `packed-refs` once it is packed).
/// Only existing files are named: cargo reruns every build for a missing one.
fn watch_head(manifest: &Path) {
    let Some(head) = git(manifest, &["rev-parse", "--git-path", "HEAD"]) else {
        return;
    };
    let head = manifest.join(head);
    watch(&head);
    let Ok(text) = std::fs::read_to_string(&head) else {
        return;
    };
    if let Some(reference) = text.trim().strip_prefix("ref: ")
        && let Some(path) = git(manifest, &["rev-parse", "--git-path", reference])
    {
        watch(&manifest.join(path));
    }
    if let Some(packed) = git(manifest, &["rev-parse", "--git-path", "packed-refs"]) {
        watch(&manifest.join(packed));
    }
}

fn watch(path: &Path) {
    if path.exists() {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

/// The trimmed standard output of a successful `git ARGS` run in `dir`.
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let output = Command::new("git").arg("-C").arg(dir).args(args).output().ok()?;
    if !output.status.success() {
        return None;
    }
    let text = String::from_utf8(output.stdout).ok()?;
    let text = text.trim();
    (!text.is_empty()).then(|| text.to_owned())
}
