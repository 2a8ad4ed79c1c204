//! Standard output and error at the edge. A reader that goes away early (`shovel sim … --format
//! json | head -1`) ends the subcommand quietly with status 141 — 128 + SIGPIPE, what `cat` gives —
//! after the work in flight is wound up (a recording is finished as on any other early end); it is
//! never a panic. A standard error nobody reads loses the message and nothing else.

use super::failure::{Failure, Outcome};
use std::fmt::Display;
use std::io::{ErrorKind, Write};

/// Writes `text` to standard output.
pub(super) fn print(text: impl Display) -> Outcome {
    write!(std::io::stdout().lock(), "{text}").map_err(|err| written_to("to standard output", err))
}

/// Writes `text` and a newline to standard output.
pub(super) fn println(text: impl Display) -> Outcome {
    writeln!(std::io::stdout().lock(), "{text}").map_err(|err| written_to("to standard output", err))
}

/// Writes `text` and a newline to standard error, if anyone is reading it.
pub(super) fn eprintln(text: impl Display) {
    let _ = writeln!(std::io::stderr().lock(), "{text}");
}

/// Writes `text` to standard error, if anyone is reading it.
pub(super) fn eprint(text: impl Display) {
    let _ = write!(std::io::stderr().lock(), "{text}");
}

/// The failure of writing `what` ("the plan to `out.csv`"): a closed pipe is the reader's
/// choice, not an error.
pub(super) fn written_to(what: &str, err: std::io::Error) -> Failure {
    if err.kind() == ErrorKind::BrokenPipe {
        Failure::output_closed()
    } else {
        Failure::user(format!("cannot write {what}: {err}"))
    }
}
