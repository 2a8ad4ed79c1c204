//! A job, planned whole and then run scoop by scoop. [`plan_job`] is the job's preflight: every
//! scoop at every entry point (at the highest and the deepest surface a touch may find), every
//! retry, the approach to each, the dump after each and the move home, in the order they will
//! run; the first refusal names the scoop and its entry point. [`simulate_job`] runs the plan on
//! one [`TerrainModel`] that remembers — its height map, loosened bed and spoil carry over, the
//! load leaves the box at every dump — so each scoop meets the surface the last one left; a
//! touch finds that surface under the cutting edge. What a protective stop or a refused scoop
//! does to the job is its [`AfterStop`] policy.

use super::metrics::TrialMetrics;
use super::run;
use super::simulate::{SimError, TrialSetup, sim_backend, snapshot};
use crate::control::Control;
use crate::job::{AfterStop, Job, JobEnd, Surface, lowered, placed};
use crate::pipeline::compile_and_preflight;
use crate::record::{Level, Recorder, ScoopRecord};
use crate::robot::approach::{self, ApproachSettings};
use crate::robot::motion::{self, MotionError};
use crate::robot::preflight::Planned;
use crate::robot::ur5e::Joints;
use crate::robot::{dump, retract};
use crate::routine::{Routine, Start};
use crate::terrain::spec::Terrain;
use crate::terrain::{TerrainModel, VolumeBalance};
use crate::trajectory::DT;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};

/// Why a job cannot start: the scoop (from 1) whose plan was refused, where, which part of it,
/// and why.
#[derive(Debug, Clone, PartialEq)]
pub struct JobRefused {
    pub scoop: usize,
    pub entry: Start,
    /// "the scoop", "the retry", "the approach", "the dump", "the move home", …
    pub part: String,
    pub reason: String,
}

impl std::fmt::Display for JobRefused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = self.entry.entry;
        write!(
            f,
            "scoop {} at ({:.3}, {:.3}, {:.3}) m, heading {:.1}°: {}: {}",
            self.scoop,
            p.x,
            p.y,
            p.z,
            self.entry.heading.to_degrees(),
            self.part,
            self.reason
        )
    }
}

/// One routine at one entry point, proved.
#[derive(Debug, Clone)]
pub struct Proved {
    pub routine: Routine,
    pub planned: Planned,
}

/// One scoop of the plan.
#[derive(Debug, Clone)]
pub struct PlannedScoop {
    /// Its entry point on the assumed surface.
    pub entry: Start,
    /// The routine placed there (with a touch, placed again at the contact when it runs).
    pub scoop: Proved,
    pub retry: Option<Proved>,
    /// The planned approach from where the last dump left the arm (the job's start for the
    /// first) to the hover pose and down to the entry, without a touch's own descent (s).
    pub approach_s: f64,
    /// The planned dump after it (s).
    pub dump_s: f64,
}

/// A scoop's routine and its retry's, proved at one entry point.
type ScoopAndRetry = (Proved, Option<Proved>);

/// The whole job, proved.
#[derive(Debug, Clone)]
pub struct JobPlan {
    pub scoops: Vec<PlannedScoop>,
    /// The move home at the end (0 when the job ends where it is).
    pub home_s: f64,
}

/// Compiles and preflights the whole job before anything moves, from the arm at `start`
/// joints, with the approach settings of the robot's configuration.
pub fn plan_job(job: &Job, start: &Joints, settings: &ApproachSettings) -> Result<JobPlan, Box<JobRefused>> {
    let mut scoops = Vec::with_capacity(job.scoops);
    let mut proved: Vec<((usize, usize), ScoopAndRetry)> = Vec::new();
    let mut current = *start;
    let deepest = job.surface.deepest_m();
    let above = match job.surface {
        Surface::Touch(touch) => touch.above_m,
        Surface::Assume => 0.0,
    };
    for k in 0..job.scoops {
        let Some((template, entry)) = job.scoop(k) else {
            break;
        };
        let refused = |part: &str, reason: String| {
            Box::new(JobRefused {
                scoop: k + 1,
                entry: *entry,
                part: part.to_owned(),
                reason,
            })
        };
        // Proved from the joints the arm will be on when the scoop starts (where the last dump
        // left it), so the approach's IK branch and the scoop's are the same. A routine at an
        // entry point proved before (the line's second pass) is proved again only if the arm
        // now comes to it on another branch.
        let key = (k % job.routines.len(), k % job.entries.len());
        let from = current;
        let prove_all = |routine: &Routine, what: &str| -> Result<Proved, Box<JobRefused>> {
            // A touch may find the surface anywhere from the top of its descent to its deepest:
            // both ends are proved, the scoop keeps the assumed one.
            if above > 0.0 {
                prove(&placed(routine, &lowered(entry, -above)), &from)
                    .map_err(|r| refused(&format!("{what} on the highest surface a touch may find"), r))?;
            }
            if deepest > 0.0 {
                prove(&placed(routine, &lowered(entry, deepest)), &from)
                    .map_err(|r| refused(&format!("{what} on the deepest surface a touch may find"), r))?;
            }
            prove(&placed(routine, entry), &from).map_err(|r| refused(what, r))
        };
        let prove_both = || -> Result<(Proved, Option<Proved>), Box<JobRefused>> {
            let scoop = prove_all(template, "the scoop")?;
            let retry = match &job.after_stop {
                AfterStop::Retry(routine) => Some(prove_all(routine, "the retry")?),
                AfterStop::Stop | AfterStop::Skip => None,
            };
            Ok((scoop, retry))
        };
        let cached = proved.iter().find(|(k, _)| *k == key).map(|(_, p)| p.clone());
        let (scoop, retry, approach) = match cached {
            Some((scoop, retry)) => match approach_to(&current, &scoop, job, settings) {
                Ok(seconds) => (scoop, retry, Ok(seconds)),
                Err(_) => {
                    let (scoop, retry) = prove_both()?;
                    let approach = approach_to(&current, &scoop, job, settings);
                    (scoop, retry, approach)
                }
            },
            None => {
                let (scoop, retry) = prove_both()?;
                proved.push((key, (scoop.clone(), retry.clone())));
                let approach = approach_to(&current, &scoop, job, settings);
                (scoop, retry, approach)
            }
        };
        let motion_refused = |part: &'static str| move |err: MotionError| refused(part, err.to_string());
        let approach_s = approach.map_err(motion_refused("the approach"))?;
        let mut dump_s = 0.0;
        // Every way the scoop can end — its own plan, or the retry's — must dump from there.
        for proved in std::iter::once(&scoop).chain(&retry) {
            let last = *proved
                .planned
                .joints()
                .last()
                .unwrap_or(proved.planned.entry_joints());
            let routine = &proved.routine;
            let planned = dump::plan(
                &last,
                &job.dump,
                routine.start.heading,
                &routine.tool,
                &routine.cell,
                settings,
            )
            .map_err(motion_refused("the dump"))?;
            if std::ptr::eq(proved, &scoop) {
                dump_s = planned.duration_s();
                current = planned.end(&last);
            }
        }
        if let Some(retry) = &retry {
            approach_to(&current, retry, job, settings)
                .map_err(motion_refused("the approach of the retry"))?;
        }
        scoops.push(PlannedScoop {
            entry: *entry,
            scoop,
            retry,
            approach_s,
            dump_s,
        });
    }
    let home_s = match (job.end, scoops.last()) {
        (JobEnd::Home, Some(last)) => {
            let routine = &last.scoop.routine;
            retract::home(
                &current,
                &routine.tool,
                &routine.cell,
                settings.rise_speed_m_s,
                settings.joint_speed_rad_s,
            )
            .map_err(|err| {
                Box::new(JobRefused {
                    scoop: scoops.len(),
                    entry: last.entry,
                    part: "the move home after it".into(),
                    reason: err.to_string(),
                })
            })?
            .targets()
            .len() as f64
                * DT
        }
        _ => 0.0,
    };
    Ok(JobPlan { scoops, home_s })
}

fn prove(routine: &Routine, start: &Joints) -> Result<Proved, String> {
    compile_and_preflight(routine, start)
        .map(|planned| Proved {
            routine: routine.clone(),
            planned,
        })
        .map_err(|diag| diag.message)
}

/// The approach from `current` to `proved`'s entry (s); with a touch, to the top of the touch's
/// descent, and the descent itself checked down to its deepest.
fn approach_to(
    current: &Joints,
    proved: &Proved,
    job: &Job,
    settings: &ApproachSettings,
) -> Result<f64, MotionError> {
    let routine = &proved.routine;
    let (tool, cell) = (&routine.tool, &routine.cell);
    let entry_pose = proved
        .planned
        .trajectory()
        .samples
        .first()
        .map_or_else(crate::geometry::Pose::identity, |s| s.pose);
    let planned = approach::plan(
        current,
        &entry_pose,
        proved.planned.entry_joints(),
        tool,
        cell,
        settings,
    )?;
    let mut samples = planned.rise.len() + planned.joint_move.len() + planned.descent.len();
    if let Surface::Touch(touch) = job.surface {
        let up = nalgebra::Translation3::new(0.0, 0.0, touch.above_m);
        let down = nalgebra::Translation3::new(0.0, 0.0, -touch.depth_m);
        let top = up * entry_pose;
        let to_top = motion::straight_line(
            &entry_pose,
            &top,
            proved.planned.entry_joints(),
            tool,
            1.0,
            "touch",
        )?;
        let from = to_top.last().map_or(*proved.planned.entry_joints(), |(_, q)| *q);
        // The path is checked at the approach's descent speed: the same line, sampled less
        // densely than the slow touch will stream it (the IK branch check holds at either).
        let check_speed = settings.descent_speed_m_s.max(touch.speed_m_s);
        let descent = motion::straight_line(
            &top,
            &(down * entry_pose),
            &from,
            tool,
            check_speed,
            "touch descent",
        )?;
        for (_, q) in &descent {
            motion::check_joint_limits(q, cell, "touch descent")?;
        }
        samples -= planned.descent.len();
    }
    Ok(samples as f64 * DT)
}

/// One scoop as it ran.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScoopResult {
    /// Which scoop of the job (from 1).
    pub scoop: usize,
    /// Whether this was the retry of that scoop.
    pub retry: bool,
    /// The entry point it started at (m): with a touch, on the surface found.
    pub entry: [f64; 3],
    /// How far below the assumed surface the touch found it (m; negative: above).
    pub touch_depth_m: Option<f64>,
    /// Its metrics; `volume_cm3` is what it dumped.
    pub metrics: TrialMetrics,
    /// Job time when it ended (s), transits and dumps included.
    pub job_time_s: f64,
    /// Why it did not run, when it did not (the touch found no surface, the placed scoop was
    /// refused).
    pub refused: Option<String>,
}

impl ScoopResult {
    /// The scoop as `/scoop` records it.
    pub fn record(&self) -> ScoopRecord {
        ScoopRecord {
            scoop: u32::try_from(self.scoop).unwrap_or(u32::MAX),
            retry: self.retry,
            routine: self.metrics.routine.clone(),
            entry: self.entry,
            touch_depth_m: self.touch_depth_m,
            volume_cm3: self.metrics.volume_cm3,
            pstop: self.metrics.pstop,
            completion: self.metrics.completion,
            ending: self.metrics.ending.to_owned(),
            job_time_s: self.job_time_s,
            refused: self.refused.clone(),
        }
    }
}

/// A whole job in the simulator.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JobTrial {
    pub job: String,
    pub terrain: String,
    pub seed: u64,
    pub scoops: Vec<ScoopResult>,
    /// Bank volume dumped over the job (cm³).
    pub total_volume_cm3: f64,
    /// Scoops that ended in a protective stop.
    pub pstops: usize,
    /// Job time: approaches, touches, scoops, dumps and the move home (s).
    pub duration_s: f64,
    /// Why the job ended before its last scoop, if it did.
    pub ended_early: Option<String>,
    /// Where the volume cut from the bed went over the job (m³), `dumped` among it.
    #[serde(skip)]
    pub balance: VolumeBalance,
    /// The height map at the end (for the plot of the dug surface).
    #[serde(skip)]
    pub surface: crate::record::GridSnapshot,
}

/// Runs a planned job on one terrain model with the seed and arm of `setup`; `recorder`, if
/// given, gets every tick (numbered on from scoop to scoop), a `/scoop` message and the terrain
/// after every scoop.
pub fn simulate_job(
    job: &Job,
    plan: &JobPlan,
    terrain: &Terrain,
    setup: &TrialSetup,
    mut recorder: Option<&mut Recorder>,
    interrupt: &AtomicBool,
) -> Result<JobTrial, SimError> {
    let first = plan.scoops.first().map_or(&job.routines[0], |s| &s.scoop.routine);
    let (tool, cell) = (&first.tool, &first.cell);
    let model = TerrainModel::new(terrain, cell, tool, setup.seed).map_err(|source| SimError::Terrain {
        terrain: terrain.name.clone(),
        source,
    })?;
    let mut backend = sim_backend(tool, cell, model, setup);
    if let Some(r) = recorder.as_deref_mut() {
        r.terrain(0, snapshot(&backend.medium));
    }
    let mut trial = JobTrial {
        job: job.name.clone(),
        terrain: terrain.name.clone(),
        seed: setup.seed,
        scoops: Vec::with_capacity(plan.scoops.len()),
        total_volume_cm3: 0.0,
        pstops: 0,
        duration_s: 0.0,
        ended_early: None,
        balance: VolumeBalance::default(),
        surface: crate::record::GridSnapshot::default(),
    };
    'job: for (k, scoop) in plan.scoops.iter().enumerate() {
        if let Some(budget) = job.time_budget_s {
            let next = scoop.approach_s + scoop.scoop.planned.trajectory().duration() + scoop.dump_s;
            if trial.duration_s + next > budget {
                trial.ended_early = Some(format!(
                    "scoop {} would end at {:.0} s, past the time budget {budget:.0} s",
                    k + 1,
                    trial.duration_s + next
                ));
                break;
            }
        }
        let mut attempt = Some((&scoop.scoop, false));
        while let Some((proved, retry)) = attempt.take() {
            trial.duration_s += scoop.approach_s;
            let (runnable, touch_depth_m) = match touched(job, proved, &mut backend.medium) {
                Ok(found) => found,
                Err(why) => {
                    trial.scoops.push(refused_scoop(
                        k,
                        retry,
                        proved,
                        terrain,
                        setup.seed,
                        why,
                        trial.duration_s,
                    ));
                    if matches!(job.after_stop, AfterStop::Stop) {
                        trial.ended_early = Some(format!("scoop {} was refused", k + 1));
                        break 'job;
                    }
                    attempt = after_stop(job, scoop, retry).map(|p| (p, true));
                    continue;
                }
            };
            let (routine, planned) = match &runnable {
                Some(p) => (&p.routine, &p.planned),
                None => (&proved.routine, &proved.planned),
            };
            if let Surface::Touch(touch) = job.surface {
                trial.duration_s += (touch.above_m + touch_depth_m.unwrap_or(0.0)).max(0.0) / touch.speed_m_s;
            }
            let control = Control::new(&routine.controller, &routine.cell);
            if let Some(r) = recorder.as_deref_mut() {
                r.begin_segment();
            }
            let outcome = run(
                &mut backend,
                planned,
                &control,
                recorder.as_deref_mut(),
                interrupt,
            );
            let dumped_cm3 = backend.medium.dump() * 1e6;
            trial.total_volume_cm3 += dumped_cm3;
            trial.duration_s += outcome.duration() + scoop.dump_s;
            let metrics = TrialMetrics::of(routine, &terrain.name, setup.seed, Some(dumped_cm3), &outcome);
            let stopped = metrics.pstop;
            trial.pstops += usize::from(stopped);
            let result = ScoopResult {
                scoop: k + 1,
                retry,
                entry: routine.start.entry.into(),
                touch_depth_m,
                metrics,
                job_time_s: trial.duration_s,
                refused: None,
            };
            if let Some(r) = recorder.as_deref_mut() {
                // At the scoop's last tick, in its segment.
                let last = outcome.ticks.saturating_sub(1);
                r.terrain(last, snapshot(&backend.medium));
                r.scoop(result.record());
                if let Some(cause) = backend.stop_cause {
                    let message = format!("scoop {}: protective stop at |f| = {:.1} N", k + 1, cause.force);
                    r.event(cause.tick, Level::Warning, message);
                }
            }
            trial.scoops.push(result);
            if interrupt.load(Ordering::Relaxed) {
                trial.ended_early = Some(format!("interrupted in scoop {}", k + 1));
                break 'job;
            }
            if stopped {
                if matches!(job.after_stop, AfterStop::Stop) {
                    trial.ended_early = Some(format!("a protective stop in scoop {}", k + 1));
                    break 'job;
                }
                attempt = after_stop(job, scoop, retry).map(|p| (p, true));
            }
        }
        if let Some(target) = job.target_volume_cm3.filter(|t| trial.total_volume_cm3 >= *t) {
            if k + 1 < plan.scoops.len() {
                trial.ended_early = Some(format!(
                    "{:.0} cm³ dumped, the target {target:.0} cm³ reached",
                    trial.total_volume_cm3
                ));
            }
            break;
        }
    }
    trial.duration_s += plan.home_s;
    trial.balance = backend.medium.volume_balance();
    trial.surface = snapshot(&backend.medium);
    Ok(trial)
}

/// The retry to run after the attempt that stopped or was refused, if the policy has one and it
/// was not the retry already.
fn after_stop<'a>(job: &Job, scoop: &'a PlannedScoop, was_retry: bool) -> Option<&'a Proved> {
    match (&job.after_stop, &scoop.retry, was_retry) {
        (AfterStop::Retry(_), Some(retry), false) => Some(retry),
        _ => None,
    }
}

/// With a touch: the guarded descent against the terrain model — the scoop at its entry
/// orientation, from `above` over the entry's height straight down at the touch's speed, one
/// terrain step a control period, until the vertical force on it reaches the threshold (what the
/// robot does, [`crate::run::robot_job`]) — and the scoop placed and proved there (`Some`), with
/// the depth found below the entry's height; on the assumed surface, nothing to do (`None`). The
/// descent's penetration is the bed's own: it loosens what it pushes into, as the robot's would.
fn touched(
    job: &Job,
    proved: &Proved,
    model: &mut TerrainModel,
) -> Result<(Option<Proved>, Option<f64>), String> {
    let Surface::Touch(touch) = job.surface else {
        return Ok((None, None));
    };
    let routine = &proved.routine;
    let Some(entry) = proved.planned.trajectory().samples.first().map(|s| s.pose) else {
        return Err("the scoop has no motion".into());
    };
    let assumed = entry.translation.vector.z;
    let step = nalgebra::Translation3::new(0.0, 0.0, -touch.speed_m_s * DT);
    let mut pose = nalgebra::Translation3::new(0.0, 0.0, touch.above_m) * entry;
    let mut contact = None;
    while pose.translation.vector.z > assumed - touch.depth_m {
        let next = step * pose;
        let wrench = model.step(&pose, &next, DT);
        pose = next;
        if wrench[2].abs() >= touch.force_n {
            contact = Some(pose.translation.vector.z);
            break;
        }
    }
    let Some(contact) = contact else {
        return Err(format!(
            "the touch found no surface within {:.0} cm below the entry's height",
            touch.depth_m * 100.0
        ));
    };
    let depth = assumed - contact;
    let here = placed(routine, &lowered(&routine.start, depth));
    prove(&here, proved.planned.entry_joints()).map(|p| (Some(p), Some(depth)))
}

fn refused_scoop(
    k: usize,
    retry: bool,
    proved: &Proved,
    terrain: &Terrain,
    seed: u64,
    why: String,
    job_time_s: f64,
) -> ScoopResult {
    let outcome = super::Outcome {
        ending: super::Ending::Completed,
        ticks: 0,
        completion: 0.0,
        peak_force: 0.0,
        peak_torque: 0.0,
        final_pose: crate::geometry::Pose::identity(),
    };
    let mut metrics = TrialMetrics::of(&proved.routine, &terrain.name, seed, Some(0.0), &outcome);
    metrics.ending = "refused";
    ScoopResult {
        scoop: k + 1,
        retry,
        entry: proved.routine.start.entry.into(),
        touch_depth_m: None,
        metrics,
        job_time_s,
        refused: Some(why),
    }
}

#[cfg(test)]
#[path = "job_tests.rs"]
mod tests;
