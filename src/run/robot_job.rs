//! A job on the robot, end to end. Nothing moves before the whole job is planned from the
//! robot's own joints ([`plan_job`]: every scoop at the highest and the deepest surface a touch
//! may find, the approaches, the dumps, the move home). Then, scoop by scoop: the touch — the
//! approach to the top of the descent, the bias at rest there, and a guarded descent at the
//! touch's speed that stops on the first reading whose vertical force passes the threshold — the
//! routine placed on the surface found, proved again from the arm's joints and run as `shovel
//! run` runs a routine (`super::robot::run_routine`: approach, loop, weighing, rise), and the
//! dump; at the end the move home. Every motion goes through a freshly uploaded servo program,
//! and is stopped before the next is planned from the joints the robot reports. A protective
//! stop is handled by the job's policy: `stop` ends the job; `skip` and `retry` wait out the
//! controller's 5 s, unlock the stop through the dashboard and go on (the dump starts with the
//! rise). Ctrl-C ends the job after the routine's own retract; the recording — one per job, a
//! segment per scoop, `/scoop` after each — is complete however the job ends.

use super::park::{self, ParkRequest};
use super::robot::{
    MotionFailure, RobotError, RobotRequest, RobotTrial, abnormal, approach_tick, arm_state, resolve,
    run_routine, stream_once_ready, upload_program,
};
use crate::backend::Backend;
use crate::backend::ur5e::Ur5eBackend;
use crate::backend::ur5e::link::{Link, RobotState};
use crate::geometry::Pose;
use crate::job::{AfterStop, Job, JobEnd, Surface, Touch, lowered, placed};
use crate::pipeline;
use crate::record::{Level, Recorder, RunInfo, ScoopRecord};
use crate::robot::config::RobotConfig;
use crate::robot::motion::{self, MotionError};
use crate::robot::ur5e::Joints;
use crate::robot::wrench::WrenchFilter;
use crate::robot::{approach, dump};
use crate::routine::Routine;
use crate::run::Ending;
use crate::run::job::{JobRefused, plan_job};
use crate::run::realtime::Granted;
use crate::trajectory::DT;
use nalgebra::Translation3;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Everything a job on the robot needs.
pub struct RobotJobRequest<'a> {
    pub job: &'a Job,
    pub host: &'a str,
    pub config: &'a RobotConfig,
    pub record: Option<(&'a Path, RunInfo)>,
    pub interrupt: &'a AtomicBool,
    pub announce: &'a dyn Fn(&Granted),
    /// The terrain's name and bulk density: each scoop's weighed load becomes its volume.
    pub terrain: Option<(&'a str, f64)>,
    /// Run only the job's first scoops (a try-out of a long job).
    pub scoops: Option<usize>,
}

/// One scoop on the robot.
#[derive(Debug)]
pub struct RobotScoop {
    pub scoop: usize,
    pub retry: bool,
    pub routine: String,
    /// How far below the entry's height the touch found the surface (m).
    pub touch_depth_m: Option<f64>,
    /// The routine's run; `None` when the scoop was refused (the reason in `refused`).
    pub trial: Option<RobotTrial>,
    pub refused: Option<String>,
    /// The dump after it, in words.
    pub dump: String,
}

impl RobotScoop {
    fn record(&self, entry: [f64; 3], job_time_s: f64) -> ScoopRecord {
        let metrics = self.trial.as_ref().map(|t| &t.metrics);
        ScoopRecord {
            scoop: u32::try_from(self.scoop).unwrap_or(u32::MAX),
            retry: self.retry,
            routine: self.routine.clone(),
            entry,
            touch_depth_m: self.touch_depth_m,
            volume_cm3: metrics.and_then(|m| m.volume_cm3),
            pstop: metrics.is_some_and(|m| m.pstop),
            completion: metrics.map_or(0.0, |m| m.completion),
            ending: metrics.map_or("refused", |m| m.ending).to_owned(),
            job_time_s,
            refused: self.refused.clone(),
        }
    }

    fn stopped(&self) -> bool {
        self.refused.is_some() || self.trial.as_ref().is_some_and(|t| t.metrics.pstop)
    }
}

/// A job that ran (to its end, to its policy's end, or to Ctrl-C).
#[derive(Debug)]
pub struct RobotJob {
    pub scoops: Vec<RobotScoop>,
    pub ended_early: Option<String>,
    /// The move home, in words (or why there was none).
    pub home: String,
    /// Wall-clock time of the job (s).
    pub duration_s: f64,
}

/// Why a job on the robot could not go on.
#[derive(Debug, thiserror::Error)]
pub enum RobotJobError {
    #[error("preflight refuses job `{job}`: {refused}; nothing was sent, the arm did not move")]
    Refused { job: String, refused: Box<JobRefused> },
    /// Scoop `scoop` failed in a way the job cannot go on from; the scoops before it ran.
    #[error("scoop {scoop}: {error}")]
    Scoop {
        scoop: usize,
        error: Box<RobotError>,
        done: Box<RobotJob>,
    },
    #[error(transparent)]
    Robot(#[from] RobotError),
}

/// Runs the job on the robot at `request.host`.
pub fn run_job_on_robot(request: &RobotJobRequest<'_>) -> Result<RobotJob, RobotJobError> {
    let job = request.job;
    let config = request.config;
    let settings = config.approach.settings();
    let (_, state) = connect(request.host, config)?;
    if let Some(reason) = abnormal(&state) {
        let report = super::robot::RobotReport::of(String::new(), &state);
        return Err(RobotError::NotReady { report, reason }.into());
    }
    let plan = plan_job(job, &state.q, &settings).map_err(|refused| RobotJobError::Refused {
        job: job.name.clone(),
        refused,
    })?;
    let mut recorder = match &request.record {
        Some((path, info)) => Some(Recorder::create(path, info).map_err(RobotError::from)?),
        None => None,
    };
    let started = Instant::now();
    let mut done = RobotJob {
        scoops: Vec::new(),
        ended_early: None,
        home: "not homed".into(),
        duration_s: 0.0,
    };
    let limit = request.scoops.unwrap_or(usize::MAX);
    let result = (|| -> Result<(), (usize, Box<RobotError>)> {
        'job: for (k, planned) in plan.scoops.iter().enumerate().take(limit) {
            // The time budget, as in the simulator: no scoop starts whose plan would end past it
            // (here in wall-clock time since the job started).
            if let Some(budget) = job.time_budget_s {
                let next =
                    planned.approach_s + planned.scoop.planned.trajectory().duration() + planned.dump_s;
                let now = started.elapsed().as_secs_f64();
                if now + next > budget {
                    done.ended_early = Some(format!(
                        "scoop {} would end at {:.0} s, past the time budget {budget:.0} s",
                        k + 1,
                        now + next
                    ));
                    break 'job;
                }
            }
            let mut attempt = Some((&planned.scoop.routine, false));
            while let Some((routine, retry)) = attempt.take() {
                let scoop = run_scoop(request, k, routine, retry, recorder.as_mut())
                    .map_err(|e| (k + 1, Box::new(e)))?;
                let stopped = scoop.stopped();
                let pstopped = scoop.trial.as_ref().is_some_and(|t| t.metrics.pstop);
                let interrupted = request.interrupt.load(Ordering::Relaxed)
                    || scoop
                        .trial
                        .as_ref()
                        .is_some_and(|t| matches!(t.outcome.ending, Ending::Interrupted { .. }));
                // Where it started: on the surface the touch found.
                let mut entry = routine.start.entry;
                entry.z -= scoop.touch_depth_m.unwrap_or(0.0);
                let mut scoop = scoop;
                if interrupted {
                    scoop.dump = "not dumped: interrupted".into();
                    push_scoop(&mut done, scoop, entry.into(), &started, recorder.as_mut());
                    done.ended_early = Some(format!("interrupted in scoop {}", k + 1));
                    break 'job;
                }
                if pstopped {
                    if matches!(job.after_stop, AfterStop::Stop) {
                        scoop.dump = "not dumped: the job stops after a protective stop".into();
                        push_scoop(&mut done, scoop, entry.into(), &started, recorder.as_mut());
                        done.ended_early = Some(format!("a protective stop in scoop {}", k + 1));
                        break 'job;
                    }
                    unlock_after_stop(request).map_err(|e| (k + 1, Box::new(e)))?;
                }
                scoop.dump = dump_load(request, job, routine).map_err(|e| (k + 1, Box::new(e)))?;
                push_scoop(&mut done, scoop, entry.into(), &started, recorder.as_mut());
                if stopped {
                    match (&job.after_stop, &planned.retry, retry) {
                        (AfterStop::Stop, _, _) => {
                            done.ended_early = Some(format!("scoop {} was refused", k + 1));
                            break 'job;
                        }
                        (AfterStop::Retry(_), Some(proved), false) => attempt = Some((&proved.routine, true)),
                        _ => {}
                    }
                }
            }
            // The volume target counts what was weighed (with `--terrain`; without it no volume is
            // known and the target is never reached).
            let weighed: f64 = done
                .scoops
                .iter()
                .filter_map(|s| s.trial.as_ref().and_then(|t| t.metrics.volume_cm3))
                .sum();
            if let Some(target) = job.target_volume_cm3.filter(|t| weighed >= *t) {
                if k + 1 < plan.scoops.len().min(limit) {
                    done.ended_early = Some(format!(
                        "{weighed:.0} cm³ weighed, the target {target:.0} cm³ reached"
                    ));
                }
                break 'job;
            }
        }
        Ok(())
    })();
    if let Err((scoop, error)) = result {
        if let Some(r) = recorder.as_mut() {
            r.event(
                r.ticks().saturating_sub(1),
                Level::Error,
                format!("scoop {scoop}: {error}"),
            );
        }
        finish(recorder, &mut done, &started);
        return Err(RobotJobError::Scoop {
            scoop,
            error,
            done: Box::new(done),
        });
    }
    done.home = match (job.end, &done.ended_early) {
        (JobEnd::Stay, _) => "the job ends where the last dump left the arm (`end: \"stay\"`)".into(),
        (JobEnd::Home, Some(why)) if why.starts_with("interrupted") => {
            "not homed: interrupted; `shovel robot home HOST` parks the arm".into()
        }
        (JobEnd::Home, _) => {
            let routine = &job.routines[0];
            let park = ParkRequest {
                host: request.host,
                config,
                tool: &routine.tool,
                cell: &routine.cell,
            };
            match park::home(&park, request.interrupt) {
                Ok(homed) => format!("homed: {}", homed.arm),
                Err(error) => format!("the move home failed: {error}"),
            }
        }
    };
    if let Some(r) = recorder.as_mut() {
        r.event(r.ticks().saturating_sub(1), Level::Info, done.home.clone());
    }
    finish(recorder, &mut done, &started);
    Ok(done)
}

fn finish(recorder: Option<Recorder>, done: &mut RobotJob, started: &Instant) {
    done.duration_s = started.elapsed().as_secs_f64();
    if let Some(r) = recorder
        && let Err(error) = r.finish()
    {
        done.home = format!("{}; the recording could not be finished: {error}", done.home);
    }
}

fn push_scoop(
    done: &mut RobotJob,
    scoop: RobotScoop,
    entry: [f64; 3],
    started: &Instant,
    recorder: Option<&mut Recorder>,
) {
    if let Some(r) = recorder {
        r.scoop(scoop.record(entry, started.elapsed().as_secs_f64()));
    }
    done.scoops.push(scoop);
}

/// One scoop: the touch when the job has one, then the routine placed on the surface found.
fn run_scoop(
    request: &RobotJobRequest<'_>,
    k: usize,
    template: &Routine,
    retry: bool,
    mut recorder: Option<&mut Recorder>,
) -> Result<RobotScoop, RobotError> {
    let job = request.job;
    let mut scoop = RobotScoop {
        scoop: k + 1,
        retry,
        routine: template.name.clone(),
        touch_depth_m: None,
        trial: None,
        refused: None,
        dump: String::new(),
    };
    let routine = match job.surface {
        Surface::Assume => template.clone(),
        Surface::Touch(touch) => match touch_off(request, template, &touch, recorder.as_deref_mut())? {
            Some(depth) => {
                scoop.touch_depth_m = Some(depth);
                placed(template, &lowered(&template.start, depth))
            }
            None => {
                scoop.refused = Some(format!(
                    "the touch found no surface within {:.0} cm below the entry's height",
                    touch.depth_m * 100.0
                ));
                return Ok(scoop);
            }
        },
    };
    let routine_request = RobotRequest {
        routine: &routine,
        host: request.host,
        config: request.config,
        record: None,
        interrupt: request.interrupt,
        announce: request.announce,
        terrain: request.terrain,
    };
    match run_routine(&routine_request, recorder) {
        Ok(trial) => scoop.trial = Some(trial),
        // Proved again on the surface found: a refusal now is a refused scoop, nothing moved.
        Err(RobotError::Preflight(diag)) => scoop.refused = Some(diag.message),
        Err(RobotError::Approach { source, .. }) => scoop.refused = Some(source.to_string()),
        Err(error) => return Err(error),
    }
    Ok(scoop)
}

/// The touch: approach to the top of the descent (`above` over the entry's height), the bias at
/// rest there, then straight down at the touch's speed until the vertical force passes the
/// threshold; the arm holds at the contact and the program is stopped. Returns how far below the
/// entry's height the surface was (m), or `None` when the descent reached its deepest without
/// contact.
fn touch_off(
    request: &RobotJobRequest<'_>,
    routine: &Routine,
    touch: &Touch,
    mut recorder: Option<&mut Recorder>,
) -> Result<Option<f64>, RobotError> {
    let config = request.config;
    let (tool, cell) = (&routine.tool, &routine.cell);
    let (mut link, state) = connect(request.host, config)?;
    let top = placed(routine, &lowered(&routine.start, -touch.above_m));
    let proved =
        pipeline::compile_and_preflight(&top, &state.q).map_err(|d| RobotError::Preflight(Box::new(d)))?;
    let approach_refused = |source: MotionError| RobotError::Approach {
        routine: routine.name.clone(),
        source,
    };
    let top_pose = proved
        .trajectory()
        .samples
        .first()
        .map_or_else(Pose::identity, |s| s.pose);
    let approach = approach::plan(
        &state.q,
        &top_pose,
        proved.entry_joints(),
        tool,
        cell,
        &config.approach.settings(),
    )
    .map_err(approach_refused)?;
    let bottom = Translation3::new(0.0, 0.0, -(touch.above_m + touch.depth_m)) * top_pose;
    let descent = motion::straight_line(
        &top_pose,
        &bottom,
        proved.entry_joints(),
        tool,
        touch.speed_m_s,
        "touch descent",
    )
    .map_err(approach_refused)?;
    let script = resolve(request.host, config.ports.script)?;
    link.clear_command(&state.q).map_err(RobotError::Connect)?;
    upload_program(script, config).map_err(RobotError::Upload)?;
    let wrench = WrenchFilter::at_control_rate(config.wrench.reported_at, config.wrench.filter_cutoff_hz);
    let mut backend = Ur5eBackend::new(link, tool, cell, wrench);
    let settle = (config.approach.settle_s / DT).round() as usize;
    let moved = (|| {
        backend
            .wait_until_ready()
            .map_err(|e| ("starting the robot program", e))?;
        let to_top: Vec<Joints> = approach
            .to_hover()
            .into_iter()
            .chain(approach.descent.iter().map(|(_, q)| *q))
            .collect();
        backend
            .stream(&to_top, request.interrupt, |_, _, _| {})
            .map_err(|e| ("the approach to the touch", e))?;
        backend
            .hold_and_measure_bias(settle, config.wrench.bias_samples as usize, request.interrupt)
            .map_err(|e| ("measuring the force/torque bias above the entry", e))?;
        if let Some(r) = recorder.as_deref_mut() {
            r.begin_segment();
        }
        let targets: Vec<Joints> = descent.iter().map(|(_, q)| *q).collect();
        let mut plan = descent.iter().map(|(pose, _)| *pose);
        let mut tick = 0u64;
        backend
            .stream_until(&targets, request.interrupt, |state, measured, wrench| {
                if let (Some(r), Some(pose)) = (recorder.as_deref_mut(), plan.next()) {
                    r.tick(&approach_tick(tick, pose, state, measured, wrench));
                    tick += 1;
                }
                wrench[2].abs() >= touch.force_n
            })
            .map_err(|e| ("the touch descent", e))
    })();
    let stopped = backend.stop();
    match moved {
        Ok((_, Some(contact))) => {
            stopped.map_err(|error| {
                RobotError::Motion(Box::new(MotionFailure {
                    during: "stopping the arm at the touch's contact",
                    arm: super::robot::known_state(&backend),
                    error,
                    latency: backend.link.latency.summary(),
                }))
            })?;
            let depth = routine.start.entry.z - contact.translation.vector.z;
            if let Some(r) = recorder {
                r.event(
                    r.ticks().saturating_sub(1),
                    Level::Info,
                    format!(
                        "touch: the surface {:.1} mm below the entry's height ({:.1} N)",
                        depth * 1000.0,
                        touch.force_n
                    ),
                );
            }
            Ok(Some(depth))
        }
        Ok((_, None)) => Ok(None),
        Err((during, error)) => Err(RobotError::Motion(Box::new(MotionFailure {
            during,
            arm: arm_state(&backend, &stopped),
            error,
            latency: backend.link.latency.summary(),
        }))),
    }
}

/// The dump after a scoop, planned from the joints the robot reports and streamed through a
/// fresh program; returns it in words.
fn dump_load(request: &RobotJobRequest<'_>, job: &Job, routine: &Routine) -> Result<String, RobotError> {
    let config = request.config;
    let (tool, cell) = (&routine.tool, &routine.cell);
    let (mut link, state) = connect(request.host, config)?;
    let planned = dump::plan(
        &state.q,
        &job.dump,
        routine.start.heading,
        tool,
        cell,
        &config.approach.settings(),
    )
    .map_err(|source| RobotError::Approach {
        routine: format!("{} (its dump)", routine.name),
        source,
    })?;
    let targets: Vec<Joints> = planned.targets().copied().collect();
    let script = resolve(request.host, config.ports.script)?;
    link.clear_command(&state.q).map_err(RobotError::Connect)?;
    upload_program(script, config).map_err(RobotError::Upload)?;
    let mut backend = Ur5eBackend::new(
        link,
        tool,
        cell,
        WrenchFilter::at_control_rate(config.wrench.reported_at, 0.0),
    );
    // The dump is not interrupted half-tilted: Ctrl-C ends the job after it.
    let never = AtomicBool::new(false);
    let moved = stream_once_ready(&mut backend, &targets, &never, "the dump");
    let stopped = backend.stop();
    match moved {
        Ok(()) => {
            let d = job.dump.at;
            Ok(format!(
                "dumped at ({:.3}, {:.3}, {:.3}) m, tilted {:.0}°, in {:.1} s",
                d.x,
                d.y,
                d.z,
                job.dump.tilt_rad.to_degrees(),
                planned.duration_s()
            ))
        }
        Err((during, error)) => Err(RobotError::Motion(Box::new(MotionFailure {
            during,
            arm: arm_state(&backend, &stopped),
            error,
            latency: backend.link.latency.summary(),
        }))),
    }
}

/// After a protective stop: the controller releases one no sooner than 5 s after it.
fn unlock_after_stop(request: &RobotJobRequest<'_>) -> Result<(), RobotError> {
    std::thread::sleep(Duration::from_millis(5_500));
    let unlock = park::unlock(request.host, request.config)?;
    if unlock.released {
        // The controller takes a moment to leave the stop.
        std::thread::sleep(Duration::from_millis(500));
        Ok(())
    } else {
        Err(RobotError::StillStopped(unlock.reply))
    }
}

fn connect(host: &str, config: &RobotConfig) -> Result<(Link, RobotState), RobotError> {
    let rtde = resolve(host, config.ports.rtde)?;
    let mut link = Link::connect(rtde, config.link.connect_timeout(), config.link.timeout())
        .map_err(RobotError::Connect)?;
    let state = link.receive().map_err(RobotError::Connect)?;
    Ok((link, state))
}
