//! `shovel test PATH... [--junit OUT.xml] [--format text|json]`: check every file (directories
//! recursively), run every `test` item in the simulator — tests and their trials in parallel — and
//! print one block per test with each expectation and what was measured, or one JSON document.
//! Exit 1 when a file does not check, a test fails, a directory holds no `.dig` file, or no test
//! was found (a CI job that runs nothing should not pass); 130 on Ctrl-C.

use super::args::{Format, TestArgs};
use super::failure::{Code, Failure, Outcome, cannot_read};
use super::render::render_text;
use super::{Output, interrupt};
use super::{outputs, stdio};
use crate::check::scope::Workspace;
use crate::diag::has_errors;
use crate::pipeline;
use crate::script_test::junit::{self, Reported};
use crate::script_test::run::{Problem, TestRun, run_all};
use crate::script_test::{TestSpec, Verdict};
use crate::source::SourceMap;
use serde_json::json;
use std::sync::atomic::Ordering;
use std::time::Instant;

pub(super) fn run(args: &TestArgs, _output: Output) -> Outcome {
    let started = Instant::now();
    let found = pipeline::collect(&args.paths, &["dig"])
        .map_err(|err| Failure::user(format!("cannot read the paths given: {err}")))?;
    // A directory with no script is a wrong path, refused before anything runs: the paths that
    // do hold scripts would otherwise pass for the whole.
    let empty: Vec<String> = found
        .iter()
        .filter(|f| f.is_empty_dir())
        .map(|f| format!("`{}`", f.given.display()))
        .collect();
    if !empty.is_empty() {
        return Err(Failure::user(format!(
            "no .dig file under {}; no test was run",
            empty.join(", ")
        )));
    }
    let files: Vec<_> = found.into_iter().flat_map(|f| f.files).collect();
    let mut ws = Workspace::new();
    let mut tests: Vec<(String, TestSpec)> = Vec::new();
    for path in &files {
        match pipeline::check_file(&mut ws, path) {
            Ok(checked) => {
                let file = path.display().to_string();
                tests.extend(checked.tests.into_iter().map(|t| (file.clone(), t)));
            }
            Err(err) => return Err(Failure::user(cannot_read(path, err))),
        }
    }
    outputs::refuse_overwriting("--junit", args.junit.as_deref(), &outputs::inputs(&ws.sources))?;
    if has_errors(&ws.diagnostics) {
        let taken = std::mem::take(&mut ws.diagnostics);
        let diagnostics = super::check::sorted(&ws, taken);
        return Err(Failure::diagnostics(Code::User, &ws.sources, diagnostics)
            .with_note("error: the scripts do not check; no test was run"));
    }
    if tests.is_empty() {
        return Err(Failure::user(format!(
            "no `test` items in {} file{}",
            files.len(),
            if files.len() == 1 { "" } else { "s" }
        )));
    }
    let interrupt = interrupt::catch();
    let specs: Vec<&TestSpec> = tests.iter().map(|(_, t)| t).collect();
    let runs = run_all(&specs, &interrupt);
    let reported: Vec<Reported> = tests
        .iter()
        .zip(&runs)
        .map(|((file, spec), run)| report(&ws.sources, file, spec, run))
        .collect();
    let failed = reported.iter().filter(|r| !r.passed).count();
    let trials: usize = reported.iter().map(|r| r.trials).sum();
    match args.format {
        Format::Text => {
            for r in &reported {
                stdio::print(block(r))?;
            }
            let plural = |n: usize| if n == 1 { "" } else { "s" };
            stdio::println(format!(
                "{} passed, {failed} failed ({} test{}, {trials} trial{}) in {:.1} s",
                reported.len() - failed,
                reported.len(),
                plural(reported.len()),
                plural(trials),
                started.elapsed().as_secs_f64()
            ))?;
        }
        Format::Json => {
            let tests: Vec<serde_json::Value> = reported
                .iter()
                .zip(&runs)
                .map(|(r, run)| to_json(r, run))
                .collect();
            stdio::println(json!({
                "passed": reported.len() - failed,
                "failed": failed,
                "trials": trials,
                "elapsed_s": started.elapsed().as_secs_f64(),
                "tests": tests,
            }))?;
        }
    }
    let mut failure = (failed > 0).then(|| Failure::printed(Code::User));
    if let Some(out) = &args.junit {
        let written = junit::report(&reported)
            .to_string()
            .map_err(|e| e.to_string())
            .and_then(|xml| crate::output::replace(out, xml).map_err(|e| e.to_string()));
        if let Err(err) = written {
            failure = Some(Failure::user(format!(
                "cannot write the JUnit report `{}`: {err}",
                out.display()
            )));
        }
    }
    if interrupt.load(Ordering::Relaxed) {
        return Err(Failure::interrupted("the tests still running were stopped"));
    }
    failure.map_or(Ok(()), Err)
}

fn report(sources: &SourceMap, file: &str, spec: &TestSpec, run: &TestRun) -> Reported {
    let source = sources.get(spec.span.file);
    let (line, col) = source.line_col(spec.span.start as usize);
    let (summary, detail) = match &run.problem {
        Some(Problem::Refused(diag)) => (
            diag.message.clone(),
            render_text(sources, std::slice::from_ref(diag), false),
        ),
        Some(Problem::Trial { seed, message }) => (
            format!("the trial with seed {seed} failed: {message}"),
            format!("trial with seed {seed}: {message}\n"),
        ),
        Some(Problem::Interrupted) => ("interrupted".to_owned(), "interrupted\n".to_owned()),
        None => {
            let failing: Vec<String> = run
                .verdicts
                .iter()
                .filter(|v| !v.holds)
                .map(|v| format!("{} (measured {})", v.expectation.describe(), measured(v)))
                .collect();
            let summary = if failing.is_empty() {
                "every expectation holds".to_owned()
            } else {
                format!("expected {}", failing.join(", "))
            };
            (summary, run.verdicts.iter().map(verdict_line).collect())
        }
    };
    Reported {
        file: file.to_owned(),
        name: spec.name.clone(),
        location: format!("{}:{line}:{col}", source.name),
        passed: run.passed(),
        summary,
        detail,
        trials: run.trials,
        expectations: spec.expectations.len(),
        elapsed: run.elapsed,
    }
}

/// One test in `--format json` (docs/data.md).
fn to_json(r: &Reported, run: &TestRun) -> serde_json::Value {
    let expectations: Vec<serde_json::Value> = run
        .verdicts
        .iter()
        .map(|v| {
            json!({
                "expectation": v.expectation.describe(),
                "measured": (!v.measured.is_nan()).then(|| v.expectation.metric.show(v.measured)),
                "holds": v.holds,
            })
        })
        .collect();
    json!({
        "file": r.file,
        "name": r.name,
        "location": r.location,
        "passed": r.passed,
        "summary": r.summary,
        "trials": r.trials,
        "elapsed_s": r.elapsed.as_secs_f64(),
        "expectations": expectations,
    })
}

fn measured(v: &Verdict) -> String {
    if v.measured.is_nan() {
        "nothing".to_owned()
    } else {
        v.expectation.metric.show(v.measured)
    }
}

fn verdict_line(v: &Verdict) -> String {
    format!(
        "{:<30} measured {:<12} {}\n",
        v.expectation.describe(),
        measured(v),
        if v.holds { "ok" } else { "FAILED" }
    )
}

fn block(r: &Reported) -> String {
    let mut out = format!(
        "{} {}  ({}, {} trial{}, {:.1} s)\n",
        if r.passed { "PASS" } else { "FAIL" },
        r.name,
        r.location,
        r.trials,
        if r.trials == 1 { "" } else { "s" },
        r.elapsed.as_secs_f64()
    );
    for line in r.detail.lines() {
        out.push_str("    ");
        out.push_str(line);
        out.push('\n');
    }
    out
}
