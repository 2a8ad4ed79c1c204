//! Shared helpers for the integration tests: check a script the way `shovel check` does and
//! collect its diagnostics; run the `shovel` binary from the repository root; scratch paths.

pub(crate) mod counting;

use shovel::check::scope::Workspace;
use shovel::diag::Diagnostic;
use shovel::pipeline;
use shovel::robot::preflight::HOME;
use shovel::routine::Routine;
use std::path::{Path, PathBuf};

pub(crate) fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the `shovel` binary from the repository root and waits for it.
pub(crate) fn shovel<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_shovel"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("run shovel")
}

/// Starts `shovel` with `args`, sends it Ctrl-C (SIGINT) after `after`, and waits for it.
pub(crate) fn interrupted<S: AsRef<std::ffi::OsStr>>(
    args: &[S],
    after: std::time::Duration,
) -> std::process::Output {
    signalled(args, "-INT", after)
}

/// Starts `shovel` with `args`, sends it `signal` (as `kill` spells it: `-HUP`, `-9`) after
/// `after`, and waits for it.
pub(crate) fn signalled<S: AsRef<std::ffi::OsStr>>(
    args: &[S],
    signal: &str,
    after: std::time::Duration,
) -> std::process::Output {
    use std::process::{Command, Stdio};
    let child = Command::new(env!("CARGO_BIN_EXE_shovel"))
        .args(args)
        .current_dir(repo())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start shovel");
    std::thread::sleep(after);
    let killed = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(killed.success());
    child.wait_with_output().expect("wait")
}

/// The ```dig code blocks of a Markdown file, each as its text.
pub(crate) fn dig_examples(markdown: &str) -> Vec<String> {
    let mut examples = Vec::new();
    let mut current: Option<String> = None;
    for line in markdown.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```dig") => current = Some(String::new()),
            (Some(block), l) if l.starts_with("```") => {
                examples.push(std::mem::take(block));
                current = None;
            }
            (Some(block), _) => {
                block.push_str(line);
                block.push('\n');
            }
            _ => {}
        }
    }
    examples
}

/// Every `<text>` of an SVG document, trimmed (panics if it is not XML).
pub(crate) fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("the figure is XML");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or_default().trim().to_owned())
        .collect()
}

pub(crate) fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A path for one test's output under this suite's scratch folder (`shovel-SUITE-PID`), with
/// whatever an earlier run left there removed.
pub(crate) fn temp(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shovel-{suite}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_dir_all(&path);
    path
}

/// Checks, compiles and preflights every routine of a file, like `shovel check`.
pub(crate) fn check(path: &Path) -> (Workspace, Vec<Routine>, Vec<Diagnostic>) {
    let mut ws = Workspace::new();
    let checked =
        pipeline::check_file(&mut ws, path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    let mut diagnostics = std::mem::take(&mut ws.diagnostics);
    for routine in &checked.routines {
        if let Err(diag) = pipeline::compile_and_preflight(routine, &HOME) {
            diagnostics.push(diag);
        }
    }
    diagnostics.sort_by_key(|d| (d.span.file, d.span.start));
    (ws, checked.routines, diagnostics)
}

/// Checks a script given as text (written to a temporary file so `use` paths work).
pub(crate) fn check_text(name: &str, text: &str) -> (Workspace, Vec<Routine>, Vec<Diagnostic>) {
    let dir = std::env::temp_dir().join(format!("shovel-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("{name}.dig"));
    std::fs::write(&path, text).expect("write temp script");
    check(&path)
}

/// The routine of that name, checked, compiled and preflighted without any diagnostic.
pub(crate) fn routine(path: &Path, name: &str) -> Routine {
    let (ws, routines, diagnostics) = check(path);
    assert!(
        diagnostics.is_empty(),
        "{} has diagnostics:\n{}",
        path.display(),
        shovel::cli::render::render_text(&ws.sources, &diagnostics, false)
    );
    routines
        .into_iter()
        .find(|r| r.name == name)
        .unwrap_or_else(|| panic!("no routine `{name}` in {}", path.display()))
}

/// The stdlib's cell and scoop (`std::cell::lab`, `std::tools::scoop`), as routines get them.
pub(crate) fn stdlib_equipment() -> (shovel::routine::Cell, shovel::routine::Tool) {
    let mut ws = Workspace::new();
    let mut diags = Vec::new();
    let cell = ws
        .std_item("cell", "lab")
        .and_then(|n| shovel::check::equipment::read_cell(&n, &mut diags));
    let tool = ws
        .std_item("tools", "scoop")
        .and_then(|n| shovel::check::equipment::read_tool(&n, &mut diags));
    assert!(diags.is_empty(), "{diags:?}");
    (cell.expect("std::cell::lab"), tool.expect("std::tools::scoop"))
}

/// The official Python reader's linear read of a recording without a summary (one cut short):
/// its JSON report (`counts` per topic, `messages`, `stopped`), or `None` when the peer is
/// skipped as for [`python_reads_recording`].
pub(crate) fn python_streams_recording(path: &Path) -> Option<serde_json::Value> {
    let Some(python) = std::env::var_os("SHOVEL_PYTHON") else {
        assert!(
            std::env::var_os("SHOVEL_REQUIRE_PEERS").is_none(),
            "SHOVEL_REQUIRE_PEERS is set but SHOVEL_PYTHON is not"
        );
        eprintln!("skipped the Python mcap reader: set SHOVEL_PYTHON to a python with `mcap` (.ci/run does)");
        return None;
    };
    let out = std::process::Command::new(python)
        .arg(repo().join("tests/peer/read_recording.py"))
        .arg(path)
        .arg("--stream")
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "python reader: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(serde_json::from_slice(&out.stdout).expect("the reader's JSON report"))
}

/// The official Python `mcap` reader (`tests/peer/read_recording.py`, installed by `.ci/run`)
/// reads `path` and finds `ticks` messages on every per-tick channel. Skipped when
/// `SHOVEL_PYTHON` is not set, unless `SHOVEL_REQUIRE_PEERS` says the peers must run.
pub(crate) fn python_reads_recording(path: &Path, ticks: usize) {
    let Some(report) = python_report(path, Some(ticks)) else {
        return;
    };
    let tool = &report["channels"]["/tool"];
    assert_eq!(tool["count"].as_u64(), Some(ticks as u64), "{report}");
    assert_eq!(tool["schema"], "foxglove.PoseInFrame", "{report}");
}

/// The official reader's report on `path` (it found nothing structurally wrong, and with
/// `ticks` that many messages on every per-tick channel); `None` when the peer is skipped as for
/// [`python_reads_recording`].
pub(crate) fn python_report(path: &Path, ticks: Option<usize>) -> Option<serde_json::Value> {
    let Some(python) = std::env::var_os("SHOVEL_PYTHON") else {
        assert!(
            std::env::var_os("SHOVEL_REQUIRE_PEERS").is_none(),
            "SHOVEL_REQUIRE_PEERS is set but SHOVEL_PYTHON is not"
        );
        eprintln!("skipped the Python mcap reader: set SHOVEL_PYTHON to a python with `mcap` (.ci/run does)");
        return None;
    };
    let mut command = std::process::Command::new(python);
    command.arg(repo().join("tests/peer/read_recording.py")).arg(path);
    if let Some(ticks) = ticks {
        command.arg("--ticks").arg(ticks.to_string());
    }
    let out = command.output().expect("run python");
    assert!(
        out.status.success(),
        "python reader: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    Some(serde_json::from_slice(&out.stdout).expect("the reader prints JSON"))
}

/// The emulator with the stdlib's lab cell and scoop on `bind`, free air.
pub(crate) fn lab(bind: std::net::IpAddr) -> shovel::emulate::EmulatorOptions {
    let (cell, tool) = shovel::check::equipment::lab_equipment().expect("the stdlib's lab cell and scoop");
    shovel::emulate::EmulatorOptions::new(bind, cell, tool)
}
