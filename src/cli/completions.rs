//! `shovel completions SHELL`: the shell's completion script for every subcommand, flag and
//! value list, made from the same clap definition as the parser (so it cannot drift from it),
//! printed to standard output like any other result: a closed pipe ends it quietly (141).

use super::args::{Cli, CompletionsArgs};
use super::failure::Outcome;
use super::stdio;
use clap::CommandFactory;

pub(super) fn run(args: &CompletionsArgs) -> Outcome {
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut Cli::command(), "shovel", &mut script);
    stdio::print(String::from_utf8_lossy(&script))
}
