//! `shovel check PATH... [--format text|json]`: parse, check and preflight every routine (in
//! parallel, with a progress bar when standard error is a terminal).

use super::Output;
use super::args::{CheckArgs, CheckFormat};
use super::failure::{Code, Failure, Outcome};
use super::render::{render_text, to_json};
use super::progress::progress_bar;
use super::stdio;
use crate::check::scope::{ItemKind, Workspace};
use crate::diag::{Diagnostic, Severity};
use crate::pipeline;
use crate::robot::preflight::HOME;
use rayon::prelude::*;
use serde_json::json;
use std::path::PathBuf;

pub(super) fn run(args: &CheckArgs, output: Output) -> Outcome {
    let paths = &args.paths;
    let files = pipeline::collect_scripts(paths)
        .map_err(|err| Failure::user(format!("cannot read {}: {err}", describe(paths))))?;
    let mut ws = Workspace::new();
    let mut routine_count = 0;
    let mut test_count = 0;
    let mut io_errors = Vec::new();
    let mut routines = Vec::new();
    for path in &files {
        let checked = match pipeline::check_file(&mut ws, path) {
            Ok(checked) => checked,
            Err(err) => {
                io_errors.push(format!("cannot read `{}`: {err}", path.display()));
                continue;
            }
        };
        routine_count += crate::check::routine_names(&ws, checked.module).len();
        test_count += ws.modules[checked.module].names_of(ItemKind::Test).count();
        routines.extend(checked.routines);
    }
    // Compile and preflight every routine that checked, in parallel (the checker's workspace is
    // single-threaded; routines are plain data).
    let bar = progress_bar(routines.len() as u64, "routines preflighted");
    let refusals: Vec<Diagnostic> = routines
        .par_iter()
        .filter_map(|routine| {
            let refused = pipeline::compile_and_preflight(routine, &HOME).err();
            bar.inc(1);
            refused
        })
        .collect();
    bar.finish_and_clear();
    ws.diagnostics.extend(refusals);
    let taken = std::mem::take(&mut ws.diagnostics);
    let diagnostics = sorted(&ws, taken);
    let errors = diagnostics.iter().filter(|d| d.is_error()).count() + io_errors.len();
    let warnings = diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Warning)
        .count();
    match args.format {
        CheckFormat::Text => {
            stdio::eprint(render_text(&ws.sources, &diagnostics, output.color));
            for err in &io_errors {
                stdio::eprintln(format!("error: {err}"));
            }
            stdio::eprintln(format!(
                "checked {} file{}, {routine_count} routine{}, {test_count} test{}: {errors} error{}, {warnings} warning{}",
                files.len(),
                plural(files.len()),
                plural(routine_count),
                plural(test_count),
                plural(errors),
                plural(warnings)
            ));
        }
        CheckFormat::Json => {
            let report = json!({
                "files": files.len(),
                "routines": routine_count,
                "tests": test_count,
                "errors": errors,
                "warnings": warnings,
                "diagnostics": diagnostics.iter().map(|d| to_json(&ws.sources, d)).collect::<Vec<_>>(),
                "io_errors": io_errors,
            });
            stdio::println(report)?;
        }
    }
    if errors > 0 {
        Err(Failure::printed(Code::User))
    } else {
        Ok(())
    }
}

/// Diagnostics in file and position order, each once (a test item's routine reports its
/// routine's problems again), so output is stable.
pub(super) fn sorted(ws: &Workspace, mut diagnostics: Vec<Diagnostic>) -> Vec<Diagnostic> {
    diagnostics.sort_by(|a, b| {
        let name = |d: &Diagnostic| ws.sources.get(d.span.file).name.clone();
        (name(a), a.span.start).cmp(&(name(b), b.span.start))
    });
    diagnostics.dedup();
    diagnostics
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

fn describe(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| format!("`{}`", p.display()))
        .collect::<Vec<_>>()
        .join(", ")
}
