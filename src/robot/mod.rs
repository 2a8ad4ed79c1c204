//! The robot model: UR5e kinematics and limits ([`ur5e`]) and the preflight that proves a
//! trajectory safe for the arm before anything moves ([`preflight`]).

pub mod preflight;
pub mod ur5e;
