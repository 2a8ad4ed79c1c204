//! How a subcommand fails: one value, printed once and turned into the process's exit code in
//! one place ([`super::run`]). The code says where to look, the same in every subcommand:
//!
//! | code | meaning |
//! |---|---|
//! | 0 | done (a simulated P-stop is a result; a script with no items is only a warning) |
//! | 1 | the files are wrong or the run failed: a script, primitive or settings file that does not check, preflight refused, a test failed, a file could not be read or written, a directory given to `check` or `test` that holds no script (as a missing file would be: a run that checks nothing must not pass), a simulated trial ended on the guard or an unreachable pose (a joint driven past a limit is a simulated P-stop: a result) |
//! | 2 | the command line is wrong: clap's own errors, a malformed flag, or a flag naming or writing something that does not resolve or check (`--routine`, `--terrain`, `--controller`, `--set`, `--baseline`, `--calibration`); an output (`-o`, `--record`, `--junit`) that names a file the run reads |
//! | 3 | the robot or its link ended the run (P-stop, E-stop, lost link, refused command), or the virtual UR5e could not start |
//! | 130 | interrupted by SIGINT (Ctrl-C), SIGTERM, SIGHUP or SIGQUIT, after stopping the arm and finalising the recording |
//! | 141 | standard output closed before everything was written (`… \| head`): ended quietly |
//!
//! The codes each subcommand can end with (2 for clap's errors everywhere):
//!
//! | subcommand | codes |
//! |---|---|
//! | `check` | 0, 1, 2, 141 |
//! | `plan` | 0, 1, 2, 141 |
//! | `sim` | 0, 1, 2, 130, 141 |
//! | `run` | 0, 1, 2, 3, 130, 141 |
//! | `emulate` | 2, 3 (otherwise it serves until killed) |
//! | `sweep` | 0, 1, 2, 130, 141 |
//! | `sweep merge` | 0, 1, 2, 141 |
//! | `calibrate` | 0, 1, 2, 130, 141 |
//! | `plot` | 0, 1, 2 |
//! | `test` | 0, 1, 2, 130, 141 |
//! | `completions` | 0, 2, 141 |
//! | `man` | 0, 1, 2 |
//! | `record repair`, `record export` | 0, 1, 2, 141 |
//! | `robot status`, `robot unlock` | 0, 1, 2, 3, 141 |
//! | `robot home` | 0, 1, 2, 3, 130, 141 |

use super::Output;
use super::render::render_text;
use super::stdio::{eprint, eprintln};
use crate::diag::Diagnostic;
use crate::source::SourceMap;

/// The exit code classes of the table above.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Code {
    User = 1,
    Usage = 2,
    Robot = 3,
    Interrupted = 130,
    /// 128 + SIGPIPE: what a shell shows for `cat` writing into a closed pipe.
    OutputClosed = 141,
}

/// The one wording of a file that could not be read: "cannot read `PATH`: REASON".
pub(super) fn cannot_read(path: &std::path::Path, reason: impl std::fmt::Display) -> String {
    format!("cannot read `{}`: {reason}", path.display())
}

/// Why a subcommand did not succeed, with what to print about it.
#[derive(Debug)]
pub struct Failure {
    pub code: Code,
    report: Report,
    /// A line printed after the report (what state the arm was left in, what was written).
    note: Option<String>,
}

#[derive(Debug)]
enum Report {
    /// `error: …` (`interrupted: …` for an interruption).
    Message(String),
    /// Diagnostics pointing into these sources.
    Diagnostics {
        sources: Box<SourceMap>,
        diagnostics: Vec<Diagnostic>,
    },
    /// The subcommand has already printed what went wrong (a failing test's report, per-trial
    /// errors above a results table).
    Printed,
}

impl Failure {
    fn message(code: Code, text: impl Into<String>) -> Failure {
        Failure {
            code,
            report: Report::Message(text.into()),
            note: None,
        }
    }

    pub fn user(text: impl Into<String>) -> Failure {
        Failure::message(Code::User, text)
    }

    pub fn usage(text: impl Into<String>) -> Failure {
        Failure::message(Code::Usage, text)
    }

    pub fn robot(text: impl Into<String>) -> Failure {
        Failure::message(Code::Robot, text)
    }

    pub fn interrupted(text: impl Into<String>) -> Failure {
        Failure::message(Code::Interrupted, text)
    }

    /// Diagnostics from the checker (or a stage converted to them) about `sources`.
    pub fn diagnostics(code: Code, sources: &SourceMap, diagnostics: Vec<Diagnostic>) -> Failure {
        Failure {
            code,
            report: Report::Diagnostics {
                sources: Box::new(sources.clone()),
                diagnostics,
            },
            note: None,
        }
    }

    pub fn printed(code: Code) -> Failure {
        Failure {
            code,
            report: Report::Printed,
            note: None,
        }
    }

    /// Standard output was closed by its reader: nothing more to say, to anyone.
    pub fn output_closed() -> Failure {
        Failure::printed(Code::OutputClosed)
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Failure {
        self.note = Some(note.into());
        self
    }

    /// Prints the failure to standard error.
    pub fn print(&self, output: Output) {
        match &self.report {
            Report::Message(text) if self.code == Code::Interrupted => {
                eprintln(format!("interrupted: {text}"))
            }
            Report::Message(text) => eprintln(format!("error: {text}")),
            Report::Diagnostics { sources, diagnostics } => {
                eprint(render_text(sources, diagnostics, output.color));
            }
            Report::Printed => {}
        }
        if let Some(note) = &self.note {
            eprintln(note);
        }
    }

    pub fn exit_code(&self) -> i32 {
        self.code as i32
    }
}

/// What every subcommand returns.
pub type Outcome = Result<(), Failure>;
