//! The UR5e over RTDE as a [`Backend`]: each tick waits for the robot's own 500 Hz
//! state package (no sleeping: the robot paces the loop), turns it into the loop's [`State`] —
//! the scoop pose from the measured joints, the wrench per [`crate::robot::wrench`] — and
//! answers with a joint target for shovel's servo program. The targets come from the same
//! [`Arm`] model the simulator uses, so a command the arm cannot follow (out of reach, a branch
//! switch, a joint limit or speed) is refused here, before it is sent.
//!
//! Besides the loop's four calls, the backend streams the approach (joint targets, with a
//! callback per tick for the recording) and holds the arm at rest while the bias is measured.

pub mod dashboard;
pub mod latency;
pub mod link;
pub mod script;

use super::arm::{Arm, ArmError};
use super::{Backend, Safety, State};
use crate::geometry::Pose;
use crate::robot::program::{Command, ProgramState};
use crate::robot::ur5e::{self, Joints};
use crate::robot::wrench::{BiasEstimator, WrenchFilter};
use crate::routine::{Cell, Tool};
use link::{Link, LinkError, RUNTIME_PLAYING, RobotState, SAFETY_MODE_REDUCED};
use nalgebra::{Vector3, Vector6};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use thiserror::Error;

/// How close the arm must be to the joints a routine starts from (rad).
const AT_START: f64 = 1e-3;
/// How long the program may take to stop after [`Command::Stop`].
const STOP_WAIT: Duration = Duration::from_secs(2);
/// How long the uploaded program may take to report READY.
const READY_WAIT: Duration = Duration::from_secs(5);

#[derive(Debug, Error)]
pub enum Ur5eError {
    #[error(transparent)]
    Link(#[from] LinkError),
    #[error(transparent)]
    Arm(#[from] ArmError),
    #[error(
        "the robot program is no longer running (runtime state {runtime}, program state {program}): stopped on the pendant, by the watchdog or by another client"
    )]
    ProgramStopped { runtime: u32, program: i32 },
    #[error("the robot program did not report ready within {} s of the upload (runtime state {runtime}, program state {program}); the controller's log says: {log}", READY_WAIT.as_secs())]
    NotReady { runtime: u32, program: i32, log: String },
    #[error("the arm is {distance:.4} rad from the joints the routine starts from")]
    NotAtStart { distance: f64 },
    #[error("the robot program did not stop within {} s of the stop command", STOP_WAIT.as_secs())]
    StopTimeout,
    #[error("a protective stop during the approach")]
    ProtectiveStop,
    #[error("an emergency stop during the approach")]
    EmergencyStop,
    #[error(
        "the controller scaled the arm's speed to {percent:.0} % (the speed slider, a safety limit or reduced mode's): the loop's 2 ms timing needs 100 %, so the routine ends"
    )]
    SpeedScaled { percent: f64 },
    #[error("the robot switched to reduced mode (a safety input or plane): the routine ends")]
    ReducedMode,
    #[error("interrupted")]
    Interrupted,
}

/// Speed scaling below this ends a routine (a rounding margin under 100 %).
const FULL_SPEED: f64 = 0.999;

/// A mid-run change that ends a routine: reduced mode, or speed scaled below 100 %.
fn mid_run_change(state: &RobotState) -> Option<Ur5eError> {
    if state.safety_mode == SAFETY_MODE_REDUCED {
        return Some(Ur5eError::ReducedMode);
    }
    (state.speed_scaling < FULL_SPEED).then_some(Ur5eError::SpeedScaled {
        percent: state.speed_scaling * 100.0,
    })
}

/// The robot, as the loop drives it.
pub struct Ur5eBackend {
    pub link: Link,
    arm: Arm,
    /// The scoop frame in the flange frame (the tool's flange transform, inverted once).
    scoop_in_flange: Pose,
    wrench: WrenchFilter,
    /// The last joint target sent (what HOLD and STOP keep).
    target: Joints,
    tick: u64,
}

impl Ur5eBackend {
    pub fn new(link: Link, tool: &Tool, cell: &Cell, wrench: WrenchFilter) -> Ur5eBackend {
        Ur5eBackend {
            link,
            arm: Arm::new(tool, cell),
            scoop_in_flange: tool.flange.inverse(),
            wrench,
            target: [0.0; 6],
            tick: 0,
        }
    }

    /// One state package, with the safety and program checks every motion tick needs.
    fn receive_moving(&mut self) -> Result<RobotState, Ur5eError> {
        let state = self.link.receive()?;
        if state.emergency_stop() {
            return Err(Ur5eError::EmergencyStop);
        }
        if state.protective_stop() {
            return Err(Ur5eError::ProtectiveStop);
        }
        if !program_running(&state) {
            return Err(Ur5eError::ProgramStopped {
                runtime: state.runtime_state,
                program: state.program_state,
            });
        }
        if let Some(change) = mid_run_change(&state) {
            return Err(change);
        }
        Ok(state)
    }

    /// After the upload: answers every state package with HOLD until the program reports READY.
    pub fn wait_until_ready(&mut self) -> Result<RobotState, Ur5eError> {
        let deadline = Instant::now() + READY_WAIT;
        loop {
            let state = self.link.receive()?;
            self.target = state.q;
            if state.protective_stop() {
                return Err(Ur5eError::ProtectiveStop);
            }
            if state.emergency_stop() {
                return Err(Ur5eError::EmergencyStop);
            }
            if program_running(&state) && state.program() == Some(ProgramState::Ready) {
                return Ok(state);
            }
            if Instant::now() > deadline {
                return Err(Ur5eError::NotReady {
                    runtime: state.runtime_state,
                    program: state.program_state,
                    log: self.link.last_text().unwrap_or_else(|| "nothing".into()),
                });
            }
            // The program arms its watchdog on its first line, and the packages read here may be
            // older than the upload (a backlog from preflight): answer every one with HOLD,
            // which no program reads as motion.
            self.link.send(Command::Hold, &state.q)?;
        }
    }

    /// Streams `targets`, one per state package; `each` sees every package, the measured scoop
    /// pose and the wrench the loop would use (the approach's recording). `each` runs between a
    /// package and its answer, so it must be quick: work done after the stream, between two
    /// streams, is time in which nothing answers the robot and its watchdog runs down.
    pub fn stream(
        &mut self,
        targets: &[Joints],
        interrupt: &AtomicBool,
        mut each: impl FnMut(&RobotState, &Pose, &Vector6<f64>),
    ) -> Result<(), Ur5eError> {
        self.stream_until(targets, interrupt, |state, measured, wrench| {
            each(state, measured, wrench);
            false
        })
        .map(|_| ())
    }

    /// [`Ur5eBackend::stream`] that stops early, holding the arm where it is, on the first
    /// package for which `done` is true (a guarded move: the touch's descent). Returns how many
    /// targets were sent before it stopped (all of them when `done` never held), and the pose
    /// measured on the package that stopped it.
    pub fn stream_until(
        &mut self,
        targets: &[Joints],
        interrupt: &AtomicBool,
        mut done: impl FnMut(&RobotState, &Pose, &Vector6<f64>) -> bool,
    ) -> Result<(usize, Option<Pose>), Ur5eError> {
        for (sent, target) in targets.iter().enumerate() {
            let state = self.receive_moving()?;
            if interrupt.load(Ordering::Relaxed) {
                return Err(Ur5eError::Interrupted);
            }
            let (measured, wrench) = self.pose_and_wrench(&state);
            if done(&state, &measured, &wrench) {
                // Hold where the arm is, not where the last target would have taken it.
                self.target = state.q;
                self.link.send(Command::Servo, &state.q)?;
                return Ok((sent, Some(measured)));
            }
            self.link.send(Command::Servo, target)?;
            self.target = *target;
        }
        Ok((targets.len(), None))
    }

    /// Holds the last target for `settle_ticks` periods (the arm comes to rest), then for
    /// `bias_samples` more whose mean reading is the force/torque bias, subtracted from every
    /// later reading.
    pub fn hold_and_measure_bias(
        &mut self,
        settle_ticks: usize,
        bias_samples: usize,
        interrupt: &AtomicBool,
    ) -> Result<Vector6<f64>, Ur5eError> {
        let mut estimator = BiasEstimator::new(bias_samples);
        let target = self.target;
        for k in 0..settle_ticks + bias_samples.max(1) {
            let state = self.receive_moving()?;
            if interrupt.load(Ordering::Relaxed) {
                return Err(Ur5eError::Interrupted);
            }
            if k >= settle_ticks {
                let raw = Vector6::from(state.tcp_force);
                let (_, lever) = self.scoop_and_lever_arm(&state.q);
                estimator.add(&self.wrench.at_tcp(&raw, &lever));
            }
            self.link.send(Command::Servo, &target)?;
        }
        let bias = estimator.bias().unwrap_or_else(Vector6::zeros);
        self.wrench.set_bias(bias);
        self.wrench.reset();
        Ok(bias)
    }

    /// After the routine's stop, with the arm at rest: skips `settle_ticks` state packages, then
    /// collects into `out` the vertical force at the TCP, bias removed and unfiltered, of the
    /// next `samples`. Sends nothing (the program has ended; the state stream goes on).
    pub fn vertical_forces_at_rest(
        &mut self,
        settle_ticks: usize,
        samples: usize,
        out: &mut Vec<f64>,
    ) -> Result<(), Ur5eError> {
        out.clear();
        for k in 0..settle_ticks + samples {
            let state = self.link.receive()?;
            if state.emergency_stop() {
                return Err(Ur5eError::EmergencyStop);
            }
            if state.protective_stop() {
                return Err(Ur5eError::ProtectiveStop);
            }
            if k >= settle_ticks {
                let (_, lever) = self.scoop_and_lever_arm(&state.q);
                let at_tcp = self.wrench.at_tcp(&Vector6::from(state.tcp_force), &lever) - self.wrench.bias();
                out.push(at_tcp[2]);
            }
        }
        Ok(())
    }

    /// The scoop pose at joints `q` and the lever arm r = p_tcp − p_flange in base axes: one
    /// forward kinematics for both.
    fn scoop_and_lever_arm(&self, q: &Joints) -> (Pose, Vector3<f64>) {
        let flange = ur5e::forward(q);
        let scoop = flange * self.scoop_in_flange;
        (scoop, scoop.translation.vector - flange.translation.vector)
    }

    /// The scoop pose at joints `q`.
    pub fn scoop_pose(&self, q: &Joints) -> Pose {
        self.scoop_and_lever_arm(q).0
    }

    /// The scoop pose and the wrench the loop uses for this reading (bias and filter applied).
    fn pose_and_wrench(&mut self, state: &RobotState) -> (Pose, Vector6<f64>) {
        let (scoop, lever) = self.scoop_and_lever_arm(&state.q);
        (scoop, self.wrench.apply(&Vector6::from(state.tcp_force), &lever))
    }

    /// The last joint target sent.
    pub fn target(&self) -> Joints {
        self.target
    }

    /// What is known of the arm: the last state package.
    pub fn last_state(&self) -> Option<&RobotState> {
        self.link.last()
    }
}

fn program_running(state: &RobotState) -> bool {
    state.runtime_state == RUNTIME_PLAYING
        && matches!(
            state.program(),
            Some(ProgramState::Ready | ProgramState::Servoing)
        )
}

impl Backend for Ur5eBackend {
    type Error = Ur5eError;

    /// The approach has brought the arm to `joints`; the loop starts from there.
    fn start(&mut self, _pose: &Pose, joints: &Joints) -> Result<(), Ur5eError> {
        let at = self.link.last().map_or(self.target, |s| s.q);
        let distance = ur5e::joint_distance(&at, joints);
        if distance > AT_START {
            return Err(Ur5eError::NotAtStart { distance });
        }
        self.arm.place(joints);
        self.target = *joints;
        self.tick = 0;
        // Latency is measured over the routine itself (the approach is not the 500 Hz loop).
        self.link.latency = latency::Latency::new();
        Ok(())
    }

    fn read(&mut self, state: &mut State) -> Result<(), Ur5eError> {
        let robot = self.link.receive()?;
        state.joints = robot.q;
        state.joint_velocity = robot.qd;
        (state.pose, state.wrench) = self.pose_and_wrench(&robot);
        state.safety = if robot.emergency_stop() {
            Safety::EmergencyStop
        } else if robot.protective_stop() {
            Safety::ProtectiveStop
        } else if !program_running(&robot) {
            return Err(Ur5eError::ProgramStopped {
                runtime: robot.runtime_state,
                program: robot.program_state,
            });
        } else if let Some(change) = mid_run_change(&robot) {
            return Err(change);
        } else {
            Safety::Normal
        };
        Ok(())
    }

    fn command(&mut self, pose: &Pose) -> Result<(), Ur5eError> {
        self.tick += 1;
        self.arm.follow(pose, self.tick)?;
        self.target = self.arm.joints;
        self.link.send(Command::Servo, &self.target)?;
        Ok(())
    }

    /// Sends STOP (the program decelerates with `stopj` and ends) and waits until it has.
    fn stop(&mut self) -> Result<(), Ur5eError> {
        let deadline = Instant::now() + STOP_WAIT;
        loop {
            let target = self.target;
            self.link.send(Command::Stop, &target)?;
            let state = self.link.receive()?;
            if !program_running(&state) || state.program() == Some(ProgramState::Stopped) {
                return Ok(());
            }
            if Instant::now() > deadline {
                return Err(Ur5eError::StopTimeout);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The program servoing, in `safety_mode`, at `speed_scaling`.
    fn running(safety_mode: i32, speed_scaling: f64) -> RobotState {
        RobotState {
            safety_mode,
            speed_scaling,
            runtime_state: RUNTIME_PLAYING,
            program_state: ProgramState::Servoing.code(),
            ..RobotState::idle_for_tests()
        }
    }

    /// Reduced mode and any speed scaling below 100 % (beyond rounding) end a routine; full
    /// speed in normal mode does not.
    #[test]
    fn reduced_mode_and_scaled_speed_end_a_routine_and_full_speed_does_not() {
        assert!(mid_run_change(&running(link::SAFETY_MODE_NORMAL, 1.0)).is_none());
        assert!(mid_run_change(&running(link::SAFETY_MODE_NORMAL, 0.9995)).is_none());
        assert!(matches!(
            mid_run_change(&running(SAFETY_MODE_REDUCED, 1.0)),
            Some(Ur5eError::ReducedMode)
        ));
        match mid_run_change(&running(link::SAFETY_MODE_NORMAL, 0.5)) {
            Some(error @ Ur5eError::SpeedScaled { .. }) => {
                assert!(error.to_string().contains("speed to 50 %"), "{error}")
            }
            other => panic!("{other:?}"),
        }
        assert!(mid_run_change(&running(link::SAFETY_MODE_NORMAL, 0.998)).is_some());
    }
}
