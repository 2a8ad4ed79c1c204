//! Ctrl-C for the commands that move an arm (`sim`, `run`): the first SIGINT or SIGTERM sets a
//! flag the loop polls each tick (it stops the arm and finalises the recording, then exits
//! 130); a second one, should anything hang, exits at once.

use super::failure::Code;
use super::stdio;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Installs the handlers and returns the flag they set.
pub(super) fn catch() -> Arc<AtomicBool> {
    let interrupt = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        let registered = signal_hook::flag::register_conditional_shutdown(
            signal,
            Code::Interrupted as i32,
            Arc::clone(&interrupt),
        )
        .and_then(|_| signal_hook::flag::register(signal, Arc::clone(&interrupt)));
        if let Err(err) = registered {
            stdio::eprintln(format!(
                "warning: cannot catch Ctrl-C ({err}); an interrupted run will not finalise its recording"
            ));
        }
    }
    interrupt
}
