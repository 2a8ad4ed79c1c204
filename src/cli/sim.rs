//! `shovel sim FILE [--routine R] [--terrain T] [--controller C] [--trials N] [--seed S]
//! [--record OUT.mcap] [--format text|json] [--arm ideal|realistic …] [--config FILE]`:
//! preflight as in `check`, then N trials on the simulator (the ideal arm, or the realistic one
//! of docs/realistic.md), trial k with seed S + k (the terrain's and the sensor's); a table of mean ± sd, or one JSON line per trial
//! (`--format json`, or its older spelling `--json`). A P-stop
//! is a result (exit 0), and so is a joint the simulated safety system stops; a guard trip or an
//! unreachable pose in simulation is a user error (exit 1);
//! Ctrl-C stops the trial, finalises the recording and exits 130. Trials run on every core and
//! are reported in trial order; each is the same whichever core ran it (its seed decides).

use super::args::{Format, SimArgs};
use super::failure::{Code, Failure, Outcome};
use super::stdio;
use super::{interrupt, load, outputs, table};
use crate::pipeline;
use crate::record::{PstopLimits, Recorder, RunInfo};
use crate::robot::preflight::HOME;
use crate::run::Ending;
use crate::run::metrics::TrialMetrics;
use crate::run::simulate::{Pace, SimArm, TrialSetup, load_sag_m, simulate_trial_on, unsettled_beyond_sag};
use rayon::prelude::*;

pub(super) fn run(request: &SimArgs) -> Outcome {
    if let Some(job) = &request.job {
        return super::sim_job::run(request, job);
    }
    let mut loaded = load::routine(&request.file, request.routine.as_deref())?;
    let config = super::run::robot_config(request.config.as_deref())?;
    let arm = SimArm::of(request.arm.model(0).map_err(Failure::usage)?, &config);
    let inputs = outputs::inputs(&loaded.ws.sources);
    outputs::refuse_overwriting("--record", request.record.as_deref(), &inputs)?;
    let terrain = loaded.terrain("--terrain", &request.terrain)?;
    if let Some(text) = &request.controller {
        loaded.routine.controller = loaded.controller(text)?;
    }
    let routine = &loaded.routine;
    let planned = pipeline::compile_and_preflight(routine, &HOME)
        .map_err(|diag| Failure::diagnostics(Code::User, &loaded.ws.sources, vec![diag]))?;
    let interrupt = interrupt::catch();
    let mut recorder = match &request.record {
        Some(path) => {
            let info = RunInfo {
                routine: routine.name.clone(),
                source: loaded.source_text(),
                controller: format!("{:?}", routine.controller),
                terrain: format!("{terrain:?}"),
                seed: request.seed,
                pstop_limits: Some(PstopLimits {
                    force: routine.cell.limits.force,
                    torque: routine.cell.limits.torque,
                }),
            };
            Some(Recorder::create(path, &info).map_err(|err| Failure::user(err.to_string()))?)
        }
        None => None,
    };
    let json = request.format() == Format::Json;
    let mut trials: Vec<TrialMetrics> = Vec::with_capacity(request.trials as usize);
    let mut failure: Option<Failure> = None;
    let mut unsettled: Vec<(f64, f64)> = Vec::new();
    let pace = if request.realtime {
        Pace::Realtime
    } else {
        Pace::Fast
    };
    // Trials run on every core, a batch of one per core at a time (one at a time when paced at
    // the robot's rate); results are taken in trial order, so output is as from one core.
    let batch = match pace {
        Pace::Realtime => 1,
        Pace::Fast => rayon::current_num_threads().max(1) as u64,
    };
    let total = u64::from(request.trials);
    let mut first = 0;
    'batches: while first < total {
        let last = (first + batch).min(total);
        // Trial 0, and only it, is recorded.
        let mut record = if first == 0 { recorder.as_mut() } else { None };
        let jobs: Vec<(u64, Option<&mut Recorder>)> = (first..last).map(|k| (k, record.take())).collect();
        let results: Vec<_> = jobs
            .into_par_iter()
            .map(|(k, record)| {
                let seed = request.seed.wrapping_add(k);
                (
                    k,
                    seed,
                    simulate_trial_on(
                        routine,
                        &planned,
                        &terrain,
                        &TrialSetup { seed, pace, arm },
                        record,
                        &interrupt,
                    ),
                )
            })
            .collect();
        first = last;
        for (k, seed, result) in results {
            let trial = match result {
                Ok(trial) => trial,
                Err(err) => {
                    failure = Some(Failure::user(err.to_string()));
                    break 'batches;
                }
            };
            if json {
                let printed = match serde_json::to_string(&trial.metrics) {
                    Ok(line) => stdio::println(line),
                    Err(err) => Err(Failure::user(format!("cannot encode the metrics: {err}"))),
                };
                // The reader has gone (or the line cannot be made): the trials left would print
                // into nothing; the recording is finished below as on any early end.
                if let Err(stop) = printed {
                    failure = Some(stop);
                    break 'batches;
                }
            }
            match &trial.outcome.ending {
                Ending::SettleTimeout => {
                    let target = planned
                        .trajectory()
                        .samples
                        .last()
                        .map_or(trial.outcome.final_pose, |s| s.pose);
                    let offset =
                        (trial.outcome.final_pose.translation.vector - target.translation.vector).norm();
                    // A held load's weight sags the compliant tool by m·g/K: no cause for a
                    // warning. What is left beyond that is.
                    let sag = load_sag_m(trial.metrics.volume_cm3, &terrain, routine);
                    if unsettled_beyond_sag(offset, sag) {
                        unsettled.push((offset, sag));
                    }
                }
                Ending::Guard { .. } | Ending::Failed { .. } => {
                    failure = Some(Failure::user(format!(
                        "trial {k} (seed {seed}): {}",
                        describe(&trial.outcome.ending)
                    )));
                }
                Ending::Interrupted { .. } => {
                    failure = Some(Failure::interrupted(
                        "the simulated arm was stopped; the recording is complete",
                    ));
                }
                _ => {}
            }
            trials.push(trial.metrics);
            if failure.is_some() {
                break 'batches;
            }
        }
    }
    if let Some(recorder) = recorder
        && let Err(err) = recorder.finish()
    {
        // The run's own failure says more; a recording that could not be finished is one too.
        failure = Some(match failure {
            Some(first) => first.with_note(format!("error: {err}")),
            None => Failure::user(err.to_string()),
        });
    }
    if let Some((worst, sag)) = unsettled.iter().copied().max_by(|a, b| a.0.total_cmp(&b.0)) {
        stdio::eprintln(format!(
            "warning: {} of {} trials did not settle within 2 mm of the final pose in 3 s after the plan ended, beyond what the held load's weight explains (up to {:.1} mm off, of which m·g/K is {:.1} mm)",
            unsettled.len(),
            trials.len(),
            worst * 1000.0,
            sag * 1000.0
        ));
    }
    if !json && !trials.is_empty() {
        let printed = stdio::print(table::metrics(&trials, &format!("from seed {}", request.seed)));
        // A trial's own failure says more than a closed output.
        failure = failure.or(printed.err());
    }
    failure.map_or(Ok(()), Err)
}

fn describe(ending: &Ending) -> String {
    match ending {
        Ending::Guard { tick, trip } => format!("at tick {tick}: {trip}; the arm holds its last good pose"),
        Ending::Failed { message, .. } => format!("{message}; the simulated arm was stopped"),
        other => format!("{other:?}"),
    }
}
