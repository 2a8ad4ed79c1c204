//! `shovel run FILE --robot HOST [--routine R] [--config FILE] [--record OUT.mcap] [--format text|json]`:
//! the routine on a UR5e (or `shovel emulate`) over RTDE. Exit codes: 0 when the
//! routine ran to its end; 1 when the script, the settings or preflight refuse it (nothing
//! moved); 3 for anything the robot or the link ended — a P-stop, an E-stop, a lost link, a
//! refused command — after stopping the arm as far as the link allows; 130 on Ctrl-C, after
//! stopping the arm and finalising the recording.

use super::args::{Format, RunArgs};
use super::failure::{Code, Failure, Outcome};
use super::stdio;
use super::{interrupt, load, outputs, table};
use crate::record::RunInfo;
use crate::robot::config::RobotConfig;
use crate::run::Ending;
use crate::run::robot::{Retract, RobotError, RobotRequest, RobotTrial, run_on_robot};
use crate::source::SourceMap;

pub(super) fn run(request: &RunArgs) -> Outcome {
    if let Some(job) = &request.job {
        return super::run_job::run(request, job);
    }
    let mut loaded = load::routine(&request.file, request.routine.as_deref())?;
    let terrain = match request.terrain.as_deref() {
        Some(text) => Some((text, loaded.terrain("--terrain", text)?.material.density)),
        None => None,
    };
    let mut inputs = outputs::inputs(&loaded.ws.sources);
    inputs.extend(request.config.clone());
    outputs::refuse_overwriting("--record", request.record.as_deref(), &inputs)?;
    let config = robot_config(request.config.as_deref())?;
    let routine = &loaded.routine;
    let interrupt = interrupt::catch();
    let record = request.record.as_deref().map(|path| {
        let info = RunInfo {
            routine: routine.name.clone(),
            source: loaded.source_text(),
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
        host: &request.robot,
        config: &config,
        record,
        interrupt: &interrupt,
        terrain,
        announce: &|granted| {
            if granted.complete() {
                stdio::eprintln(granted.to_string());
            } else {
                stdio::eprintln(format!("warning: {granted}"));
            }
        },
    };
    match run_on_robot(&robot_request) {
        Ok(trial) => report(&trial, request),
        Err(RobotError::Preflight(diag)) => {
            Err(Failure::diagnostics(Code::User, &loaded.ws.sources, vec![*diag])
                .with_note("nothing was sent to the robot; the arm did not move"))
        }
        Err(error @ (RobotError::Approach { .. } | RobotError::Record(_))) => {
            Err(Failure::user(error.to_string()))
        }
        Err(error) if error.interrupted() => {
            Err(Failure::interrupted(format!("during the approach: {error}")))
        }
        Err(error) => {
            let latency = match &error {
                RobotError::Motion(failure) => Some(failure.latency.to_string()),
                _ => None,
            };
            let failure = Failure::robot(error.to_string());
            Err(match latency {
                Some(latency) => failure.with_note(latency),
                None => failure,
            })
        }
    }
}

/// The robot settings of `--config`, or the defaults; a bad file is refused with its
/// diagnostics.
pub(super) fn robot_config(path: Option<&std::path::Path>) -> Result<RobotConfig, Failure> {
    let Some(path) = path else {
        return Ok(RobotConfig::default());
    };
    RobotConfig::load(path).map_err(|error| {
        let mut sources = SourceMap::new();
        match error.diagnostics(&mut sources) {
            Some(diags) => Failure::diagnostics(Code::User, &sources, diags),
            None => Failure::user(error.to_string()),
        }
    })
}

/// Prints the metrics and says how the routine ended.
fn report(trial: &RobotTrial, request: &RunArgs) -> Outcome {
    let weighing = &trial.weighed;
    let printed = if request.format() == Format::Json {
        match serde_json::to_string(&trial.metrics) {
            Ok(line) => stdio::println(line),
            Err(err) => Err(Failure::user(format!("cannot encode the metrics: {err}"))),
        }
    } else {
        let table = table::metrics(
            std::slice::from_ref(&trial.metrics),
            &format!("on {}", request.robot),
        );
        stdio::print(format!(
            "{table}  {:<20} {}\n  {:<20} {}\n  {:<20} {}\n  {:<20} {}\n",
            "robot", trial.robot, "latency", trial.latency, "weighing", weighing, "retract", trial.retract
        ))
    };
    if request.format() == Format::Json {
        stdio::eprintln(format!("weighing: {weighing}"));
        stdio::eprintln(format!("retract: {}", trial.retract));
    }
    // How the routine ended says more than a closed output; the arm is stopped either way.
    ending(trial).and(printed)
}

/// The run's ending as an outcome.
fn ending(trial: &RobotTrial) -> Outcome {
    let time = |tick: &u64| *tick as f64 * crate::trajectory::DT;
    let stranded = || match &trial.retract {
        Retract::Failed(_) => Err(Failure::robot(format!(
            "the routine ended, but {}; {}. `shovel robot home HOST` rises and parks the arm",
            trial.retract, trial.arm
        ))),
        _ => Ok(()),
    };
    match &trial.outcome.ending {
        Ending::Completed => stranded(),
        Ending::SettleTimeout => {
            stdio::eprintln(
                "warning: the tool did not settle within 2 mm and 1° of the final pose in 3 s after the plan ended",
            );
            stranded()
        }
        Ending::ProtectiveStop { tick } => Err(Failure::robot(format!(
            "protective stop at t = {:.3} s ({:.1} % of the routine): the robot halted the arm; {}. Inspect the cause, then clear the stop on the pendant or with `shovel robot unlock HOST` (at least 5 s after it), and `shovel robot home HOST` rises out of the box and parks the arm",
            time(tick),
            trial.outcome.completion,
            trial.arm
        ))),
        Ending::EmergencyStop { tick } => Err(Failure::robot(format!(
            "emergency stop at t = {:.3} s: the arm is halted; {}",
            time(tick),
            trial.arm
        ))),
        Ending::Guard { tick, trip } => Err(Failure::robot(format!(
            "at t = {:.3} s the controller's guard refused a command ({trip}); the arm was stopped; {}",
            time(tick),
            trial.arm
        ))),
        Ending::Failed { tick, message } => Err(Failure::robot(format!(
            "at t = {:.3} s: {message}; the robot program's watchdog stops the arm when commands stop arriving; {}",
            time(tick),
            trial.arm
        ))),
        Ending::Interrupted { .. } => Err(Failure::interrupted(format!(
            "the arm was stopped; {}; the recording is complete",
            trial.retract
        ))),
    }
}
