//! The built-in simulator as a [`Backend`] (SPEC §6): the kinematic [`Arm`] follows each command
//! exactly, a [`Medium`] (the terrain model, or nothing) turns the tool's motion into the wrench
//! it feels, and the cell's force / torque limits raise a protective stop. After a P-stop the arm
//! holds where it is and further commands are ignored, as on the robot.

use super::arm::{Arm, ArmError};
use super::{Backend, Safety, State};
use crate::compile::trajectory::DT;
use crate::geometry::Pose;
use crate::robot::ur5e::Joints;
use crate::routine::{Cell, Tool};
use nalgebra::Vector6;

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

// @@TERRAIN_IMPL@@

/// Which limit a protective stop tripped on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopCause {
    pub tick: u64,
    pub force: f64,
    pub torque: f64,
}

/// The simulated robot.
pub struct SimBackend<M: Medium> {
    pub arm: Arm,
    pub medium: M,
    force_limit: f64,
    torque_limit: f64,
    pose: Pose,
    wrench: Vector6<f64>,
    safety: Safety,
    tick: u64,
    pub stop_cause: Option<StopCause>,
}

impl<M: Medium> SimBackend<M> {
    pub fn new(tool: &Tool, cell: &Cell, medium: M) -> SimBackend<M> {
        SimBackend {
            arm: Arm::new(tool, cell),
            medium,
            force_limit: cell.force_limit,
            torque_limit: cell.torque_limit,
            pose: Pose::identity(),
            wrench: Vector6::zeros(),
            safety: Safety::Normal,
            tick: 0,
            stop_cause: None,
        }
    }
}

impl<M: Medium> Backend for SimBackend<M> {
    type Error = ArmError;

    fn start(&mut self, pose: &Pose, joints: &Joints) -> Result<(), ArmError> {
        self.arm.place(joints);
        self.pose = *pose;
        self.wrench = Vector6::zeros();
        self.safety = Safety::Normal;
        self.tick = 0;
        self.stop_cause = None;
        Ok(())
    }

    fn read(&mut self, state: &mut State) -> Result<(), ArmError> {
        state.pose = self.pose;
        state.wrench = self.wrench;
        state.joints = self.arm.joints;
        state.joint_velocity = self.arm.joint_velocity;
        state.safety = self.safety;
        Ok(())
    }

    fn command(&mut self, pose: &Pose) -> Result<(), ArmError> {
        self.tick += 1;
        if self.safety != Safety::Normal {
            return Ok(());
        }
        self.arm.follow(pose, self.tick)?;
        self.wrench = self.medium.step(&self.pose, pose, DT);
        self.pose = *pose;
        let force = self.wrench.fixed_rows::<3>(0).norm();
        let torque = self.wrench.fixed_rows::<3>(3).norm();
        if force > self.force_limit || torque > self.torque_limit {
            self.safety = Safety::ProtectiveStop;
            self.arm.halt();
            self.stop_cause = Some(StopCause {
                tick: self.tick,
                force,
                torque,
            });
        }
        Ok(())
    }

    fn stop(&mut self) -> Result<(), ArmError> {
        self.arm.halt();
        Ok(())
    }
}
