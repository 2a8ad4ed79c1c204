//! `shovel sim FILE --job J [--trials N] [--seed S] [--terrain T] [--record OUT.mcap]
//! [--csv OUT.csv] [--format text|json] [--arm …]`: the whole job preflighted from the cell's
//! home joints (a refusal names the scoop and its entry, at the job's line), then N trials — a
//! trial is the whole job on one terrain that remembers, trial k with seed S + k — in parallel.
//! Text: trial 0's scoops and the job's totals over the trials; JSON: one line per trial (the
//! job's metrics with its scoops); CSV: one row per scoop of every trial. Trial 0 is recorded
//! (every scoop's ticks, `/scoop` and the terrain after each). Ctrl-C ends the job, finishes the
//! recording and exits 130.

use super::args::{Format, SimArgs};
use super::failure::{Failure, Outcome};
use super::{interrupt, load, outputs, stdio, table};
use crate::output::replace;
use crate::record::{PstopLimits, Recorder, RunInfo};
use crate::run::job::{JobTrial, plan_job, simulate_job};
use crate::run::simulate::{Pace, SimArm, TrialSetup};
use rayon::prelude::*;
use std::fmt::Write as _;

pub(super) fn run(request: &SimArgs, name: &str) -> Outcome {
    let mut loaded = load::job(&request.file, Some(name))?;
    let config = super::run::robot_config(request.config.as_deref())?;
    let arm = SimArm::of(request.arm.model(0).map_err(Failure::usage)?, &config);
    let inputs = outputs::inputs(&loaded.ws.sources);
    outputs::refuse_overwriting("--record", request.record.as_deref(), &inputs)?;
    outputs::refuse_overwriting("--csv", request.csv.as_deref(), &inputs)?;
    let terrain = loaded.terrain(&request.terrain)?;
    let job = &loaded.job;
    let first = &job.routines[0];
    let plan =
        plan_job(job, &first.cell.home, &config.approach.settings()).map_err(|r| loaded.refused(&r))?;
    let interrupt = interrupt::catch();
    let mut recorder = match &request.record {
        Some(path) => {
            let info = RunInfo {
                routine: format!("job {}", job.name),
                source: loaded.ws.sources.get(job.span.file).text.clone(),
                controller: format!("{:?}", first.controller),
                terrain: format!("{terrain:?}"),
                seed: request.seed,
                pstop_limits: Some(PstopLimits {
                    force: first.cell.limits.force,
                    torque: first.cell.limits.torque,
                }),
            };
            Some(Recorder::create(path, &info).map_err(|err| Failure::user(err.to_string()))?)
        }
        None => None,
    };
    let pace = if request.realtime {
        Pace::Realtime
    } else {
        Pace::Fast
    };
    let seeds: Vec<u64> = (0..u64::from(request.trials))
        .map(|k| request.seed.wrapping_add(k))
        .collect();
    let mut record = recorder.as_mut();
    let runs: Vec<(u64, Option<&mut Recorder>)> = seeds.iter().map(|s| (*s, record.take())).collect();
    let results: Vec<_> = runs
        .into_par_iter()
        .map(|(seed, record)| {
            let setup = TrialSetup { seed, pace, arm };
            simulate_job(job, &plan, &terrain, &setup, record, &interrupt)
        })
        .collect();
    let mut failure: Option<Failure> = None;
    let mut trials: Vec<JobTrial> = Vec::with_capacity(results.len());
    for result in results {
        match result {
            Ok(trial) => trials.push(trial),
            Err(err) => {
                failure = Some(Failure::user(err.to_string()));
                break;
            }
        }
    }
    if let Some(recorder) = recorder
        && let Err(err) = recorder.finish()
    {
        failure = Some(match failure {
            Some(first) => first.with_note(format!("error: {err}")),
            None => Failure::user(err.to_string()),
        });
    }
    let interrupted = trials.iter().any(|t| {
        t.ended_early
            .as_deref()
            .is_some_and(|e| e.starts_with("interrupted"))
    });
    if interrupted && failure.is_none() {
        failure = Some(Failure::interrupted(
            "the simulated job was stopped; the recording is complete",
        ));
    }
    if let Some(path) = &request.csv
        && let Err(err) = replace(path, csv(&trials))
    {
        failure = failure.or(Some(Failure::user(format!(
            "cannot write `{}`: {err}",
            path.display()
        ))));
    }
    let printed = if request.format() == Format::Json {
        trials.iter().try_for_each(|trial| {
            let line = serde_json::to_string(trial)
                .map_err(|err| Failure::user(format!("cannot encode the metrics: {err}")))?;
            stdio::println(line)
        })
    } else if trials.is_empty() {
        Ok(())
    } else {
        stdio::print(table::job(&trials, &format!("from seed {}", request.seed)))
    };
    failure = failure.or(printed.err());
    failure.map_or(Ok(()), Err)
}

/// One row per scoop of every trial (docs/data.md, "Job CSV").
pub(crate) fn csv(trials: &[JobTrial]) -> String {
    let mut out = String::from(
        "job,terrain,seed,scoop,retry,routine,entry_x_m,entry_y_m,entry_z_m,touch_depth_m,volume_cm3,pstop,completion,peak_force_n,peak_torque_nm,duration_s,ending,job_time_s\n",
    );
    for trial in trials {
        for s in &trial.scoops {
            let m = &s.metrics;
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                trial.job,
                trial.terrain,
                trial.seed,
                s.scoop,
                s.retry,
                m.routine,
                s.entry[0],
                s.entry[1],
                s.entry[2],
                s.touch_depth_m.map_or(String::new(), |d| d.to_string()),
                m.volume_cm3.map_or(String::new(), |v| v.to_string()),
                m.pstop,
                m.completion,
                m.peak_force_n,
                m.peak_torque_nm,
                m.duration_s,
                m.ending,
                s.job_time_s
            );
        }
    }
    out
}
