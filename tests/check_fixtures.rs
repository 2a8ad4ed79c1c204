//! Fixture-driven checker tests. Each `tests/fixtures/check/*.dig` file marks the diagnostics
//! it must produce with inline comments on the offending line:
//!
//! ```text
//! penetrate { attack: 200 deg, depth: 7 cm },   //~ error: `attack` is 200 deg
//! ```
//!
//! The set of (line, severity, message substring) must match exactly — no missing and no
//! extra diagnostics — and the rendered report is kept as an insta snapshot, so any change to
//! what a technician sees shows up in review.

use crate::support;

use shovel::cli::render::render_text;
use shovel::diag::Severity;

#[derive(Debug, Clone, PartialEq)]
struct Expected {
    line: usize,
    severity: Severity,
    text: String,
}

fn expectations(text: &str) -> Vec<Expected> {
    let mut out = Vec::new();
    for (index, line) in text.lines().enumerate() {
        for marker in line.split("//~").skip(1) {
            let marker = marker.trim();
            let (severity, rest) = if let Some(rest) = marker.strip_prefix("error:") {
                (Severity::Error, rest)
            } else if let Some(rest) = marker.strip_prefix("warning:") {
                (Severity::Warning, rest)
            } else {
                panic!(
                    "line {}: a marker reads `//~ error: text` or `//~ warning: text`",
                    index + 1
                );
            };
            out.push(Expected {
                line: index + 1,
                severity,
                text: rest.trim().to_string(),
            });
        }
    }
    out
}

#[test]
fn fixtures_produce_exactly_the_marked_diagnostics() {
    let dir = support::repo().join("tests/fixtures/check");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .expect("fixture dir")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "dig"))
        .collect();
    paths.sort();
    assert!(
        paths.len() >= 8,
        "expected the fixture set, found {}",
        paths.len()
    );
    let mut failures = Vec::new();
    let mut snapshots = Vec::new();
    for path in &paths {
        let text = std::fs::read_to_string(path).expect("read fixture");
        let (ws, _, diagnostics) = support::check(path);
        let mut expected = expectations(&text);
        let rendered = render_text(&ws.sources, &diagnostics, false);
        let mut unexpected = Vec::new();
        for diag in &diagnostics {
            let file = ws.sources.get(diag.span.file);
            let (line, _) = file.line_col(diag.span.start as usize);
            let found = expected.iter().position(|e| {
                file.name == path.display().to_string()
                    && e.line == line
                    && e.severity == diag.severity
                    && diag.message.contains(&e.text)
            });
            match found {
                Some(i) => {
                    expected.remove(i);
                }
                None => unexpected.push(format!(
                    "{}:{line}: {:?}: {}",
                    file.name, diag.severity, diag.message
                )),
            }
        }
        if !expected.is_empty() || !unexpected.is_empty() {
            failures.push(format!(
                "{}\n  missing: {expected:#?}\n  unexpected: {unexpected:#?}\n{rendered}",
                path.display()
            ));
        }
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        // Paths differ between checkouts; the snapshot shows them relative to the repo.
        snapshots.push((
            name,
            rendered.replace(&format!("{}/", support::repo().display()), ""),
        ));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    for (name, shown) in snapshots {
        insta::with_settings!({ snapshot_path => "snapshots", prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!(name, shown);
        });
    }
}
