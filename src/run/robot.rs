//! One routine on the robot, end to end: connect (RTDE setup only), read and report the
//! robot's state and refuse anything abnormal, preflight from the robot's current joints (the
//! routine and its approach) — and only then upload the servo program, make the approach
//! (joint move to the hover pose, the bias measured there at rest, the slow descent, recorded),
//! run the same loop as the simulator ([`super::run`]) and stop the arm. Then, unless the robot
//! halted it (a P-stop or an E-stop) or the link failed, the scoop rises straight out of the box
//! to the cell's clearance height ([`crate::robot::retract`]) through a freshly uploaded program —
//! after Ctrl-C too — so the next routine can start. Every way out stops the arm and finalises
//! the recording; errors say what is known of the arm.

use super::metrics::TrialMetrics;
use super::{Ending, Outcome, run};
use crate::backend::Backend;
use crate::backend::ur5e::dashboard::DashboardError;
use crate::backend::ur5e::latency::LatencySummary;
use crate::backend::ur5e::link::{
    Link, LinkError, ROBOT_MODE_RUNNING, RUNTIME_PLAYING, RobotState, SAFETY_MODE_NORMAL,
};
use crate::backend::ur5e::script::{UploadError, upload};
use crate::backend::ur5e::{Ur5eBackend, Ur5eError};
use crate::control::Control;
use crate::diag::Diagnostic;
use crate::pipeline;
use crate::record::{Level, RecordError, Recorder, RunInfo, Stage, TickRecord};
use crate::robot::approach;
use crate::robot::config::RobotConfig;
use crate::robot::motion::MotionError;
use crate::robot::program::program;
use crate::robot::retract;
use crate::robot::weigh::{BiasOrigin, Weighing};
use crate::robot::wrench::WrenchFilter;
use crate::routine::Routine;
use crate::run::realtime::{Granted, make_realtime};
use crate::trajectory::DT;
use nalgebra::Vector6;
use std::net::{SocketAddr, ToSocketAddrs};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;
use thiserror::Error;

/// Everything a robot run needs.
pub struct RobotRequest<'a> {
    pub routine: &'a Routine,
    /// Host name or address of the controller.
    pub host: &'a str,
    pub config: &'a RobotConfig,
    /// Where to record, and what the recording's metadata says.
    pub record: Option<(&'a Path, RunInfo)>,
    pub interrupt: &'a AtomicBool,
    /// Told what real-time scheduling the loop's thread got, before anything moves.
    pub announce: &'a dyn Fn(&Granted),
    /// The terrain in the box, by name, and its bulk density (kg/m³): turns the weighed mass
    /// into `volume_cm3`. `None`: the mass is weighed and reported, the volume stays unknown.
    pub terrain: Option<(&'a str, f64)>,
}

/// A routine that ran (to its end or to a stop the loop handled).
#[derive(Debug, Clone)]
pub struct RobotTrial {
    pub metrics: TrialMetrics,
    pub outcome: Outcome,
    pub latency: LatencySummary,
    /// The force/torque bias measured at the hover pose (subtracted from every reading).
    pub bias: Vector6<f64>,
    /// The robot's state when it was read before anything moved.
    pub robot: RobotReport,
    /// The last state package: what is known of the arm at the end.
    pub last_state: Option<RobotState>,
    /// The same, in words.
    pub arm: String,
    /// What became of the rise out of the box after the routine.
    pub retract: Retract,
    /// The held load weighed at rest after the lift (a routine that reached its end, with
    /// `[weigh]` on).
    pub weighing: Option<Weighing>,
    /// The weighing (or why there was none), in words.
    pub weighed: String,
}

/// The rise out of the box after a routine or Ctrl-C.
#[derive(Debug, Clone, PartialEq)]
pub enum Retract {
    /// The scoop rose by `rise_m` to its clearance height, edge at `edge_z` (m).
    Done { rise_m: f64, edge_z: f64 },
    /// The scoop was already at or above its clearance height.
    NotNeeded,
    /// Not tried, and why (the robot halted the arm, or the link failed).
    Skipped(String),
    /// Refused before it moved, or failed while moving; the arm was stopped.
    Failed(String),
}

impl Retract {
    /// Whether the arm is where the next routine's approach can start from.
    pub fn ok(&self) -> bool {
        matches!(self, Retract::Done { .. } | Retract::NotNeeded)
    }
}

impl std::fmt::Display for Retract {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Retract::Done { rise_m, edge_z } => write!(
                f,
                "the scoop rose {:.1} cm straight up, its edge at z = {edge_z:.3} m, clear of the box",
                rise_m * 100.0
            ),
            Retract::NotNeeded => write!(f, "the scoop was already clear of the box"),
            Retract::Skipped(why) => write!(f, "the scoop was not retracted: {why}"),
            Retract::Failed(why) => write!(f, "the retract failed: {why}"),
        }
    }
}

/// What the robot said about itself before the run.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotReport {
    pub version: String,
    pub robot_mode: i32,
    pub safety_mode: i32,
    pub runtime_state: u32,
    pub speed_fraction: f64,
    pub joints: [f64; 6],
}

impl RobotReport {
    /// The report of controller `version` in `state`.
    pub fn of(version: String, state: &RobotState) -> RobotReport {
        RobotReport {
            version,
            robot_mode: state.robot_mode,
            safety_mode: state.safety_mode,
            runtime_state: state.runtime_state,
            speed_fraction: state.speed_fraction,
            joints: state.q,
        }
    }
}

impl std::fmt::Display for RobotReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "controller {}, robot mode {}, safety mode {}, program {}, speed slider {:.0} %",
            self.version,
            robot_mode_name(self.robot_mode),
            safety_mode_name(self.safety_mode),
            runtime_name(self.runtime_state),
            self.speed_fraction * 100.0
        )
    }
}

#[derive(Debug, Error)]
pub enum RobotError {
    #[error("cannot resolve the robot's address `{host}`: {reason}")]
    Address { host: String, reason: String },
    #[error("{0}; nothing was sent, the arm did not move")]
    Connect(LinkError),
    #[error("the robot is not ready ({report}): {reason}; nothing was sent, the arm did not move")]
    NotReady { report: RobotReport, reason: String },
    /// Preflight refused the routine (rendered as a diagnostic at the routine).
    #[error("preflight refused the routine")]
    Preflight(Box<Diagnostic>),
    #[error("preflight refuses the approach to routine `{routine}`: {source}; the arm did not move")]
    Approach { routine: String, source: MotionError },
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error("{0}; the arm did not move")]
    Upload(UploadError),
    #[error("preflight refuses the move home: {source}; the arm did not move")]
    Home { source: MotionError },
    #[error(transparent)]
    Dashboard(#[from] DashboardError),
    /// A job's unlock after a protective stop was refused: the controller's words.
    #[error("the protective stop was not released ({0}); the arm is halted where it stopped")]
    StillStopped(String),
    /// Something failed once the program ran; the arm was stopped (as far as the link allowed).
    #[error("{}: {}; {}", .0.during, .0.error, .0.arm)]
    Motion(Box<MotionFailure>),
}

/// A failure after the program started (during the approach).
#[derive(Debug)]
pub struct MotionFailure {
    pub during: &'static str,
    pub error: Ur5eError,
    /// What is known of the arm, in words (after the retract, when one was made).
    pub arm: String,
    pub latency: LatencySummary,
}

impl RobotError {
    /// Ctrl-C during the approach.
    pub fn interrupted(&self) -> bool {
        matches!(self, RobotError::Motion(failure) if matches!(failure.error, Ur5eError::Interrupted))
    }
}

/// Runs the routine on the robot at `request.host`.
pub fn run_on_robot(request: &RobotRequest<'_>) -> Result<RobotTrial, RobotError> {
    run_routine(request, None)
}

/// [`run_on_robot`], recording into `shared` (a job's one recording, as a new segment) instead
/// of a file of its own when given; `shared` is left open for the caller to finish.
pub(super) fn run_routine(
    request: &RobotRequest<'_>,
    shared: Option<&mut Recorder>,
) -> Result<RobotTrial, RobotError> {
    let config = request.config;
    let routine = request.routine;
    let rtde = resolve(request.host, config.ports.rtde)?;
    let mut link = Link::connect(rtde, config.link.connect_timeout(), config.link.timeout())
        .map_err(RobotError::Connect)?;
    let first = link.receive().map_err(RobotError::Connect)?;
    let report = RobotReport::of(link.version.to_string(), &first);
    if let Some(reason) = abnormal(&first) {
        return Err(RobotError::NotReady { report, reason });
    }

    // Preflight: the routine from the robot's own joints, then the approach to its entry.
    let planned =
        pipeline::compile_and_preflight(routine, &first.q).map_err(|d| RobotError::Preflight(Box::new(d)))?;
    let entry_joints = planned.entry_joints();
    let Some(entry) = planned.trajectory().samples.first() else {
        return Err(RobotError::Approach {
            routine: routine.name.clone(),
            source: MotionError::Settings("the routine has no samples".into()),
        });
    };
    let settings = config.approach.settings();
    let approach = approach::plan(
        &first.q,
        &entry.pose,
        entry_joints,
        &routine.tool,
        &routine.cell,
        &settings,
    )
    .map_err(|source| RobotError::Approach {
        routine: routine.name.clone(),
        source,
    })?;

    // Only once preflight has passed: a refused routine writes no recording.
    let mut own = match (&shared, &request.record) {
        (None, Some((path, info))) => Some(Recorder::create(path, info)?),
        _ => None,
    };
    let mut recorder: Option<&mut Recorder> = match shared {
        Some(r) => {
            r.begin_segment();
            Some(r)
        }
        None => own.as_mut(),
    };
    if let Some(r) = recorder.as_deref_mut() {
        r.event(0, Level::Info, format!("robot at {}: {report}", request.host));
    }
    // After the recorder's writer started, so that only this thread (the loop's) is real-time;
    // the guard puts it back when the run ends, however it ends.
    let realtime = make_realtime(&config.realtime);
    (request.announce)(realtime.granted());
    if let Some(r) = recorder.as_deref_mut() {
        let level = if realtime.granted().complete() {
            Level::Info
        } else {
            Level::Warning
        };
        r.event(0, level, realtime.granted().to_string());
    }
    if let Some(r) = recorder.as_deref_mut() {
        r.event(0, Level::Info, config.payload.to_string());
    }
    let script = resolve(request.host, config.ports.script)?;
    // Only now, with everything proved: the first thing sent.
    link.clear_command(&first.q).map_err(RobotError::Connect)?;
    upload_program(script, config).map_err(RobotError::Upload)?;

    let wrench = WrenchFilter::at_control_rate(config.wrench.reported_at, config.wrench.filter_cutoff_hz);
    let mut backend = Ur5eBackend::new(link, &routine.tool, &routine.cell, wrench);
    let (bias, bias_at) = match approach_entry(
        &mut backend,
        &approach,
        config,
        recorder.as_deref_mut(),
        request.interrupt,
    ) {
        Ok(measured) => measured,
        Err((during, error)) => {
            let stopped = backend.stop();
            let latency = backend.link.latency.summary();
            // Ctrl-C in the approach leaves the scoop wherever it was, perhaps in the descent.
            let retracted = match (&error, &stopped) {
                (Ur5eError::Interrupted, Ok(())) => Some(retract_out(&mut backend, routine, config, script)),
                _ => None,
            };
            let mut arm = arm_state(&backend, &stopped);
            if let Some(retracted) = &retracted {
                arm = format!("{retracted}; {arm}");
            }
            if let Some(r) = recorder {
                r.event(0, Level::Error, format!("{during}: {error}; {arm}"));
            }
            if let Some(r) = own {
                r.finish()?;
            }
            return Err(RobotError::Motion(Box::new(MotionFailure {
                during,
                error,
                arm,
                latency,
            })));
        }
    };

    let control = Control::new(&routine.controller, &routine.cell);
    let outcome = run(
        &mut backend,
        &planned,
        &control,
        recorder.as_deref_mut(),
        request.interrupt,
    );
    let latency = backend.link.latency.summary();
    let weighed = match &outcome.ending {
        Ending::Completed | Ending::SettleTimeout if config.weigh.enabled => {
            weigh(&mut backend, config, bias_at).transpose()
        }
        _ => None,
    };
    let weighing = weighed.as_ref().and_then(|w| w.as_ref().ok().copied());
    let volume = weighing
        .zip(request.terrain)
        .map(|(w, (_, density))| w.volume_cm3(density).0);
    let metrics = TrialMetrics::of(routine, "robot", 0, volume, &outcome);
    let retract = match &outcome.ending {
        Ending::Completed | Ending::SettleTimeout | Ending::Interrupted { .. } | Ending::Guard { .. } => {
            retract_out(&mut backend, routine, config, script)
        }
        Ending::ProtectiveStop { .. } | Ending::EmergencyStop { .. } => Retract::Skipped(
            "the robot halted the arm; once the stop is cleared, `shovel robot home` rises and parks it"
                .into(),
        ),
        Ending::Failed { .. } => Retract::Skipped(
            "the run failed; check the robot, then `shovel robot home` rises and parks the arm".into(),
        ),
    };
    let (level, words) = match &weighed {
        Some(Ok(w)) => (Level::Info, describe_weighing(w, request.terrain)),
        Some(Err(error)) => (Level::Warning, format!("weighing failed: {error}")),
        None => (
            Level::Info,
            "not weighed: the routine did not reach its end, or `[weigh]` is off".to_string(),
        ),
    };
    if let Some(r) = recorder.as_deref_mut() {
        r.event(outcome.ticks, level, words.clone());
    }
    if let Some(r) = recorder {
        let level = if retract.ok() { Level::Info } else { Level::Warning };
        r.event(outcome.ticks, level, retract.to_string());
        r.event(outcome.ticks, Level::Info, format!("latency {latency}"));
        let line = serde_json::to_string(&metrics).unwrap_or_else(|e| format!("metrics unavailable: {e}"));
        r.event(outcome.ticks, Level::Info, format!("metrics {line}"));
    }
    if let Some(r) = own {
        r.finish()?;
    }
    Ok(RobotTrial {
        metrics,
        outcome,
        latency,
        bias,
        robot: report,
        last_state: backend.last_state().copied(),
        arm: known_state(&backend),
        retract,
        weighing,
        weighed: words,
    })
}

/// Rests and reads the held load (`[weigh]`); `None` with fewer than two readings.
fn weigh(
    backend: &mut Ur5eBackend,
    config: &RobotConfig,
    bias_at: Instant,
) -> Result<Option<Weighing>, Ur5eError> {
    let settle = (config.weigh.settle_s / DT).round() as usize;
    let samples = ((config.weigh.window_s / DT).round() as usize).max(2);
    let mut forces = Vec::with_capacity(samples);
    backend.vertical_forces_at_rest(settle, samples, &mut forces)?;
    let bias = BiasOrigin {
        samples: config.wrench.bias_samples as usize,
        drift_n: config.weigh.drift_n_per_sqrt_s * bias_at.elapsed().as_secs_f64().sqrt(),
    };
    Ok(Weighing::of(&forces, bias))
}

/// The weighing in words: the force, the mass, and the volume when the terrain is known.
fn describe_weighing(w: &Weighing, terrain: Option<(&str, f64)>) -> String {
    let (mass, mass_se) = w.mass_kg();
    let volume = match terrain {
        Some((name, density)) => {
            let (v, se) = w.volume_cm3(density);
            format!("; {v:.1} ± {se:.1} cm³ of `{name}` at {density:.0} kg/m³")
        }
        None => "; no volume without `--terrain`".to_string(),
    };
    format!(
        "weighed at rest: F_z = {:.3} ± {:.3} N over {} readings → {mass:.4} ± {mass_se:.4} kg held{volume}",
        w.force_z_n, w.force_z_uncertainty_n, w.samples
    )
}

/// The rise out of the box, through a freshly uploaded servo program (the routine's ended with
/// its stop), planned from the arm's joints now and checked before it moves. Ctrl-C does not
/// stop it: it is what Ctrl-C asks for; a second signal ends shovel at once, and the program's
/// watchdog stops the arm.
fn retract_out(
    backend: &mut Ur5eBackend,
    routine: &Routine,
    config: &RobotConfig,
    script: SocketAddr,
) -> Retract {
    let state = match backend.link.receive() {
        Ok(state) => state,
        Err(error) => return Retract::Failed(format!("reading the arm's joints: {error}")),
    };
    let rise = match retract::rise(
        &state.q,
        &routine.tool,
        &routine.cell,
        config.approach.rise_speed_m_s,
    ) {
        Ok(rise) => rise,
        Err(error) => {
            return Retract::Failed(format!(
                "preflight refuses the rise: {error}; the arm did not move"
            ));
        }
    };
    let Some((top, _)) = rise.last() else {
        return Retract::NotNeeded;
    };
    let edge_z = top.translation.vector.z;
    let rise_m = edge_z - backend.scoop_pose(&state.q).translation.vector.z;
    let targets: Vec<_> = rise.iter().map(|(_, q)| *q).collect();
    if let Err(error) = backend.link.clear_command(&state.q) {
        return Retract::Failed(format!(
            "clearing the last program's STOP: {error}; the arm did not move"
        ));
    }
    if let Err(error) = upload_program(script, config) {
        return Retract::Failed(format!("{error}; the arm did not move"));
    }
    let never = AtomicBool::new(false);
    let moved = stream_once_ready(backend, &targets, &never, "the rise to the clearance height");
    let stopped = backend.stop();
    match (moved, stopped) {
        (Ok(()), Ok(())) => Retract::Done { rise_m, edge_z },
        (Err((during, error)), stopped) => {
            Retract::Failed(format!("{during}: {error}; {}", arm_state(backend, &stopped)))
        }
        (Ok(()), Err(error)) => Retract::Failed(format!("stopping the arm at the top of the rise: {error}")),
    }
}

/// The program's start, the joint move, the hold with the bias, the recorded descent and a
/// short hold at the entry. Returns the bias and when it was measured (the weighing's drift
/// counts from then).
fn approach_entry(
    backend: &mut Ur5eBackend,
    approach: &approach::Approach,
    config: &RobotConfig,
    mut recorder: Option<&mut Recorder>,
    interrupt: &AtomicBool,
) -> Result<(Vector6<f64>, Instant), (&'static str, Ur5eError)> {
    let settle_ticks = (config.approach.settle_s / DT).round() as usize;
    backend
        .wait_until_ready()
        .map_err(|e| ("starting the robot program", e))?;
    backend
        .stream(&approach.to_hover(), interrupt, |_, _, _| {})
        .map_err(|e| ("the joint move to the hover pose", e))?;
    let bias = backend
        .hold_and_measure_bias(settle_ticks, config.wrench.bias_samples as usize, interrupt)
        .map_err(|e| ("measuring the force/torque bias at the hover pose", e))?;
    let bias_at = Instant::now();
    if let Some(r) = recorder.as_deref_mut() {
        r.event(
            0,
            Level::Info,
            format!(
                "bias at the hover pose: force ({:.2}, {:.2}, {:.2}) N, torque ({:.3}, {:.3}, {:.3}) N·m",
                bias[0], bias[1], bias[2], bias[3], bias[4], bias[5]
            ),
        );
    }
    // Each descent tick is recorded as it streams: recorded in one go afterwards, thousands of
    // ticks left the robot unanswered for longer than its watchdog's period.
    let targets: Vec<_> = approach.descent.iter().map(|(_, q)| *q).collect();
    let mut plan = approach.descent.iter().map(|(pose, _)| *pose);
    let mut tick = 0u64;
    let streamed = backend.stream(&targets, interrupt, |state, measured, wrench| {
        let (Some(r), Some(pose)) = (recorder.as_mut(), plan.next()) else {
            return;
        };
        r.tick(&approach_tick(tick, pose, state, measured, wrench));
        tick += 1;
    });
    if let Some(r) = recorder {
        r.start_at(tick);
    }
    streamed.map_err(|e| ("the descent to the entry point", e))?;
    let hold = vec![backend.target(); settle_ticks.max(1)];
    backend
        .stream(&hold, interrupt, |_, _, _| {})
        .map_err(|e| ("settling at the entry point", e))?;
    Ok((bias, bias_at))
}

/// A tick of a move outside the routine (a descent), as recorded: the streamed pose is plan,
/// attractor and tool alike, the gains are 1, the phase `approach`.
pub(super) fn approach_tick(
    tick: u64,
    pose: crate::geometry::Pose,
    state: &RobotState,
    measured: &crate::geometry::Pose,
    wrench: &Vector6<f64>,
) -> TickRecord {
    TickRecord {
        tick,
        plan: pose,
        attractor: pose,
        tool: pose,
        measured: *measured,
        wrench: *wrench,
        feedforward: [1.0; 6],
        feedback: [1.0; 6],
        joints: state.q,
        joint_velocity: state.qd,
        phase: Stage::Approach,
    }
}

/// Uploads the servo program the settings describe to the script port at `script`.
pub(super) fn upload_program(script: SocketAddr, config: &RobotConfig) -> Result<(), UploadError> {
    upload(
        script,
        &program(&config.servo, &config.payload),
        config.link.connect_timeout(),
    )
}

/// Waits for a freshly uploaded program to report ready, then streams `targets` through it;
/// a failure names the step (`during` for the stream).
pub(super) fn stream_once_ready(
    backend: &mut Ur5eBackend,
    targets: &[crate::robot::ur5e::Joints],
    interrupt: &AtomicBool,
    during: &'static str,
) -> Result<(), (&'static str, Ur5eError)> {
    backend
        .wait_until_ready()
        .map_err(|e| ("starting the robot program", e))?;
    backend
        .stream(targets, interrupt, |_, _, _| {})
        .map_err(|e| (during, e))
}

/// What is known of the arm after a failure, for the message.
pub(super) fn arm_state(backend: &Ur5eBackend, stopped: &Result<(), Ur5eError>) -> String {
    let known = known_state(backend);
    match stopped {
        Ok(()) => format!("the arm was stopped; {known}"),
        Err(error) => format!(
            "stopping the arm failed ({error}): the robot program's watchdog stops the arm when commands stop arriving; {known}"
        ),
    }
}

/// The last state package, in words.
pub(super) fn known_state(backend: &Ur5eBackend) -> String {
    match backend.last_state() {
        Some(state) => {
            let p = backend.scoop_pose(&state.q).translation.vector;
            format!(
                "last known state: joints [{}] rad, scoop edge at ({:.3}, {:.3}, {:.3}) m, safety mode {}, program {}",
                state.q.map(|q| format!("{q:.4}")).join(", "),
                p.x,
                p.y,
                p.z,
                safety_mode_name(state.safety_mode),
                runtime_name(state.runtime_state)
            )
        }
        None => "no state was received".into(),
    }
}

pub(super) fn resolve(host: &str, port: u16) -> Result<SocketAddr, RobotError> {
    let failed = |reason: String| RobotError::Address {
        host: host.to_owned(),
        reason,
    };
    (host, port)
        .to_socket_addrs()
        .map_err(|e| failed(e.to_string()))?
        .next()
        .ok_or_else(|| failed("no address".into()))
}

/// Why the robot may not start a routine, if anything.
pub(super) fn abnormal(state: &RobotState) -> Option<String> {
    if state.robot_mode != ROBOT_MODE_RUNNING {
        return Some(format!(
            "robot mode is {}, not RUNNING: power on and release the brakes",
            robot_mode_name(state.robot_mode)
        ));
    }
    if state.emergency_stop() || state.protective_stop() || state.safety_mode != SAFETY_MODE_NORMAL {
        return Some(format!(
            "safety mode is {}: inspect its cause, then clear the stop on the pendant or with `shovel robot unlock HOST`",
            safety_mode_name(state.safety_mode)
        ));
    }
    if state.runtime_state == RUNTIME_PLAYING {
        return Some("a program is already running on the controller: stop it first".into());
    }
    if (state.speed_fraction - 1.0).abs() > 1e-3 {
        return Some(format!(
            "the speed slider is at {:.0} %; the servo program's timing needs 100 %",
            state.speed_fraction * 100.0
        ));
    }
    None
}

pub fn robot_mode_name(mode: i32) -> &'static str {
    match mode {
        -1 => "NO_CONTROLLER",
        0 => "DISCONNECTED",
        1 => "CONFIRM_SAFETY",
        2 => "BOOTING",
        3 => "POWER_OFF",
        4 => "POWER_ON",
        5 => "IDLE",
        6 => "BACKDRIVE",
        7 => "RUNNING",
        8 => "UPDATING_FIRMWARE",
        _ => "UNKNOWN",
    }
}

pub fn safety_mode_name(mode: i32) -> &'static str {
    match mode {
        1 => "NORMAL",
        2 => "REDUCED",
        3 => "PROTECTIVE_STOP",
        4 => "RECOVERY",
        5 => "SAFEGUARD_STOP",
        6 => "SYSTEM_EMERGENCY_STOP",
        7 => "ROBOT_EMERGENCY_STOP",
        8 => "VIOLATION",
        9 => "FAULT",
        10 => "VALIDATE_JOINT_ID",
        11 => "UNDEFINED",
        12 => "AUTOMATIC_MODE_SAFEGUARD_STOP",
        13 => "SYSTEM_THREE_POSITION_ENABLING_STOP",
        _ => "UNKNOWN",
    }
}

pub fn runtime_name(state: u32) -> &'static str {
    match state {
        0 => "STOPPING",
        1 => "STOPPED",
        2 => "PLAYING",
        3 => "PAUSING",
        4 => "PAUSED",
        5 => "RESUMING",
        _ => "UNKNOWN",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::ur5e::link::{BIT_PROTECTIVE_STOP, BITS_EMERGENCY_STOP};

    /// A controller ready for a routine: RUNNING, NORMAL, no program playing, slider at 100 %.
    fn ready() -> RobotState {
        RobotState::idle_for_tests()
    }

    /// Each reason the robot may not start, in the order they are checked, and none when ready.
    #[test]
    fn the_robot_starts_only_running_normal_idle_and_at_full_speed() {
        assert_eq!(abnormal(&ready()), None);
        let powered_off = RobotState {
            robot_mode: 3,
            ..ready()
        };
        let reason = abnormal(&powered_off).expect("not running");
        assert!(
            reason.starts_with("robot mode is POWER_OFF, not RUNNING"),
            "{reason}"
        );
        let protective = RobotState {
            safety_bits: BIT_PROTECTIVE_STOP,
            ..ready()
        };
        let emergency = RobotState {
            safety_bits: BITS_EMERGENCY_STOP & (1 << 6),
            ..ready()
        };
        let reduced = RobotState {
            safety_mode: 2,
            ..ready()
        };
        for (state, mode) in [
            (protective, "NORMAL"),
            (emergency, "NORMAL"),
            (reduced, "REDUCED"),
        ] {
            let reason = abnormal(&state).expect("a stop or a reduced mode");
            assert!(reason.starts_with(&format!("safety mode is {mode}:")), "{reason}");
        }
        let playing = RobotState {
            runtime_state: RUNTIME_PLAYING,
            ..ready()
        };
        assert!(abnormal(&playing).expect("playing").contains("already running"));
        // The slider: 99.95 % is 100 % within the tolerance; 99 % is not.
        let nearly = RobotState {
            speed_fraction: 0.9995,
            ..ready()
        };
        assert_eq!(abnormal(&nearly), None);
        for fraction in [0.99, 1.01] {
            let slider = RobotState {
                speed_fraction: fraction,
                ..ready()
            };
            let reason = abnormal(&slider).expect("the slider");
            assert!(reason.contains(&format!("{:.0} %", fraction * 100.0)), "{reason}");
        }
    }

    /// The names of UR's robot modes, safety modes and program states (the RTDE guide's
    /// `robot_mode`, `safety_mode` and `runtime_state` values), and UNKNOWN outside them.
    #[test]
    fn every_ur_mode_and_state_has_its_name() {
        let robot = [
            "NO_CONTROLLER",
            "DISCONNECTED",
            "CONFIRM_SAFETY",
            "BOOTING",
            "POWER_OFF",
            "POWER_ON",
            "IDLE",
            "BACKDRIVE",
            "RUNNING",
            "UPDATING_FIRMWARE",
        ];
        for (mode, name) in (-1..).zip(robot) {
            assert_eq!(robot_mode_name(mode), name, "robot mode {mode}");
        }
        assert_eq!(robot_mode_name(9), "UNKNOWN");
        let safety = [
            "NORMAL",
            "REDUCED",
            "PROTECTIVE_STOP",
            "RECOVERY",
            "SAFEGUARD_STOP",
            "SYSTEM_EMERGENCY_STOP",
            "ROBOT_EMERGENCY_STOP",
            "VIOLATION",
            "FAULT",
            "VALIDATE_JOINT_ID",
            "UNDEFINED",
            "AUTOMATIC_MODE_SAFEGUARD_STOP",
            "SYSTEM_THREE_POSITION_ENABLING_STOP",
        ];
        for (mode, name) in (1..).zip(safety) {
            assert_eq!(safety_mode_name(mode), name, "safety mode {mode}");
        }
        assert_eq!(safety_mode_name(0), "UNKNOWN");
        let runtime = ["STOPPING", "STOPPED", "PLAYING", "PAUSING", "PAUSED", "RESUMING"];
        for (state, name) in (0..).zip(runtime) {
            assert_eq!(runtime_name(state), name, "runtime state {state}");
        }
        assert_eq!(runtime_name(6), "UNKNOWN");
    }

    #[test]
    fn the_report_names_every_mode_and_the_slider_in_percent() {
        let report = RobotReport {
            version: "5.15.0".into(),
            robot_mode: 7,
            safety_mode: 3,
            runtime_state: 1,
            speed_fraction: 0.5,
            joints: [0.0; 6],
        };
        assert_eq!(
            report.to_string(),
            "controller 5.15.0, robot mode RUNNING, safety mode PROTECTIVE_STOP, program STOPPED, speed slider 50 %"
        );
    }
}
