//! Rendering diagnostics — the one place they are turned into text: ariadne reports
//! (`file:line:col`, the excerpt, labels, hints) for people, JSON for editors and CI.

use crate::diag::{Diagnostic, Severity};
use crate::source::SourceMap;
use ariadne::{Color, Config, IndexType, Label, Report, ReportKind};
use serde::Serialize;

/// Reports shown in full per file; past these, one line counts the rest. Garbage given as a
/// script (a binary, a random paste) makes hundreds of errors, each repeating its long line:
/// the first few say what is wrong, and `--format json` still lists every one.
pub const SHOWN_PER_FILE: usize = 10;

/// Renders diagnostics as rustc-like text reports, every one.
pub fn render_text(sources: &SourceMap, diagnostics: &[Diagnostic], color: bool) -> String {
    let mut out = Vec::new();
    for diag in diagnostics {
        render_one(sources, diag, color, &mut out);
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Renders diagnostics for a terminal: as [`render_text`], but at most [`SHOWN_PER_FILE`] per
/// file and a line counting the rest.
pub fn render_for_terminal(sources: &SourceMap, diagnostics: &[Diagnostic], color: bool) -> String {
    let mut out = Vec::new();
    let mut shown: std::collections::BTreeMap<crate::source::FileId, usize> = Default::default();
    let mut hidden: std::collections::BTreeMap<crate::source::FileId, usize> = Default::default();
    for diag in diagnostics {
        let count = shown.entry(diag.span.file).or_default();
        if *count < SHOWN_PER_FILE {
            *count += 1;
            render_one(sources, diag, color, &mut out);
        } else {
            *hidden.entry(diag.span.file).or_default() += 1;
        }
    }
    for (file, more) in hidden {
        out.extend_from_slice(
            format!(
                "… and {more} more in `{}`, not shown: the first {SHOWN_PER_FILE} are above (`--format json` lists all)\n",
                sources.get(file).name
            )
            .as_bytes(),
        );
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn render_one(sources: &SourceMap, diag: &Diagnostic, color: bool, out: &mut Vec<u8>) {
    let name = |span: &crate::source::Span| sources.get(span.file).name.clone();
    let (kind, tint) = match diag.severity {
        Severity::Error => (ReportKind::Error, Color::Red),
        Severity::Warning => (ReportKind::Warning, Color::Yellow),
    };
    let label = if diag.label.is_empty() {
        &diag.message
    } else {
        &diag.label
    };
    let mut report = Report::build(kind, (name(&diag.span), diag.span.range()))
        .with_config(Config::new().with_index_type(IndexType::Byte).with_color(color))
        .with_message(&diag.message)
        .with_label(
            Label::new((name(&diag.span), diag.span.range()))
                .with_message(label)
                .with_color(tint),
        );
    for extra in &diag.extra_labels {
        report = report.with_label(
            Label::new((name(&extra.span), extra.span.range()))
                .with_message(&extra.message)
                .with_color(Color::Blue),
        );
    }
    for hint in &diag.hints {
        report = report.with_help(hint);
    }
    let cache = ariadne::sources(sources.files().map(|(_, f)| (f.name.clone(), f.text.clone())));
    if report.finish().write(cache, &mut *out).is_err() {
        // Rendering into memory cannot fail for a known file; fall back to a plain line.
        out.extend_from_slice(format!("{}\n", diag.one_line(sources)).as_bytes());
    }
}

/// One diagnostic in the machine-readable form of `check --format json`.
#[derive(Debug, Serialize)]
pub struct JsonDiagnostic {
    pub severity: Severity,
    pub file: String,
    /// 1-based, columns in characters.
    pub line: usize,
    pub column: usize,
    pub end_line: usize,
    pub end_column: usize,
    pub message: String,
    pub label: String,
    pub hints: Vec<String>,
}

pub fn to_json(sources: &SourceMap, diag: &Diagnostic) -> JsonDiagnostic {
    let file = sources.get(diag.span.file);
    let (line, column) = file.line_col(diag.span.start as usize);
    let (end_line, end_column) = file.line_col(diag.span.end as usize);
    JsonDiagnostic {
        severity: diag.severity,
        file: file.name.clone(),
        line,
        column,
        end_line,
        end_column,
        message: diag.message.clone(),
        label: diag.label.clone(),
        hints: diag.hints.clone(),
    }
}
