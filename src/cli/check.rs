//! `shovel check PATH... [--format text|json]`: parse, check and preflight every routine (in
//! parallel, with a progress bar when standard error is a terminal).
//! A `.rhai` file is checked as a user primitive, as a `use` would load it (see
//! [`Workspace::check_primitive_path`]); a directory stands for every `.dig` and `.rhai` file
//! under it. A check that checked nothing must not pass: a directory with neither is an error
//! (exit 1, like a missing file), and a script with no items is warned about.

use super::Output;
use super::args::{CheckArgs, Format};
use super::failure::{Code, Failure, Outcome, cannot_read};
use super::progress::progress_bar;
use super::render::{render_for_terminal, to_json};
use super::stdio;
use crate::check::scope::{ItemKind, Workspace};
use crate::diag::{Diagnostic, Severity};
use crate::pipeline;
use crate::robot::preflight::HOME;
use crate::source::Span;
use rayon::prelude::*;
use serde_json::json;
use std::path::{Path, PathBuf};

/// The extensions a directory is searched for.
const EXTENSIONS: [&str; 2] = ["dig", "rhai"];

pub(super) fn run(args: &CheckArgs, output: Output) -> Outcome {
    let paths = &args.paths;
    // Each path on its own: a missing one is reported with the others' results (and in the
    // JSON report), not instead of them.
    let mut io_errors = Vec::new();
    let mut found = Vec::with_capacity(paths.len());
    for path in paths {
        match pipeline::collect(std::slice::from_ref(path), &EXTENSIONS) {
            Ok(mut collected) => found.append(&mut collected),
            Err(err) => io_errors.push(cannot_read(path, err)),
        }
    }
    io_errors.extend(
        found
            .iter()
            .filter(|f| f.is_empty_dir())
            .map(|f| format!("no .dig or .rhai file under `{}`", f.given.display())),
    );
    let files: Vec<PathBuf> = found.into_iter().flat_map(|f| f.files).collect();
    let mut ws = Workspace::new();
    let mut routine_count = 0;
    let mut test_count = 0;
    let mut primitive_count = 0;
    let mut routines = Vec::new();
    let mut jobs = Vec::new();
    for path in &files {
        if is_primitive(path) {
            match ws.check_primitive_path(path) {
                Ok(_) => primitive_count += 1,
                Err(err) => io_errors.push(cannot_read(path, err)),
            }
            continue;
        }
        let errors_before = ws.diagnostics.len();
        let checked = match pipeline::check_file(&mut ws, path) {
            Ok(checked) => checked,
            Err(err) => {
                io_errors.push(cannot_read(path, err));
                continue;
            }
        };
        let module = &ws.modules[checked.module];
        if module.is_empty() && ws.diagnostics.len() == errors_before {
            let file = module.file;
            ws.diagnostics.push(
                Diagnostic::warning(Span::new(file, 0..0), "empty: no items")
                    .with_label("nothing but whitespace and comments")
                    .with_hint("a script defines items, e.g. `routine NAME { … }`; is this the file meant?"),
            );
        }
        routine_count += crate::check::routine_names(&ws, checked.module).len();
        test_count += ws.modules[checked.module].names_of(ItemKind::Test).count();
        routines.extend(checked.routines);
        jobs.extend(checked.jobs);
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
    // Every job planned whole, as `sim --job` and `run --job` will before anything moves.
    let settings = crate::robot::config::RobotConfig::default().approach.settings();
    let job_refusals: Vec<Diagnostic> = jobs
        .par_iter()
        .filter_map(|job| {
            let home = job.routines.first().map_or(HOME, |r| r.cell.home);
            crate::run::job::plan_job(job, &home, &settings)
                .err()
                .map(|refused| {
                    Diagnostic::error(
                        job.span,
                        format!("preflight refuses job `{}`: {refused}", job.name),
                    )
                    .with_label("this job")
                })
        })
        .collect();
    ws.diagnostics.extend(job_refusals);
    let job_count = jobs.len();
    let taken = std::mem::take(&mut ws.diagnostics);
    let diagnostics = sorted(&ws, taken);
    let errors = diagnostics.iter().filter(|d| d.is_error()).count() + io_errors.len();
    let warnings = diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Warning)
        .count();
    match args.format {
        Format::Text => {
            stdio::eprint(render_for_terminal(&ws.sources, &diagnostics, output.color));
            for err in &io_errors {
                stdio::eprintln(format!("error: {err}"));
            }
            // Jobs are named only where there are some, so the line others parse stays as it was.
            let jobs_text = match job_count {
                0 => String::new(),
                n => format!(", {n} job{}", plural(n)),
            };
            stdio::eprintln(format!(
                "checked {} file{}, {routine_count} routine{}, {test_count} test{}{jobs_text}, {primitive_count} primitive{}: {errors} error{}, {warnings} warning{}",
                files.len(),
                plural(files.len()),
                plural(routine_count),
                plural(test_count),
                plural(primitive_count),
                plural(errors),
                plural(warnings)
            ));
        }
        Format::Json => {
            let report = json!({
                "files": files.len(),
                "routines": routine_count,
                "tests": test_count,
                "jobs": job_count,
                "primitives": primitive_count,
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

/// A user primitive rather than a script: by extension, as `use "….rhai"` decides.
fn is_primitive(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "rhai")
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}
