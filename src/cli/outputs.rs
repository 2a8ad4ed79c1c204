//! Output paths against the run's inputs: a plan, figure, recording or report written over a
//! script, a primitive or a settings file the run has read is a command-line mistake, refused
//! before anything runs (`shovel sim victim.dig --record victim.dig`).

use super::failure::{Failure, Outcome};
use crate::output::same_file;
use crate::source::SourceMap;
use std::path::{Path, PathBuf};

/// Every file on disk the sources were read from (the stdlib is embedded: not a file).
pub(super) fn inputs(sources: &SourceMap) -> Vec<PathBuf> {
    sources
        .files()
        .filter(|(_, file)| file.dir.is_some())
        .map(|(_, file)| PathBuf::from(&file.name))
        .collect()
}

/// Refuses `flag OUTPUT` when it names one of `inputs`.
pub(super) fn refuse_overwriting(flag: &str, output: Option<&Path>, inputs: &[PathBuf]) -> Outcome {
    let Some(output) = output else {
        return Ok(());
    };
    match inputs.iter().find(|input| same_file(output, input)) {
        Some(input) => Err(Failure::usage(format!(
            "`{flag} {}` would overwrite `{}`, which this run reads; write it somewhere else",
            output.display(),
            input.display()
        ))),
        None => Ok(()),
    }
}
