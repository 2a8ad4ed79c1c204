//! Preflight: the last gate before any motion. It takes the poses that will be
//! commanded and proves, sample by sample, that the arm can follow them: an IK solution on one
//! continuous branch, joints within their limits and speeds, the cutting edge inside the cell's
//! box while it cuts, tool speeds within the cell's limits. The first failing sample is
//! reported with its time, phase, the quantity, its value and the limit. What passes comes out
//! as a [`Planned`]: the trajectory with the joint path proved for it, the only value the
//! simulator and the robot accept.

use super::ur5e::{self, Joints};
use crate::geometry::Pose;
use crate::routine::{Cell, Tool};
use crate::trajectory::{DT, Phase, Sample, Trajectory};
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

/// A joint step small enough to accept the same-branch IK solution without comparing it with
/// the other branches (well below [`BRANCH_JUMP`], and above any step at π rad/s: 6 mrad).
const SMALL_STEP: f64 = 0.1;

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

/// A trajectory that passed preflight, with the joint path preflight proved for the motion
/// commanded at zero load (the plan's samples, then the settle). The fields are private: the only
/// way to one is [`Planned::prove`], so a run cannot start from an unproved trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    trajectory: Trajectory,
    passed: Passed,
    /// The joints the motion starts on: the first of the proved path (the IK branch the approach
    /// move must bring the arm onto), or the start joints when there is no motion at all.
    entry: Joints,
}

impl Planned {
    /// Preflights `trajectory` as it will be commanded (`commanded`: its samples passed through
    /// the routine's controller at zero load, settle included) for its tool in `cell`, starting the
    /// IK branch search from `start`.
    pub fn prove(
        trajectory: Trajectory,
        commanded: &[Sample],
        cell: &Cell,
        start: &Joints,
    ) -> Result<Planned, Failure> {
        let passed = preflight(commanded, &trajectory.tool, cell, start)?;
        let entry = passed.joints.first().copied().unwrap_or(*start);
        Ok(Planned {
            trajectory,
            passed,
            entry,
        })
    }

    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The proved joint path, one entry per commanded sample.
    pub fn joints(&self) -> &[Joints] {
        &self.passed.joints
    }

    /// The joints the motion starts on.
    pub fn entry_joints(&self) -> &Joints {
        &self.entry
    }

    /// The path's margins: peak joint speed, wrist clearance.
    pub fn report(&self) -> &Passed {
        &self.passed
    }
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

/// Largest joint difference, each taken modulo 2π into [−π, π].
fn wrapped_distance(a: &Joints, b: &Joints) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI)
        .fold(0.0, |m, d| m.max(d.abs()))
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
        // Fast path: the solution on the branch followed so far, if it is a small step.
        let on_branch = (index > 0)
            .then(|| ur5e::inverse_on_branch(&flange, ur5e::Branch::of(&previous)))
            .flatten()
            .and_then(|q| ur5e::unwrap_near(&q, &previous))
            .filter(|q| distance(q, &previous) < SMALL_STEP);
        let q = if index == 0 {
            first
        } else if let Some(q) = on_branch {
            q
        } else {
            let solutions = ur5e::inverse(&flange);
            // Pick by distance modulo 2π, then unwrap only the winner.
            let nearest = solutions
                .iter()
                .min_by(|a, b| wrapped_distance(a, &previous).total_cmp(&wrapped_distance(b, &previous)))
                .and_then(|q| ur5e::unwrap_near(q, &previous));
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
        // Every phase, lift and settle included: the edge never leaves the footprint.
        if !cell.contains_edge(&edge) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::pose;
    use std::f64::consts::{PI, TAU};

    fn stdlib() -> (Cell, Tool) {
        crate::compile::test_routines::stdlib_equipment()
    }

    fn lab() -> Cell {
        stdlib().0
    }

    fn scoop() -> Tool {
        stdlib().1
    }

    /// The scoop pose the HOME joints hold, then the same pose turned `angle` about the base
    /// one period later.
    fn home_then_base_turn(tool: &Tool, angle: f64) -> [Sample; 2] {
        base_turn(ur5e::forward(&HOME) * tool.flange.inverse(), angle)
    }

    /// The scoop at `tcp`, then turned `angle` about the base one period later.
    fn base_turn(tcp: Pose, angle: f64) -> [Sample; 2] {
        let turn = nalgebra::Isometry3::rotation(Vector3::z() * angle);
        [
            Sample {
                t: 0.0,
                pose: tcp,
                phase: Phase::Drag,
            },
            Sample {
                t: DT,
                pose: turn * tcp,
                phase: Phase::Drag,
            },
        ]
    }

    /// A straight line of samples from `from` to `to` at `speed` m/s, attitude fixed.
    fn line(from: Vector3<f64>, to: Vector3<f64>, speed: f64, yaw: f64, pitch: f64) -> Vec<Sample> {
        let steps = ((to - from).norm() / (speed * DT)).ceil().max(1.0) as usize;
        (0..=steps)
            .map(|k| Sample {
                t: k as f64 * DT,
                pose: pose(from + (to - from) * (k as f64 / steps as f64), yaw, pitch, 0.0),
                phase: Phase::Drag,
            })
            .collect()
    }

    /// HOME is the UR5e's upright pose: shoulder lifted a quarter turn, forearm level, wrist
    /// pointing the flange down, so the flange sits in front of the base and above it.
    #[test]
    fn home_is_the_upright_pose_with_the_flange_pointing_down() {
        let flange = ur5e::forward(&HOME);
        let out = flange.rotation * Vector3::z();
        assert!((out.z + 1.0).abs() < 1e-9, "the flange faces down: {out}");
        let p = flange.translation.vector;
        assert!(p.z > 0.0, "above the base: {p}");
        assert!(
            p.x.abs() > 0.3 || p.y.abs() > 0.3,
            "reaching out from the base: {p}"
        );
        // Joint 2 at −π/2 lifts the upper arm; the opposite sign would put it below the base.
        let mut lowered = HOME;
        lowered[1] = -lowered[1];
        assert!(ur5e::forward(&lowered).translation.vector.z < p.z - 0.3);
    }

    /// A step too big for the fast path (more than SMALL_STEP, less than a branch switch) is
    /// solved in full and continues on the branch nearest the last joints.
    #[test]
    fn a_step_beyond_the_fast_path_stays_on_the_nearest_branch() {
        let tool = scoop();
        let mut cell = lab();
        cell.joint_speed = 1e3;
        let start = HOME;
        let samples = home_then_base_turn(&tool, 0.3);
        let passed = follow_branch(&samples, &tool, &cell, start).expect("one branch through both");
        let moved = passed.joints[1];
        assert!(
            (moved[0] - start[0] - 0.3).abs() < 1e-9,
            "the base turns 0.3 rad: {moved:?}"
        );
        for j in 1..6 {
            assert!(
                (moved[j] - start[j]).abs() < 1e-9,
                "joint {} stays: {moved:?}",
                j + 1
            );
        }
        assert!(wrapped_distance(&moved, &start) > SMALL_STEP);
        // Modulo 2π: joints at +3 and −3 rad are 2π − 6 apart, not 6.
        let (a, b) = ([0.0, 0.0, 0.0, 0.0, 0.0, 3.0], [0.0, 0.0, 0.0, 0.0, 0.0, -3.0]);
        assert!((wrapped_distance(&a, &b) - (TAU - 6.0)).abs() < 1e-12);
    }

    #[test]
    fn a_slow_drag_inside_the_box_passes_on_one_branch() {
        let samples = line(
            Vector3::new(0.5, 0.0, -0.17),
            Vector3::new(0.3, 0.0, -0.17),
            0.04,
            PI,
            PI / 6.0,
        );
        let passed = preflight(&samples, &scoop(), &lab(), &HOME).expect("reachable");
        assert_eq!(passed.joints.len(), samples.len());
        // The joint path reproduces every commanded flange pose.
        for (q, s) in passed.joints.iter().zip(&samples) {
            let flange = scoop().flange_pose(&s.pose);
            let fk = ur5e::forward(q);
            assert!((fk.translation.vector - flange.translation.vector).norm() < 1e-9);
        }
        assert!(passed.peak_joint_speed.0 < PI);
    }

    /// A line straight out from 0.6 m to 1.4 m at 0.2 m/s: past the box and then past the reach.
    fn out_of_reach_line() -> Vec<Sample> {
        line(
            Vector3::new(0.6, 0.0, -0.12),
            Vector3::new(1.4, 0.0, -0.12),
            0.2,
            0.0,
            0.0,
        )
    }

    #[test]
    fn a_pose_beyond_reach_is_refused_at_its_sample() {
        let samples = out_of_reach_line();
        // A box that allows it, and joints allowed any speed (the elbow speeds up as the arm
        // stretches): what must stop this line is reach itself.
        let cell = Cell {
            box_max: Vector3::new(2.0, 0.45, -0.10),
            joint_speed: 1e3,
            ..lab()
        };
        let failure = preflight(&samples, &scoop(), &cell, &HOME).expect_err("out of reach");
        assert!(
            matches!(failure.problem, Problem::Unreachable { .. }),
            "{failure}"
        );
        assert!(failure.t > 0.0 && failure.t < samples[samples.len() - 1].t);
        assert!(failure.to_string().contains("cannot reach"));
    }

    /// Both checks fail on this line: the edge leaves the box (x > box_max) well before the
    /// arm runs out of reach. The earlier failure is the one reported.
    #[test]
    fn of_two_failures_the_earlier_one_is_reported() {
        let samples = out_of_reach_line();
        let cell = Cell {
            joint_speed: 1e3,
            ..lab()
        };
        let arm = check_joints(&samples, &scoop(), &cell, &HOME).expect_err("out of reach");
        assert!(matches!(arm.problem, Problem::Unreachable { .. }), "{arm}");
        let edge = check_cartesian(&samples, &cell).expect_err("out of the box");
        assert!(matches!(edge.problem, Problem::OutsideBox { .. }), "{edge}");
        assert!(
            edge.t < arm.t,
            "the box first: {} s, then reach: {} s",
            edge.t,
            arm.t
        );
        let reported = preflight(&samples, &scoop(), &cell, &HOME).expect_err("refused");
        assert_eq!(reported, edge);
    }

    /// A base turn of 1 rad within one period is no motion the arm can make on its branch: a
    /// branch switch of joint 1 by 1 rad. The same sample is also far too fast for the tool;
    /// at equal times the arm's failure is the one reported (it says more).
    #[test]
    fn a_jump_between_periods_is_a_branch_switch_reported_before_the_speeds_at_the_same_sample() {
        let tool = scoop();
        // Inside the box, then out of it and far too fast.
        let samples = base_turn(pose(Vector3::new(0.4, 0.0, -0.17), PI, PI / 6.0, 0.0), 1.0);
        let speeds = check_cartesian(&samples, &lab()).expect_err("1 rad in 2 ms");
        assert_eq!(speeds.t, DT);
        let failure = preflight(&samples, &tool, &lab(), &HOME).expect_err("a jump");
        assert_eq!(failure.t, DT);
        match failure.problem {
            Problem::BranchSwitch { joint, jump } => {
                assert_eq!(joint, 1);
                assert!((jump - 1.0).abs() < 1e-9, "{jump}");
            }
            ref other => panic!("expected a branch switch, got {other:?}"),
        }
        assert!(
            failure
                .to_string()
                .contains("joint 1 would jump by 1.000 rad in one period"),
            "{failure}"
        );
    }

    /// HOME holds joint 2 at −π/2: a cell that allows ±1.5 rad refuses it at the first sample,
    /// naming the joint, its angle and the limit.
    #[test]
    fn a_joint_beyond_the_cells_limit_is_named_with_its_angle() {
        let tool = scoop();
        let samples = home_then_base_turn(&tool, 0.001);
        let cell = Cell {
            joint_limit: 1.5,
            ..lab()
        };
        let failure = preflight(&samples, &tool, &cell, &HOME).expect_err("joint 2 at 1.571 rad");
        assert_eq!(failure.t, 0.0);
        assert_eq!(
            failure.problem,
            Problem::JointLimit {
                joint: 2,
                value: -std::f64::consts::FRAC_PI_2,
                limit: 1.5
            }
        );
        assert!(
            failure
                .to_string()
                .contains("joint 2 would be at -1.571 rad; the limit is ±1.500 rad"),
            "{failure}"
        );
        // Just inside the limit, the same motion passes.
        let wide = Cell {
            joint_limit: 1.6,
            ..lab()
        };
        assert!(check_joints(&samples, &tool, &wide, &HOME).is_ok());
    }

    /// The worst joint is the one farthest from zero, either way, numbered from 1.
    #[test]
    fn the_worst_joint_is_the_largest_in_magnitude() {
        assert_eq!(worst_joint(&[0.1, -3.0, 2.0, 0.0, 2.9, -0.5]), (2, -3.0));
        assert_eq!(worst_joint(&[0.1, 0.2, 0.3, 0.0, 0.0, 4.0]), (6, 4.0));
    }

    #[test]
    fn leaving_the_box_names_the_edge_position() {
        let samples = line(
            Vector3::new(0.3, 0.0, -0.17),
            Vector3::new(0.1, 0.0, -0.17),
            0.04,
            PI,
            PI / 6.0,
        );
        let failure = preflight(&samples, &scoop(), &lab(), &HOME).expect_err("leaves the box");
        match failure.problem {
            Problem::OutsideBox { edge, .. } => assert!(edge.x < 0.15 && edge.x > 0.149),
            other => panic!("expected the box, got {other:?}"),
        }
    }

    /// The edge stays inside the box's footprint in every phase — the lift out (and the settle,
    /// which carries the last phase) included: above the surface is allowed, beside the box is
    /// not.
    #[test]
    fn the_box_holds_in_every_phase() {
        for phase in [Phase::Penetrate, Phase::Drag, Phase::Scoop, Phase::Lift] {
            let samples: Vec<Sample> = line(
                Vector3::new(0.3, 0.0, -0.17),
                Vector3::new(0.1, 0.0, -0.17),
                0.04,
                PI,
                PI / 6.0,
            )
            .into_iter()
            .map(|s| Sample { phase, ..s })
            .collect();
            let outside = matches!(
                preflight(&samples, &scoop(), &lab(), &HOME),
                Err(Failure {
                    problem: Problem::OutsideBox { .. },
                    phase: failed_in,
                    ..
                }) if failed_in == phase
            );
            assert!(outside, "{phase:?}");
        }
    }

    /// A profile that cruises exactly at a limit passes (the limits carry a relative slack of
    /// 1e-6 for rounding); a hair over the slack fails. Tool speed, attitude rate and joint speed.
    #[test]
    fn a_motion_exactly_at_a_limit_passes_and_just_over_it_fails() {
        let tool = scoop();
        let at = |speed_fraction: f64, rate_fraction: f64| {
            let mut cell = lab();
            // One step of 1 mm and 0.001 rad of yaw: the limits are set around what it implies.
            let a = pose(Vector3::new(0.5, 0.0, -0.12), PI, PI / 6.0, 0.0);
            let b = pose(Vector3::new(0.499, 0.0, -0.12), PI + 0.001, PI / 6.0, 0.0);
            let samples = [
                Sample {
                    t: 0.0,
                    pose: a,
                    phase: Phase::Drag,
                },
                Sample {
                    t: DT,
                    pose: b,
                    phase: Phase::Drag,
                },
            ];
            let speed = 0.001 / DT;
            let rate = a.rotation.angle_to(&b.rotation) / DT;
            cell.max_speed = speed / speed_fraction;
            cell.max_rate = rate / rate_fraction;
            cell.joint_speed = 1e3;
            check_cartesian(&samples, &cell).map(|_| ())
        };
        assert_eq!(at(1.0, 1.0), Ok(()), "exactly at both limits");
        assert!(matches!(
            at(1.0 + 1e-5, 1.0).map_err(|f| f.problem),
            Err(Problem::ToolSpeed { .. })
        ));
        assert!(matches!(
            at(1.0, 1.0 + 1e-5).map_err(|f| f.problem),
            Err(Problem::ToolRate { .. })
        ));
        // The joints: a base turn of 0.002 rad in one period is 1 rad/s.
        let start = HOME;
        let samples = home_then_base_turn(&tool, 0.002);
        let mut cell = lab();
        cell.joint_speed = 1.0;
        let passed = follow_branch(&samples, &tool, &cell, start).expect("exactly at the joint limit");
        assert!((passed.peak_joint_speed.0 - 1.0).abs() < 1e-6 && passed.peak_joint_speed.1 == 1);
        cell.joint_speed = 1.0 - 1e-5;
        assert!(matches!(
            follow_branch(&samples, &tool, &cell, start).map_err(|f| f.problem),
            Err(Problem::JointSpeed { joint: 1, .. })
        ));
    }

    #[test]
    fn a_fast_yaw_oscillation_trips_the_joint_speed_and_the_rate_limit() {
        // 0.6 rad at 12 rad/s: 7.2 rad/s of yaw, over both the joints' and the cell's limit.
        let samples: Vec<Sample> = (0..1500)
            .map(|k| {
                let t = k as f64 * DT;
                let p = Vector3::new(0.5 - 0.04 * t, 0.0, -0.17);
                Sample {
                    t,
                    pose: pose(p, PI + 0.6 * (12.0 * t).sin(), PI / 6.0, 0.0),
                    phase: Phase::Drag,
                }
            })
            .collect();
        let joint_limited = preflight(&samples, &scoop(), &lab(), &HOME).expect_err("too fast");
        assert!(
            matches!(joint_limited.problem, Problem::JointSpeed { .. }),
            "{joint_limited}"
        );
        // With the joints allowed anything, the cell's attitude-rate limit still refuses it.
        let fast_joints = Cell {
            joint_speed: 1e3,
            ..lab()
        };
        let rate_limited = preflight(&samples, &scoop(), &fast_joints, &HOME).expect_err("too fast");
        assert!(
            matches!(rate_limited.problem, Problem::ToolRate { .. }),
            "{rate_limited}"
        );
    }

    #[test]
    fn tool_speed_over_the_cell_limit_is_refused() {
        let samples = line(
            Vector3::new(0.5, 0.0, -0.17),
            Vector3::new(0.3, 0.0, -0.17),
            0.5,
            PI,
            PI / 6.0,
        );
        let failure = preflight(&samples, &scoop(), &lab(), &HOME).expect_err("too fast");
        assert!(matches!(failure.problem, Problem::ToolSpeed { .. }), "{failure}");
    }
}
