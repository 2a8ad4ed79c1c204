//! The script ports 30001, 30002 and 30003: a client writes URScript program text and the
//! controller runs it. The emulator accepts only shovel's `def shovel_servo():` program (reading
//! its watchdog and servo numbers, [`super::program`]); `sec` programs, other `def` programs
//! and bare script lines are logged and refused, and the controller stays as it was. The ports
//! send nothing back (the real ones stream state packages no shovel client reads).

use super::controller::Controller;
use super::program::{ProgramError, ProgramSettings, parse_program};
use super::{Shared, log};
use std::io::Read;
use std::net::TcpStream;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How long a program may stay unfinished (no final `end`, peer silent) before it is dropped.
pub const PROGRAM_TIMEOUT: Duration = Duration::from_secs(5);

/// Largest program accepted (bytes); ur-rtde's own control script is ~42 kB.
const PROGRAM_LIMIT: usize = 1 << 20;

/// Why an uploaded program did not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScriptRefused {
    #[error("program refused: {0}")]
    Program(#[from] ProgramError),
    #[error("program refused: {0}")]
    Controller(#[from] super::controller::StartRefused),
}

/// Parses a complete program and starts it in the controller.
pub fn start_program_text(text: &str, controller: &mut Controller) -> Result<ProgramSettings, ScriptRefused> {
    let settings = parse_program(text)?;
    controller.start_program(settings)?;
    Ok(settings)
}

/// Whether `line` closes a program: `end` in column 1 (the body's lines are indented).
fn is_final_end(line: &[u8]) -> bool {
    line.strip_suffix(b"\r").unwrap_or(line) == b"end"
}

/// Serves one script-port connection until the peer closes or the emulator shuts down.
pub(crate) fn session(mut stream: TcpStream, shared: Arc<Shared>, port: u16) {
    let peer = stream
        .peer_addr()
        .map_or_else(|_| "?".to_string(), |a| a.to_string());
    if let Err(e) = stream.set_read_timeout(Some(super::POLL)) {
        log(&format!(
            "script port {port}: {peer}: setting the read timeout: {e}"
        ));
        return;
    }
    let mut program: Vec<u8> = Vec::new();
    let mut line_start = 0;
    let mut last_byte = Instant::now();
    let mut chunk = [0u8; 8192];
    while !shared.is_shutting_down() {
        match stream.read(&mut chunk) {
            Ok(0) => {
                if program.iter().any(|b| !b.is_ascii_whitespace()) {
                    run(&program, &shared, port, &peer);
                }
                return;
            }
            Ok(n) => {
                last_byte = Instant::now();
                program.extend_from_slice(&chunk[..n]);
                while let Some(newline) = program[line_start..].iter().position(|b| *b == b'\n') {
                    let end = line_start + newline;
                    let closes = is_final_end(&program[line_start..end]);
                    line_start = end + 1;
                    if closes {
                        run(&program[..line_start], &shared, port, &peer);
                        program.drain(..line_start);
                        line_start = 0;
                    }
                }
                if program.len() > PROGRAM_LIMIT {
                    log(&format!(
                        "script port {port}: {peer}: program over {PROGRAM_LIMIT} bytes without a final `end`; dropped"
                    ));
                    program.clear();
                    line_start = 0;
                }
            }
            Err(e) if super::nothing_yet(&e) => {
                if !program.is_empty() && last_byte.elapsed() > PROGRAM_TIMEOUT {
                    log(&format!(
                        "script port {port}: {peer}: {} bytes without a final `end` for {} s; dropped",
                        program.len(),
                        PROGRAM_TIMEOUT.as_secs()
                    ));
                    program.clear();
                    line_start = 0;
                }
            }
            Err(e) => {
                log(&format!("script port {port}: {peer}: reading the program: {e}"));
                return;
            }
        }
    }
}

fn run(program: &[u8], shared: &Shared, port: u16, peer: &str) {
    let text = String::from_utf8_lossy(program);
    let result = start_program_text(&text, &mut shared.lock().controller);
    match result {
        Ok(settings) => log(&format!(
            "script port {port}: {peer}: running `shovel_servo` (watchdog {}, lookahead {} s, gain {}, {})",
            settings.watchdog.map_or("off".to_string(), |w| format!(
                "{} Hz on input_int_register_{}",
                w.frequency_hz, w.register
            )),
            settings.lookahead_time_s,
            settings.gain,
            settings.payload.map_or("no payload set".to_string(), |p| format!(
                "payload {} kg at ({}, {}, {}) m",
                p.mass_kg, p.cog_m[0], p.cog_m[1], p.cog_m[2]
            ))
        )),
        Err(e) => log(&format!("script port {port}: {peer}: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emulate::controller::{ProgramState, RuntimeState};

    use crate::emulate::controller::in_air as controller;

    #[test]
    fn shovels_program_starts_and_others_leave_the_controller_stopped() {
        let mut c = controller();
        for refused in [
            "def rtde_control():\n  sync()\nend\n",
            "sec shovel_servo():\n  textmsg(\"hi\")\nend\n",
            "movej([0, -1.57, 1.57, -1.57, -1.57, 0])\n",
        ] {
            assert!(start_program_text(refused, &mut c).is_err(), "{refused}");
            c.cycle(&Default::default());
            assert_eq!(c.status().runtime_state, RuntimeState::Stopped);
            assert_eq!(c.status().program_state, ProgramState::NotRunning);
        }
        let program = "def shovel_servo():\n  rtde_set_watchdog(\"input_int_register_25\", 50, \"stop\")\n  servoj(q, t=0.002, lookahead_time=0.1, gain=300)\nend\n";
        start_program_text(program, &mut c).expect("shovel's program runs");
        c.cycle(&Default::default());
        assert_eq!(c.status().runtime_state, RuntimeState::Playing);
    }

    #[test]
    fn only_an_unindented_end_closes_a_program() {
        assert!(is_final_end(b"end"));
        assert!(is_final_end(b"end\r"));
        assert!(!is_final_end(b"  end"));
        assert!(!is_final_end(b"endthread"));
    }
}
