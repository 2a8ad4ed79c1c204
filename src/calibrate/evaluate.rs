//! Running candidates: every cell's routine compiles and preflights once ([`prepare`]) — the
//! terrain does not change the trajectory — and a batch of candidates × cells × trials runs on
//! rayon's pool as independent simulated trials ([`run`]). Trial k of every cell and every
//! candidate uses seed `seed + k` (common random numbers: candidates differ only in their
//! parameters), and the results come back in candidate, cell, trial order however the pool
//! scheduled them.
//!
//! A trial whose arm or guard could not follow the controller under load — a joint driven past
//! its speed or position limit, the guard refusing a jump — ends before its plan does, as a
//! UR5e's safety system would end it: it counts as a stop at the share of the path it reached,
//! with nothing held. A candidate whose terrain the checker refuses, or one of whose trials
//! cannot be simulated at all, is **infeasible** for that cell: it is reported and costs
//! [`INFEASIBLE`], so the search moves away from it.

use super::error::CalibrateError;
use super::objective::{Settings, Simulated, Terms};
use crate::check::calibration::spec::{Cell, Measured};
use crate::pipeline;
use crate::robot::preflight::HOME;
use crate::robot::preflight::Planned;
use crate::routine::Routine;
use crate::run::Ending;
use crate::run::simulate::{Pace, simulate_trial};
use crate::terrain::spec::Terrain;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};

/// What an infeasible cell costs (the objective of a feasible cell is rarely above 100).
pub const INFEASIBLE: f64 = 1.0e6;

/// A routine compiled and preflighted from the robot's home joints, as `check` does.
#[derive(Debug)]
pub struct Prepared {
    pub routine: Routine,
    pub planned: Planned,
}

/// Compiles and preflights each distinct routine of the cells once; returns them and, per cell,
/// the index of its routine. A refusal stops the calibration (nothing can be fitted to a
/// routine that cannot run).
pub fn prepare(cells: &[Cell]) -> Result<(Vec<Prepared>, Vec<usize>), CalibrateError> {
    let mut routines: Vec<&Routine> = Vec::new();
    let mut of_cell = Vec::with_capacity(cells.len());
    for cell in cells {
        let index = match routines.iter().position(|r| **r == cell.routine) {
            Some(i) => i,
            None => {
                routines.push(&cell.routine);
                routines.len() - 1
            }
        };
        of_cell.push(index);
    }
    let prepared: Vec<Result<Prepared, CalibrateError>> = routines
        .into_par_iter()
        .map(|routine| {
            pipeline::compile_and_preflight(routine, &HOME)
                .map(|planned| Prepared {
                    routine: routine.clone(),
                    planned,
                })
                .map_err(|diag| CalibrateError::Refused(Box::new(diag)))
        })
        .collect();
    Ok((prepared.into_iter().collect::<Result<_, _>>()?, of_cell))
}

/// One cell's result for one candidate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CellOutcome {
    Ran(Simulated),
    /// Why the candidate cannot be judged on this cell.
    Infeasible(String),
}

/// A cell's weighted share of the objective: its terms where its trials ran, [`INFEASIBLE`]
/// where the candidate could not be judged, `None` for a cell that measured nothing.
pub fn cost(measured: Option<&Measured>, outcome: &CellOutcome, settings: &Settings) -> Option<f64> {
    let measured = measured?;
    Some(match outcome {
        CellOutcome::Ran(sim) => Terms::of(measured, sim, settings).weighted(settings),
        CellOutcome::Infeasible(_) => INFEASIBLE,
    })
}

/// A batch to run: for each candidate, the terrain it makes for each cell (`Err`: the checker
/// refused it).
pub struct Batch<'a> {
    pub prepared: &'a [Prepared],
    /// Per cell, its routine in `prepared`.
    pub routine_of: &'a [usize],
    /// The cells to run, as indices into `routine_of`.
    pub cells: &'a [usize],
    pub terrains: &'a [Vec<Result<Terrain, String>>],
    pub trials: u32,
    pub seed: u64,
    /// How a P-stopped trial's volume counts.
    pub pstop_volume: super::objective::PstopVolume,
    pub interrupt: &'a AtomicBool,
    /// Called once per finished trial, from any thread: the progress bar.
    pub on_trial: &'a (dyn Fn() + Sync),
}

/// One trial's result: `(pstop, completion ratio, held volume cm³)` or why it is infeasible.
type TrialResult = Result<(bool, f64, f64), String>;

/// Runs the batch; per candidate, its cells' outcomes in `cells` order, or `None` when the
/// interrupt stopped one of its trials.
pub fn run(batch: &Batch<'_>) -> Vec<Option<Vec<CellOutcome>>> {
    let m = batch.trials as usize;
    let per_candidate = batch.cells.len() * m;
    let jobs = batch.terrains.len() * per_candidate;
    let results: Vec<Option<TrialResult>> = (0..jobs)
        .into_par_iter()
        .map(|job| {
            let (candidate, rest) = (job / per_candidate, job % per_candidate);
            let (slot, k) = (rest / m, rest % m);
            let cell = batch.cells[slot];
            let terrain = match &batch.terrains[candidate][slot] {
                Ok(terrain) => terrain,
                Err(message) => {
                    (batch.on_trial)();
                    return Some(Err(format!("the terrain refuses the candidate: {message}")));
                }
            };
            if batch.interrupt.load(Ordering::Relaxed) {
                return None;
            }
            let prepared = &batch.prepared[batch.routine_of[cell]];
            let seed = batch.seed.wrapping_add(k as u64);
            let trial = simulate_trial(
                &prepared.routine,
                &prepared.planned,
                terrain,
                seed,
                Pace::Fast,
                None,
                batch.interrupt,
            );
            let result = match trial {
                Err(err) => Err(err.to_string()),
                Ok(trial) => match &trial.outcome.ending {
                    Ending::Interrupted { .. } => return None,
                    Ending::Guard { .. } | Ending::Failed { .. } => {
                        Ok((true, trial.metrics.completion / 100.0, 0.0))
                    }
                    _ => Ok((
                        trial.metrics.pstop,
                        trial.metrics.completion / 100.0,
                        trial.metrics.volume_cm3.unwrap_or(0.0),
                    )),
                },
            };
            (batch.on_trial)();
            Some(result)
        })
        .collect();
    results
        .chunks(per_candidate.max(1))
        .map(|candidate| {
            candidate
                .chunks(m.max(1))
                .map(|trials| {
                    let trials: Option<Vec<TrialResult>> = trials.iter().cloned().collect();
                    let trials = trials?;
                    Some(match trials.iter().find_map(|t| t.as_ref().err()) {
                        Some(problem) => CellOutcome::Infeasible(problem.clone()),
                        None => CellOutcome::Ran(Simulated::of(
                            &trials.into_iter().filter_map(Result::ok).collect::<Vec<_>>(),
                            batch.pstop_volume,
                        )),
                    })
                })
                .collect()
        })
        .collect()
}
