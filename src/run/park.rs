//! The robot between routines: `shovel robot status` (what the controller says of itself and
//! the arm, read over RTDE; nothing is sent), `shovel robot home` (the checked rise out of the
//! box and joint move to the cell's home joints, [`crate::robot::retract::home`], through the
//! same servo program as a routine) and `shovel robot unlock` (the dashboard's protective-stop
//! unlock, which the controller allows 5 s after the stop). Like a routine, nothing moves
//! before its plan has passed every check.

use super::robot::{
    MotionFailure, RobotError, RobotReport, abnormal, arm_state, known_state, resolve, stream_once_ready,
    upload_program,
};
use crate::backend::Backend;
use crate::backend::ur5e::Ur5eBackend;
use crate::backend::ur5e::dashboard::Dashboard;
use crate::backend::ur5e::link::{Link, RobotState};
use crate::geometry::Pose;
use crate::robot::config::RobotConfig;
use crate::robot::retract;
use crate::robot::ur5e;
use crate::robot::wrench::WrenchFilter;
use crate::routine::{Cell, Tool};
use std::sync::atomic::AtomicBool;

/// What the commands need besides the host: the settings and the equipment on the arm.
pub struct ParkRequest<'a> {
    pub host: &'a str,
    pub config: &'a RobotConfig,
    pub tool: &'a Tool,
    pub cell: &'a Cell,
}

/// The controller and the arm, as one state package shows them.
#[derive(Debug, Clone)]
pub struct ArmStatus {
    pub report: RobotReport,
    pub state: RobotState,
    /// The scoop frame (its cutting edge) at the measured joints.
    pub scoop: Pose,
    /// How far the scoop must rise to the cell's clearance height (0 when it is there).
    pub below_clearance_m: f64,
}

/// Reads one state package; sends nothing.
pub fn status(request: &ParkRequest<'_>) -> Result<ArmStatus, RobotError> {
    let (_, state, report) = connect(request)?;
    let flange = ur5e::forward(&state.q);
    Ok(ArmStatus {
        scoop: flange * request.tool.flange.inverse(),
        below_clearance_m: retract::rise_needed(&state.q, request.tool, request.cell),
        report,
        state,
    })
}

/// How the move home went.
#[derive(Debug, Clone)]
pub struct Homed {
    /// The rise before the joint move (m; 0 when the scoop was clear).
    pub rise_m: f64,
    /// Seconds of motion streamed (0 when the arm was already home).
    pub duration_s: f64,
    /// The arm at the end, in words.
    pub arm: String,
}

/// Joints within this of home (rad) are home: nothing is uploaded.
const AT_HOME: f64 = 1e-4;

/// Rises, then moves to the cell's home joints; refuses, without moving, when the robot is not
/// ready or the plan fails a check. Ctrl-C stops the arm where it is.
pub fn home(request: &ParkRequest<'_>, interrupt: &AtomicBool) -> Result<Homed, RobotError> {
    let (mut link, state, report) = connect(request)?;
    if let Some(reason) = abnormal(&state) {
        return Err(RobotError::NotReady { report, reason });
    }
    let approach = &request.config.approach;
    let homing = retract::home(
        &state.q,
        request.tool,
        request.cell,
        approach.rise_speed_m_s,
        approach.joint_speed_rad_s,
    )
    .map_err(|source| RobotError::Home { source })?;
    let rise_m = retract::rise_needed(&state.q, request.tool, request.cell);
    if homing.rise.is_empty() && ur5e::joint_distance(&state.q, &request.cell.home) < AT_HOME {
        let backend = Ur5eBackend::new(
            link,
            request.tool,
            request.cell,
            WrenchFilter::at_control_rate(request.config.wrench.reported_at, 0.0),
        );
        return Ok(Homed {
            rise_m: 0.0,
            duration_s: 0.0,
            arm: format!("the arm was already home; {}", known_state(&backend)),
        });
    }
    let targets = homing.targets();
    let config = request.config;
    let script = resolve(request.host, config.ports.script)?;
    link.clear_command(&state.q).map_err(RobotError::Connect)?;
    upload_program(script, config).map_err(RobotError::Upload)?;
    let wrench = WrenchFilter::at_control_rate(config.wrench.reported_at, 0.0);
    let mut backend = Ur5eBackend::new(link, request.tool, request.cell, wrench);
    let moved = stream_once_ready(&mut backend, &targets, interrupt, "the move home");
    let stopped = backend.stop();
    match moved {
        Ok(()) => match stopped {
            Ok(()) => Ok(Homed {
                rise_m,
                duration_s: targets.len() as f64 * crate::trajectory::DT,
                arm: known_state(&backend),
            }),
            Err(error) => Err(RobotError::Motion(Box::new(MotionFailure {
                during: "stopping the arm at home",
                arm: known_state(&backend),
                error,
                latency: backend.link.latency.summary(),
            }))),
        },
        Err((during, error)) => Err(RobotError::Motion(Box::new(MotionFailure {
            during,
            arm: arm_state(&backend, &stopped),
            error,
            latency: backend.link.latency.summary(),
        }))),
    }
}

/// What the dashboard answered to the unlock.
#[derive(Debug, Clone, PartialEq)]
pub struct Unlock {
    /// Whether the controller is releasing the stop.
    pub released: bool,
    /// The controller's own words.
    pub reply: String,
}

/// Asks the dashboard to unlock a protective stop (and closes the safety pop-up it leaves on
/// the pendant). The controller refuses within 5 s of the stop; its answer is returned as is.
pub fn unlock(host: &str, config: &RobotConfig) -> Result<Unlock, RobotError> {
    let addr = resolve(host, config.ports.dashboard)?;
    let mut dashboard = Dashboard::connect(addr, config.link.connect_timeout())?;
    let reply = dashboard.ask("unlock protective stop")?;
    let released = reply.starts_with("Protective stop releasing");
    if released {
        dashboard.ask("close safety popup")?;
    }
    Ok(Unlock { released, reply })
}

/// The RTDE session (setup only) and its first state package.
fn connect(request: &ParkRequest<'_>) -> Result<(Link, RobotState, RobotReport), RobotError> {
    let config = request.config;
    let rtde = resolve(request.host, config.ports.rtde)?;
    let mut link = Link::connect(rtde, config.link.connect_timeout(), config.link.timeout())
        .map_err(RobotError::Connect)?;
    let state = link.receive().map_err(RobotError::Connect)?;
    let report = RobotReport::of(link.version.to_string(), &state);
    Ok((link, state, report))
}
