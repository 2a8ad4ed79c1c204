//! The progress bar of the commands that run many trials (`sweep`, `calibrate`) or preflight many
//! routines (`check`): elapsed time, items done of the most there may be, and the ETA, on
//! standard error — hidden when standard error is not a terminal, so CI logs and pipes stay
//! quiet.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// A bar counting `what` (`trials`) with the ETA on stderr; hidden when stderr is not a
/// terminal (CI logs, pipes).
pub(super) fn progress_bar(len: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    if let Ok(style) = ProgressStyle::with_template(&format!(
        "{{elapsed_precise}} [{{wide_bar}}] {{pos}}/{{len}} {what}, ETA {{eta}}"
    )) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}
