//! `shovel robot status|home|unlock HOST [--config FILE] [--script FILE [--routine R]]`: the
//! robot between routines ([`crate::run::park`]). The tool and cell come from the script's
//! routine, or the stdlib's lab cell and scoop. Exit codes as `run`'s: 0 done; 1 a file or preflight
//! refused (nothing moved); 3 the robot or its link refused or failed; 130 on Ctrl-C (`home`),
//! after stopping the arm.

use super::args::{Format, RobotArgs, RobotCommand, RobotHost, RobotTarget};
use super::failure::{Failure, Outcome};
use super::run::robot_config;
use super::{interrupt, load, stdio};
use crate::check::equipment::lab_equipment;
use crate::robot::config::RobotConfig;
use crate::routine::{Cell, Tool};
use crate::run::park::{self, ArmStatus, ParkRequest};
use crate::run::robot::{RobotError, runtime_name, safety_mode_name};

pub(super) fn run(args: &RobotArgs) -> Outcome {
    match &args.command {
        RobotCommand::Status(target) => status(target),
        RobotCommand::Home(target) => home(target),
        RobotCommand::Unlock(target) => unlock(target),
    }
}

/// The settings and the equipment a command works with.
struct Setup {
    config: RobotConfig,
    tool: Tool,
    cell: Cell,
}

impl Setup {
    fn load(target: &RobotTarget) -> Result<Setup, Failure> {
        let config = robot_config(target.config.as_deref())?;
        let (cell, tool) = match &target.script {
            Some(file) => {
                let loaded = load::routine(file, target.routine.as_deref())?;
                (loaded.routine.cell, loaded.routine.tool)
            }
            None => lab_equipment().map_err(Failure::user)?,
        };
        Ok(Setup { config, tool, cell })
    }

    fn request<'a>(&'a self, target: &'a RobotTarget) -> ParkRequest<'a> {
        ParkRequest {
            host: &target.host,
            config: &self.config,
            tool: &self.tool,
            cell: &self.cell,
        }
    }
}

/// A robot error as the exit codes have it: refused by preflight → 1, Ctrl-C → 130, the robot
/// or its link → 3.
fn failure(error: RobotError) -> Failure {
    match error {
        error @ RobotError::Home { .. } => Failure::user(error.to_string()),
        error if error.interrupted() => Failure::interrupted(error.to_string()),
        error => Failure::robot(error.to_string()),
    }
}

fn status(target: &RobotTarget) -> Outcome {
    let setup = Setup::load(target)?;
    let arm = park::status(&setup.request(target)).map_err(failure)?;
    let text = match target.format {
        Format::Json => format!("{}\n", status_json(&arm, &setup.cell)),
        Format::Text => status_text(&arm, &target.host),
    };
    stdio::print(text)
}

fn status_text(arm: &ArmStatus, host: &str) -> String {
    let p = arm.scoop.translation.vector;
    let (roll, pitch, yaw) = arm.scoop.rotation.euler_angles();
    let clearance = if arm.below_clearance_m > 0.0 {
        format!(
            "{:.1} cm below the cell's clearance height: `shovel robot home` and `run` rise straight up first",
            arm.below_clearance_m * 100.0
        )
    } else {
        "at or above the cell's clearance height".to_string()
    };
    let force = arm.state.tcp_force;
    format!(
        "robot at {host}: {}\n  {:<14} {} rad\n  {:<14} ({:.3}, {:.3}, {:.3}) m, roll {:.1}°, pitch {:.1}°, yaw {:.1}°; {clearance}\n  {:<14} ({:.2}, {:.2}, {:.2}) N, ({:.3}, {:.3}, {:.3}) N·m, as the controller reports it\n",
        arm.report,
        "joints",
        arm.state.q.map(|q| format!("{q:.4}")).join(", "),
        "scoop edge",
        p.x,
        p.y,
        p.z,
        roll.to_degrees(),
        pitch.to_degrees(),
        yaw.to_degrees(),
        "force/torque",
        force[0],
        force[1],
        force[2],
        force[3],
        force[4],
        force[5],
    )
}

fn status_json(arm: &ArmStatus, cell: &Cell) -> serde_json::Value {
    let p = arm.scoop.translation.vector;
    let (roll, pitch, yaw) = arm.scoop.rotation.euler_angles();
    serde_json::json!({
        "controller": arm.report.version,
        "robot_mode": crate::run::robot::robot_mode_name(arm.state.robot_mode),
        "safety_mode": safety_mode_name(arm.state.safety_mode),
        "program": runtime_name(arm.state.runtime_state),
        "speed_fraction": arm.state.speed_fraction,
        "joints_rad": arm.state.q,
        "scoop_position_m": [p.x, p.y, p.z],
        "scoop_rpy_rad": [roll, pitch, yaw],
        "tcp_force": arm.state.tcp_force,
        "below_clearance_m": arm.below_clearance_m,
        "home_rad": cell.home,
    })
}

fn home(target: &RobotTarget) -> Outcome {
    let setup = Setup::load(target)?;
    let interrupt = interrupt::catch();
    let homed = park::home(&setup.request(target), &interrupt).map_err(failure)?;
    let rise = if homed.rise_m > 0.0 {
        format!("rose {:.1} cm straight up, then ", homed.rise_m * 100.0)
    } else {
        String::new()
    };
    let text = match target.format {
        Format::Json => format!(
            "{}\n",
            serde_json::json!({ "rise_m": homed.rise_m, "duration_s": homed.duration_s, "arm": homed.arm })
        ),
        Format::Text if homed.duration_s == 0.0 => format!("home: {}\n", homed.arm),
        Format::Text => format!(
            "home: {rise}moved to the cell's home joints in {:.1} s; {}\n",
            homed.duration_s, homed.arm
        ),
    };
    stdio::print(text)
}

fn unlock(target: &RobotHost) -> Outcome {
    let config = robot_config(target.config.as_deref())?;
    let unlocked = park::unlock(&target.host, &config).map_err(failure)?;
    if !unlocked.released {
        return Err(Failure::robot(format!(
            "the controller did not unlock the protective stop: \"{}\"",
            unlocked.reply
        )));
    }
    let text = match target.format {
        Format::Json => format!(
            "{}\n",
            serde_json::json!({ "released": true, "reply": unlocked.reply })
        ),
        Format::Text => format!(
            "unlock: \"{}\"; `shovel robot home {}` rises out of the box and parks the arm\n",
            unlocked.reply, target.host
        ),
    };
    stdio::print(text)
}
