//! The command line: subcommand and flag names are a contract that scripts and CI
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
    Check(CheckArgs),
    /// Compile a routine to its sampled trajectory (one row per 2 ms period).
    Plan(PlanArgs),
    /// Run a routine in the built-in simulator and print its metrics.
    Sim(SimArgs),
    /// Run a routine on a UR5e over RTDE (preflight first; refuses on failure).
    Run(RunArgs),
    /// A virtual UR5e on loopback: RTDE, script and dashboard ports, backed by the simulator.
    Emulate(EmulateArgs),
    /// Sweep a routine's parameters over values × terrains × trials, in parallel: a CSV row per
    /// trial and a Fig. 4-style SVG (`shovel sweep merge DIR...` combines shards).
    Sweep(SweepArgs),
    /// Fit simulator parameters (fields of terrains, or of items terrains use) to measured
    /// outcomes: a script's `calibration` item, searched with CMA-ES, resumable.
    Calibrate(CalibrateArgs),
    /// Draw a routine's side and top views (a `.dig` file) or a recorded run's traces (MCAP).
    Plot(PlotArgs),
    /// Run the `test` items of scripts (files, or directories recursively) in the simulator.
    Test(TestArgs),
    /// Work with recordings: salvage one cut short, or export its channels as CSV tables.
    Record(RecordArgs),
}

/// `shovel check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    #[arg(long, value_enum, default_value_t = CheckFormat::Text)]
    pub format: CheckFormat,
}

/// `shovel plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    pub file: PathBuf,
    /// The routine to compile (may be omitted when the file has one).
    #[arg(long)]
    pub routine: Option<String>,
    #[arg(long, value_enum, default_value_t = PlanFormat::Csv)]
    pub format: PlanFormat,
    /// Write here instead of standard output.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// `shovel sim`.
#[derive(Debug, clap::Args)]
pub struct SimArgs {
    pub file: PathBuf,
    /// The routine to run (may be omitted when the file has one).
    #[arg(long)]
    pub routine: Option<String>,
    /// The terrain: a stdlib or script terrain, or an override such as
    /// `'gravel { density: 1900 kg/m^3 }'`.
    #[arg(long, default_value = "pebbles")]
    pub terrain: String,
    /// Run with this controller instead of the routine's (a name or an override).
    #[arg(long)]
    pub controller: Option<String>,
    /// Number of trials; trial k uses seed S + k.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub trials: u32,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Record trial 0 to this MCAP file.
    #[arg(long, value_name = "OUT.mcap")]
    pub record: Option<PathBuf>,
    /// One JSON object per trial per line instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Pace the simulation at the robot's rate (2 ms of wall-clock time per tick).
    #[arg(long)]
    pub realtime: bool,
}

/// `shovel run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    pub file: PathBuf,
    /// The robot controller's host name or address (or a `shovel emulate` address).
    #[arg(long, value_name = "HOST")]
    pub robot: String,
    /// The routine to run (may be omitted when the file has one).
    #[arg(long)]
    pub routine: Option<String>,
    /// Robot settings (TOML; defaults and every key documented in stdlib/robot.toml).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Record the approach's descent and the routine to this MCAP file.
    #[arg(long, value_name = "OUT.mcap")]
    pub record: Option<PathBuf>,
    /// The metrics as one JSON line instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// `shovel emulate`.
#[derive(Debug, clap::Args)]
pub struct EmulateArgs {
    /// The address to serve on; tests running several emulators give each its own
    /// 127.0.0.x (the ports are fixed, as on a robot).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: std::net::IpAddr,
    /// The terrain in the emulated box: a stdlib terrain or an override.
    #[arg(long, default_value = "pebbles")]
    pub terrain: String,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// `shovel plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// A `.dig` script or an MCAP recording (`sim --record`, `run --record`).
    #[arg(value_name = "FILE|REC.mcap")]
    pub file: PathBuf,
    /// The routine to draw (for a `.dig` file; may be omitted when the file has one).
    #[arg(long)]
    pub routine: Option<String>,
    /// The SVG file to write.
    #[arg(short, long, value_name = "OUT.svg")]
    pub output: PathBuf,
}

/// `shovel test`.
#[derive(Debug, clap::Args)]
pub struct TestArgs {
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Also write the results as JUnit XML (for CI systems).
    #[arg(long, value_name = "OUT.xml")]
    pub junit: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The script.
    #[arg(required = true)]
    pub file: Option<PathBuf>,
    /// The routine to sweep (may be omitted when the file has one).
    #[arg(long)]
    pub routine: Option<String>,
    /// A dotted path into the routine and its values, dig values split at top-level commas
    /// (`swivel.amplitude=pi/16 rad,pi/8 rad`); several `--set` make a full grid.
    #[arg(long = "set", value_name = "KEY=V1,V2,...", required = true)]
    pub set: Vec<String>,
    /// The routine run as the `baseline` setting (default: the swept routine as written).
    #[arg(long, value_name = "ROUTINE")]
    pub baseline: Option<String>,
    /// Comma-separated terrains: stdlib or script terrains, or overrides.
    #[arg(long, default_value = "pebbles", value_name = "T1,T2,...")]
    pub terrain: String,
    /// Run every setting with this controller instead of the routine's (a name or an override).
    #[arg(long)]
    pub controller: Option<String>,
    /// Trials per setting and terrain; trial k uses seed S + k.
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u32).range(1..))]
    pub trials: u32,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Where results.csv, sweep.json and volume.svg go (default `sweep-ROUTINE`, or
    /// `sweep-ROUTINE-K-of-N` for a shard).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run only the K-th of N slices of the jobs (1-based; job index mod N = K − 1).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<crate::sweep::jobs::Shard>,
}

#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// The script with the `calibration` item.
    pub file: PathBuf,
    /// The calibration to run (may be omitted when the file has one).
    #[arg(long, value_name = "NAME")]
    pub calibration: Option<String>,
    /// Where fitted.dig, table.txt, table.csv, fit.svg, journal.jsonl and calibration.json go
    /// (default `calibration-NAME`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the calibration in DIR from its journal: evaluated candidates are replayed, not
    /// simulated again.
    #[arg(long)]
    pub resume: bool,
    /// Generations at most (default: the item's `search.generations`, else 40).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub generations: Option<u32>,
    /// Candidates per generation (default: the item's `search.population`, else 4 + ⌊3 ln n⌋).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(2..=10_000))]
    pub population: Option<u32>,
    /// Stop after the generation in which this many candidates have been evaluated.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub max_evaluations: Option<u64>,
    /// Trial k of every cell uses seed S + k (default: the item's `seed`).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Simulated trials per cell and candidate (default: the item's `trials`).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub trials: Option<u32>,
}

#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Combine the shards of one sweep into one results file and figure; refuses shards of
    /// different sweeps and missing or duplicated shards or jobs.
    Merge {
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Where the merged sweep goes (default `sweep-ROUTINE`).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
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

/// `shovel record`.
#[derive(Debug, clap::Args)]
pub struct RecordArgs {
    #[command(subcommand)]
    pub command: RecordCommand,
}

#[derive(Debug, Subcommand)]
pub enum RecordCommand {
    /// Copy every complete message of a recording cut short (`kill -9`, power lost, disk full)
    /// into a complete file that every reader opens, and say how many were saved.
    Repair {
        /// The damaged recording (it is only read).
        #[arg(value_name = "IN.mcap")]
        input: PathBuf,
        /// The repaired recording to write.
        #[arg(short, long, value_name = "OUT.mcap")]
        output: PathBuf,
    },
    /// A recording's channels as tables: one topic to standard output (or `-o FILE`) with
    /// `--topic`, or one file per topic into the folder `-o DIR`.
    Export {
        /// The recording (`sim --record`, `run --record`, or a repaired one).
        #[arg(value_name = "REC.mcap")]
        input: PathBuf,
        /// The table format.
        #[arg(long, value_enum, default_value_t = ExportFormat::Csv)]
        format: ExportFormat,
        /// Export only this topic (`/wrench`, `/joints`, …).
        #[arg(long, value_name = "TOPIC")]
        topic: Option<String>,
        /// With `--topic`: the file to write (default standard output). Without: the folder
        /// that receives one `TOPIC.csv` per topic.
        #[arg(short, long, value_name = "FILE|DIR")]
        output: Option<PathBuf>,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    Csv,
}
