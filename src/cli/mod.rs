//! The edge of the program: subcommands call the pipeline and return an [`failure::Outcome`];
//! [`run`] prints a failure once and maps it to the exit codes of [`failure`].

pub mod args;
mod arm_args;
mod calibrate;
mod check;
mod completions;
mod emulate;
pub mod failure;
mod interrupt;
mod load;
pub mod man;
mod outputs;
mod plan;
mod plot;
mod progress;
mod record;
pub mod render;
mod robot;
mod run;
mod run_job;
mod sim;
mod sim_job;
mod stdio;
mod sweep;
mod table;
mod test;

use args::{Cli, ColorChoice, Command};
use failure::Outcome;
use std::io::IsTerminal;

/// Output settings shared by the subcommands.
#[derive(Debug, Clone, Copy)]
pub struct Output {
    pub color: bool,
}

/// Runs a parsed command line and returns the process exit code: the one place a failure is
/// printed and mapped to its code ([`failure`]).
pub fn run(cli: Cli) -> i32 {
    let output = Output {
        color: match cli.color {
            ColorChoice::Always => true,
            ColorChoice::Never => false,
            ColorChoice::Auto => std::io::stderr().is_terminal(),
        },
    };
    let outcome: Outcome = match &cli.command {
        Command::Check(args) => check::run(args, output),
        Command::Plan(args) => plan::run(args, output),
        Command::Sim(args) => sim::run(args),
        Command::Run(args) => run::run(args),
        Command::Emulate(args) => emulate::run(args),
        Command::Sweep(args) => sweep::run(args, output),
        Command::Calibrate(args) => calibrate::run(args, output),
        Command::Plot(args) => plot::run(args, output),
        Command::Test(args) => test::run(args, output),
        Command::Record(args) => record::run(args),
        Command::Robot(args) => robot::run(args),
        Command::Completions(args) => completions::run(args),
        Command::Man(args) => man::run(args),
    };
    match outcome {
        Ok(()) => 0,
        Err(failure) => {
            failure.print(output);
            failure.exit_code()
        }
    }
}
