//! The built-in simulator as a [`Backend`]: the kinematic [`Arm`] follows each command
//! exactly, a [`Medium`] (the terrain model, or nothing) turns the tool's motion into the wrench
//! it feels, and the cell's protective stop ([`super::pstop`]) filters that wrench — what the
//! controller reads — and raises a stop on it. A command that would drive a joint past its
//! position or speed limit is a protective stop too — a UR5e's safety system enforces both
//! limits by stopping the arm — and so is one that would make a joint jump to another IK branch
//! within a period, far past its speed limit. A compliant controller can get there at run time
//! (a tool stalled under RAIC curling the scoop where it stands, short of the plan) where
//! preflight proved the plan itself safe. After
//! a P-stop the arm holds where it is and further commands are ignored, as on the robot.

use super::arm::{Arm, ArmError};
use super::pstop::ProtectiveStop;
use super::realistic::{ArmModel, FtSensor, ServoLag};
use super::{Backend, Safety, State};
use crate::geometry::Pose;
use crate::robot::ur5e::{self, Joints};
use crate::robot::wrench::{lever_arm, shift_to_tcp};
use crate::routine::{Cell, Tool};
use crate::terrain::TerrainModel;
use crate::trajectory::DT;
use nalgebra::Vector6;
use std::time::{Duration, Instant};

/// What the tool moves through: it answers each period's motion with a wrench.
pub trait Medium {
    /// The wrench on the tool (world axes, at the TCP) after moving from `from` to `to` in `dt`.
    fn step(&mut self, from: &Pose, to: &Pose, dt: f64) -> Vector6<f64>;
    /// Bank volume the scoop holds (m³).
    fn held_volume(&self) -> f64;
}

/// Free air: no force, nothing held (zero-load runs and tests).
#[derive(Debug, Clone, Copy, Default)]
pub struct Air;

impl Medium for Air {
    fn step(&mut self, _: &Pose, _: &Pose, _: f64) -> Vector6<f64> {
        Vector6::zeros()
    }
    fn held_volume(&self) -> f64 {
        0.0
    }
}

impl Medium for TerrainModel {
    fn step(&mut self, from: &Pose, to: &Pose, dt: f64) -> Vector6<f64> {
        TerrainModel::step(self, from, to, dt)
    }
    fn held_volume(&self) -> f64 {
        TerrainModel::held_volume(self)
    }
}

/// The reading a protective stop tripped on (filtered; the torque about the cell's point), or,
/// when a joint's limit stopped the arm, that limit with the safety system's last reading (the
/// same quantities: filtered, torque about the cell's point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopCause {
    pub tick: u64,
    pub force: f64,
    pub torque: f64,
    pub joint: Option<ArmError>,
}

/// The simulated robot.
#[derive(Clone)]
pub struct SimBackend<M: Medium> {
    pub arm: Arm,
    pub medium: M,
    pstop: ProtectiveStop,
    pose: Pose,
    wrench: Vector6<f64>,
    /// |f| and |τ| of the last reading, as the protective stop takes them.
    last_reading: (f64, f64),
    safety: Safety,
    tick: u64,
    pub stop_cause: Option<StopCause>,
    /// When set, each command waits for its tick's wall-clock time (2 ms per tick), so the
    /// simulation runs as fast as the robot would: for watching a run live and for testing
    /// what happens mid-run (Ctrl-C). `None` runs as fast as the CPU allows.
    pacing: Option<Instant>,
    realtime: bool,
    /// The realistic arm and sensor (`sim --arm realistic`); `None`: the ideal arm.
    realistic: Option<RealisticArm>,
}

/// The realistic arm of [`super::realistic`] in the simulator: `arm` solves each command for
/// the joint targets (and enforces their limits, as preflight does), the servo follows them
/// late, and the tool is where the servo's joints put it. The sensor's readings reach the loop
/// as the robot backend delivers them: shifted to the TCP, less a bias averaged at rest at the
/// start.
#[derive(Clone)]
struct RealisticArm {
    lookahead_time_s: f64,
    gain: f64,
    bias_samples: usize,
    servo: ServoLag,
    sensor: FtSensor,
    joints: Joints,
    joint_velocity: Joints,
    /// The flange where `joints` put it: one forward kinematics a tick serves the tool pose and
    /// the sensor.
    flange: Pose,
    bias: Vector6<f64>,
}

impl RealisticArm {
    /// What the sensor reports (shifted to the TCP, bias off) for the true `wrench` at the TCP
    /// (world axes) with the servo's joints where they are.
    fn report(&mut self, wrench: &Vector6<f64>, tool: &crate::routine::Tool) -> Vector6<f64> {
        let flange = self.flange;
        let lever = lever_arm(&flange, &(flange * tool.flange.inverse()));
        // About the flange, as the controller reports: τ_flange = τ_tcp + r × F.
        let about_flange = shift_to_tcp(wrench, &-lever);
        let raw = self.sensor.read(&about_flange.into(), &flange.rotation, DT);
        shift_to_tcp(&Vector6::from(raw), &lever) - self.bias
    }
}

impl<M: Medium> SimBackend<M> {
    pub fn new(tool: &Tool, cell: &Cell, medium: M) -> SimBackend<M> {
        SimBackend {
            arm: Arm::new(tool, cell),
            medium,
            pstop: ProtectiveStop::new(&cell.limits, tool),
            pose: Pose::identity(),
            wrench: Vector6::zeros(),
            last_reading: (0.0, 0.0),
            safety: Safety::Normal,
            tick: 0,
            stop_cause: None,
            pacing: None,
            realtime: false,
            realistic: None,
        }
    }

    /// Runs on `model`; with the realistic one the servo follows with `lookahead_time_s` and
    /// `gain` (the `[servo]` settings a robot run sends), and the bias is the mean of
    /// `bias_samples` readings at rest at the start (`[wrench] bias_samples`).
    pub fn with_arm(
        mut self,
        model: &ArmModel,
        lookahead_time_s: f64,
        gain: f64,
        bias_samples: usize,
    ) -> SimBackend<M> {
        self.realistic = model.sensor().map(|settings| RealisticArm {
            lookahead_time_s,
            gain,
            bias_samples: bias_samples.max(1),
            servo: ServoLag::new(lookahead_time_s, gain, DT, &[0.0; 6]),
            sensor: FtSensor::new(*settings),
            joints: [0.0; 6],
            joint_velocity: [0.0; 6],
            flange: Pose::identity(),
            bias: Vector6::zeros(),
        });
        self
    }

    /// Paces the simulation at the robot's rate (one tick per 2 ms of wall-clock time).
    pub fn realtime(mut self) -> SimBackend<M> {
        self.realtime = true;
        self
    }
}

impl<M: Medium> SimBackend<M> {
    /// Stops the arm where it is and keeps why.
    fn protective_stop(&mut self, force: f64, torque: f64, joint: Option<ArmError>) {
        self.safety = Safety::ProtectiveStop;
        self.halt();
        self.stop_cause = Some(StopCause {
            tick: self.tick,
            force,
            torque,
            joint,
        });
    }
}

impl<M: Medium> SimBackend<M> {
    /// The arm stops where it is: its joints stay, their velocities drop to zero, and the
    /// realistic servo forgets the targets in flight.
    fn halt(&mut self) {
        self.arm.halt();
        if let Some(real) = self.realistic.as_mut() {
            real.joint_velocity = [0.0; 6];
            real.servo.hold(&real.joints);
        }
    }

    /// Where the tool is after this period's command (already solved into `arm.joints`): the
    /// commanded pose itself for the ideal arm, where the servo's joints put it otherwise.
    fn follow_servo(&mut self, commanded: &Pose) -> Pose {
        let Some(real) = self.realistic.as_mut() else {
            return *commanded;
        };
        real.joint_velocity =
            real.servo
                .step(&real.joints, &self.arm.joints, 1.0, self.arm.joint_speed(), DT);
        for (q, v) in real.joints.iter_mut().zip(real.joint_velocity) {
            *q += v * DT;
        }
        real.flange = ur5e::forward(&real.joints);
        real.flange * self.arm.tool.flange.inverse()
    }
}

impl<M: Medium> Backend for SimBackend<M> {
    type Error = ArmError;

    fn start(&mut self, pose: &Pose, joints: &Joints) -> Result<(), ArmError> {
        self.arm.place(joints);
        self.pose = *pose;
        self.wrench = Vector6::zeros();
        self.last_reading = (0.0, 0.0);
        self.safety = Safety::Normal;
        self.pstop.reset();
        self.tick = 0;
        self.stop_cause = None;
        self.pacing = self.realtime.then(Instant::now);
        if let Some(real) = self.realistic.as_mut() {
            real.servo = ServoLag::new(real.lookahead_time_s, real.gain, DT, joints);
            real.joints = *joints;
            real.joint_velocity = [0.0; 6];
            real.flange = ur5e::forward(joints);
            real.bias = Vector6::zeros();
            let mut sum = Vector6::zeros();
            for _ in 0..real.bias_samples {
                sum += real.report(&Vector6::zeros(), &self.arm.tool);
            }
            real.bias = sum / real.bias_samples as f64;
        }
        Ok(())
    }

    fn read(&mut self, state: &mut State) -> Result<(), ArmError> {
        state.pose = self.pose;
        state.wrench = self.wrench;
        match &self.realistic {
            Some(real) => {
                state.joints = real.joints;
                state.joint_velocity = real.joint_velocity;
            }
            None => {
                state.joints = self.arm.joints;
                state.joint_velocity = self.arm.joint_velocity;
            }
        }
        state.safety = self.safety;
        Ok(())
    }

    fn command(&mut self, pose: &Pose) -> Result<(), ArmError> {
        self.tick += 1;
        if let Some(start) = self.pacing {
            let due = start + Duration::from_secs_f64(self.tick as f64 * DT);
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
        }
        if self.safety != Safety::Normal {
            return Ok(());
        }
        match self.arm.follow(pose, self.tick) {
            Err(
                limit @ (ArmError::JointSpeed { .. }
                | ArmError::JointLimit { .. }
                | ArmError::BranchSwitch { .. }),
            ) => {
                let (force, torque) = self.last_reading;
                self.protective_stop(force, torque, Some(limit));
                return Ok(());
            }
            other => other?,
        }
        let pose = self.follow_servo(pose);
        let raw = self.medium.step(&self.pose, &pose, DT);
        self.pose = pose;
        let reading = self.pstop.read(&raw, &pose);
        // The safety system acts on the true wrench; the loop reads the sensor's report of it.
        self.wrench = match self.realistic.as_mut() {
            Some(real) => real.report(&reading.wrench, &self.arm.tool),
            None => reading.wrench,
        };
        self.last_reading = (reading.force, reading.torque);
        if reading.tripped {
            self.protective_stop(reading.force, reading.torque, None);
        }
        Ok(())
    }

    fn stop(&mut self) -> Result<(), ArmError> {
        self.halt();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::compile::test_routines::stdlib_paper_routine as paper_routine;
    use crate::geometry::pose;
    use crate::robot::preflight::{HOME, Planned};
    use nalgebra::Vector3;

    /// A medium that pushes back with a fixed force once the edge is below z = −0.13 m.
    struct Floor(f64);

    impl Medium for Floor {
        fn step(&mut self, _: &Pose, to: &Pose, _: f64) -> Vector6<f64> {
            let below = to.translation.vector.z < -0.13;
            Vector6::new(0.0, 0.0, if below { self.0 } else { 0.0 }, 0.0, 0.0, 0.0)
        }
        fn held_volume(&self) -> f64 {
            0.0
        }
    }

    /// The stdlib routine and cell, with the stop rule `limits`.
    fn started_with<M: Medium>(
        medium: M,
        limits: crate::routine::ProtectiveLimits,
    ) -> (SimBackend<M>, Planned) {
        let mut routine = paper_routine();
        routine.cell.limits = limits;
        let trajectory = compile(&routine).expect("compiles");
        let samples = trajectory.samples.clone();
        let planned = Planned::prove(trajectory, &samples, &routine.cell, &HOME).expect("preflight");
        let mut backend = SimBackend::new(&routine.tool, &routine.cell, medium);
        backend
            .start(&samples[0].pose, planned.entry_joints())
            .expect("start");
        (backend, planned)
    }

    /// The force limit alone: torque about the TCP, no filter.
    fn force_rule() -> crate::routine::ProtectiveLimits {
        crate::routine::ProtectiveLimits {
            about: crate::routine::TorquePoint::Tcp,
            filter_hz: None,
            ..paper_routine().cell.limits
        }
    }

    fn started<M: Medium>(medium: M) -> (SimBackend<M>, Planned) {
        started_with(medium, force_rule())
    }

    /// Runs the plan until a P-stop; the stop's cause, if any.
    fn first_stop<M: Medium>(
        backend: &mut SimBackend<M>,
        trajectory: &crate::trajectory::Trajectory,
    ) -> Option<StopCause> {
        for sample in &trajectory.samples[1..] {
            backend.command(&sample.pose).expect("follows");
            if backend.safety == Safety::ProtectiveStop {
                break;
            }
        }
        backend.stop_cause
    }

    /// A medium that resists the drag (toward −x) with a fixed force once the edge is below
    /// z = −0.13 m.
    struct Drag(f64);

    impl Medium for Drag {
        fn step(&mut self, _: &Pose, to: &Pose, _: f64) -> Vector6<f64> {
            let below = to.translation.vector.z < -0.13;
            Vector6::new(if below { self.0 } else { 0.0 }, 0.0, 0.0, 0.0, 0.0, 0.0)
        }
        fn held_volume(&self) -> f64 {
            0.0
        }
    }

    /// Under the stdlib cell (torque about the flange, 10 Hz filter) a steady 58 N of drag at
    /// the edge — under the 60 N force limit — stops the arm on the torque it makes about the
    /// flange, which sits 17.7 cm above the edge while the scoop cuts at 30°, once the filter
    /// has let it through; about the TCP it makes no torque and does not stop the arm.
    #[test]
    fn under_the_stdlib_cell_a_drag_load_stops_on_its_flange_torque() {
        let limits = paper_routine().cell.limits;
        assert_eq!(limits.about, crate::routine::TorquePoint::Flange);
        let (mut backend, planned) = started_with(Drag(58.0), limits);
        let trajectory = planned.trajectory();
        let cause = first_stop(&mut backend, trajectory).expect("a stop");
        assert!(cause.force < 58.0 && cause.torque > 10.0, "{cause:?}");
        let (mut backend, planned) = started_with(Drag(58.0), force_rule());
        let trajectory = planned.trajectory();
        assert_eq!(
            first_stop(&mut backend, trajectory),
            None,
            "58 N alone is under the limit"
        );
    }

    /// Stopping halts the arm where it is: the joints stay, their velocities read zero; free
    /// air holds nothing and pushes nothing.
    #[test]
    fn stopping_halts_the_arm_in_place_and_air_holds_nothing() {
        let (mut backend, planned) = started(Air);
        let trajectory = planned.trajectory();
        for sample in &trajectory.samples[1..200] {
            backend.command(&sample.pose).expect("the arm follows");
        }
        assert!(
            backend.arm.joint_velocity.iter().any(|v| v.abs() > 1e-6),
            "moving before the stop"
        );
        let joints = backend.arm.joints;
        backend.stop().expect("the simulated arm always stops");
        assert_eq!(backend.arm.joint_velocity, [0.0; 6]);
        assert_eq!(backend.arm.joints, joints);
        let mut state = State {
            pose: Pose::identity(),
            wrench: Vector6::repeat(1.0),
            joints: [0.0; 6],
            joint_velocity: [1.0; 6],
            safety: Safety::Normal,
        };
        backend.read(&mut state).expect("read");
        assert_eq!(state.joint_velocity, [0.0; 6]);
        assert_eq!(backend.medium.held_volume(), 0.0);
        assert_eq!(Air.held_volume(), 0.0);
        assert_eq!(
            Air.step(&trajectory.samples[0].pose, &trajectory.samples[1].pose, DT),
            Vector6::zeros()
        );
    }

    #[test]
    fn the_arm_follows_the_plan_on_the_branch_preflight_proved() {
        let (mut backend, planned) = started(Air);
        let trajectory = planned.trajectory();
        for (sample, joints) in trajectory.samples.iter().zip(planned.joints()).skip(1) {
            backend.command(&sample.pose).expect("the arm follows");
            assert!(crate::robot::ur5e::joint_distance(&backend.arm.joints, joints) < 1e-9);
        }
    }

    /// Commands `pose` from the plan's start at rest: the command is a protective stop (not an
    /// error), the arm stays where it was, and the stop names the joint limit it hit.
    fn joint_stop_at_the_start(pose_of: impl Fn(&Pose) -> Pose) -> ArmError {
        let (mut backend, planned) = started(Air);
        let trajectory = planned.trajectory();
        let joints = backend.arm.joints;
        backend
            .command(&pose_of(&trajectory.samples[0].pose))
            .expect("a stop, not an error");
        assert_eq!(backend.safety, Safety::ProtectiveStop);
        assert_eq!(backend.arm.joints, joints, "the arm stays where it was");
        backend
            .stop_cause
            .and_then(|cause| cause.joint)
            .expect("a joint's stop")
    }

    #[test]
    fn a_command_too_fast_for_a_joint_is_a_protective_stop_naming_tick_and_joint() {
        // Yaw the tool by 0.3 rad in one period: the wrist would turn at ~150 rad/s.
        let limit = joint_stop_at_the_start(|here| {
            pose(here.translation.vector, 0.3 + std::f64::consts::PI, 0.5, 0.0)
        });
        match limit {
            ArmError::JointSpeed { tick: 1, joint, .. } => assert!((1..=6).contains(&joint)),
            other => panic!("expected a joint-speed stop at tick 1, got {other:?}"),
        }
    }

    #[test]
    fn a_command_that_needs_a_joint_to_jump_branches_is_a_protective_stop() {
        // Move the tool 0.4 m sideways in one period: the base would turn by more than 0.5 rad.
        let limit = joint_stop_at_the_start(|here| {
            Pose::from_parts(
                (here.translation.vector + Vector3::new(0.0, 0.4, 0.0)).into(),
                here.rotation,
            )
        });
        match limit {
            ArmError::BranchSwitch { tick: 1, joint, .. } => assert!((1..=6).contains(&joint)),
            other => panic!("expected a branch-jump stop at tick 1, got {other:?}"),
        }
    }

    /// A joint's stop reports the safety system's last reading as a force stop would: under the
    /// stdlib cell a drag at the edge makes torque about the flange (17.7 cm above the edge),
    /// none about the TCP.
    #[test]
    fn a_joint_stop_reports_the_torque_about_the_cells_point() {
        let limits = paper_routine().cell.limits;
        let (mut backend, planned) = started_with(Drag(40.0), limits);
        let trajectory = planned.trajectory();
        let in_drag = trajectory
            .samples
            .iter()
            .position(|s| s.pose.translation.vector.z < -0.14)
            .expect("the plan goes below −0.14 m")
            + 200;
        for sample in &trajectory.samples[1..in_drag] {
            backend.command(&sample.pose).expect("follows");
        }
        assert_eq!(backend.safety, Safety::Normal, "40 N is under both limits");
        let here = trajectory.samples[in_drag].pose;
        let turned = pose(here.translation.vector, 0.3 + std::f64::consts::PI, 0.5, 0.0);
        backend.command(&turned).expect("a stop, not an error");
        let cause = backend.stop_cause.expect("a stop");
        assert!(
            matches!(cause.joint, Some(ArmError::JointSpeed { .. })),
            "{cause:?}"
        );
        assert!((cause.force - 40.0).abs() < 1.0, "{cause:?}");
        assert!(
            cause.torque > 0.1 * 40.0,
            "40 N at ≥ 10 cm from the flange: {cause:?}"
        );
    }

    /// The arm stops on a joint's position limit, not only on its speed: with the limit set just
    /// beyond where the joints start, following the plan drives one joint past it.
    #[test]
    fn a_joint_driven_past_its_position_limit_is_a_protective_stop() {
        let (_, planned) = started(Air);
        let trajectory = planned.trajectory();
        let start = *planned.entry_joints();
        let limit = start.iter().fold(0.0f64, |m, q| m.max(q.abs())) + 1e-3;
        let beyond = planned
            .joints()
            .iter()
            .position(|q| q.iter().any(|a| a.abs() > limit))
            .expect("the plan takes a joint past the start's largest angle");
        let mut routine = paper_routine();
        routine.cell.joint_limit = limit;
        let mut backend = SimBackend::new(&routine.tool, &routine.cell, Air);
        backend.start(&trajectory.samples[0].pose, &start).expect("start");
        for sample in &trajectory.samples[1..beyond] {
            backend.command(&sample.pose).expect("follows");
        }
        assert_eq!(
            backend.safety,
            Safety::Normal,
            "every joint still within ±{limit}"
        );
        backend
            .command(&trajectory.samples[beyond].pose)
            .expect("a stop, not an error");
        assert_eq!(backend.safety, Safety::ProtectiveStop);
        match backend.stop_cause.and_then(|cause| cause.joint) {
            Some(ArmError::JointLimit { joint, value, .. }) => {
                assert!(value.abs() > limit, "joint {joint} at {value}");
                assert!(
                    (planned.joints()[beyond][joint - 1].abs() - value.abs()).abs() < 1e-9,
                    "the joint the plan takes past the limit"
                );
            }
            other => panic!("expected a joint-limit stop, got {other:?}"),
        }
    }

    #[test]
    fn a_force_beyond_the_cell_limit_is_a_protective_stop_that_halts_the_arm() {
        let (mut backend, planned) = started(Floor(61.0));
        let trajectory = planned.trajectory();
        let mut state = State {
            pose: Pose::identity(),
            wrench: Vector6::zeros(),
            joints: [0.0; 6],
            joint_velocity: [0.0; 6],
            safety: Safety::Normal,
        };
        let mut stopped_at = None;
        for sample in &trajectory.samples[1..] {
            backend.command(&sample.pose).expect("follows");
            backend.read(&mut state).expect("read");
            if state.safety == Safety::ProtectiveStop {
                stopped_at = Some(state.pose);
                break;
            }
        }
        let held = stopped_at.expect("61 N > 60 N stops the arm");
        assert!(held.translation.vector.z < -0.13);
        backend
            .command(&pose(Vector3::new(0.5, 0.0, 0.0), 0.0, 0.0, 0.0))
            .expect("ignored");
        backend.read(&mut state).expect("read");
        assert_eq!(state.pose, held, "after a P-stop the arm holds");
        assert_eq!(state.joint_velocity, [0.0; 6]);
        let cause = backend.stop_cause.expect("the cause is kept");
        assert!((cause.force - 61.0).abs() < 1e-12);
    }

    #[test]
    fn a_force_at_the_limit_is_not_a_stop() {
        let (mut backend, planned) = started(Floor(60.0));
        let trajectory = planned.trajectory();
        for sample in &trajectory.samples[1..] {
            backend.command(&sample.pose).expect("follows");
        }
        assert_eq!(backend.safety, Safety::Normal);
    }
}

#[cfg(test)]
#[path = "sim_realistic_tests.rs"]
mod realistic_tests;
