//! `shovel plot FILE|REC.mcap [--routine R] -o OUT.svg`: a `.dig` routine's side and
//! top views, or a recording's traces. The file's kind is decided by its content (the MCAP
//! magic), then its extension. Like `plan`, a routine is drawn even when preflight refuses it
//! (its findings are printed as warnings): seeing the motion is how one finds out why.

use super::args::PlotArgs;
use super::failure::{Failure, Outcome};
use super::{Output, load, outputs};
use crate::plot::{self, Input, PlotError};
use std::path::Path;

pub(super) fn run(args: &PlotArgs, output: Output) -> Outcome {
    let (file, routine) = (args.file.as_path(), args.routine.as_deref());
    outputs::refuse_overwriting("-o", Some(&args.output), &[file.to_path_buf()])?;
    let svg = match plot::input_kind(file) {
        Ok(Input::Recording) => {
            if routine.is_some() {
                return Err(Failure::usage(format!(
                    "`--routine` picks a routine of a `.dig` file; the recording `{}` holds one run",
                    file.display()
                )));
            }
            plot::recording_svg(file)
        }
        Ok(Input::Script) if args.job.is_some() => job_svg(args)?,
        Ok(Input::Script) => routine_svg(file, routine, &args.output, output)?,
        Err(err) => Err(err),
    };
    svg.and_then(|svg| plot::write(&args.output, &svg))
        .map_err(|err| Failure::user(err.to_string()))
}

/// Checks and plans the job (a refusal is an error: a job is drawn as it will run), simulates it
/// once with `--simulate`, and draws it.
fn job_svg(args: &PlotArgs) -> Result<Result<String, PlotError>, Failure> {
    let mut loaded = load::job(&args.file, args.job.as_deref())?;
    outputs::refuse_overwriting("-o", Some(&args.output), &outputs::inputs(&loaded.ws.sources))?;
    let settings = crate::robot::config::RobotConfig::default().approach.settings();
    let job = loaded.job.clone();
    let plan = crate::run::job::plan_job(&job, &job.routines[0].cell.home, &settings)
        .map_err(|r| loaded.refused(&r))?;
    let surface = if args.simulate {
        let terrain = loaded.terrain(&args.terrain)?;
        let setup = crate::run::simulate::TrialSetup {
            seed: args.seed,
            pace: crate::run::simulate::Pace::Fast,
            arm: crate::run::simulate::SimArm::ideal(),
        };
        let interrupt = super::interrupt::catch();
        let trial = crate::run::job::simulate_job(&job, &plan, &terrain, &setup, None, &interrupt)
            .map_err(|err| Failure::user(err.to_string()))?;
        Some(trial.surface)
    } else {
        None
    };
    Ok(plot::job_svg(&job, &plan, surface.as_ref()))
}

/// Checks and compiles the routine (refusing an output over any file it reads), printing preflight's findings as warnings, and draws it.
fn routine_svg(
    file: &Path,
    routine: Option<&str>,
    out: &Path,
    output: Output,
) -> Result<Result<String, PlotError>, Failure> {
    let loaded = load::routine(file, routine)?;
    // Every file the script reads (its `use`s too), as the other subcommands refuse.
    outputs::refuse_overwriting("-o", Some(out), &outputs::inputs(&loaded.ws.sources))?;
    let trajectory = loaded.compile_showing_preflight(output)?;
    let selected = &loaded.routine;
    Ok(plot::routine_svg(selected, &trajectory))
}
