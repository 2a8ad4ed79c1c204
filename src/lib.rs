//! shovel: excavation routines written as `.dig` scripts, checked, compiled to scoop-tip pose
//! trajectories, and executed by a 500 Hz adaptive impedance loop.
//!
//! # Steps
//! - **parse** ([`parse::parse_file`]): text → syntax tree, with error recovery.
//! - **check** ([`check::check_module`]): names, units and dimensions, derivation, defaults,
//!   structure and ranges → [`routine::Routine`] (plain SI data).
//! - **compile** ([`compile::compile`]): routine → [`trajectory::Trajectory`], one
//!   scoop-tip pose per 2 ms period; user primitives ([`primitive`], Rhai in a sandbox) are
//!   evaluated here, never in the 500 Hz loop.
//! - **preflight** ([`robot::preflight::preflight`]): IK on one continuous branch, joint and
//!   speed limits, the workspace box — before anything moves.
//!
//! - **robot link** ([`rtde::RtdeClient`]): the RTDE protocol to the UR controller, a sans-io
//!   codec ([`rtde::codec`]) under a blocking client.
//! - **emulator** ([`emulate::Emulator::start`]): a virtual UR5e serving RTDE, the dashboard and
//!   the script ports, backed by the terrain simulator, so the robot path runs in tests.
//! - **plot** ([`plot::routine`], [`plot::traces`]): a routine's side and top views and a
//!   recording's traces, as SVG.
//!
//! - **sweep** ([`sweep`]): a routine's parameters over a grid of values × terrains × trials,
//!   in parallel, to a CSV and a Fig. 4-style SVG.
//! - **script tests** ([`script_test`]): the `test` items of scripts, run in the simulator.
//! - **calibration** ([`calibrate::run`]): a `calibration` item's free terrain parameters fitted
//!   to measured outcomes with CMA-ES, resumable from its journal.
//!
//! [`pipeline`] strings the stages together for the CLI ([`cli`]) and the tests.

pub mod backend;
pub mod calibrate;
pub mod check;
pub mod cli;
pub mod compile;
pub mod control;
pub mod diag;
pub mod emulate;
pub mod geometry;
pub mod parse;
pub mod pipeline;
pub mod plot;
pub mod primitive;
pub mod record;
pub mod robot;
pub mod routine;
pub mod rtde;
pub mod run;
pub mod script_test;
pub mod source;
pub mod sweep;
pub mod terrain;
pub mod trajectory;
pub mod units;
