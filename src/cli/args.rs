//! The command line: subcommand and flag names are a contract that scripts and CI
//! depend on. Every argument carries its help text and every subcommand its examples, since the
//! same definition also makes the shell completions and the man pages (`shovel completions`,
//! `shovel man`); the examples are real commands on the repository's own files.

use super::arm_args::speed_change;
pub use super::arm_args::{ArmArgs, ArmKind};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// `shovel --version`: the package version and the commit it was built from (`unknown` outside
/// a git checkout; see `build.rs`), so a bug report names the exact build.
pub const LONG_VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("SHOVEL_COMMIT"), ")");

#[derive(Debug, Parser)]
#[command(
    name = "shovel",
    version = LONG_VERSION,
    about = "Write, check, simulate and run robotic excavation routines",
    after_help = examples::TOP
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Colour diagnostics (default: when stderr is a terminal).
    #[arg(long, global = true, value_enum, default_value_t = ColorChoice::Auto)]
    pub color: ColorChoice,
}

/// When diagnostics are coloured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorChoice {
    /// When standard error is a terminal.
    Auto,
    Always,
    Never,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Parse and check files (directories recursively) and preflight every routine; a `.rhai`
    /// file is checked as a user primitive.
    #[command(after_help = examples::CHECK)]
    Check(CheckArgs),
    /// Compile a routine to its sampled trajectory (one row per 2 ms period).
    #[command(after_help = examples::PLAN)]
    Plan(PlanArgs),
    /// Run a routine in the built-in simulator and print its metrics.
    #[command(after_help = examples::SIM)]
    Sim(SimArgs),
    /// Run a routine on a UR5e over RTDE (preflight first; refuses on failure).
    #[command(after_help = examples::RUN)]
    Run(RunArgs),
    /// A virtual UR5e on loopback: RTDE, script and dashboard ports, backed by the simulator.
    #[command(after_help = examples::EMULATE)]
    Emulate(EmulateArgs),
    /// Sweep a routine's parameters over values × terrains × trials, in parallel: a CSV row per
    /// trial and a Fig. 4-style SVG (`shovel sweep merge DIR...` combines shards).
    #[command(after_help = examples::SWEEP)]
    Sweep(SweepArgs),
    /// Fit simulator parameters (fields of terrains, or of items terrains use) to measured
    /// outcomes: a script's `calibration` item, searched with CMA-ES, resumable.
    #[command(after_help = examples::CALIBRATE)]
    Calibrate(CalibrateArgs),
    /// Draw a routine's side and top views (a `.dig` file) or a recorded run's traces (MCAP).
    #[command(after_help = examples::PLOT)]
    Plot(PlotArgs),
    /// Run the `test` items of scripts (files, or directories recursively) in the simulator.
    #[command(after_help = examples::TEST)]
    Test(TestArgs),
    /// Print a shell completion script to standard output.
    #[command(after_help = examples::COMPLETIONS)]
    Completions(CompletionsArgs),
    /// Write the man pages (`shovel.1`, `shovel-SUBCOMMAND.1`) into a directory; the
    /// repository's copies are in docs/man/.
    #[command(after_help = examples::MAN)]
    Man(ManArgs),
    /// Work with recordings: salvage one cut short, or export its channels as CSV tables.
    #[command(after_help = examples::RECORD)]
    Record(RecordArgs),
    /// The robot between routines: its state, the move home, the protective-stop unlock.
    #[command(after_help = examples::ROBOT)]
    Robot(RobotArgs),
}

/// `shovel check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// `.dig` scripts and `.rhai` primitives to check; a directory is searched recursively for
    /// both, and one that holds neither is an error.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Diagnostics as text on standard error, or one JSON document on standard output.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// `shovel plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// The `.dig` script.
    pub file: PathBuf,
    /// The routine to compile (may be omitted when the file has one).
    #[arg(long)]
    pub routine: Option<String>,
    /// One CSV row per sample, or the same rows as one JSON array.
    #[arg(long, value_enum, default_value_t = PlanFormat::Csv)]
    pub format: PlanFormat,
    /// Write here instead of standard output.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// `shovel sim`.
#[derive(Debug, clap::Args)]
pub struct SimArgs {
    /// The `.dig` script.
    pub file: PathBuf,
    /// The routine to run (may be omitted when the file has one).
    #[arg(long, conflicts_with = "job")]
    pub routine: Option<String>,
    /// Run this `job` item instead of a routine: a trial is the whole job, scoop after scoop on
    /// one terrain that remembers.
    #[arg(long, value_name = "JOB")]
    pub job: Option<String>,
    /// With `--job`: also write one CSV row per scoop of every trial to this file.
    #[arg(long, value_name = "OUT.csv", requires = "job")]
    pub csv: Option<PathBuf>,
    /// The terrain: a stdlib or script terrain, or an override such as
    /// `'gravel { density: 1900 kg/m^3 }'`.
    #[arg(long, default_value = "pebbles")]
    pub terrain: String,
    /// Run with this controller instead of the routine's (a name or an override).
    #[arg(long, conflicts_with = "job")]
    pub controller: Option<String>,
    /// Number of trials; trial k uses seed S + k.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub trials: u32,
    /// The seed of trial 0, which draws the terrain's roughness and force chains.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Record trial 0 to this MCAP file.
    #[arg(long, value_name = "OUT.mcap")]
    pub record: Option<PathBuf>,
    /// A table of mean ± sd over the trials, or one JSON object per trial per line.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// The same as `--format json` (the older spelling, kept for scripts).
    #[arg(long, hide = true, conflicts_with = "format")]
    pub json: bool,
    /// Pace the simulation at the robot's rate (2 ms of wall-clock time per tick).
    #[arg(long)]
    pub realtime: bool,
    #[command(flatten)]
    pub arm: ArmArgs,
    /// Robot settings (TOML, as `run --config`): the realistic arm follows with their `[servo]`
    /// lookahead time and gain and measures its bias over their `[wrench] bias_samples`.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
}

/// `shovel run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The `.dig` script.
    pub file: PathBuf,
    /// The robot controller's host name or address (or a `shovel emulate` address).
    #[arg(long, value_name = "HOST")]
    pub robot: String,
    /// The routine to run (may be omitted when the file has one).
    #[arg(long, conflicts_with = "job")]
    pub routine: Option<String>,
    /// Run this `job` item instead of a routine: touch, scoop and dump, scoop after scoop, then
    /// home (the whole job is preflighted first).
    #[arg(long, value_name = "JOB")]
    pub job: Option<String>,
    /// With `--job`: run only its first N scoops (a try-out of a long job).
    #[arg(long, value_name = "N", requires = "job", value_parser = clap::value_parser!(u32).range(1..))]
    pub scoops: Option<u32>,
    /// Robot settings (TOML; defaults and every key documented in stdlib/robot.toml).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// The terrain in the box (a stdlib or script terrain, or an override): its bulk density
    /// turns the load weighed after the lift into `volume_cm3`.
    #[arg(long)]
    pub terrain: Option<String>,
    /// Record the approach's descent and the routine to this MCAP file.
    #[arg(long, value_name = "OUT.mcap")]
    pub record: Option<PathBuf>,
    /// The metrics as a table, or as one JSON line.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// The same as `--format json` (the older spelling, kept for scripts).
    #[arg(long, hide = true, conflicts_with = "format")]
    pub json: bool,
}

/// `shovel emulate`.
#[derive(Debug, clap::Args)]
pub struct EmulateArgs {
    /// The address to serve on, or a host name that resolves to one (`localhost`), as
    /// `run --robot` takes; tests running several emulators give each its own 127.0.0.x (the
    /// ports are fixed, as on a robot).
    #[arg(long, default_value = "127.0.0.1", value_parser = host_address)]
    pub bind: std::net::IpAddr,
    /// The terrain in the emulated box: a stdlib terrain or an override.
    #[arg(long, default_value = "pebbles")]
    pub terrain: String,
    /// Seeds the emulated terrain's roughness and force chains, and the realistic sensor's
    /// noise and drift.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub arm: ArmArgs,
    /// Realistic arm: the tool's true mass (kg); its weight beyond the payload a program sets
    /// (none set: all of it) is in every F/T reading. Omitted: the payload is always right.
    #[arg(long, value_name = "KG")]
    pub tool_mass_kg: Option<f64>,
    /// Set the speed slider to FRACTION (0–1) AT_S seconds after the emulator started, as an
    /// operator or a safety limit would; repeat for a schedule (`--speed-scaling 20:0.5
    /// --speed-scaling 30:1`).
    #[arg(long, value_name = "AT_S:FRACTION", value_parser = speed_change)]
    pub speed_scaling: Vec<crate::emulate::controller::SpeedChange>,
}

/// An address as written, or the first address a host name resolves to (IPv4 first, as a
/// robot's network is).
pub fn host_address(text: &str) -> Result<std::net::IpAddr, String> {
    use std::net::ToSocketAddrs;
    if let Ok(address) = text.parse() {
        return Ok(address);
    }
    let addresses: Vec<std::net::IpAddr> = (text, 0)
        .to_socket_addrs()
        .map_err(|err| format!("`{text}` is not an address, and does not resolve to one: {err}"))?
        .map(|a| a.ip())
        .collect();
    addresses
        .iter()
        .find(|a| a.is_ipv4())
        .or(addresses.first())
        .copied()
        .ok_or_else(|| format!("`{text}` resolves to no address"))
}

/// `shovel plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// A `.dig` script or an MCAP recording (`sim --record`, `run --record`).
    #[arg(value_name = "FILE|REC.mcap")]
    pub file: PathBuf,
    /// The routine to draw (for a `.dig` file; may be omitted when the file has one).
    #[arg(long, conflicts_with = "job")]
    pub routine: Option<String>,
    /// Draw this `job` item instead: the entry points and scoop paths over the box.
    #[arg(long, value_name = "JOB")]
    pub job: Option<String>,
    /// With `--job`: simulate the job once and add the dug surface (sections along and across
    /// the first scoop's drag).
    #[arg(long, requires = "job")]
    pub simulate: bool,
    /// The terrain `--simulate` digs.
    #[arg(long, default_value = "pebbles", requires = "simulate")]
    pub terrain: String,
    /// The seed `--simulate` runs with.
    #[arg(long, default_value_t = 0, requires = "simulate")]
    pub seed: u64,
    /// The SVG file to write.
    #[arg(short, long, value_name = "OUT.svg")]
    pub output: PathBuf,
}

/// `shovel test`.
#[derive(Debug, clap::Args)]
pub struct TestArgs {
    /// `.dig` scripts with `test` items; a directory is searched recursively, and one that
    /// holds no `.dig` file is an error.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Also write the results as JUnit XML (for CI systems).
    #[arg(long, value_name = "OUT.xml")]
    pub junit: Option<PathBuf>,
    /// One block per test, or one JSON document with every test and expectation.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// `shovel completions`.
#[derive(Debug, clap::Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// `shovel man`.
#[derive(Debug, clap::Args)]
pub struct ManArgs {
    /// The directory to write the pages into (created if missing; pages there are replaced).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

/// `shovel sweep`.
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
    /// The seed S of trial 0 of every setting and terrain.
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

/// `shovel calibrate`.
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

/// `shovel sweep merge`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Combine the shards of one sweep into one results file and figure; refuses shards of
    /// different sweeps and missing or duplicated shards or jobs.
    #[command(after_help = examples::SWEEP_MERGE)]
    Merge {
        /// The shards' output directories (`sweep --shard K/N --out DIR`).
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Where the merged sweep goes (default `sweep-ROUTINE`).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

/// How a subcommand prints its results (`check`, `sim`, `run`, `test`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// For people: diagnostics, tables, test blocks.
    Text,
    /// For programs: the JSON of docs/data.md.
    Json,
}

/// How `shovel plan` writes the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlanFormat {
    /// A header and one row per sample.
    Csv,
    /// One array of objects.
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
    #[command(after_help = examples::RECORD_REPAIR)]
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
    #[command(after_help = examples::RECORD_EXPORT)]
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

/// `shovel robot`.
#[derive(Debug, clap::Args)]
pub struct RobotArgs {
    #[command(subcommand)]
    pub command: RobotCommand,
}

#[derive(Debug, Subcommand)]
pub enum RobotCommand {
    /// Read one state package over RTDE — modes, program, joints, the scoop's pose, the raw
    /// force/torque — and how far the scoop is below the cell's clearance height. Sends nothing.
    #[command(after_help = examples::ROBOT_STATUS)]
    Status(RobotTarget),
    /// Rise straight up to the cell's clearance height, then make a joint move to the cell's
    /// home joints; both checked before anything moves. Ctrl-C stops the arm.
    #[command(after_help = examples::ROBOT_HOME)]
    Home(RobotTarget),
    /// Ask the dashboard server to unlock a protective stop (allowed 5 s after it; inspect its
    /// cause first), and close the pop-up it leaves on the pendant.
    #[command(after_help = examples::ROBOT_UNLOCK)]
    Unlock(RobotHost),
}

/// The robot alone (the unlock moves nothing, so no equipment is needed).
#[derive(Debug, clap::Args)]
pub struct RobotHost {
    /// The robot controller's host name or address (or a `shovel emulate` address).
    #[arg(value_name = "HOST")]
    pub host: String,
    /// Robot settings (TOML; defaults and every key documented in stdlib/robot.toml).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// A report in words, or one JSON document.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// The robot, and the equipment on it.
#[derive(Debug, clap::Args)]
pub struct RobotTarget {
    /// The robot controller's host name or address (or a `shovel emulate` address).
    #[arg(value_name = "HOST")]
    pub host: String,
    /// Robot settings (TOML; defaults and every key documented in stdlib/robot.toml).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// A `.dig` script whose routine names the tool and cell on the arm (default: the
    /// stdlib's `std::cell::lab` and `std::tools::scoop`, what routines get by default).
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// The routine of `--script` (may be omitted when the script has one).
    #[arg(long, requires = "script")]
    pub routine: Option<String>,
    /// A report in words, or one JSON document.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    /// Comma-separated values with a header row (RFC 4180).
    Csv,
}

impl SimArgs {
    /// The output format, `--json` being `--format json`.
    pub fn format(&self) -> Format {
        if self.json { Format::Json } else { self.format }
    }
}

impl RunArgs {
    /// The output format, `--json` being `--format json`.
    pub fn format(&self) -> Format {
        if self.json { Format::Json } else { self.format }
    }
}

/// The examples at the end of each `--help` and man page: commands on the repository's own
/// files, so each can be tried from a checkout (a test parses every one and finds its files).
pub mod examples {
    pub const TOP: &str = "\
Examples:
  shovel check scripts/ stdlib/
  shovel sim scripts/tutorial/01_first_scoop.dig --terrain gravel --trials 6
  shovel test scripts/
  shovel completions bash > shovel.bash";

    pub const CHECK: &str = "\
Examples:
  shovel check scripts/ stdlib/
  shovel check --format json scripts/tutorial/01_first_scoop.dig
  shovel check scripts/tutorial/rake.rhai";

    pub const PLAN: &str = "\
Examples:
  shovel plan scripts/tutorial/01_first_scoop.dig > plan.csv
  shovel plan scripts/paper/obstacles.dig --routine rock_run --format json -o plan.json";

    pub const SIM: &str = "\
Examples:
  shovel sim scripts/paper/ablation.dig --routine raic_primitives --terrain gravel --trials 12
  shovel sim scripts/tutorial/01_first_scoop.dig --format json --record run.mcap
  shovel sim scripts/paper/obstacles.dig --routine rock_run --terrain rock_in_soil --controller impedance_paper
  shovel sim scripts/jobs/trench.dig --job trench --trials 4 --csv trench.csv --record trench.mcap";

    pub const RUN: &str = "\
Examples:
  shovel run scripts/paper/ablation.dig --routine raic_pds --robot 127.0.0.1 --record run.mcap
  shovel run scripts/tutorial/01_first_scoop.dig --robot 192.168.1.10 --config stdlib/robot.toml --format json";

    pub const EMULATE: &str = "\
Examples:
  shovel emulate
  shovel emulate --bind 127.0.0.2 --terrain gravel --seed 3";

    pub const SWEEP: &str = "\
Examples:
  shovel sweep scripts/paper/primitives.dig --routine swivel_amplitude_low --baseline pds --set 'swivel.amplitude=pi/16 rad,pi/8 rad' --terrain pebbles,gravel
  shovel sweep scripts/paper/primitives.dig --routine dive_low --baseline pds --set 'dive.curve=0.33,0.66,1.0' --shard 1/2 --out dive-1-of-2";

    pub const SWEEP_MERGE: &str = "\
Examples:
  shovel sweep merge dive-1-of-2 dive-2-of-2 --out dive";

    pub const CALIBRATE: &str = "\
Examples:
  shovel calibrate scripts/paper/calibration.dig
  shovel calibrate scripts/paper/calibration.dig --out calibration-paper --resume";

    pub const PLOT: &str = "\
Examples:
  shovel plot scripts/tutorial/01_first_scoop.dig -o first_scoop.svg
  shovel plot scripts/paper/primitives.dig --routine swivel_amplitude_high -o swivel.svg
  shovel plot run.mcap -o run.svg
  shovel plot scripts/jobs/trench.dig --job trench --simulate -o trench.svg";

    pub const TEST: &str = "\
Examples:
  shovel test scripts/
  shovel test scripts/ --junit target/script-tests.xml
  shovel test --format json scripts/tutorial/01_first_scoop.dig";

    pub const COMPLETIONS: &str = "\
Examples:
  shovel completions bash > ~/.local/share/bash-completion/completions/shovel
  shovel completions zsh > ~/.zfunc/_shovel
  shovel completions fish > ~/.config/fish/completions/shovel.fish";

    pub const MAN: &str = "\
Examples:
  shovel man docs/man
  shovel man target/man && man target/man/shovel-sim.1";

    pub const RECORD: &str = "\
Examples:
  shovel record repair killed.mcap -o repaired.mcap
  shovel record export run.mcap --format csv --topic /wrench > wrench.csv
  shovel record export run.mcap -o run-tables";

    pub const RECORD_REPAIR: &str = "\
Examples:
  shovel record repair killed.mcap -o repaired.mcap";

    pub const RECORD_EXPORT: &str = "\
Examples:
  shovel record export run.mcap --format csv --topic /wrench > wrench.csv
  shovel record export run.mcap -o run-tables";

    pub const ROBOT: &str = "\
Examples:
  shovel robot status 127.0.0.1
  shovel robot unlock 192.168.1.10
  shovel robot home 192.168.1.10 --script scripts/paper/ablation.dig --routine raic_pds";

    pub const ROBOT_STATUS: &str = "\
Examples:
  shovel robot status 127.0.0.1
  shovel robot status 192.168.1.10 --format json";

    pub const ROBOT_HOME: &str = "\
Examples:
  shovel robot home 127.0.0.1
  shovel robot home 192.168.1.10 --script scripts/paper/ablation.dig --routine raic_pds --config stdlib/robot.toml";

    pub const ROBOT_UNLOCK: &str = "\
Examples:
  shovel robot unlock 192.168.1.10";
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--bind` takes what `run --robot` takes: an address, or a name that resolves to one.
    #[test]
    fn a_bind_address_may_be_a_host_name() {
        assert_eq!(host_address("127.0.0.2"), Ok("127.0.0.2".parse().expect("ip")));
        assert_eq!(host_address("::1"), Ok("::1".parse().expect("ip")));
        let local = host_address("localhost").expect("localhost resolves");
        assert!(local.is_loopback(), "{local}");
        let bad = host_address("not a host!").expect_err("no such host");
        assert!(bad.contains("not a host!"), "{bad}");
    }
}
