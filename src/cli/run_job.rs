//! `shovel run FILE --job J --robot HOST [--scoops N] [--terrain T] [--config FILE]
//! [--record OUT.mcap] [--format text|json]`: a job on a UR5e (or `shovel emulate`). The whole
//! job is planned from the robot's joints first (a refusal names the scoop at the job's line,
//! exit 1, nothing moved); then touch, scoop and dump, scoop after scoop, and home. Exit 0 when
//! the job ran to its end or its policy's; 3 when the robot or the link ended it (the scoops that
//! ran are printed); 130 on Ctrl-C, after the scoop's retract, with the recording complete.

use super::args::{Format, RunArgs};
use super::failure::{Code, Failure, Outcome};
use super::{interrupt, load, outputs, stdio};
use crate::diag::Diagnostic;
use crate::record::RunInfo;
use crate::run::robot::RobotError;
use crate::run::robot_job::{RobotJob, RobotJobError, RobotJobRequest, run_job_on_robot};
use std::fmt::Write as _;

pub(super) fn run(request: &RunArgs, name: &str) -> Outcome {
    let mut loaded = load::job(&request.file, Some(name))?;
    let terrain = match request.terrain.as_deref() {
        Some(text) => Some((text, loaded.terrain(text)?.material.density)),
        None => None,
    };
    let mut inputs = outputs::inputs(&loaded.ws.sources);
    inputs.extend(request.config.clone());
    outputs::refuse_overwriting("--record", request.record.as_deref(), &inputs)?;
    let config = super::run::robot_config(request.config.as_deref())?;
    let job = &loaded.job;
    let interrupt = interrupt::catch();
    let record = request.record.as_deref().map(|path| {
        let info = RunInfo {
            routine: format!("job {}", job.name),
            source: loaded.ws.sources.get(job.span.file).text.clone(),
            controller: format!("{:?}", job.routines[0].controller),
            terrain: format!("robot at {}", request.robot),
            seed: 0,
            pstop_limits: None,
        };
        (path, info)
    });
    let job_request = RobotJobRequest {
        job,
        host: &request.robot,
        config: &config,
        record,
        interrupt: &interrupt,
        terrain,
        scoops: request.scoops.map(|n| n as usize),
        announce: &|granted| {
            if !granted.complete() {
                stdio::eprintln(format!("warning: {granted}"));
            }
        },
    };
    let json = request.format() == Format::Json;
    match run_job_on_robot(&job_request) {
        Ok(done) => {
            print(&done, json)?;
            match &done.ended_early {
                Some(why) if why.starts_with("interrupted") => Err(Failure::interrupted(format!(
                    "{why}: the scoop rose out of the box and the arm was stopped; {}; the recording is complete",
                    done.home
                ))),
                _ => Ok(()),
            }
        }
        Err(RobotJobError::Refused { refused, .. }) => Err(loaded
            .refused(&refused)
            .with_note("nothing was sent to the robot; the arm did not move")),
        Err(RobotJobError::Scoop { scoop, error, done }) => {
            print(&done, json)?;
            if error.interrupted() {
                return Err(Failure::interrupted(format!("scoop {scoop}: {error}")));
            }
            match *error {
                RobotError::Preflight(diag) => Err(Failure::diagnostics(
                    Code::User,
                    &loaded.ws.sources,
                    vec![Diagnostic {
                        message: format!("scoop {scoop}: {}", diag.message),
                        ..*diag
                    }],
                )),
                error => Err(Failure::robot(format!("scoop {scoop}: {error}"))),
            }
        }
        Err(RobotJobError::Robot(error)) => Err(Failure::robot(error.to_string())),
    }
}

/// The scoops that ran, as a table or one JSON line each.
fn print(done: &RobotJob, json: bool) -> Outcome {
    if json {
        for s in &done.scoops {
            let line = serde_json::json!({
                "scoop": s.scoop,
                "retry": s.retry,
                "routine": s.routine,
                "touch_depth_m": s.touch_depth_m,
                "metrics": s.trial.as_ref().map(|t| &t.metrics),
                "refused": s.refused,
                "dump": s.dump,
            });
            stdio::println(line)?;
        }
        return Ok(());
    }
    let mut out =
        String::from("  scoop  routine            touch      volume   stop  completion  peak force\n");
    for s in &done.scoops {
        let which = format!("{}{}", s.scoop, if s.retry { "r" } else { "" });
        let touch = s
            .touch_depth_m
            .map_or("—".to_owned(), |d| format!("{:+.1} cm", -d * 100.0));
        let (volume, stop, completion, force) = match &s.trial {
            Some(t) => (
                t.metrics
                    .volume_cm3
                    .map_or("—".to_owned(), |v| format!("{v:.0} cm³")),
                if t.metrics.pstop { "P-stop" } else { "" },
                format!("{:.0} %", t.metrics.completion),
                format!("{:.1} N", t.metrics.peak_force_n),
            ),
            None => ("refused".to_owned(), "", "—".to_owned(), "—".to_owned()),
        };
        let _ = writeln!(
            out,
            "  {which:<6} {:<18} {touch:>8} {volume:>9} {stop:>6} {completion:>11} {force:>11}",
            s.routine
        );
        if let Some(why) = &s.refused {
            let _ = writeln!(out, "         refused: {why}");
        }
        let _ = writeln!(out, "         {}", s.dump);
    }
    if let Some(why) = &done.ended_early {
        let _ = writeln!(out, "  ended early: {why}");
    }
    let _ = writeln!(out, "  {}", done.home);
    let _ = writeln!(out, "  job time {:.0} s", done.duration_s);
    stdio::print(out)
}
