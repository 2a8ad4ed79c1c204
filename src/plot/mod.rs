//! Figures (`shovel plot`): beside the pipeline, reading what it makes. A routine's
//! trajectory becomes side and top views of the scoop ([`routine`], the paper's Figs. 2–3); a
//! recording read back from MCAP ([`recording`]) becomes time traces of the plan, attractor,
//! tool, wrench and gains ([`traces`]). Both are built as a pure [`figure::Figure`] in world
//! units — tested for the numbers they show — and only then drawn to SVG ([`render`]).

pub mod bars;
pub mod error;
pub mod figure;
pub mod job;
pub mod recording;
pub mod render;
pub mod routine;
pub mod style;
pub mod traces;

pub use error::PlotError;

use crate::routine::Routine;
use crate::trajectory::Trajectory;
use std::io::Read;
use std::path::Path;

/// What a file given to `shovel plot` is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// A `.dig` script: plot one of its routines.
    Script,
    /// An MCAP recording of a run.
    Recording,
}

/// Decides by content first (the MCAP magic), then by extension: a file that starts with the
/// magic is a recording whatever its name; otherwise `.dig` is a script, and anything else
/// (including a `.mcap` file without the magic) is refused with a message naming the file.
pub fn input_kind(path: &Path) -> Result<Input, PlotError> {
    let read_error = |source| PlotError::Read {
        path: path.to_owned(),
        source,
    };
    let mut head = Vec::with_capacity(mcap::MAGIC.len());
    std::fs::File::open(path)
        .and_then(|file| file.take(mcap::MAGIC.len() as u64).read_to_end(&mut head))
        .map_err(read_error)?;
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if recording::is_mcap(&head) {
        Ok(Input::Recording)
    } else if extension.eq_ignore_ascii_case("dig") {
        Ok(Input::Script)
    } else if extension.eq_ignore_ascii_case("mcap") {
        Err(PlotError::NotMcap {
            path: path.to_owned(),
        })
    } else {
        Err(PlotError::UnknownKind {
            path: path.to_owned(),
        })
    }
}

/// The SVG of a recording file.
pub fn recording_svg(path: &Path) -> Result<String, PlotError> {
    let bytes = std::fs::read(path).map_err(|source| PlotError::Read {
        path: path.to_owned(),
        source,
    })?;
    let recording = recording::read(path, &bytes)?;
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    render::to_svg(&traces::figure(&recording, &name))
}

/// The SVG of a routine's side and top views.
pub fn routine_svg(routine: &Routine, trajectory: &Trajectory) -> Result<String, PlotError> {
    let step = routine::outline_step(trajectory.len());
    render::to_svg(&routine::figure(routine, trajectory, step))
}

/// The SVG of a job's top view, and with the height map a simulated run left, its sections.
pub fn job_svg(
    job: &crate::job::Job,
    plan: &crate::run::job::JobPlan,
    surface: Option<&crate::record::GridSnapshot>,
) -> Result<String, PlotError> {
    render::to_svg(&job::figure(job, plan, surface))
}

/// Writes the SVG to `out`.
pub fn write(out: &Path, svg: &str) -> Result<(), PlotError> {
    crate::output::replace(out, svg).map_err(|source| PlotError::Write {
        path: out.to_owned(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("shovel-plot-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join(name);
        std::fs::write(&path, bytes).expect("write");
        path
    }

    #[test]
    fn the_kind_comes_from_the_magic_first_then_the_extension() {
        let mut mcap_bytes = mcap::MAGIC.to_vec();
        mcap_bytes.push(0);
        assert_eq!(
            input_kind(&temp("run.bin", &mcap_bytes)).ok(),
            Some(Input::Recording)
        );
        assert_eq!(
            input_kind(&temp("r.dig", b"routine r {}")).ok(),
            Some(Input::Script)
        );
        let fake = input_kind(&temp("fake.mcap", b"routine r {}")).expect_err("no magic");
        assert!(matches!(fake, PlotError::NotMcap { .. }), "{fake}");
        let other = input_kind(&temp("notes.txt", b"hello")).expect_err("unknown");
        assert!(other.to_string().contains("notes.txt"), "{other}");
        let missing = input_kind(Path::new("/nonexistent/x.dig")).expect_err("missing");
        assert!(missing.to_string().contains("`/nonexistent/x.dig`"), "{missing}");
    }
}
