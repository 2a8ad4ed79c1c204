//! Preflight: the last gate before any motion (SPEC §3.3, §7). It takes the poses that will be
//! commanded and proves, sample by sample, that the arm can follow them: an IK solution on one
//! continuous branch, joints within their limits and speeds, the cutting edge inside the cell's
//! box while it cuts, tool speeds within the cell's limits. The first failing sample is
//! reported with its time, phase, the quantity, its value and the limit.

use super::ur5e::{self, Joints};
use crate::compile::trajectory::{DT, Phase, Sample};
use crate::geometry::Pose;
use crate::routine::{Cell, Tool};
use nalgebra::Vector3;
use std::fmt;

/// Where the emulated arm starts, and the reference branch when the robot's joints are unknown.
pub const HOME: Joints = [
    0.0,
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
    0.0,
];

/// Largest joint step between consecutive samples that still counts as one continuous branch
/// (a jump beyond it means the IK solution switched branch, e.g. through a wrist flip).
const BRANCH_JUMP: f64 = 0.5;

/// Relative slack on speed limits, so a profile that cruises exactly at a limit passes.
const SPEED_SLACK: f64 = 1e-6;

/// What preflight proved: the joint path the arm will take, one entry per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Passed {
    pub joints: Vec<Joints>,
    /// Largest joint speed along the path (rad/s) and which joint (1-based).
    pub peak_joint_speed: (f64, usize),
    /// Smallest |sin q5| (distance from the wrist singularity).
    pub min_wrist_clearance: f64,
}

/// Why preflight refused, at the first failing sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    pub t: f64,
    pub phase: Phase,
    pub problem: Problem,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Problem {
    /// No IK solution: the flange pose is out of the arm's reach.
    Unreachable {
        flange: Vector3<f64>,
    },
    /// The only solutions are on another branch than the one followed so far.
    BranchSwitch {
        joint: usize,
        jump: f64,
    },
    JointLimit {
        joint: usize,
        value: f64,
        limit: f64,
    },
    JointSpeed {
        joint: usize,
        speed: f64,
        limit: f64,
    },
    OutsideBox {
        edge: Vector3<f64>,
        cell: String,
    },
    ToolSpeed {
        speed: f64,
        limit: f64,
    },
    ToolRate {
        rate: f64,
        limit: f64,
    },
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at t = {:.3} s ({}) ", self.t, self.phase)?;
        match &self.problem {
            Problem::Unreachable { flange } => write!(
                f,
                "the arm cannot reach the pose: the flange would be at ({:.3}, {:.3}, {:.3}) m, {:.3} m from the base axis (a UR5e reaches about 0.85 m)",
                flange.x,
                flange.y,
                flange.z,
                (flange.x * flange.x + flange.y * flange.y).sqrt()
            ),
            Problem::BranchSwitch { joint, jump } => write!(
                f,
                "the arm would have to switch IK branch: joint {joint} would jump by {jump:.3} rad in one period"
            ),
            Problem::JointLimit { joint, value, limit } => {
                write!(
                    f,
                    "joint {joint} would be at {value:.3} rad; the limit is ±{limit:.3} rad"
                )
            }
            Problem::JointSpeed { joint, speed, limit } => {
                write!(
                    f,
                    "joint {joint} would move at {speed:.3} rad/s; the limit is {limit:.3} rad/s"
                )
            }
            Problem::OutsideBox { edge, cell } => write!(
                f,
                "the cutting edge would be at ({:.3}, {:.3}, {:.3}) m, outside the terrain box of cell `{cell}`",
                edge.x, edge.y, edge.z
            ),
            Problem::ToolSpeed { speed, limit } => {
                write!(
                    f,
                    "the tool would move at {speed:.3} m/s; the cell's limit is {limit:.3} m/s"
                )
            }
            Problem::ToolRate { rate, limit } => {
                write!(
                    f,
                    "the tool would turn at {rate:.3} rad/s; the cell's limit is {limit:.3} rad/s"
                )
            }
        }
    }
}

/// Checks the commanded poses (`samples`, one per period) for `tool` in `cell`, starting the IK
/// branch search from `start` (the robot's current joints; [`HOME`] when unknown).
pub fn preflight(samples: &[Sample], tool: &Tool, cell: &Cell, start: &Joints) -> Result<Passed, Failure> {
    // Both checks run; the earlier failing sample is reported, the arm's at equal times (an
    // unreachable pose says more than "outside the box").
    let cartesian = check_cartesian(samples, cell);
    match (check_joints(samples, tool, cell, start), cartesian) {
        (Ok(passed), Ok(())) => Ok(passed),
        (Err(arm), Err(box_or_speed)) if box_or_speed.t < arm.t => Err(box_or_speed),
        (Err(arm), _) => Err(arm),
        (Ok(_), Err(box_or_speed)) => Err(box_or_speed),
    }
}

/// IK along the whole trajectory on the branch nearest `start` that gets through.
fn check_joints(samples: &[Sample], tool: &Tool, cell: &Cell, start: &Joints) -> Result<Passed, Failure> {
    let Some(first) = samples.first() else {
        return Ok(Passed {
            joints: Vec::new(),
            peak_joint_speed: (0.0, 1),
            min_wrist_clearance: 1.0,
        });
    };
    let flange = tool.flange_pose(&first.pose);
    let mut candidates: Vec<Joints> = ur5e::inverse(&flange)
        .iter()
        .filter_map(|q| ur5e::unwrap_near(q, start))
        .collect();
    if candidates.is_empty() {
        return Err(Failure {
            t: first.t,
            phase: first.phase,
            problem: Problem::Unreachable {
                flange: flange.translation.vector,
            },
        });
    }
    candidates.sort_by(|a, b| distance(a, start).total_cmp(&distance(b, start)));
    let mut latest: Option<Failure> = None;
    for candidate in candidates {
        match follow_branch(samples, tool, cell, candidate) {
            Ok(passed) => return Ok(passed),
            Err(failure) => {
                if latest.as_ref().is_none_or(|l| failure.t > l.t) {
                    latest = Some(failure);
                }
            }
        }
    }
    Err(latest.unwrap_or(Failure {
        t: first.t,
        phase: first.phase,
        problem: Problem::Unreachable {
            flange: flange.translation.vector,
        },
    }))
}

fn distance(a: &Joints, b: &Joints) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Follows one IK branch from `first` along every sample.
fn follow_branch(samples: &[Sample], tool: &Tool, cell: &Cell, first: Joints) -> Result<Passed, Failure> {
    let mut joints = Vec::with_capacity(samples.len());
    let mut previous = first;
    let mut peak = (0.0, 1);
    let mut min_wrist = f64::INFINITY;
    for (index, sample) in samples.iter().enumerate() {
        let fail = |problem| Failure {
            t: sample.t,
            phase: sample.phase,
            problem,
        };
        let flange = tool.flange_pose(&sample.pose);
        let q = if index == 0 {
            first
        } else {
            let solutions = ur5e::inverse(&flange);
            let nearest = solutions
                .iter()
                .filter_map(|q| ur5e::unwrap_near(q, &previous))
                .min_by(|a, b| distance(a, &previous).total_cmp(&distance(b, &previous)));
            match nearest {
                Some(q) => q,
                None if solutions.is_empty() => {
                    return Err(fail(Problem::Unreachable {
                        flange: flange.translation.vector,
                    }));
                }
                None => {
                    let (joint, value) = worst_joint(&solutions.iter().copied().next().unwrap_or(previous));
                    return Err(fail(Problem::JointLimit {
                        joint,
                        value,
                        limit: cell.joint_limit,
                    }));
                }
            }
        };
        for (j, value) in q.iter().enumerate() {
            if value.abs() > cell.joint_limit {
                return Err(fail(Problem::JointLimit {
                    joint: j + 1,
                    value: *value,
                    limit: cell.joint_limit,
                }));
            }
        }
        if index > 0 {
            for j in 0..6 {
                let step = (q[j] - previous[j]).abs();
                if step > BRANCH_JUMP {
                    return Err(fail(Problem::BranchSwitch {
                        joint: j + 1,
                        jump: step,
                    }));
                }
                let speed = step / DT;
                if speed > peak.0 {
                    peak = (speed, j + 1);
                }
                if speed > cell.joint_speed * (1.0 + SPEED_SLACK) {
                    return Err(fail(Problem::JointSpeed {
                        joint: j + 1,
                        speed,
                        limit: cell.joint_speed,
                    }));
                }
            }
        }
        min_wrist = min_wrist.min(q[4].sin().abs());
        joints.push(q);
        previous = q;
    }
    Ok(Passed {
        joints,
        peak_joint_speed: peak,
        min_wrist_clearance: min_wrist,
    })
}

fn worst_joint(q: &Joints) -> (usize, f64) {
    q.iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .map_or((1, 0.0), |(j, v)| (j + 1, *v))
}

/// The checks that need no kinematics: the box while cutting, and tool speeds.
fn check_cartesian(samples: &[Sample], cell: &Cell) -> Result<(), Failure> {
    for (index, sample) in samples.iter().enumerate() {
        let fail = |problem| Failure {
            t: sample.t,
            phase: sample.phase,
            problem,
        };
        let edge = sample.pose.translation.vector;
        if sample.phase != Phase::Lift && !cell.contains_edge(&edge) {
            return Err(fail(Problem::OutsideBox {
                edge,
                cell: cell.name.clone(),
            }));
        }
        if index == 0 {
            continue;
        }
        let before: &Pose = &samples[index - 1].pose;
        let speed = (edge - before.translation.vector).norm() / DT;
        if speed > cell.max_speed * (1.0 + SPEED_SLACK) {
            return Err(fail(Problem::ToolSpeed {
                speed,
                limit: cell.max_speed,
            }));
        }
        let rate = before.rotation.angle_to(&sample.pose.rotation) / DT;
        if rate > cell.max_rate * (1.0 + SPEED_SLACK) {
            return Err(fail(Problem::ToolRate {
                rate,
                limit: cell.max_rate,
            }));
        }
    }
    Ok(())
}
