//! shovel: excavation routines written as `.dig` scripts, checked, compiled to scoop-tip pose
//! trajectories, and executed by a 500 Hz adaptive impedance loop on a UR5e or in the simulator.
//! The reference — the method, the language, every field, the data contracts, the simulator's
//! model — is in the repository's `docs/`; `src/README.md` maps the folders.
//!
//! # The pipeline
//! Each stage is a module with its own error type; data flows one way (a test keeps the module
//! graph free of cycles):
//!
//! 1. **parse** ([`parse::parse_file`]): text → syntax tree, with error recovery.
//! 2. **check** ([`check::check_module`]): names, units and dimensions, derivation, defaults,
//!    structure and ranges → [`Routine`] (plain SI data); `test`, `job` and `calibration` items
//!    as plain data ([`check::test_spec`], [`job`], [`check::calibration::spec`]); flags naming
//!    items ([`check::flags`]).
//! 3. **compile** ([`compile::compile`]): routine → [`Trajectory`], one scoop-tip pose per 2 ms
//!    period; user primitives ([`primitive`], Rhai in a sandbox) are tabulated here, never in the
//!    500 Hz loop.
//! 4. **preflight** ([`Planned::prove`]): IK on one continuous branch, joint and speed limits,
//!    the workspace box, on the motion commanded at zero load → [`Planned`], the only value the
//!    loop runs.
//! 5. **loop** ([`run::run`]): per tick, the control law ([`control::Control::tick`]: RAIC's
//!    attractor in [`control::raic`], the impedance step, the guard) over a backend.
//! 6. **backend** ([`backend::Backend`]): the simulator ([`backend::sim::SimBackend`]: a
//!    kinematic arm over the terrain model, [`terrain::TerrainModel`]) or a UR5e over RTDE
//!    ([`backend::ur5e::Ur5eBackend`], [`rtde`]); the virtual UR5e ([`emulate`]) speaks the same
//!    protocol.
//! 7. **record** ([`record::Recorder`]): MCAP beside the loop, off the tick path.
//!
//! Around them: [`run::job`] plans a job whole and runs it on a terrain that remembers
//! ([`run::robot_job`] on the robot); [`sweep`], [`script_test`] and [`calibrate`] run many
//! simulated trials; [`plot`]
//! draws SVGs; [`output`] replaces the files they write whole; [`cli`] is the command line.
//!
//! # The short way in
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use std::sync::atomic::AtomicBool;
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/paper/ablation.dig");
//! let (routine, planned) = shovel::load_routine(&path, Some("raic_pds"))?;
//! let terrain = shovel::check::terrain::stdlib_terrain("gravel").expect("a stdlib terrain");
//! let trial = shovel::run::simulate::simulate_trial(
//!     &routine, &planned, &terrain, 0, shovel::run::simulate::Pace::Fast, None, &AtomicBool::new(false),
//! )?;
//! assert!(trial.metrics.completion > 0.0);
//! # Ok(())
//! # }
//! ```

pub mod backend;
pub mod calibrate;
pub mod check;
pub mod cli;
pub mod compile;
pub mod control;
pub mod diag;
pub mod emulate;
pub mod geometry;
pub mod job;
pub mod output;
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

pub use pipeline::{LoadError, check_file, compile_and_preflight, load_job, load_routine};
pub use robot::preflight::Planned;
pub use routine::Routine;
pub use trajectory::Trajectory;
