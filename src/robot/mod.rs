//! The robot: UR5e kinematics and limits ([`ur5e`]), the preflight that proves a trajectory safe
//! for the arm before anything moves ([`preflight`]), the approach that brings the arm to a
//! routine's entry point ([`approach`]) and the retract and move home after it ([`retract`]),
//! both made of the checked motions in [`motion`], the settings file ([`config`]), the URScript program
//! shovel uploads ([`program`]) and the wrench pipeline that turns what the controller measures
//! into the loop's `f` ([`wrench`]), and the held volume read from it at rest ([`weigh`]).

pub mod approach;
pub mod config;
pub mod dump;
pub mod motion;
pub mod preflight;
pub mod program;
pub mod retract;
pub mod ur5e;
pub mod weigh;
pub mod wrench;
