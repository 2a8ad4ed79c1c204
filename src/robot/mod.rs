//! The robot model: UR5e kinematics and limits ([`ur5e`]), the preflight that proves a
//! trajectory safe for the arm before anything moves ([`preflight`]), and the approach that
//! brings the arm to a routine's entry point ([`approach`]).

pub mod approach;
pub mod preflight;
pub mod ur5e;
