//! A job in the simulator: scoop after scoop at a list of entry points on one terrain that
//! remembers. Every scoop is compiled and preflighted before the first moves (the first refusal
//! names the scoop and its entry point); then each runs through the ordinary loop on the same
//! [`TerrainModel`] — its height map, loosened bed and spoil carry over — and the load is dumped
//! out of the box after it, so the next scoop meets the surface the last one left. What a
//! protective stop does to the job is its [`AfterStop`] policy: end the job, skip to the next
//! entry, or retry the same entry once with another routine (the paper's finding as a policy:
//! the plain cut, then the swivel).

use super::metrics::TrialMetrics;
use super::run;
use super::simulate::{SimError, TrialSetup};
use crate::backend::sim::SimBackend;
use crate::control::Control;
use crate::diag::Diagnostic;
use crate::robot::preflight::{HOME, Planned};
use crate::routine::{Routine, Start};
use crate::terrain::spec::Terrain;
use crate::terrain::{TerrainModel, VolumeBalance};
use std::sync::atomic::{AtomicBool, Ordering};

/// What a protective stop does to the job.
#[derive(Debug, Clone, PartialEq)]
pub enum AfterStop {
    /// The job ends with the stopped scoop.
    Stop,
    /// On to the next entry point.
    Skip,
    /// The same entry point once more with this routine (placed there as the first was).
    Retry(Box<Routine>),
}

/// A job as plain data: the routines used in turn at the entry points, and the policies.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    pub name: String,
    /// Used in turn: scoop k runs `routines[k % routines.len()]`.
    pub routines: Vec<Routine>,
    /// Where each scoop starts: its entry point and heading (one scoop each, in order).
    pub entries: Vec<Start>,
    pub after_stop: AfterStop,
    /// The job ends once this much (bank volume, cm³) has been dumped.
    pub target_volume_cm3: Option<f64>,
}

/// One scoop, compiled and proved, and the retry's when the policy has one.
#[derive(Debug, Clone)]
pub struct PlannedScoop {
    pub entry: Start,
    pub routine: Routine,
    pub planned: Planned,
    pub retry: Option<(Routine, Planned)>,
}

/// `routine` moved so that it starts at `entry` (its cell, tool and motion unchanged).
pub fn placed(routine: &Routine, entry: &Start) -> Routine {
    Routine {
        start: *entry,
        ..routine.clone()
    }
}

/// Why a job cannot start: the scoop (from 1) whose plan was refused, where, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct JobRefused {
    pub scoop: usize,
    pub entry: Start,
    pub retry: bool,
    pub diagnostic: Diagnostic,
}

impl std::fmt::Display for JobRefused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = self.entry.entry;
        let which = if self.retry { "the retry of scoop" } else { "scoop" };
        write!(
            f,
            "{which} {} at ({:.3}, {:.3}, {:.3}) m, heading {:.1}°: {}",
            self.scoop,
            p.x,
            p.y,
            p.z,
            self.entry.heading.to_degrees(),
            self.diagnostic.message
        )
    }
}

/// Compiles and preflights every scoop of `job` (and every retry) before anything moves; the
/// first refusal, with its scoop and entry point.
pub fn plan_job(job: &Job) -> Result<Vec<PlannedScoop>, Box<JobRefused>> {
    let refused = |scoop: usize, entry: &Start, retry: bool, diagnostic: Diagnostic| {
        Box::new(JobRefused {
            scoop,
            entry: *entry,
            retry,
            diagnostic,
        })
    };
    let prove = |routine: &Routine| crate::pipeline::compile_and_preflight(routine, &HOME);
    let mut scoops = Vec::with_capacity(job.entries.len());
    for (k, entry) in job.entries.iter().enumerate() {
        let Some(template) = job.routines.get(k % job.routines.len().max(1)) else {
            break;
        };
        let routine = placed(template, entry);
        let planned = prove(&routine).map_err(|d| refused(k + 1, entry, false, d))?;
        let retry = match &job.after_stop {
            AfterStop::Retry(template) => {
                let routine = placed(template, entry);
                let planned = prove(&routine).map_err(|d| refused(k + 1, entry, true, d))?;
                Some((routine, planned))
            }
            AfterStop::Stop | AfterStop::Skip => None,
        };
        scoops.push(PlannedScoop {
            entry: *entry,
            routine,
            planned,
            retry,
        });
    }
    Ok(scoops)
}

/// One scoop as it ran: which entry (from 1), whether it was the retry, its metrics (volume:
/// what it dumped).
#[derive(Debug, Clone, PartialEq)]
pub struct ScoopResult {
    pub scoop: usize,
    pub retry: bool,
    pub metrics: TrialMetrics,
}

/// A whole job in the simulator.
#[derive(Debug, Clone, PartialEq)]
pub struct JobTrial {
    pub scoops: Vec<ScoopResult>,
    /// Bank volume dumped over the job (cm³).
    pub total_volume_cm3: f64,
    /// Why the job ended early, if it did (a stop under `AfterStop::Stop`, the target reached,
    /// an interrupt).
    pub ended_early: Option<String>,
    /// Where the volume cut from the bed went over the job (m³), `dumped` among it.
    pub balance: VolumeBalance,
}

/// Runs the planned scoops of `job` on one terrain model with the seed and arm of `setup`.
pub fn simulate_job(
    job: &Job,
    scoops: &[PlannedScoop],
    terrain: &Terrain,
    setup: &TrialSetup,
    interrupt: &AtomicBool,
) -> Result<JobTrial, SimError> {
    let Some(first) = scoops.first() else {
        return Ok(JobTrial {
            scoops: Vec::new(),
            total_volume_cm3: 0.0,
            ended_early: None,
            balance: VolumeBalance::default(),
        });
    };
    let (tool, cell) = (&first.routine.tool, &first.routine.cell);
    let model = TerrainModel::new(terrain, cell, tool, setup.seed).map_err(|source| SimError::Terrain {
        terrain: terrain.name.clone(),
        source,
    })?;
    let arm = &setup.arm;
    let mut backend = SimBackend::new(tool, cell, model).with_arm(
        &arm.model,
        arm.lookahead_time_s,
        arm.gain,
        arm.bias_samples,
    );
    let mut results = Vec::with_capacity(scoops.len());
    let mut total_cm3 = 0.0;
    let mut ended_early = None;
    'job: for (k, scoop) in scoops.iter().enumerate() {
        let mut attempt = Some((&scoop.routine, &scoop.planned, false));
        while let Some((routine, planned, retry)) = attempt.take() {
            let control = Control::new(&routine.controller, &routine.cell);
            let outcome = run(&mut backend, planned, &control, None, interrupt);
            let dumped_cm3 = backend.medium.dump() * 1e6;
            total_cm3 += dumped_cm3;
            let metrics = TrialMetrics::of(routine, &terrain.name, setup.seed, Some(dumped_cm3), &outcome);
            let stopped = metrics.pstop;
            results.push(ScoopResult {
                scoop: k + 1,
                retry,
                metrics,
            });
            if interrupt.load(Ordering::Relaxed) {
                ended_early = Some(format!("interrupted in scoop {}", k + 1));
                break 'job;
            }
            if stopped {
                match (&job.after_stop, &scoop.retry, retry) {
                    (AfterStop::Stop, _, _) => {
                        ended_early = Some(format!("a protective stop in scoop {}", k + 1));
                        break 'job;
                    }
                    (AfterStop::Retry(_), Some((routine, planned)), false) => {
                        attempt = Some((routine, planned, true));
                    }
                    _ => {}
                }
            }
        }
        if let Some(target) = job.target_volume_cm3.filter(|t| total_cm3 >= *t) {
            if k + 1 < scoops.len() {
                ended_early = Some(format!(
                    "{total_cm3:.0} cm³ dumped, the target {target:.0} cm³ reached"
                ));
            }
            break;
        }
    }
    Ok(JobTrial {
        scoops: results,
        total_volume_cm3: total_cm3,
        ended_early,
        balance: backend.medium.volume_balance(),
    })
}
