//! The integration tests, one binary (`autotests = false`): each module drives the library or
//! the `shovel` binary the way a user, CI or a peer tool does. One binary links once, and one
//! counting allocator ([`support::counting`], counts per thread) serves every test that proves a
//! path allocates nothing.

mod support;

#[global_allocator]
static ALLOCATOR: support::counting::Counting = support::counting::Counting;

mod architecture;
mod calibrate;
mod check_fixtures;
mod cli;
mod emulator;
mod emulator_peer;
mod job_library;
mod job_sim;
mod library;
mod no_panic;
mod plan_invariants;
mod plot;
mod primitives;
mod raic_stall;
mod reach;
mod readme;
mod record_cli;
mod recording;
mod reference;
mod robot_job;
mod robot_realistic;
mod robot_run;
mod script_tests;
mod sim_cli;
mod sweep;
mod terrain_alloc;
mod tick_alloc;
