//! Running a sweep: every setting compiles and preflights once (in parallel), then the jobs of
//! the shard run on rayon's pool, each an independent simulated trial. A refused setting's jobs
//! finish at once as `refused`. When the interrupt flag is set, running trials stop and jobs not
//! yet started are skipped; neither appears in the results.

use super::jobs::{Job, Plan, Shard};
use super::results::Outcome;
use super::settings::Setting;
use crate::diag::Diagnostic;
use crate::pipeline;
use crate::robot::preflight::{HOME, Planned};
use crate::run::Ending;
use crate::run::simulate::{Pace, simulate_trial};
use crate::terrain::spec::Terrain;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// A setting with its compiled, preflighted trajectory, or the diagnostic that refused it.
#[derive(Debug)]
pub struct Prepared {
    pub setting: Setting,
    pub planned: Result<Planned, Diagnostic>,
}

/// Compiles and preflights every setting from the robot's home joints, as `check` does.
pub fn prepare(settings: Vec<Setting>) -> Vec<Prepared> {
    settings
        .into_par_iter()
        .map(|setting| {
            let planned = pipeline::compile_and_preflight(&setting.routine, &HOME);
            Prepared { setting, planned }
        })
        .collect()
}

/// What a sweep run needs besides the settings.
pub struct Run<'a> {
    pub plan: Plan,
    pub shard: Shard,
    pub terrains: &'a [Terrain],
    /// Trial k uses `seed + k`.
    pub seed: u64,
    pub interrupt: &'a AtomicBool,
    /// Called once per finished (or refused) job, from any thread: the progress bar.
    pub on_done: &'a (dyn Fn() + Sync),
}

/// Runs the shard's jobs; the finished ones come back in job order.
pub fn run(prepared: &[Prepared], run: &Run<'_>) -> Vec<(Job, Outcome)> {
    let jobs: Vec<Job> = run.plan.jobs(run.shard).collect();
    jobs.into_par_iter()
        .filter_map(|job| {
            if run.interrupt.load(Ordering::Relaxed) {
                return None;
            }
            let setting = &prepared[job.setting];
            let outcome = match &setting.planned {
                Err(_) => Outcome::Refused,
                Ok(planned) => {
                    let trial = simulate_trial(
                        &setting.setting.routine,
                        planned,
                        &run.terrains[job.terrain],
                        job.seed(run.seed),
                        Pace::Fast,
                        None,
                        run.interrupt,
                    );
                    match trial {
                        Ok(trial) if matches!(trial.outcome.ending, Ending::Interrupted { .. }) => {
                            return None;
                        }
                        Ok(trial) => Outcome::Ran(trial.metrics),
                        Err(err) => Outcome::Error(err.to_string()),
                    }
                }
            };
            (run.on_done)();
            Some((job, outcome))
        })
        .collect()
}
