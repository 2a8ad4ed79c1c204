//! Running one test: compile and preflight its routine from HOME as `shovel sim` does (a routine
//! preflight refuses fails its test) — or plan its whole job as `sim --job` does — simulate the
//! trials in parallel (trial k with seed `seed + k`), and judge every expectation. A trial that ends in a guard trip or a simulator
//! failure fails the test whatever the expectations say: it is what `sim` reports as an error.

use super::{TestSpec, Verdict};
use crate::check::test_spec::Subject;
use crate::diag::Diagnostic;
use crate::job::Job;
use crate::pipeline;
use crate::robot::config::RobotConfig;
use crate::robot::preflight::HOME;
use crate::routine::Routine;
use crate::run::Ending;
use crate::run::job::{JobTrial, plan_job, simulate_job};
use crate::run::metrics::TrialMetrics;
use crate::run::simulate::{Pace, SimArm, TrialSetup, simulate_trial};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Why a test failed without its expectations being judged.
#[derive(Debug, Clone)]
pub enum Problem {
    /// The routine did not compile or preflight refused it.
    Refused(Box<Diagnostic>),
    /// A trial ended in a guard trip or a simulator failure.
    Trial {
        seed: u64,
        message: String,
    },
    Interrupted,
}

/// One test's result.
#[derive(Debug, Clone)]
pub struct TestRun {
    pub name: String,
    /// How many trials ran (0 when the routine or the job was refused).
    pub trials: usize,
    pub verdicts: Vec<Verdict>,
    pub problem: Option<Problem>,
    pub elapsed: Duration,
}

impl TestRun {
    pub fn passed(&self) -> bool {
        self.problem.is_none() && self.verdicts.iter().all(|v| v.holds)
    }
}

/// Runs several tests, in parallel with each other and within each.
pub fn run_all(specs: &[&TestSpec], interrupt: &AtomicBool) -> Vec<TestRun> {
    specs.par_iter().map(|spec| run_test(spec, interrupt)).collect()
}

pub fn run_test(spec: &TestSpec, interrupt: &AtomicBool) -> TestRun {
    let started = Instant::now();
    let (trials, verdicts, problem) = match &spec.subject {
        Subject::Routine(routine) => routine_trials(spec, routine, interrupt),
        Subject::Job(job) => job_trials(spec, job, interrupt),
    };
    TestRun {
        name: spec.name.clone(),
        trials,
        verdicts,
        problem,
        elapsed: started.elapsed(),
    }
}

type Judged = (usize, Vec<Verdict>, Option<Problem>);

fn routine_trials(spec: &TestSpec, routine: &Routine, interrupt: &AtomicBool) -> Judged {
    let planned = match pipeline::compile_and_preflight(routine, &HOME) {
        Ok(planned) => planned,
        Err(diag) => return (0, Vec::new(), Some(Problem::Refused(Box::new(diag)))),
    };
    let outcomes: Vec<Result<TrialMetrics, Problem>> = (0..u64::from(spec.trials))
        .into_par_iter()
        .map(|k| {
            let seed = spec.seed.wrapping_add(k);
            if interrupt.load(Ordering::Relaxed) {
                return Err(Problem::Interrupted);
            }
            let trial = simulate_trial(
                routine,
                &planned,
                &spec.terrain,
                seed,
                Pace::Fast,
                None,
                interrupt,
            )
            .map_err(|err| Problem::Trial {
                seed,
                message: err.to_string(),
            })?;
            match &trial.outcome.ending {
                Ending::Guard { tick, trip } => Err(Problem::Trial {
                    seed,
                    message: format!("the controller's guard tripped at tick {tick}: {trip}"),
                }),
                Ending::Failed { message, .. } => Err(Problem::Trial {
                    seed,
                    message: message.clone(),
                }),
                Ending::Interrupted { .. } => Err(Problem::Interrupted),
                _ => Ok(trial.metrics),
            }
        })
        .collect();
    let (trials, problem) = gather(outcomes);
    let verdicts = match problem {
        None => spec.expectations.iter().map(|e| e.judge(&trials)).collect(),
        Some(_) => Vec::new(),
    };
    (trials.len(), verdicts, problem)
}

/// A job test: the job planned from the cell's home joints with the default approach settings
/// (as `shovel sim --job` without `--config`), each trial a whole job.
fn job_trials(spec: &TestSpec, job: &Job, interrupt: &AtomicBool) -> Judged {
    let settings = RobotConfig::default().approach.settings();
    let home = job.routines.first().map_or(HOME, |r| r.cell.home);
    let plan = match plan_job(job, &home, &settings) {
        Ok(plan) => plan,
        Err(refused) => {
            let diag = Diagnostic::error(
                job.span,
                format!("preflight refuses job `{}`: {refused}", job.name),
            )
            .with_label("this job");
            return (0, Vec::new(), Some(Problem::Refused(Box::new(diag))));
        }
    };
    let outcomes: Vec<Result<JobTrial, Problem>> = (0..u64::from(spec.trials))
        .into_par_iter()
        .map(|k| {
            let seed = spec.seed.wrapping_add(k);
            if interrupt.load(Ordering::Relaxed) {
                return Err(Problem::Interrupted);
            }
            let setup = TrialSetup {
                seed,
                pace: Pace::Fast,
                arm: SimArm::ideal(),
            };
            let trial = simulate_job(job, &plan, &spec.terrain, &setup, None, interrupt).map_err(|err| {
                Problem::Trial {
                    seed,
                    message: err.to_string(),
                }
            })?;
            let failed = trial
                .scoops
                .iter()
                .find(|s| matches!(s.metrics.ending, "guard" | "failed"));
            match failed {
                Some(scoop) => Err(Problem::Trial {
                    seed,
                    message: format!("scoop {} ended in `{}`", scoop.scoop, scoop.metrics.ending),
                }),
                None if interrupt.load(Ordering::Relaxed) => Err(Problem::Interrupted),
                None => Ok(trial),
            }
        })
        .collect();
    let (trials, problem) = gather(outcomes);
    let verdicts = match problem {
        None => spec.expectations.iter().map(|e| e.judge_jobs(&trials)).collect(),
        Some(_) => Vec::new(),
    };
    (trials.len(), verdicts, problem)
}

/// The trials that ran, and the first problem (in seed order) if any did not.
fn gather<T>(outcomes: Vec<Result<T, Problem>>) -> (Vec<T>, Option<Problem>) {
    let mut trials = Vec::with_capacity(outcomes.len());
    let mut problem = None;
    for outcome in outcomes {
        match outcome {
            Ok(trial) => trials.push(trial),
            Err(p) => {
                problem.get_or_insert(p);
            }
        }
    }
    (trials, problem)
}
