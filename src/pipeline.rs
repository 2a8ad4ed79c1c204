//! The pipeline end to end, as the CLI and the tests drive it: load scripts, check them, compile
//! every routine and preflight it. Each stage keeps its own error type; this is the edge where
//! they all become [`Diagnostic`]s pointing at the routine.

use crate::check::scope::ModuleId;
use crate::check::test_spec::TestSpec;
use crate::check::{self, scope::Workspace};
use crate::compile;
use crate::control::{Control, commanded_at_zero_load};
use crate::diag::Diagnostic;
use crate::robot::preflight::{self, Planned};
use crate::robot::ur5e::Joints;
use crate::routine::Routine;
use crate::trajectory::Trajectory;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// One script file and the routines in it that checked cleanly.
#[derive(Debug)]
pub struct CheckedFile {
    pub path: PathBuf,
    pub module: ModuleId,
    pub routines: Vec<Routine>,
    /// Its `test` items that checked cleanly.
    pub tests: Vec<TestSpec>,
    /// Its `job` items that checked cleanly.
    pub jobs: Vec<crate::job::Job>,
}

/// Every `.dig` file under `paths` (directories recursively, sorted, so output is stable).
pub fn collect_scripts(paths: &[PathBuf]) -> std::io::Result<Vec<PathBuf>> {
    Ok(collect(paths, &["dig"])?
        .into_iter()
        .flat_map(|found| found.files)
        .collect())
}

/// A path given on the command line and the files it stands for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Found {
    pub given: PathBuf,
    /// The file itself, or the directory's files with one of the extensions asked for.
    pub files: Vec<PathBuf>,
}

impl Found {
    /// A directory with nothing to check in it: a typo'd or wrong path, which must not pass
    /// as "checked, no errors".
    pub fn is_empty_dir(&self) -> bool {
        self.files.is_empty()
    }
}

/// The files each path stands for: a file named explicitly is itself whatever its extension (a
/// missing one is an error); a directory is searched recursively for files ending in one of
/// `extensions`, sorted, so output is stable.
pub fn collect(paths: &[PathBuf], extensions: &[&str]) -> std::io::Result<Vec<Found>> {
    let mut out = Vec::with_capacity(paths.len());
    for path in paths {
        let mut files = Vec::new();
        if path.is_dir() {
            collect_dir(path, extensions, &mut files)?;
        } else {
            std::fs::metadata(path)?;
            files.push(path.clone());
        }
        out.push(Found {
            given: path.clone(),
            files,
        });
    }
    Ok(out)
}

fn collect_dir(dir: &Path, extensions: &[&str], out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()?;
    entries.sort();
    for entry in entries {
        if entry.is_dir() {
            collect_dir(&entry, extensions, out)?;
        } else if entry
            .extension()
            .is_some_and(|e| extensions.iter().any(|x| e == *x))
        {
            out.push(entry);
        }
    }
    Ok(())
}

/// Loads and checks one file; its diagnostics are added to `ws.diagnostics`.
pub fn check_file(ws: &mut Workspace, path: &Path) -> std::io::Result<CheckedFile> {
    let module = ws.load_path(path)?;
    let items = check::check_module_items(ws, module);
    Ok(CheckedFile {
        path: path.to_path_buf(),
        module,
        routines: items.routines,
        tests: items.tests,
        jobs: items.jobs,
    })
}

/// Compiles a checked routine; a compile error becomes a diagnostic at the routine, except a
/// user primitive's, which points at the script's line (and labels the routine and its part).
pub fn compile_routine(routine: &Routine) -> Result<Trajectory, Diagnostic> {
    compile::compile(routine).map_err(|err| match err {
        compile::CompileError::Primitive(err) => {
            let part = routine.primitives.iter().find(|p| p.name == err.primitive);
            let mut diag = err.to_diagnostic();
            diag.message = format!("routine `{}` cannot be compiled: {}", routine.name, diag.message);
            match part {
                Some(part) if part.span != routine.span => diag.with_extra(
                    part.span,
                    format!("`{}` is used by routine `{}` here", part.name, routine.name),
                ),
                _ => diag.with_extra(routine.span, "in this routine"),
            }
        }
        err => Diagnostic::error(
            routine.span,
            format!("routine `{}` cannot be compiled: {err}", routine.name),
        )
        .with_label("this routine"),
    })
}

/// Preflights a compiled trajectory from the given joints (the robot's current joints, or
/// [`preflight::HOME`]); a failure becomes a diagnostic at the routine naming the first failing
/// sample. What is checked is the motion that will be commanded at zero load — the plan passed
/// through the routine's controller with f = 0, settle included — not the plan.
pub fn preflight_routine(
    routine: &Routine,
    trajectory: Trajectory,
    start: &Joints,
) -> Result<Planned, Diagnostic> {
    let refuse = |reason: String, hint: String| {
        Diagnostic::error(
            routine.span,
            format!("preflight refuses routine `{}`: {reason}", routine.name),
        )
        .with_label("fails preflight")
        .with_hint(hint)
    };
    let control = Control::new(&routine.controller, &routine.cell);
    let commanded = commanded_at_zero_load(&control, &trajectory).map_err(|trip| {
        refuse(
            format!("at zero load the controller's guard trips: {trip}"),
            "lower the phase speeds or the oscillation amplitude and frequency".into(),
        )
    })?;
    Planned::prove(trajectory, &commanded, &routine.cell, start)
        .map_err(|failure| refuse(failure.to_string(), preflight_hint(&failure.problem)))
}

fn preflight_hint(problem: &preflight::Problem) -> String {
    use preflight::Problem::*;
    match problem {
        Unreachable { .. } | BranchSwitch { .. } | JointLimit { .. } => {
            "move the entry point closer to the robot, shorten the drag, or change the heading".into()
        }
        JointSpeed { .. } | ToolRate { .. } => {
            "lower the oscillation amplitude or frequency, or the phase speeds and `rate`".into()
        }
        ToolSpeed { .. } => "lower the phase speeds".into(),
        OutsideBox { .. } => "keep the entry point, depth and drag inside the terrain box".into(),
    }
}

/// Compile and preflight: what `check` runs on every routine, and the only way to a value the
/// simulator and the robot run.
pub fn compile_and_preflight(routine: &Routine, start: &Joints) -> Result<Planned, Diagnostic> {
    preflight_routine(routine, compile_routine(routine)?, start)
}

/// Why [`load_routine`] could not hand back a routine ready to run.
#[derive(Debug, Error)]
pub enum LoadError {
    #[error("cannot read `{path}`: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    /// The file does not check, or preflight refuses the routine: one `file:line:col: error:
    /// message` line per error ([`Diagnostic::one_line`]).
    #[error("{0}")]
    Refused(String),
    /// The file has no routine (or job) of that name, or several and none was named.
    #[error("{0}")]
    NoRoutine(String),
}

/// The short way in, for code that runs a script's routine (benches, tests, tools built on the
/// crate): read and check `path`, pick `routine` (or the file's only one), compile it and
/// preflight it from [`preflight::HOME`]. Returns the checked routine and its [`Planned`]
/// trajectory, which the simulator ([`crate::run::simulate::simulate_trial`]) and the robot take.
pub fn load_routine(path: &Path, routine: Option<&str>) -> Result<(Routine, Planned), LoadError> {
    let (ws, checked) = load_checked(path)?;
    let names: Vec<&str> = checked.routines.iter().map(|r| r.name.as_str()).collect();
    let chosen = pick(&checked.routines, |r| &r.name, routine)
        .ok_or_else(|| LoadError::NoRoutine(missing(path, "routine", routine, &names)))?
        .clone();
    let planned = compile_and_preflight(&chosen, &preflight::HOME).map_err(|diag| refused(&ws, &[diag]))?;
    Ok((chosen, planned))
}

/// The same for a `job` item: read and check `path` and pick `job` (or the file's only one).
/// The job is planned by [`crate::run::job::plan_job`], from the joints the arm starts at.
pub fn load_job(path: &Path, job: Option<&str>) -> Result<crate::job::Job, LoadError> {
    let (_, checked) = load_checked(path)?;
    let names: Vec<&str> = checked.jobs.iter().map(|j| j.name.as_str()).collect();
    pick(&checked.jobs, |j| &j.name, job)
        .cloned()
        .ok_or_else(|| LoadError::NoRoutine(missing(path, "job", job, &names)))
}

fn load_checked(path: &Path) -> Result<(Workspace, CheckedFile), LoadError> {
    let mut ws = Workspace::new();
    let checked = check_file(&mut ws, path).map_err(|source| LoadError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    if crate::diag::has_errors(&ws.diagnostics) {
        return Err(refused(&ws, &ws.diagnostics));
    }
    Ok((ws, checked))
}

/// One line per error: this is for code, not for a terminal.
fn refused(ws: &Workspace, diagnostics: &[Diagnostic]) -> LoadError {
    let lines: Vec<String> = diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.one_line(&ws.sources))
        .collect();
    LoadError::Refused(lines.join("\n"))
}

fn pick<'a, T>(items: &'a [T], name_of: impl Fn(&T) -> &String, wanted: Option<&str>) -> Option<&'a T> {
    match (wanted, items) {
        (Some(name), items) => items.iter().find(|i| name_of(i) == name),
        (None, [only]) => Some(only),
        (None, _) => None,
    }
}

fn missing(path: &Path, kind: &str, wanted: Option<&str>, names: &[&str]) -> String {
    format!(
        "`{}` has no {kind} {} (it has {names:?})",
        path.display(),
        wanted.map_or("to pick without a name".to_owned(), |n| format!("`{n}`"))
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repo(path: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
    }

    /// The facade hands back the named routine with its proved plan, or says why not: a file
    /// with several routines needs a name, a bad file names file, line and column.
    #[test]
    fn load_routine_plans_a_named_routine_or_says_why_not() {
        let (routine, planned) =
            load_routine(&repo("scripts/paper/ablation.dig"), Some("raic_pds")).expect("the ablation checks");
        assert_eq!(routine.name, "raic_pds");
        assert_eq!(planned.trajectory().routine, "raic_pds");
        assert!(
            planned.joints().len() >= planned.trajectory().len(),
            "a proved joint per commanded sample"
        );
        let unnamed = load_routine(&repo("scripts/paper/ablation.dig"), None).expect_err("four routines");
        assert!(matches!(unnamed, LoadError::NoRoutine(_)), "{unnamed}");
        let bad = load_routine(&repo("tests/fixtures/check/units.dig"), None).expect_err("does not check");
        let LoadError::Refused(text) = bad else {
            panic!("expected diagnostics, got {bad}");
        };
        assert!(text.contains("units.dig:3:"), "{text}");
        let missing = load_routine(&repo("no/such.dig"), None).expect_err("no file");
        assert!(matches!(missing, LoadError::Read { .. }), "{missing}");
    }
}
