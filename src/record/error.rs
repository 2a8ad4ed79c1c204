//! What can go wrong with a recording, naming the file and the step that failed. Creating a
//! recording fails synchronously in [`Recorder::create`](super::Recorder::create); anything that
//! goes wrong later on the writer thread is kept (the first error only) and returned by
//! [`Recorder::finish`](super::Recorder::finish), so the control loop never sees I/O.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot create recording `{}`: {source}", path.display())]
    Create { path: PathBuf, source: std::io::Error },
    #[error("cannot write the header of recording `{}`: {source}", path.display())]
    Header { path: PathBuf, source: mcap::McapError },
    #[error("cannot start the writer thread of recording `{}`: {source}", path.display())]
    Spawn { path: PathBuf, source: std::io::Error },
    #[error("cannot encode a `{topic}` message for recording `{}`: {source}", path.display())]
    Encode {
        path: PathBuf,
        topic: &'static str,
        source: serde_json::Error,
    },
    #[error("cannot write a `{topic}` message to recording `{}`: {source}", path.display())]
    Write {
        path: PathBuf,
        topic: &'static str,
        source: mcap::McapError,
    },
    #[error("cannot finish recording `{}`: {source}", path.display())]
    Finish { path: PathBuf, source: mcap::McapError },
    #[error("cannot flush recording `{}`: {source}", path.display())]
    Flush { path: PathBuf, source: std::io::Error },
    #[error("cannot read recording `{}`: {source}", path.display())]
    Read { path: PathBuf, source: mcap::McapError },
    #[error("`{}` is not an MCAP recording: it does not start with the MCAP magic and header", path.display())]
    NoHeader { path: PathBuf },
    #[error("recording `{p}` is cut short ({source}); `shovel record repair {p} -o REPAIRED.mcap` salvages what it holds", p = path.display())]
    Cut { path: PathBuf, source: mcap::McapError },
    #[error("a `{topic}` message of recording `{}` is not JSON: {source}", path.display())]
    NotJson {
        path: PathBuf,
        topic: String,
        source: serde_json::Error,
    },
    #[error("cannot copy recording `{}`: {source}", path.display())]
    Copy { path: PathBuf, source: mcap::McapError },
    #[error("the writer thread of recording `{}` panicked; the file may be incomplete", path.display())]
    Panicked { path: PathBuf },
}

impl RecordError {
    /// The recording the error is about.
    pub fn path(&self) -> &std::path::Path {
        match self {
            RecordError::Create { path, .. }
            | RecordError::Header { path, .. }
            | RecordError::Spawn { path, .. }
            | RecordError::Encode { path, .. }
            | RecordError::Write { path, .. }
            | RecordError::Finish { path, .. }
            | RecordError::Flush { path, .. }
            | RecordError::Read { path, .. }
            | RecordError::NoHeader { path }
            | RecordError::Copy { path, .. }
            | RecordError::Cut { path, .. }
            | RecordError::NotJson { path, .. }
            | RecordError::Panicked { path } => path,
        }
    }
}
