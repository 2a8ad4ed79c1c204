//! `shovel run FILE --robot HOST [--routine R] [--config FILE] [--record OUT.mcap] [--json]`:
//! the routine on a UR5e (or `shovel emulate`) over RTDE. Exit codes: 0 when the
//! routine ran to its end; 1 when the script, the settings or preflight refuse it (nothing
//! moved); 3 for anything the robot or the link ended — a P-stop, an E-stop, a lost link, a
//! refused command — after stopping the arm as far as the link allows; 130 on Ctrl-C, after
//! stopping the arm and finalising the recording.

use super::render::render_text;
use super::{Output, exit, interrupt, load, table};
use crate::record::RunInfo;
use crate::robot::config::RobotConfig;
use crate::run::Ending;
use crate::run::robot::{RobotError, RobotRequest, RobotTrial, run_on_robot};
use crate::source::SourceMap;
use std::path::Path;

pub struct Request<'a> {
    pub file: &'a Path,
    pub robot: &'a str,
    pub routine: Option<&'a str>,
    pub config: Option<&'a Path>,
    pub record: Option<&'a Path>,
    pub json: bool,
}

pub fn run(request: &Request<'_>, output: Output) -> i32 {
    let loaded = match load::routine(request.file, request.routine, output) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let config = match request.config {
        Some(path) => match RobotConfig::load(path) {
            Ok(config) => config,
            Err(error) => {
                let mut sources = SourceMap::new();
                match error.diagnostics(&mut sources) {
                    Some(diags) => eprint!("{}", render_text(&sources, &diags, output.color)),
                    None => eprintln!("error: {error}"),
                }
                return exit::USER;
            }
        },
        None => RobotConfig::default(),
    };
    let routine = &loaded.routine;
    let interrupt = interrupt::catch();
    let record = request.record.map(|path| {
        let info = RunInfo {
            routine: routine.name.clone(),
            source: loaded.ws.sources.get(routine.span.file).text.clone(),
            controller: format!("{:?}", routine.controller),
            terrain: format!("robot at {}", request.robot),
            seed: 0,
            // The robot's own safety configuration decides its P-stops.
            pstop_limits: None,
        };
        (path, info)
    });
    let robot_request = RobotRequest {
        routine,
        host: request.robot,
        config: &config,
        record,
        interrupt: &interrupt,
    };
    match run_on_robot(&robot_request) {
        Ok(trial) => report(&trial, request),
        Err(RobotError::Preflight(diag)) => {
            eprint!("{}", render_text(&loaded.ws.sources, &[*diag], output.color));
            eprintln!("nothing was sent to the robot; the arm did not move");
            exit::USER
        }
        Err(error @ RobotError::Approach { .. }) => {
            eprintln!("error: {error}");
            exit::USER
        }
        Err(error @ RobotError::Record(_)) => {
            eprintln!("error: {error}");
            exit::USER
        }
        Err(error) if error.interrupted() => {
            eprintln!("interrupted during the approach: {error}");
            exit::INTERRUPTED
        }
        Err(error) => {
            eprintln!("error: {error}");
            if let RobotError::Motion(failure) = &error {
                eprintln!("{}", failure.latency);
            }
            exit::ROBOT
        }
    }
}

/// Prints the metrics and says how the routine ended; returns the exit code.
fn report(trial: &RobotTrial, request: &Request<'_>) -> i32 {
    if request.json {
        match serde_json::to_string(&trial.metrics) {
            Ok(line) => println!("{line}"),
            Err(err) => eprintln!("error: cannot encode the metrics: {err}"),
        }
    } else {
        print!(
            "{}",
            table::metrics(
                std::slice::from_ref(&trial.metrics),
                &format!("on {}", request.robot)
            )
        );
        println!("  {:<20} {}", "robot", trial.robot);
        println!("  {:<20} {}", "latency", trial.latency);
    }
    let time = |tick: &u64| *tick as f64 * crate::trajectory::DT;
    match &trial.outcome.ending {
        Ending::Completed => exit::OK,
        Ending::SettleTimeout => {
            eprintln!(
                "warning: the tool did not settle within 2 mm and 1° of the final pose in 3 s after the plan ended"
            );
            exit::OK
        }
        Ending::ProtectiveStop { tick } => {
            eprintln!(
                "error: protective stop at t = {:.3} s ({:.1} % of the routine): the robot halted the arm; {}. Inspect the cause, then clear the stop on the pendant (or the dashboard's `unlock protective stop`, at least 5 s after it)",
                time(tick),
                trial.outcome.completion,
                trial.arm
            );
            exit::ROBOT
        }
        Ending::EmergencyStop { tick } => {
            eprintln!(
                "error: emergency stop at t = {:.3} s: the arm is halted; {}",
                time(tick),
                trial.arm
            );
            exit::ROBOT
        }
        Ending::Guard { tick, trip } => {
            eprintln!(
                "error: at t = {:.3} s the controller's guard refused a command ({trip}); the arm was stopped; {}",
                time(tick),
                trial.arm
            );
            exit::ROBOT
        }
        Ending::Failed { tick, message } => {
            eprintln!(
                "error: at t = {:.3} s: {message}; the robot program's watchdog stops the arm when commands stop arriving; {}",
                time(tick),
                trial.arm
            );
            exit::ROBOT
        }
        Ending::Interrupted { .. } => {
            eprintln!("interrupted: the arm was stopped; the recording is complete");
            exit::INTERRUPTED
        }
    }
}
