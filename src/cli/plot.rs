//! `shovel plot FILE|REC.mcap [--routine R] -o OUT.svg`: a `.dig` routine's side and
//! top views, or a recording's traces. The file's kind is decided by its content (the MCAP
//! magic), then its extension. Like `plan`, a routine is drawn even when preflight refuses it
//! (its findings are printed as warnings): seeing the motion is how one finds out why.

use super::render::render_text;
use super::{Output, exit, load};
use crate::diag::{Diagnostic, Severity};
use crate::pipeline;
use crate::plot::{self, Input, PlotError};
use crate::robot::preflight::HOME;
use std::path::Path;

pub fn run(file: &Path, routine: Option<&str>, out: &Path, output: Output) -> i32 {
    let svg = match plot::input_kind(file) {
        Ok(Input::Recording) => {
            if routine.is_some() {
                eprintln!(
                    "error: `--routine` picks a routine of a `.dig` file; the recording `{}` holds one run",
                    file.display()
                );
                return exit::USAGE;
            }
            plot::recording_svg(file)
        }
        Ok(Input::Script) => match routine_svg(file, routine, output) {
            Ok(result) => result,
            Err(code) => return code,
        },
        Err(err) => Err(err),
    };
    match svg.and_then(|svg| plot::write(out, &svg)) {
        Ok(()) => exit::OK,
        Err(err) => {
            eprintln!("error: {err}");
            exit::USER
        }
    }
}

/// Checks and compiles the routine, printing diagnostics (`Err` is the exit code), and draws it.
fn routine_svg(file: &Path, routine: Option<&str>, output: Output) -> Result<Result<String, PlotError>, i32> {
    let loaded = load::routine(file, routine, output)?;
    let (ws, selected) = (&loaded.ws, &loaded.routine);
    let trajectory = pipeline::compile_routine(selected).map_err(|diag| {
        eprint!("{}", render_text(&ws.sources, &[diag], output.color));
        exit::USER
    })?;
    if let Err(diag) = pipeline::preflight_routine(selected, trajectory.clone(), &HOME) {
        let warning = Diagnostic {
            severity: Severity::Warning,
            ..diag
        };
        eprint!("{}", render_text(&ws.sources, &[warning], output.color));
    }
    Ok(plot::routine_svg(selected, &trajectory))
}
