//! `shovel sweep FILE --routine R --set KEY=V1,V2,... [--set ...] [--baseline B] [--terrain
//! T1,T2] [--controller C] [--trials N] [--seed S] [--out DIR] [--shard K/N]` and `shovel sweep
//! merge DIR... [--out DIR]`: the edge of [`crate::sweep`] — read the script and the
//! flags, report checker errors (exit 1 in the script, 2 in a flag) and preflight refusals
//! (recorded, the sweep goes on), show a progress bar, write `results.csv`, `sweep.json` and
//! `volume.svg`. Exit 0 when every job ran (P-stops and refused settings are results), 1 when a
//! trial could not run or a file could not be written, 130 on Ctrl-C after writing what finished.

use super::args::{SweepArgs, SweepCommand};
use super::failure::{Code, Failure, Outcome};
use super::load::flag_failure;
use super::progress::progress_bar;
use super::render::render_text;
use super::stdio;
use super::{Output, interrupt, load};
use crate::check::{self, flags};
use crate::diag::suggest;
use crate::sweep::jobs::{Job, Plan, Shard};
use crate::sweep::manifest::{AxisRecord, Manifest, fnv64};
use crate::sweep::merge::{Part, merge};
use crate::sweep::results::{self, Outcome as JobOutcome, Table};
use crate::sweep::runner::{self, Prepared, Run};
use crate::sweep::{self, FIGURE_FILE, figure, grid, settings, svg};
use crate::terrain::spec::Terrain;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

pub(super) fn run(args: &SweepArgs, output: Output) -> Outcome {
    match &args.command {
        Some(SweepCommand::Merge { dirs, out }) => run_merge(dirs, out.as_deref()),
        None => run_sweep(args, output),
    }
}

fn run_sweep(args: &SweepArgs, output: Output) -> Outcome {
    // Caught from the start: Ctrl-C while checking still ends in a written (empty) result.
    let interrupt = interrupt::catch();
    let Some(file) = args.file.as_deref() else {
        return Err(Failure::usage("`shovel sweep` needs a script"));
    };
    let sweep = resolve(args, file, output)?;
    let plan = Plan {
        settings: sweep.prepared.len(),
        terrains: sweep.terrains.len(),
        trials: args.trials,
    };
    let shard = args.shard.unwrap_or(Shard::WHOLE);
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| default_dir(&sweep.routine, shard));
    std::fs::create_dir_all(&dir)
        .map_err(|err| Failure::user(format!("cannot create `{}`: {err}", dir.display())))?;
    let mut manifest = manifest(args, file, &sweep, plan.len(), shard);

    let todo = plan.jobs(shard).count();
    let bar = progress_bar(todo as u64, "trials");
    let on_done = || bar.inc(1);
    let done = runner::run(
        &sweep.prepared,
        &Run {
            plan,
            shard,
            terrains: &sweep.terrains,
            seed: args.seed,
            interrupt: &interrupt,
            on_done: &on_done,
        },
    );
    bar.finish_and_clear();
    let interrupted = interrupt.load(Ordering::Relaxed);
    manifest.complete = done.len() == todo;

    let failed_jobs = report_failed_jobs(&sweep, args.seed, &done);
    let table = sweep::table(
        &sweep.axes,
        &sweep.prepared,
        &sweep.terrain_texts,
        args.seed,
        &done,
    );
    let written = write_results(&dir, &manifest, &table, shard == Shard::WHOLE);
    if interrupted {
        let failure = Failure::interrupted(format!(
            "{} of {todo} trials finished and are written to `{}`",
            done.len(),
            dir.display()
        ));
        return Err(match written {
            Err(message) => failure.with_note(format!("error: {message}")),
            Ok(summary) => match stdio::print(summary) {
                Err(closed) => closed,
                Ok(()) => failure,
            },
        });
    }
    stdio::print(written.map_err(Failure::user)?)?;
    if failed_jobs > 0 {
        return Err(Failure::printed(Code::User));
    }
    Ok(())
}

/// What the script and the flags resolve to before any trial runs.
struct Resolved {
    axes: Vec<grid::Axis>,
    routine: String,
    baseline: String,
    /// The `--terrain` values as given, and what each resolved to.
    terrain_texts: Vec<String>,
    terrains: Vec<Terrain>,
    /// Every setting compiled and preflighted (a refusal is kept: its rows say `refused`).
    prepared: Vec<Prepared>,
    source: String,
}

/// Reads the script and every flag through the checker: a mistake in the script is exit 1, one
/// in a flag exit 2; preflight's refusals are printed and the sweep goes on.
fn resolve(args: &SweepArgs, file: &Path, output: Output) -> Result<Resolved, Failure> {
    let axes = grid::parse_axes(&args.set).map_err(|err| Failure::usage(err.to_string()))?;
    let mut loaded = load::routine(file, args.routine.as_deref())?;
    let routine = loaded.routine.name.clone();
    let baseline = args.baseline.clone().unwrap_or_else(|| routine.clone());
    let names = check::routine_names(&loaded.ws, loaded.module);
    if !names.contains(&baseline) {
        let hint = suggest(&baseline, names.iter().map(String::as_str))
            .map_or(String::new(), |s| format!("; did you mean `{s}`?"));
        return Err(Failure::usage(format!(
            "`--baseline {baseline}`: `{}` has no routine `{baseline}`{hint}",
            file.display()
        )));
    }
    let controller = match &args.controller {
        Some(text) => Some(
            flags::controller_tree(&mut loaded.ws, Some(loaded.module), text).map_err(|diags| {
                flag_failure(&loaded.ws.sources, diags, "--controller", text, "controller")
            })?,
        ),
        None => None,
    };
    let terrain_texts: Vec<String> = grid::split_top_level(&args.terrain)
        .into_iter()
        .map(str::to_owned)
        .collect();
    let mut terrains = Vec::with_capacity(terrain_texts.len());
    for (i, text) in terrain_texts.iter().enumerate() {
        let origin = grid::origin("--terrain", i, terrain_texts.len());
        terrains.push(loaded.terrain(&origin, text)?);
    }
    let ws = &mut loaded.ws;
    let module = loaded.module;
    let (swept, baseline_tree) = flags::attempt(ws, |ws| {
        let swept = check::routine_tree(ws, module, &routine);
        let baseline_tree = check::routine_tree(ws, module, &baseline);
        swept.zip(baseline_tree)
    })
    .map_err(|diags| Failure::diagnostics(Code::User, &ws.sources, diags))?;
    // The settings are the routine with the `--set` values in: what does not check is in a flag.
    let settings = flags::attempt(ws, |ws| {
        settings::build(ws, module, &swept, &baseline_tree, controller.as_ref(), &axes)
    })
    .map_err(|diags| Failure::diagnostics(Code::Usage, &ws.sources, diags))?;
    let source = ws.sources.get(loaded.routine.span.file).text.clone();

    let prepared = runner::prepare(settings);
    for p in &prepared {
        if let Err(diag) = &p.planned {
            stdio::eprintln(format!(
                "setting `{}` is refused by preflight; its rows are recorded as `refused`:",
                p.setting.label
            ));
            // The routine's excerpt shows its own values: point at the swept ones too.
            let shown = p
                .setting
                .values
                .iter()
                .zip(&axes)
                .fold(diag.clone(), |d, (value, axis)| {
                    d.with_extra(value.span, format!("this setting's `{}`", axis.key))
                });
            stdio::eprint(render_text(
                &ws.sources,
                std::slice::from_ref(&shown),
                output.color,
            ));
        }
    }
    Ok(Resolved {
        axes,
        routine,
        baseline,
        terrain_texts,
        terrains,
        prepared,
        source,
    })
}

/// `sweep-ROUTINE`, or `sweep-ROUTINE-K-of-N` for a shard.
fn default_dir(routine: &str, shard: Shard) -> PathBuf {
    PathBuf::from(if shard == Shard::WHOLE {
        format!("sweep-{routine}")
    } else {
        format!("sweep-{routine}-{}-of-{}", shard.index, shard.count)
    })
}

/// `sweep.json`: everything that identifies the sweep, so shards can be checked to belong
/// together; `complete` is set once the trials ran.
fn manifest(args: &SweepArgs, file: &Path, sweep: &Resolved, jobs: usize, shard: Shard) -> Manifest {
    Manifest {
        shovel: env!("CARGO_PKG_VERSION").to_owned(),
        file: file.display().to_string(),
        source_fnv64: fnv64(&sweep.source),
        routine: sweep.routine.clone(),
        baseline: sweep.baseline.clone(),
        controller: args.controller.clone(),
        axes: sweep
            .axes
            .iter()
            .map(|a| AxisRecord {
                key: a.key.clone(),
                values: a.values.clone(),
            })
            .collect(),
        settings: sweep.prepared.iter().map(|p| p.setting.label.clone()).collect(),
        terrains: sweep.terrain_texts.clone(),
        trials: args.trials,
        seed: args.seed,
        jobs,
        shard,
        complete: false,
    }
}

/// Prints each job that could not run or ended in a guard trip or a failure; returns how many.
fn report_failed_jobs(sweep: &Resolved, seed: u64, done: &[(Job, JobOutcome)]) -> usize {
    let mut failed = 0;
    for (job, outcome) in done {
        let problem = match outcome {
            JobOutcome::Error(message) => Some(message.clone()),
            JobOutcome::Ran(m) if matches!(m.ending, "guard" | "failed") => {
                Some(format!("the trial ended in `{}`", m.ending))
            }
            _ => None,
        };
        if let Some(problem) = problem {
            stdio::eprintln(format!(
                "error: job {} (setting `{}`, terrain `{}`, seed {}): {problem}",
                job.index,
                sweep.prepared[job.setting].setting.label,
                sweep.terrain_texts[job.terrain],
                job.seed(seed)
            ));
            failed += 1;
        }
    }
    failed
}

/// Writes the CSV, the manifest and (for a whole sweep) the figure; returns the figure's summary
/// (empty for a shard) for standard output.
fn write_results(
    dir: &Path,
    manifest: &Manifest,
    table: &Table,
    with_figure: bool,
) -> Result<String, String> {
    let csv = dir.join(results::FILE);
    table.write(&csv).map_err(|e| e.to_string())?;
    manifest.write(dir).map_err(|e| e.to_string())?;
    let mut wrote = vec![format!("`{}` ({} rows)", csv.display(), table.rows.len())];
    let mut summary = String::new();
    if with_figure {
        let fig = build_figure(manifest, table, &csv)?;
        let path = dir.join(FIGURE_FILE);
        let text = svg::render(&fig).map_err(|e| format!("cannot draw the figure: {e}"))?;
        crate::output::replace(&path, text).map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
        wrote.push(format!("`{}`", path.display()));
        summary = figure::summary(&fig);
    } else {
        wrote.push(format!(
            "shard {}: merge the shards with `shovel sweep merge` for the figure",
            manifest.shard
        ));
    }
    stdio::eprintln(format!("wrote {}", wrote.join(", ")));
    Ok(summary)
}

fn build_figure(manifest: &Manifest, table: &Table, csv: &Path) -> Result<figure::Figure, String> {
    let observations = table
        .observations(&manifest.plan(), csv)
        .map_err(|e| e.to_string())?;
    let keys: Vec<String> = manifest.axes.iter().map(|a| a.key.clone()).collect();
    Ok(figure::figure(
        &sweep::title(&keys, &manifest.routine, &manifest.baseline),
        &manifest.settings,
        &manifest.terrains,
        &observations,
    ))
}

fn run_merge(dirs: &[PathBuf], out: Option<&Path>) -> Outcome {
    let mut parts = Vec::with_capacity(dirs.len());
    for dir in dirs {
        let part = Manifest::read(dir)
            .map_err(|e| e.to_string())
            .and_then(|manifest| {
                let table = Table::read(&dir.join(results::FILE)).map_err(|e| e.to_string())?;
                Ok(Part {
                    dir: dir.clone(),
                    manifest,
                    table,
                })
            });
        parts.push(part.map_err(Failure::user)?);
    }
    let (manifest, table) = merge(&parts).map_err(|err| Failure::user(format!("cannot merge: {err}")))?;
    let dir = out.map_or_else(
        || PathBuf::from(format!("sweep-{}", manifest.routine)),
        Path::to_path_buf,
    );
    std::fs::create_dir_all(&dir)
        .map_err(|err| Failure::user(format!("cannot create `{}`: {err}", dir.display())))?;
    stdio::print(write_results(&dir, &manifest, &table, true).map_err(Failure::user)?)
}
