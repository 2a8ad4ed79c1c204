//! Shared by the commands that run one routine (`plan`, `sim`, `run`, `sweep`): read and check
//! the file, pick the routine (`--routine`, or the file's only one), and resolve the items named
//! on the command line (`--controller`, `--terrain`) through the checker's entry point for flags
//! ([`crate::check::flags`]), in the file's scope, then the stdlib's.

use super::Output;
use super::failure::{Code, Failure, cannot_read};
use super::render::render_text;
use super::stdio;
use crate::check::flags;
use crate::check::scope::ModuleId;
use crate::check::scope::Workspace;
use crate::diag::{Diagnostic, Severity, has_errors, suggest};
use crate::pipeline;
use crate::robot::preflight::HOME;
use crate::routine::{Controller, Routine};
use crate::source::SourceMap;
use crate::terrain::spec::Terrain;
use crate::trajectory::Trajectory;
use std::path::Path;

/// A checked file and the routine chosen from it.
pub(super) struct Loaded {
    pub ws: Workspace,
    pub module: ModuleId,
    pub routine: Routine,
}

/// Reads, checks and selects.
pub(super) fn routine(file: &Path, wanted: Option<&str>) -> Result<Loaded, Failure> {
    let mut ws = Workspace::new();
    let checked = pipeline::check_file(&mut ws, file).map_err(|err| Failure::user(cannot_read(file, err)))?;
    if has_errors(&ws.diagnostics) {
        let diagnostics = std::mem::take(&mut ws.diagnostics);
        return Err(Failure::diagnostics(Code::User, &ws.sources, diagnostics));
    }
    let names = crate::check::routine_names(&ws, checked.module);
    let routine = select(&checked.routines, &names, wanted, file)
        .map_err(Failure::usage)?
        .clone();
    Ok(Loaded {
        ws,
        module: checked.module,
        routine,
    })
}

/// A checked file and the job chosen from it.
pub(super) struct LoadedJob {
    pub ws: Workspace,
    pub module: ModuleId,
    pub job: crate::job::Job,
}

/// Reads, checks and selects a job (`--job NAME`, or the file's only one).
pub(super) fn job(file: &Path, wanted: Option<&str>) -> Result<LoadedJob, Failure> {
    let mut ws = Workspace::new();
    let checked = pipeline::check_file(&mut ws, file).map_err(|err| Failure::user(cannot_read(file, err)))?;
    if has_errors(&ws.diagnostics) {
        let diagnostics = std::mem::take(&mut ws.diagnostics);
        return Err(Failure::diagnostics(Code::User, &ws.sources, diagnostics));
    }
    let names: Vec<String> = ws.modules[checked.module]
        .names_of(crate::check::scope::ItemKind::Job)
        .map(str::to_owned)
        .collect();
    let name = choose(&names, wanted, "job", file).map_err(Failure::usage)?;
    let job = checked
        .jobs
        .iter()
        .find(|j| j.name == name)
        .cloned()
        .ok_or_else(|| Failure::usage(format!("`{}` has no job `{name}` that checks", file.display())))?;
    Ok(LoadedJob {
        ws,
        module: checked.module,
        job,
    })
}

impl LoadedJob {
    /// `--terrain TEXT`.
    pub(super) fn terrain(&mut self, text: &str) -> Result<Terrain, Failure> {
        terrain_flag(&mut self.ws, self.module, "--terrain", text)
    }

    /// The job refused by its preflight, as a diagnostic at the job (exit 1).
    pub(super) fn refused(&self, refused: &crate::run::job::JobRefused) -> Failure {
        let diag = Diagnostic::error(
            self.job.span,
            format!("preflight refuses job `{}`: {refused}", self.job.name),
        )
        .with_label("this job")
        .with_hint("nothing has moved; move or shrink the pattern, or change the routine");
        Failure::diagnostics(Code::User, &self.ws.sources, vec![diag])
    }
}

fn terrain_flag(ws: &mut Workspace, module: ModuleId, flag: &str, text: &str) -> Result<Terrain, Failure> {
    flags::terrain(ws, Some(module), flag, text)
        .map_err(|diags| flag_failure(&ws.sources, diags, flag, text, "terrain"))
}

impl Loaded {
    /// `--terrain TEXT` (`flag` names it in messages: `--terrain (value 2)` in a list).
    pub(super) fn terrain(&mut self, flag: &str, text: &str) -> Result<Terrain, Failure> {
        terrain_flag(&mut self.ws, self.module, flag, text)
    }

    /// `--controller TEXT`.
    pub(super) fn controller(&mut self, text: &str) -> Result<Controller, Failure> {
        flags::controller(&mut self.ws, Some(self.module), text)
            .map_err(|diags| flag_failure(&self.ws.sources, diags, "--controller", text, "controller"))
    }

    /// The routine compiled; preflight's refusal, if any, printed as a warning (`plan` and `plot`
    /// show a motion preflight refuses: seeing it is how one finds out why).
    pub(super) fn compile_showing_preflight(&self, output: Output) -> Result<Trajectory, Failure> {
        let trajectory = pipeline::compile_routine(&self.routine)
            .map_err(|diag| Failure::diagnostics(Code::User, &self.ws.sources, vec![diag]))?;
        if let Err(diag) = pipeline::preflight_routine(&self.routine, trajectory.clone(), &HOME) {
            let warning = Diagnostic {
                severity: Severity::Warning,
                ..diag
            };
            stdio::eprint(render_text(&self.ws.sources, &[warning], output.color));
        }
        Ok(trajectory)
    }

    /// The routine's file as the checker read it (not a second read of the file).
    pub(super) fn source_text(&self) -> String {
        self.ws.sources.get(self.routine.span.file).text.clone()
    }
}

/// A flag that does not resolve or check: the command line is wrong (exit 2).
pub(super) fn flag_failure(
    sources: &SourceMap,
    diagnostics: Vec<Diagnostic>,
    flag: &str,
    text: &str,
    kind: &str,
) -> Failure {
    if diagnostics.is_empty() {
        Failure::usage(format!("`{flag} {text}` is not a {kind}"))
    } else {
        Failure::diagnostics(Code::Usage, sources, diagnostics)
    }
}

pub(super) fn select<'a>(
    routines: &'a [Routine],
    names: &[String],
    wanted: Option<&str>,
    file: &Path,
) -> Result<&'a Routine, String> {
    let name = choose(names, wanted, "routine", file)?;
    routines
        .iter()
        .find(|r| r.name == name)
        .ok_or_else(|| format!("`{}` has no routine `{name}` that checks", file.display()))
}

/// The item of `kind` a command runs: `wanted` (`--KIND NAME`) if the file defines it, or the
/// file's only one; otherwise a message saying what the file has.
pub(super) fn choose<'a>(
    names: &'a [String],
    wanted: Option<&'a str>,
    kind: &str,
    file: &Path,
) -> Result<&'a str, String> {
    let list = || match names {
        [] => "none".to_owned(),
        _ => names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", "),
    };
    match (wanted, names) {
        (Some(name), _) if names.iter().any(|n| n == name) => Ok(name),
        (Some(name), _) => {
            let hint = suggest(name, names.iter().map(String::as_str))
                .map_or(String::new(), |s| format!("; did you mean `{s}`?"));
            Err(format!(
                "`{}` has no {kind} `{name}` (it has {}){hint}",
                file.display(),
                list()
            ))
        }
        (None, [only]) => Ok(only),
        (None, []) => Err(format!("`{}` defines no {kind}", file.display())),
        (None, _) => Err(format!(
            "`{}` defines several {kind}s ({}); choose one with --{kind}",
            file.display(),
            list()
        )),
    }
}
