//! The README, literally: every ```sh block runs, line by line, as a reader would paste it, and
//! every ```text block that starts with `$ COMMAND` shows that command's real standard output.
//!
//! The commands run in a scratch folder that holds the repository's `scripts/`, `stdlib/`,
//! `tests/` and `docs/` (links), so what they write (`plan.csv`, `sweep-rake/`) lands there,
//! with the binary under test first on `PATH` as `shovel`. `cargo run --release -- ARGS` is that
//! binary with ARGS; `cargo test` is the run this test is part of, so it is not started again. A
//! block that cannot run here says so on the line before its fence —
//! `<!-- readme-test: skip: REASON -->` (a robot's address, a server left running, a 9-minute
//! calibration) — and the reason is part of what this test checks is given.

use crate::support;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A fenced block of the README: its info string, first line number and text.
struct Block {
    info: String,
    line: usize,
    text: String,
    skip: Option<String>,
}

fn blocks(markdown: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    let mut open: Option<Block> = None;
    let mut skip: Option<String> = None;
    for (index, line) in markdown.lines().enumerate() {
        let trimmed = line.trim_start();
        match &mut open {
            None if trimmed.starts_with("```") => {
                open = Some(Block {
                    info: trimmed.trim_start_matches('`').trim().to_owned(),
                    line: index + 1,
                    text: String::new(),
                    skip: skip.take(),
                });
            }
            None => {
                if let Some(reason) = trimmed
                    .strip_prefix("<!-- readme-test: skip:")
                    .and_then(|r| r.strip_suffix("-->"))
                {
                    skip = Some(reason.trim().to_owned());
                } else if !trimmed.is_empty() {
                    skip = None;
                }
            }
            Some(_) if trimmed.starts_with("```") => blocks.extend(open.take()),
            Some(block) => {
                block.text.push_str(line);
                block.text.push('\n');
            }
        }
    }
    blocks
}

/// The scratch folder: links to the repository's folders, and `bin/shovel`.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shovel-readme-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("bin")).expect("scratch folder");
    for folder in ["scripts", "stdlib", "tests", "docs"] {
        symlink(&support::repo().join(folder), &dir.join(folder));
    }
    symlink(Path::new(env!("CARGO_BIN_EXE_shovel")), &dir.join("bin/shovel"));
    dir
}

#[cfg(unix)]
fn symlink(target: &Path, link: &Path) {
    std::os::unix::fs::symlink(target, link).expect("symlink");
}

#[cfg(not(unix))]
fn symlink(_target: &Path, _link: &Path) {
    panic!("the README's commands are shell commands: run this test on a Unix system");
}

/// Runs `script` with bash in `dir`, stopping at the first failing command.
fn bash(dir: &Path, script: &str) -> std::process::Output {
    let prelude = r#"
cargo() {
    if [ "$1" = run ] && [ "$2" = --release ] && [ "$3" = -- ]; then shift 3; shovel "$@"
    elif [ "$1" = test ]; then echo "(cargo test: the run this check is part of)"
    else echo "the README test runs only \`cargo run --release -- …\` and \`cargo test\`: $*" >&2; return 2
    fi
}
set -e
"#;
    let path = format!(
        "{}:{}",
        dir.join("bin").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new("bash")
        .arg("-c")
        .arg(format!("{prelude}{script}"))
        .current_dir(dir)
        .env("PATH", path)
        .output()
        .expect("run bash")
}

fn readme() -> String {
    std::fs::read_to_string(support::repo().join("README.md")).expect("README.md")
}

/// Every shell block of the README runs and succeeds, in order, from a clean folder; the ones
/// that cannot run here give their reason.
#[test]
fn every_shell_block_of_the_readme_runs() {
    let dir = scratch("shell");
    let mut ran = 0;
    for block in blocks(&readme()).iter().filter(|b| b.info == "sh") {
        if let Some(reason) = &block.skip {
            assert!(
                reason.len() > 10,
                "README.md:{}: say why the block is skipped",
                block.line
            );
            continue;
        }
        let out = bash(&dir, &block.text);
        assert!(
            out.status.success(),
            "README.md:{}: the block failed ({:?}):\n{}\n--- stdout\n{}\n--- stderr\n{}",
            block.line,
            out.status.code(),
            block.text,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        ran += 1;
    }
    assert!(ran >= 8, "only {ran} shell blocks ran");
}

/// Every output the README shows after a `$ COMMAND` line is that command's real output:
/// standard output, then standard error, line for line. A line `...` stands for the rest of a
/// command's output; the seconds a run took (`in 0.1 s`, `3 trials, 0.1 s)`) are the one thing
/// not compared, since they are the machine's.
#[test]
fn every_output_the_readme_shows_is_the_real_one() {
    let dir = scratch("outputs");
    let mut shown = 0;
    for block in blocks(&readme()).iter().filter(|b| b.info == "text") {
        for (command, expected) in transcript(&block.text) {
            let out = bash(&dir, &command);
            let actual = format!(
                "{}{}",
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            );
            // `...` ends what is compared of this command's output.
            let (expected, actual) = match expected.lines().position(|l| l == "...") {
                Some(kept) => (
                    expected.lines().take(kept).map(|l| format!("{l}\n")).collect(),
                    actual.lines().take(kept).map(|l| format!("{l}\n")).collect(),
                ),
                None => (expected, actual),
            };
            assert_eq!(
                mask_seconds(&actual),
                mask_seconds(&expected),
                "README.md:{}: `{command}` prints something else",
                block.line
            );
            shown += 1;
        }
    }
    assert!(shown >= 8, "only {shown} outputs are checked");
}

/// The commands of a console block (`$ ` lines with their `\` continuation lines), each with
/// the output shown after it; nothing when the block does not start with `$ `.
fn transcript(text: &str) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    if !text.starts_with("$ ") {
        return out;
    }
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if let Some(first) = line.strip_prefix("$ ") {
            let mut command = first.to_owned();
            while command.ends_with('\\') {
                let Some(next) = lines.next() else { break };
                command.push('\n');
                command.push_str(next);
            }
            out.push((command, String::new()));
        } else if let Some((_, output)) = out.last_mut() {
            output.push_str(line);
            output.push('\n');
        }
    }
    out
}

/// `0.1 s` → `#.# s` where it is a run's duration: after `in ` or `, ` and before `)` or the
/// end of the line.
fn mask_seconds(text: &str) -> String {
    text.lines()
        .map(|line| {
            let mut masked = line.to_owned();
            for lead in ["in ", ", "] {
                let mut from = 0;
                while let Some(found) = masked[from..].find(lead) {
                    let start = from + found + lead.len();
                    let number_len = masked[start..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                        .unwrap_or(masked.len() - start);
                    let rest = &masked[start + number_len..];
                    if number_len > 0 && (rest.starts_with(" s)") || rest == " s") {
                        masked.replace_range(start..start + number_len, "#.#");
                    }
                    from = start;
                }
            }
            format!("{masked}\n")
        })
        .collect()
}

/// The harness itself: a skip marker applies to the next block only, and output blocks are
/// found by their `$ ` line.
#[test]
fn blocks_and_skip_markers_are_read_as_written() {
    let markdown = "text\n<!-- readme-test: skip: needs a robot on the network -->\n```sh\nshovel run x\n```\n\n```sh\nshovel check x\n```\n";
    let found = blocks(markdown);
    assert_eq!(found.len(), 2);
    assert_eq!(found[0].skip.as_deref(), Some("needs a robot on the network"));
    assert_eq!(found[0].text, "shovel run x\n");
    assert_eq!(found[1].skip, None);
    assert_eq!(found[1].line, 7);
    let steps = transcript("$ shovel sweep x \\\n    --out y\nvolume\n$ shovel plot z\nerror: no\n");
    assert_eq!(steps.len(), 2);
    assert_eq!(
        steps[0],
        ("shovel sweep x \\\n    --out y".into(), "volume\n".into())
    );
    assert_eq!(steps[1], ("shovel plot z".into(), "error: no\n".into()));
    assert!(transcript("routine `r` · terrain\n").is_empty());
    assert_eq!(
        mask_seconds(
            "PASS t  (f.dig:1:1, 3 trials, 0.1 s)\n1 passed, 0 failed (1 test, 3 trials) in 12.5 s\n  duration 17.36 s\n"
        ),
        "PASS t  (f.dig:1:1, 3 trials, #.# s)\n1 passed, 0 failed (1 test, 3 trials) in #.# s\n  duration 17.36 s\n"
    );
}
