//! What the control loop drives: one [`Backend`] trait — start, read state,
//! command, stop — implemented by the built-in simulator ([`sim`]) and, through the same trait,
//! by the UR5e over RTDE ([`ur5e`]). The loop never knows which one it runs on.

pub mod arm;
pub mod pstop;
pub mod realistic;
pub mod sim;
pub mod ur5e;

use crate::geometry::Pose;
use crate::robot::ur5e::Joints;
use nalgebra::Vector6;

/// The safety status a backend reports each tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Safety {
    Normal,
    /// A protective stop: the arm halted because a limit was exceeded.
    ProtectiveStop,
    /// An emergency stop.
    EmergencyStop,
}

/// The state read at the start of a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// The tool (scoop-frame) pose, world frame.
    pub pose: Pose,
    /// The external wrench on the tool at the TCP, world axes, translation first.
    pub wrench: Vector6<f64>,
    pub joints: Joints,
    pub joint_velocity: Joints,
    pub safety: Safety,
}

/// A robot (real, emulated or simulated) the 500 Hz loop can drive.
pub trait Backend {
    type Error: std::error::Error + Send + Sync + 'static;

    /// Puts the tool at `pose` on the IK branch of `joints` (preflight's first sample), at rest.
    fn start(&mut self, pose: &Pose, joints: &Joints) -> Result<(), Self::Error>;

    /// The state at the start of this tick. Fills `state` in place: reading allocates nothing.
    fn read(&mut self, state: &mut State) -> Result<(), Self::Error>;

    /// Sends the pose for the next tick.
    fn command(&mut self, pose: &Pose) -> Result<(), Self::Error>;

    /// Halts the arm where it is; called on every way out of the loop.
    fn stop(&mut self) -> Result<(), Self::Error>;
}
