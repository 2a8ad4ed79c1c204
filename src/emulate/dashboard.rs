//! The dashboard server (port 29999): ASCII, a banner on connect, one `\n`-terminated reply per
//! command line, the reply texts of UR's dashboard server for the commands ur-rtde and shovel use
//! (protective-stop recovery, modes, power, play / stop, version queries). Unknown commands get
//! the real server's `could not understand: '<command>'`. Remote control is always on.

use super::controller::{Controller, RobotMode, SafetyMode};
use super::{Shared, log};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::sync::Arc;

/// Sent on connect.
pub const BANNER: &str = "Connected: Universal Robots Dashboard Server";
/// `PolyscopeVersion` reply (matches the RTDE controller version 5.15.0.12345).
pub const POLYSCOPE_VERSION: &str = "URSoftware 5.15.0.12345 (Jun 05 2023)";
/// `get serial number` reply (an emulator's made-up serial).
pub const SERIAL_NUMBER: &str = "20235500001";

const UNLOCK_REFUSED: &str = "Cannot unlock protective stop until 5s after occurrence. Always inspect cause of protective stop before unlocking";

/// A command line longer than this is answered as not understood and dropped.
const LINE_LIMIT: usize = 4096;

/// What the dashboard does with one command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reply {
    pub text: String,
    /// `quit`: the server closes the connection after replying.
    pub close: bool,
}

fn robot_mode_name(mode: RobotMode) -> &'static str {
    match mode {
        RobotMode::PowerOff => "POWER_OFF",
        RobotMode::Idle => "IDLE",
        RobotMode::Running => "RUNNING",
    }
}

fn safety_name(safety: SafetyMode) -> &'static str {
    match safety {
        SafetyMode::Normal => "NORMAL",
        SafetyMode::Reduced => "REDUCED",
        SafetyMode::ProtectiveStop => "PROTECTIVE_STOP",
        SafetyMode::RobotEmergencyStop => "ROBOT_EMERGENCY_STOP",
    }
}

/// The reply to one command (without its line end).
pub fn reply(command: &str, controller: &mut Controller) -> Reply {
    let command = command.trim();
    let text = match command.to_ascii_lowercase().as_str() {
        "unlock protective stop" => match controller.unlock_protective_stop() {
            Ok(()) => "Protective stop releasing".to_string(),
            Err(_) => UNLOCK_REFUSED.to_string(),
        },
        "close safety popup" => "closing safety popup".into(),
        "close popup" => "closing popup".into(),
        "robotmode" => format!("Robotmode: {}", robot_mode_name(controller.robot_mode())),
        "safetystatus" => format!("Safetystatus: {}", safety_name(controller.status().safety)),
        "safetymode" => format!("Safetymode: {}", safety_name(controller.status().safety)),
        "power on" => {
            controller.power_on();
            "Powering on".into()
        }
        "power off" => {
            controller.power_off();
            "Powering off".into()
        }
        "brake release" => {
            controller.brake_release();
            "Brake releasing".into()
        }
        "play" => match controller.play() {
            Ok(true) => "Starting program".into(),
            Ok(false) | Err(_) => "Failed to execute: play".into(),
        },
        "stop" => {
            if controller.program_running() {
                controller.stop_program();
                "Stopped".into()
            } else {
                "Failed to execute: stop".into()
            }
        }
        "restart safety" => {
            controller.restart_safety();
            "Restarting safety".into()
        }
        "is in remote control" => "true".into(),
        "polyscopeversion" => POLYSCOPE_VERSION.into(),
        "version" => "5.15.0.12345".into(),
        "get serial number" => SERIAL_NUMBER.into(),
        "get robot model" => "UR5".into(),
        "get loaded program" => "No program loaded".into(),
        "programstate" => {
            let state = if controller.program_running() {
                "PLAYING"
            } else {
                "STOPPED"
            };
            format!("{state} shovel_servo")
        }
        "running" => format!("Program running: {}", controller.program_running()),
        "quit" => {
            return Reply {
                text: "Disconnected".into(),
                close: true,
            };
        }
        _ => format!("could not understand: '{command}'"),
    };
    Reply { text, close: false }
}

/// Serves one dashboard connection until `quit`, the peer closes or the emulator shuts down.
pub(crate) fn session(mut stream: TcpStream, shared: Arc<Shared>) {
    let peer = stream
        .peer_addr()
        .map_or_else(|_| "?".to_string(), |a| a.to_string());
    if let Err(e) = serve(&mut stream, &shared) {
        log(&format!("dashboard: {peer}: {e}"));
    }
}

fn serve(stream: &mut TcpStream, shared: &Shared) -> std::io::Result<()> {
    stream.set_read_timeout(Some(super::POLL))?;
    stream.set_nodelay(true)?;
    stream.write_all(format!("{BANNER}\n").as_bytes())?;
    let mut pending: Vec<u8> = Vec::new();
    let mut chunk = [0u8; 1024];
    while !shared.is_shutting_down() {
        let n = match stream.read(&mut chunk) {
            Ok(0) => return Ok(()),
            Ok(n) => n,
            Err(e) if super::nothing_yet(&e) => {
                continue;
            }
            Err(e) => return Err(e),
        };
        pending.extend_from_slice(&chunk[..n]);
        while let Some(newline) = pending.iter().position(|b| *b == b'\n') {
            let line: Vec<u8> = pending.drain(..=newline).collect();
            let command = String::from_utf8_lossy(&line);
            if command.trim().is_empty() {
                continue;
            }
            let answer = reply(&command, &mut shared.lock().controller);
            stream.write_all(format!("{}\n", answer.text).as_bytes())?;
            if answer.close {
                return Ok(());
            }
        }
        if pending.len() > LINE_LIMIT {
            stream.write_all(b"could not understand: '<line too long>'\n")?;
            pending.clear();
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emulate::program::ProgramSettings;

    use crate::emulate::controller::in_air as controller;

    #[test]
    fn queries_answer_with_the_documented_texts() {
        let mut c = controller();
        let mut ask = |command: &str| reply(command, &mut c).text;
        assert_eq!(ask("robotmode"), "Robotmode: RUNNING");
        assert_eq!(ask("safetystatus\r"), "Safetystatus: NORMAL");
        assert_eq!(ask("safetymode"), "Safetymode: NORMAL");
        assert_eq!(ask("is in remote control"), "true");
        assert_eq!(ask("PolyscopeVersion"), POLYSCOPE_VERSION);
        assert_eq!(ask("running"), "Program running: false");
        assert_eq!(ask("close safety popup"), "closing safety popup");
        assert_eq!(ask("dance"), "could not understand: 'dance'");
        assert!(reply("quit", &mut c).close);
    }

    #[test]
    fn unlock_is_refused_within_5_s_of_the_stop_and_accepted_after() {
        let mut c = controller();
        c.protective_stop();
        assert_eq!(
            reply("safetystatus", &mut c).text,
            "Safetystatus: PROTECTIVE_STOP"
        );
        for _ in 0..2400 {
            c.cycle(&Default::default());
        }
        assert_eq!(reply("unlock protective stop", &mut c).text, UNLOCK_REFUSED);
        for _ in 0..100 {
            c.cycle(&Default::default());
        }
        assert_eq!(
            reply("unlock protective stop", &mut c).text,
            "Protective stop releasing"
        );
        assert_eq!(reply("safetymode", &mut c).text, "Safetymode: NORMAL");
    }

    #[test]
    fn power_cycle_and_play_restart_the_last_program() {
        let mut c = controller();
        assert_eq!(reply("play", &mut c).text, "Failed to execute: play");
        c.start_program(ProgramSettings::default()).expect("starts");
        assert_eq!(reply("stop", &mut c).text, "Stopped");
        assert_eq!(reply("power off", &mut c).text, "Powering off");
        assert_eq!(reply("robotmode", &mut c).text, "Robotmode: POWER_OFF");
        assert_eq!(reply("play", &mut c).text, "Failed to execute: play");
        reply("power on", &mut c);
        assert_eq!(reply("brake release", &mut c).text, "Brake releasing");
        assert_eq!(reply("play", &mut c).text, "Starting program");
        assert_eq!(reply("programState", &mut c).text, "PLAYING shovel_servo");
    }
}
