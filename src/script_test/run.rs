//! Running one test: compile and preflight its routine from HOME as `shovel sim` does (a routine
//! preflight refuses fails its test), simulate the trials in parallel (trial k with seed
//! `seed + k`), and judge every expectation. A trial that ends in a guard trip or a simulator
//! failure fails the test whatever the expectations say: it is what `sim` reports as an error.

use super::{TestSpec, Verdict};
use crate::diag::Diagnostic;
use crate::pipeline;
use crate::robot::preflight::HOME;
use crate::run::Ending;
use crate::run::metrics::TrialMetrics;
use crate::run::simulate::{Pace, simulate_trial};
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
    /// The trials in seed order (empty when the routine was refused).
    pub trials: Vec<TrialMetrics>,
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
    let finish = |trials: Vec<TrialMetrics>, verdicts: Vec<Verdict>, problem: Option<Problem>| TestRun {
        name: spec.name.clone(),
        trials,
        verdicts,
        problem,
        elapsed: started.elapsed(),
    };
    let planned = match pipeline::compile_and_preflight(&spec.routine, &HOME) {
        Ok(planned) => planned,
        Err(diag) => return finish(Vec::new(), Vec::new(), Some(Problem::Refused(Box::new(diag)))),
    };
    let outcomes: Vec<Result<TrialMetrics, Problem>> = (0..u64::from(spec.trials))
        .into_par_iter()
        .map(|k| {
            let seed = spec.seed.wrapping_add(k);
            if interrupt.load(Ordering::Relaxed) {
                return Err(Problem::Interrupted);
            }
            let trial = simulate_trial(
                &spec.routine,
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
    let mut trials = Vec::with_capacity(outcomes.len());
    let mut problem = None;
    for outcome in outcomes {
        match outcome {
            Ok(metrics) => trials.push(metrics),
            Err(p) => {
                problem.get_or_insert(p);
            }
        }
    }
    let verdicts = if problem.is_none() {
        spec.expectations.iter().map(|e| e.judge(&trials)).collect()
    } else {
        Vec::new()
    };
    finish(trials, verdicts, problem)
}
