//! `shovel calibrate FILE [--calibration NAME] [--out DIR] [--resume] [--generations N]
//! [--population N] [--max-evaluations N] [--seed S] [--trials N]`: the edge of
//! [`crate::calibrate`] — check the script (exit 1 on any error), choose the calibration, apply
//! the flags over the item's settings, show a progress bar, print the table and say what was
//! written. Exit 0 when the calibration finished, 1 for a checker error, a routine preflight
//! refuses or an output that cannot be written, 2 for a calibration that does not exist, 130
//! after Ctrl-C (the outputs are written for the best candidate so far).

use super::args::CalibrateArgs;
use super::failure::{Code, Failure, Outcome, cannot_read};
use super::progress::progress_bar;
use super::stdio;
use super::{Output, interrupt};
use crate::calibrate::error::CalibrateError;
use crate::calibrate::{self, Options, Progress};
use crate::check::calibration::read_calibration;
use crate::check::flags::attempt;
use crate::check::scope::{ItemKind, Workspace};
use crate::diag::has_errors;
use crate::pipeline;
use indicatif::ProgressBar;
use std::path::PathBuf;
use std::sync::atomic::Ordering;

struct Bar(ProgressBar);

impl Progress for Bar {
    fn total(&self, trials: u64) {
        self.0.set_length(trials);
    }

    fn advance(&self, trials: u64) {
        self.0.inc(trials);
    }
}

pub(super) fn run(args: &CalibrateArgs, _output: Output) -> Outcome {
    // Caught from the start: Ctrl-C while checking still ends in exit 130.
    let interrupt = interrupt::catch();
    let file = &args.file;
    let mut ws = Workspace::new();
    let checked = pipeline::check_file(&mut ws, file).map_err(|err| Failure::user(cannot_read(file, err)))?;
    if has_errors(&ws.diagnostics) {
        return Err(Failure::diagnostics(
            Code::User,
            &ws.sources,
            std::mem::take(&mut ws.diagnostics),
        ));
    }
    let names: Vec<String> = ws.modules[checked.module]
        .names_of(ItemKind::Calibration)
        .map(str::to_owned)
        .collect();
    let name = super::load::choose(&names, args.calibration.as_deref(), "calibration", file)
        .map_err(Failure::usage)?
        .to_owned();
    let mut calibration = attempt(&mut ws, |ws| {
        let node = ws.resolve_item(checked.module, &name)?;
        read_calibration(ws, &node)
    })
    .map_err(|diags| Failure::diagnostics(Code::User, &ws.sources, diags))?;
    if let Some(trials) = args.trials {
        calibration.trials = trials;
    }
    if let Some(seed) = args.seed {
        calibration.seed = seed;
    }
    let search = &mut calibration.search;
    search.generations = args.generations.unwrap_or(search.generations);
    search.population = args.population.unwrap_or(search.population);
    search.max_evaluations = args.max_evaluations.or(search.max_evaluations);

    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("calibration-{name}")));
    let bar = Bar(progress_bar(0, "trials"));
    let file_text = file.display().to_string();
    let result = calibrate::run(
        &mut ws,
        &calibration,
        &Options {
            file: &file_text,
            out: &out,
            resume: args.resume,
            interrupt: &interrupt,
            progress: &bar,
        },
    );
    bar.0.finish_and_clear();
    let outcome = result.map_err(|err| match err {
        CalibrateError::Refused(diag) => Failure::diagnostics(Code::User, &ws.sources, vec![*diag]),
        err => Failure::user(err.to_string()),
    })?;
    if outcome.replaced_journal {
        stdio::eprintln(format!(
            "note: `{}` held a journal; this run started a new one (`--resume` continues a journal)",
            out.display()
        ));
    }
    if outcome.replayed > 0 {
        stdio::eprintln(format!(
            "resumed: {} of {} candidates came from the journal",
            outcome.replayed, outcome.candidates
        ));
    }
    stdio::print(&outcome.table)?;
    let written: Vec<String> = outcome
        .written
        .iter()
        .map(|p| format!("`{}`", p.display()))
        .collect();
    stdio::eprintln(format!("wrote {}", written.join(", ")));
    if !outcome.complete || interrupt.load(Ordering::Relaxed) {
        return Err(Failure::interrupted(format!(
            "{} candidates are in `{}`; `shovel calibrate {} --resume{}` continues",
            outcome.candidates,
            out.display(),
            file.display(),
            args.out
                .as_ref()
                .map_or(String::new(), |d| format!(" --out {}", d.display()))
        )));
    }
    Ok(())
}
