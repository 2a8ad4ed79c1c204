//! Interruptions for the commands that run trials or move an arm (`sim`, `run`, `sweep`, `test`,
//! `calibrate`): the first SIGINT (Ctrl-C), SIGTERM, SIGHUP (the terminal or SSH session gone)
//! or SIGQUIT (Ctrl-\\) sets a flag the loop polls each tick — it stops the arm, finalises the
//! recording and exits 130; a second one, should anything hang, exits at once. Only SIGKILL
//! cannot be caught: `shovel record repair` salvages what such a run recorded.

use super::failure::Code;
use super::stdio;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Installs the handlers and returns the flag they set.
pub(super) fn catch() -> Arc<AtomicBool> {
    let interrupt = Arc::new(AtomicBool::new(false));
    use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
    for signal in [SIGINT, SIGTERM, SIGHUP, SIGQUIT] {
        let registered = signal_hook::flag::register_conditional_shutdown(
            signal,
            Code::Interrupted as i32,
            Arc::clone(&interrupt),
        )
        .and_then(|_| signal_hook::flag::register(signal, Arc::clone(&interrupt)));
        if let Err(err) = registered {
            stdio::eprintln(format!(
                "warning: cannot catch signal {signal} ({err}); an interrupted run will not finalise its recording"
            ));
        }
    }
    interrupt
}
