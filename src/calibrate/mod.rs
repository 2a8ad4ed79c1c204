//! Calibration (`shovel calibrate`): fits the simulator's parameters — fields of terrains, or of
//! items terrains use — to measured outcomes, so a lab can make the simulator's verdicts agree
//! with its own material. The checker reads a `calibration` item into a [`crate::check::calibration::spec::Calibration`]
//! (`check::calibration`); this stage runs it:
//!
//! 1. every cell's routine compiles and preflights once ([`evaluate::prepare`]);
//! 2. the start — the items' own values — is evaluated, then CMA-ES searches the free
//!    parameters' ranges ([`optimise`], through the mapping of [`params`]; the loop is in
//!    `search.rs`): each generation's candidates × fitted cells × trials run in parallel
//!    ([`evaluate::run`]), every candidate on the same seeds and at its values as `fitted.dig`
//!    would print them, and each candidate's objective
//!    ([`objective`]) and per-cell metrics go to the journal ([`journal`]) as its generation
//!    finishes;
//! 3. the best candidate's values are rounded as `fitted.dig` prints them and every cell, the
//!    predictions too, is simulated once more at exactly those values;
//! 4. the outputs: `fitted.dig` ([`fitted`]), `table.txt` and `table.csv` ([`report`]),
//!    `fit.svg` ([`svg`]), `journal.jsonl` and `calibration.json` ([`manifest`]).
//!
//! The same file and settings give byte-identical outputs. `--resume` replays the optimiser
//! with the journal's evaluations and simulates only what is missing, so an interrupted run ends
//! exactly as an uninterrupted one. On an interrupt the outputs are written for the best
//! candidate so far and marked as interrupted.

pub mod error;
pub mod evaluate;
pub mod fitted;
pub mod journal;
pub mod manifest;
pub mod objective;
pub mod optimise;
pub mod report;
mod search;
pub mod svg;

use crate::check::calibration::params;
use crate::check::calibration::spec::{Calibration, Role};
use crate::check::scope::Workspace;
use error::CalibrateError;
use journal::{Entry, Journal};
use manifest::Manifest;
use report::{CellRow, ParamRow, Report};
use search::{Evaluator, values_of};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Where progress goes (a bar on a terminal); called from any thread.
pub trait Progress: Sync {
    /// The most trials the run may simulate.
    fn total(&self, trials: u64);
    /// `trials` more are done (or were taken from the journal).
    fn advance(&self, trials: u64);
}

/// What a run needs besides the calibration.
pub struct Options<'a> {
    /// The script as given on the command line (recorded, and named in the outputs).
    pub file: &'a str,
    pub out: &'a Path,
    pub resume: bool,
    pub interrupt: &'a AtomicBool,
    pub progress: &'a dyn Progress,
}

/// How a run ended.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// `table.txt`'s text.
    pub table: String,
    /// False after an interrupt.
    pub complete: bool,
    /// Candidates evaluated in all (the start included), and of those, taken from the journal.
    pub candidates: usize,
    pub replayed: usize,
    /// A journal was in the folder and this run (without `--resume`) started a new one.
    pub replaced_journal: bool,
    pub written: Vec<PathBuf>,
}

/// FNV-1a 64 of every script the workspace read (the stdlib aside), in load order.
pub fn sources_fingerprint(ws: &Workspace) -> String {
    let mut text = String::new();
    for module in ws.modules.iter().filter(|m| !m.is_std) {
        text.push_str(&ws.sources.get(module.file).text);
        text.push('\u{0}');
    }
    crate::sweep::manifest::fnv64(&text)
}

fn write_error(path: &Path) -> impl Fn(std::io::Error) -> CalibrateError + '_ {
    move |source| CalibrateError::Write {
        path: path.display().to_string(),
        source,
    }
}

/// Runs a calibration into `options.out` (see the module docs); the outputs are written
/// whether it completes or is interrupted.
pub fn run(
    ws: &mut Workspace,
    calibration: &Calibration,
    options: &Options<'_>,
) -> Result<Outcome, CalibrateError> {
    let out = options.out;
    std::fs::create_dir_all(out).map_err(write_error(out))?;
    let mut manifest = Manifest::new(calibration, options.file, sources_fingerprint(ws));
    let journal_path = out.join(journal::FILE);
    let resume_error = |reason: String| CalibrateError::Resume {
        dir: out.display().to_string(),
        reason,
    };
    let previous = if options.resume {
        if !out.join(manifest::FILE).exists() {
            return Err(resume_error(format!(
                "no calibration was started there (it has no `{}`)",
                manifest::FILE
            )));
        }
        let old = Manifest::read(out)?;
        if let Some(field) = manifest.differs_from(&old) {
            return Err(resume_error(format!(
                "the journal there is of another calibration: its {field} changed"
            )));
        }
        journal::read(&journal_path)?
    } else {
        Vec::new()
    };
    let replaced_journal = !options.resume && std::fs::metadata(&journal_path).is_ok_and(|m| m.len() > 0);
    let (prepared, routine_of) = evaluate::prepare(&calibration.cells)?;
    let mut writer = Journal::open(&journal_path, !options.resume)?;
    manifest.write(out)?;

    let evaluator = Evaluator {
        calibration,
        prepared: &prepared,
        routine_of: &routine_of,
        fitted: (0..calibration.cells.len())
            .filter(|&i| calibration.cells[i].role == Role::Fit)
            .collect(),
        interrupt: options.interrupt,
        progress: options.progress,
    };
    let search = calibration.search;
    let per_candidate = (evaluator.fitted.len() as u64) * u64::from(calibration.trials);
    let mut most = 1 + u64::from(search.generations) * u64::from(search.population);
    if let Some(max) = search.max_evaluations {
        most = most.min(1 + max + u64::from(search.population));
    }
    options
        .progress
        .total(per_candidate * most + calibration.cells.len() as u64 * u64::from(calibration.trials));

    let start: Vec<f64> = calibration
        .free
        .iter()
        .map(|p| params::coordinate(p, p.start))
        .collect();
    let searched = search::search(&evaluator, &start, &previous, &mut writer)?;
    drop(writer);
    let mut journal_entries = searched.evaluated.clone();
    journal_entries.extend(searched.leftover.iter().cloned());
    journal::rewrite(&journal_path, &journal_entries)?;
    let search::Searched {
        evaluated: canonical,
        finish,
        generations,
        replayed,
        interrupted,
        ..
    } = searched;
    let evaluated = canonical.len();
    let objective_of = |e: &Entry| e.objective_exact().unwrap_or(f64::INFINITY);
    let best = canonical[..evaluated]
        .iter()
        .min_by(|a, b| objective_of(a).total_cmp(&objective_of(b)));
    let best_values: Vec<f64> = match best {
        Some(entry) => calibration
            .free
            .iter()
            .zip(&entry.point)
            .map(|(p, &u)| params::value(p, u))
            .collect(),
        None => calibration
            .free
            .iter()
            .map(|p| p.start.clamp(p.low, p.high))
            .collect(),
    };
    let fitted_values: Vec<f64> = calibration
        .free
        .iter()
        .zip(&best_values)
        .map(|(p, &v)| params::rounded(p, v))
        .collect();
    let all: Vec<usize> = (0..calibration.cells.len()).collect();
    let last_run = if interrupted {
        None
    } else {
        evaluator
            .outcomes(&all, std::slice::from_ref(&fitted_values))
            .pop()
            .flatten()
    };
    let complete = last_run.is_some();
    let rows: Vec<CellRow> = match last_run {
        Some(outcomes) => outcomes
            .into_iter()
            .enumerate()
            .map(|(i, o)| CellRow::new(calibration, i, Some(o)))
            .collect(),
        None => (0..calibration.cells.len())
            .map(|i| {
                let from_best = best.and_then(|b| {
                    b.cells
                        .iter()
                        .find(|e| e.cell == calibration.cells[i].name)
                        .map(|e| e.outcome.clone())
                });
                CellRow::new(calibration, i, from_best)
            })
            .collect(),
    };
    let start_key = optimise::key(&start);
    let start_objective = canonical
        .iter()
        .find(|e| e.key_bits().as_ref() == Some(&start_key))
        .and_then(Entry::objective_exact);
    let fit_objective = if complete {
        Some(
            rows.iter()
                .filter(|r| r.role == Role::Fit)
                .filter_map(|r| r.cost)
                .sum(),
        )
    } else {
        best.and_then(Entry::objective_exact)
    };
    let interrupted_note = (!complete).then(|| match (best, &finish) {
        (None, _) => "no candidate finished; the outputs show the items' own values".to_owned(),
        (Some(_), Some(_)) => "the search finished, the run at the fitted values did not: the cells show the best candidate's trials, unrounded, and the predictions were not run".to_owned(),
        (Some(_), None) => format!(
            "the outputs are the best of the {evaluated} candidates evaluated so far (the predictions were not run); `--resume` continues"
        ),
    });
    let rankings = report::rankings(&rows);
    let report = Report {
        calibration: calibration.name.clone(),
        file: options.file.to_owned(),
        trials: calibration.trials,
        seed: calibration.seed,
        params: calibration
            .free
            .iter()
            .zip(&fitted_values)
            .map(|(p, &v)| ParamRow {
                key: p.key.clone(),
                low: params::format_value(p, p.low),
                high: params::format_value(p, p.high),
                start: params::format_value(p, p.start),
                fitted: params::format_value(p, v),
            })
            .collect(),
        start_objective,
        best_objective: best.and_then(Entry::objective_exact),
        fit_objective,
        candidates: evaluated,
        generations,
        population: search.population,
        cells: rows,
        rankings,
        interrupted: interrupted_note.clone(),
    };
    let table = report.text(&calibration.objective);
    let put = |name: &str, text: &str| -> Result<(), CalibrateError> {
        let path = out.join(name);
        crate::output::replace(&path, text).map_err(write_error(&path))
    };
    let header = fitted_header(calibration, options.file, &report);
    put(
        fitted::FILE,
        &fitted::text(ws, calibration, &fitted_values, out, &header),
    )?;
    put(report::TEXT_FILE, &table)?;
    let csv = out.join(report::CSV_FILE);
    report.write_csv(&csv)?;
    put(svg::FILE, &svg::render(&report).map_err(CalibrateError::Figure)?)?;
    manifest.complete = complete;
    manifest.finish = finish;
    manifest.candidates = evaluated;
    manifest.start_objective = start_objective;
    manifest.fit = best.map(|b| manifest::Fit {
        objective: fit_objective,
        best_candidate_objective: objective_of(b),
        values: values_of(calibration, &fitted_values),
    });
    manifest.verdict = Some(report.verdict());
    manifest.write(out)?;
    let written = [
        fitted::FILE,
        report::TEXT_FILE,
        report::CSV_FILE,
        svg::FILE,
        journal::FILE,
        manifest::FILE,
    ]
    .map(|name| out.join(name))
    .to_vec();
    Ok(Outcome {
        table,
        complete,
        candidates: evaluated,
        replayed,
        replaced_journal,
        written,
    })
}

/// The opening comment of `fitted.dig`.
fn fitted_header(calibration: &Calibration, file: &str, report: &Report) -> String {
    let objective = |x: Option<f64>| x.map_or("—".to_owned(), |v| format!("{v:.3}"));
    let mut out = format!(
        "// Fitted by `shovel calibrate`: calibration `{}` of `{file}`.\n// Objective {} at these values, the best candidate ({} at the items' own), {} candidates in {} generation{}.\n",
        calibration.name,
        objective(report.fit_objective.or(report.best_objective)),
        objective(report.start_objective),
        report.candidates,
        report.generations,
        if report.generations == 1 { "" } else { "s" },
    );
    if let Some(note) = &report.interrupted {
        out.push_str(&format!("// Interrupted: {note}.\n"));
    }
    out.push_str("// Use them from a script: `use \"PATH/fitted.dig\" as fitted;` and `terrain: fitted::NAME_fitted`.\n\n");
    out
}
