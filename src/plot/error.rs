//! What can go wrong making a plot: every message names the file it is about.

use std::path::PathBuf;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum PlotError {
    #[error("cannot read `{}`: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error(
        "`{}` is neither a `.dig` script nor an MCAP recording (plot takes a routine's `.dig` file or a recording made with `--record`)",
        path.display()
    )]
    UnknownKind { path: PathBuf },
    #[error("`{}` is not an MCAP file: it does not start with the MCAP magic bytes", path.display())]
    NotMcap { path: PathBuf },
    #[error("`{}` is not a readable MCAP recording: {source}", path.display())]
    Mcap { path: PathBuf, source: mcap::McapError },
    #[error(
        "`{}` is not a shovel recording: it has no {} channel (a recording from `shovel sim --record` or `shovel run --record` has them all)",
        path.display(),
        missing.iter().map(|t| format!("`{t}`")).collect::<Vec<_>>().join(", ")
    )]
    MissingChannels {
        path: PathBuf,
        missing: Vec<&'static str>,
    },
    #[error("`{}` holds no ticks: the run stopped before its first control period", path.display())]
    NoTicks { path: PathBuf },
    #[error("`{}`: message {sequence} on `{topic}` is not a valid `{schema}`: {reason}", path.display())]
    BadMessage {
        path: PathBuf,
        topic: String,
        schema: &'static str,
        sequence: u32,
        reason: String,
    },
    #[error("cannot draw the plot: {message}")]
    Render { message: String },
    #[error("cannot write the plot to `{}`: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
}
