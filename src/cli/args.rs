//! The command line (SPEC §5): subcommand and flag names are a contract that scripts and CI
//! depend on.

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Debug, Parser)]
#[command(
    name = "shovel",
    version,
    about = "Write, check, simulate and run robotic excavation routines"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Colour diagnostics (default: when stderr is a terminal).
    #[arg(long, global = true, value_enum, default_value_t = ColorChoice::Auto)]
    pub color: ColorChoice,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorChoice {
    Auto,
    Always,
    Never,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Parse and check files (directories recursively) and preflight every routine.
    Check {
        #[arg(required = true)]
        paths: Vec<PathBuf>,
        #[arg(long, value_enum, default_value_t = CheckFormat::Text)]
        format: CheckFormat,
    },
    /// Compile a routine to its sampled trajectory (one row per 2 ms period).
    Plan {
        file: PathBuf,
        /// The routine to compile (may be omitted when the file has one).
        #[arg(long)]
        routine: Option<String>,
        #[arg(long, value_enum, default_value_t = PlanFormat::Csv)]
        format: PlanFormat,
        /// Write here instead of standard output.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Run a routine in the built-in simulator and print its metrics.
    Sim {
        file: PathBuf,
        /// The routine to run (may be omitted when the file has one).
        #[arg(long)]
        routine: Option<String>,
        /// The terrain: a stdlib or script terrain, or an override such as
        /// `'gravel { density: 1900 kg/m^3 }'`.
        #[arg(long, default_value = "pebbles")]
        terrain: String,
        /// Run with this controller instead of the routine's (a name or an override).
        #[arg(long)]
        controller: Option<String>,
        /// Number of trials; trial k uses seed S + k.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
        trials: u32,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Record trial 0 to this MCAP file.
        #[arg(long, value_name = "OUT.mcap")]
        record: Option<PathBuf>,
        /// One JSON object per trial per line instead of the table.
        #[arg(long)]
        json: bool,
        /// Pace the simulation at the robot's rate (2 ms of wall-clock time per tick).
        #[arg(long)]
        realtime: bool,
    },
    /// Run a routine on a UR5e over RTDE (preflight first; refuses on failure).
    Run {
        file: PathBuf,
        /// The robot controller's host name or address (or a `shovel emulate` address).
        #[arg(long, value_name = "HOST")]
        robot: String,
        /// The routine to run (may be omitted when the file has one).
        #[arg(long)]
        routine: Option<String>,
        /// Robot settings (TOML; defaults and every key documented in stdlib/robot.toml).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Record the approach's descent and the routine to this MCAP file.
        #[arg(long, value_name = "OUT.mcap")]
        record: Option<PathBuf>,
        /// The metrics as one JSON line instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// A virtual UR5e on loopback: RTDE, script and dashboard ports, backed by the simulator.
    Emulate {
        /// The address to serve on; tests running several emulators give each its own
        /// 127.0.0.x (the ports are fixed, as on a robot).
        #[arg(long, default_value = "127.0.0.1")]
        bind: std::net::IpAddr,
        /// The terrain in the emulated box: a stdlib terrain or an override.
        #[arg(long, default_value = "pebbles")]
        terrain: String,
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Draw a routine's side and top views (a `.dig` file) or a recorded run's traces (MCAP).
    Plot {
        /// A `.dig` script or an MCAP recording (`sim --record`, `run --record`).
        #[arg(value_name = "FILE|REC.mcap")]
        file: PathBuf,
        /// The routine to draw (for a `.dig` file; may be omitted when the file has one).
        #[arg(long)]
        routine: Option<String>,
        /// The SVG file to write.
        #[arg(short, long, value_name = "OUT.svg")]
        output: PathBuf,
    },
    /// Run the `test` items of scripts (files, or directories recursively) in the simulator.
    Test {
        #[arg(required = true)]
        paths: Vec<PathBuf>,
        /// Also write the results as JUnit XML (for CI systems).
        #[arg(long, value_name = "OUT.xml")]
        junit: Option<PathBuf>,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CheckFormat {
    Text,
    Json,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlanFormat {
    Csv,
    Json,
}
