//! `shovel sim FILE [--routine R] [--terrain T] [--controller C] [--trials N] [--seed S]
//! [--record OUT.mcap] [--json]`: preflight as in `check`, then N trials on the
//! simulator, trial k with seed S + k; a table of mean ± sd, or one JSON line per trial. A P-stop
//! is a result (exit 0); a joint limit or a guard trip in simulation is a user error (exit 1);
//! Ctrl-C stops the trial, finalises the recording and exits 130.

use super::render::render_text;
use super::{Output, exit, interrupt, load, table};
use crate::check::{controller::read_controller, terrain::read_terrain};
use crate::pipeline;
use crate::record::{PstopLimits, Recorder, RunInfo};
use crate::robot::preflight::HOME;
use crate::run::Ending;
use crate::run::metrics::TrialMetrics;
use crate::run::simulate::{Pace, simulate_trial};
use std::path::Path;

pub struct Request<'a> {
    pub file: &'a Path,
    pub routine: Option<&'a str>,
    pub terrain: &'a str,
    pub controller: Option<&'a str>,
    pub trials: u32,
    pub seed: u64,
    pub record: Option<&'a Path>,
    pub json: bool,
    pub realtime: bool,
}

pub fn run(request: &Request<'_>, output: Output) -> i32 {
    let mut loaded = match load::routine(request.file, request.routine, output) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let terrain = match loaded.named("--terrain", request.terrain, "terrain", output, read_terrain) {
        Ok(terrain) => terrain,
        Err(code) => return code,
    };
    if let Some(text) = request.controller {
        match loaded.named("--controller", text, "controller", output, read_controller) {
            Ok(controller) => loaded.routine.controller = controller,
            Err(code) => return code,
        }
    }
    let routine = &loaded.routine;
    let planned = match pipeline::compile_and_preflight(routine, &HOME) {
        Ok(planned) => planned,
        Err(diag) => {
            eprint!("{}", render_text(&loaded.ws.sources, &[diag], output.color));
            return exit::USER;
        }
    };
    let interrupt = interrupt::catch();
    let mut recorder = match request.record {
        Some(path) => {
            let info = RunInfo {
                routine: routine.name.clone(),
                // The text the checker read (not a second read of the file).
                source: loaded.ws.sources.get(routine.span.file).text.clone(),
                controller: format!("{:?}", routine.controller),
                terrain: format!("{terrain:?}"),
                seed: request.seed,
                pstop_limits: Some(PstopLimits {
                    force: routine.cell.limits.force,
                    torque: routine.cell.limits.torque,
                }),
            };
            match Recorder::create(path, &info) {
                Ok(recorder) => Some(recorder),
                Err(err) => {
                    eprintln!("error: {err}");
                    return exit::USER;
                }
            }
        }
        None => None,
    };
    let mut trials: Vec<TrialMetrics> = Vec::with_capacity(request.trials as usize);
    let mut code = exit::OK;
    let mut unsettled: Vec<f64> = Vec::new();
    for k in 0..u64::from(request.trials) {
        let seed = request.seed.wrapping_add(k);
        let record = if k == 0 { recorder.as_mut() } else { None };
        let pace = if request.realtime {
            Pace::Realtime
        } else {
            Pace::Fast
        };
        let trial = match simulate_trial(routine, &planned, &terrain, seed, pace, record, &interrupt) {
            Ok(trial) => trial,
            Err(err) => {
                eprintln!("error: {err}");
                code = exit::USER;
                break;
            }
        };
        if request.json {
            match serde_json::to_string(&trial.metrics) {
                Ok(line) => println!("{line}"),
                Err(err) => eprintln!("error: cannot encode the metrics: {err}"),
            }
        }
        match &trial.outcome.ending {
            Ending::SettleTimeout => {
                let target = planned
                    .trajectory()
                    .samples
                    .last()
                    .map_or(trial.outcome.final_pose, |s| s.pose);
                let offset = (trial.outcome.final_pose.translation.vector - target.translation.vector).norm();
                unsettled.push(offset);
            }
            Ending::Guard { .. } | Ending::Failed { .. } => {
                eprintln!(
                    "error: trial {k} (seed {seed}): {}",
                    describe(&trial.outcome.ending)
                );
                code = exit::USER;
            }
            Ending::Interrupted { .. } => code = exit::INTERRUPTED,
            _ => {}
        }
        trials.push(trial.metrics);
        if code != exit::OK {
            break;
        }
    }
    if let Some(recorder) = recorder {
        match recorder.finish() {
            Ok(_) => {}
            Err(err) => {
                eprintln!("error: {err}");
                code = code.max(exit::USER);
            }
        }
    }
    if !unsettled.is_empty() {
        let worst = unsettled.iter().copied().fold(0.0, f64::max);
        eprintln!(
            "warning: {} of {} trials did not settle within 2 mm and 1° of the final pose in 3 s after the plan ended (up to {:.1} mm off: a held load's weight deflects the compliant tool by about m·g/K)",
            unsettled.len(),
            trials.len(),
            worst * 1000.0
        );
    }
    if code == exit::INTERRUPTED {
        eprintln!("interrupted: the simulated arm was stopped; the recording is complete");
    }
    if !request.json && !trials.is_empty() {
        print!(
            "{}",
            table::metrics(&trials, &format!("from seed {}", request.seed))
        );
    }
    code
}

fn describe(ending: &Ending) -> String {
    match ending {
        Ending::Guard { tick, trip } => format!("at tick {tick}: {trip}; the arm holds its last good pose"),
        Ending::Failed { message, .. } => format!("{message}; the simulated arm was stopped"),
        other => format!("{other:?}"),
    }
}
