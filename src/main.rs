//! `shovel`: argument parsing only; everything else is the library.

use clap::Parser;

fn main() {
    let cli = shovel::cli::args::Cli::parse();
    std::process::exit(shovel::cli::run(cli));
}
