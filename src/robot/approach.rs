//! The approach to a routine's entry point on the robot, planned before anything moves
//! and checked like the routine itself: a joint move from the arm's current joints to a hover
//! pose a few centimetres above the entry (on the IK branch preflight proved, nearest the
//! current joints), then a slow straight descent to the entry. Both are sampled at the control
//! period, so the robot path streams them through the same servo program as the routine.
//!
//! Each motion uses a quintic time scaling s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero velocity and
//! acceleration at both ends), stretched so that its peak speed, 1.875 · distance / duration,
//! is the configured one.

use crate::geometry::Pose;
use crate::robot::ur5e::{self, Branch, Joints, forward};
use crate::routine::{Cell, Tool};
use nalgebra::{Translation3, Vector3};
use thiserror::Error;

/// The peak of ds/dτ for the quintic scaling.
const QUINTIC_PEAK: f64 = 1.875;
/// The shortest motion (s): a tiny move still starts and stops smoothly.
const MIN_DURATION: f64 = 0.2;
/// Above the box footprint, the scoop's edge and the flange stay this far above the surface
/// during the joint move (the hover height is the goal; the sweep may dip a little below it).
const SWEEP_CLEARANCE: f64 = 0.01;
/// A descent sample's joints may differ from the previous one's by at most this (rad): larger
/// is a branch switch.
const BRANCH_JUMP: f64 = 0.05;
/// The descent must end on the joints preflight proved for the routine's first sample.
const ENTRY_MATCH: f64 = 1e-6;

/// How the approach moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApproachSettings {
    /// Height of the hover pose above the entry point (m).
    pub hover_height_m: f64,
    /// Peak joint speed of the joint move (rad/s).
    pub joint_speed_rad_s: f64,
    /// Peak speed of the descent (m/s).
    pub descent_speed_m_s: f64,
}

/// The planned approach, one sample per control period.
#[derive(Debug, Clone)]
pub struct Approach {
    /// The scoop-frame pose above the entry.
    pub hover: Pose,
    /// Joints from the current ones (excluded) to the hover joints (included).
    pub joint_move: Vec<Joints>,
    /// Scoop poses and joints from the hover (excluded) to the entry (included).
    pub descent: Vec<(Pose, Joints)>,
}

impl Approach {
    /// Joints at the hover pose (where the bias is measured).
    pub fn hover_joints(&self, current: &Joints) -> Joints {
        self.joint_move.last().copied().unwrap_or(*current)
    }
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum ApproachError {
    #[error(
        "the hover pose {height_cm:.0} cm above the entry point is out of reach on the routine's IK branch"
    )]
    HoverUnreachable { height_cm: f64 },
    #[error(
        "the joint move to the hover pose would bring the {part} to z = {z:.3} m, below the terrain surface at {surface:.3} m plus {clearance_cm:.0} cm; move the arm above the box first"
    )]
    SweepsThroughBox {
        part: &'static str,
        z: f64,
        surface: f64,
        clearance_cm: f64,
    },
    #[error(
        "the descent to the entry point leaves the routine's IK branch {height_cm:.1} cm above the entry"
    )]
    DescentBranch { height_cm: f64 },
    #[error("joint {joint} would reach {value:.3} rad during the approach, beyond ±{limit:.3} rad")]
    JointLimit { joint: usize, value: f64, limit: f64 },
    #[error("the approach settings are not usable: {0}")]
    Settings(String),
}

/// Plans the approach from `current` joints to `entry` (the routine's first scoop pose), whose
/// joints preflight proved to be `entry_joints`.
pub fn plan(
    current: &Joints,
    entry: &Pose,
    entry_joints: &Joints,
    tool: &Tool,
    cell: &Cell,
    settings: &ApproachSettings,
) -> Result<Approach, ApproachError> {
    let valid = |v: f64| v.is_finite() && v > 0.0;
    if !(valid(settings.hover_height_m)
        && valid(settings.joint_speed_rad_s)
        && valid(settings.descent_speed_m_s))
    {
        return Err(ApproachError::Settings(format!("{settings:?}")));
    }
    let height = settings.hover_height_m;
    let hover = Translation3::from(Vector3::new(0.0, 0.0, height)) * entry;
    let branch = Branch::of(entry_joints);
    let hover_joints = ur5e::inverse_on_branch(&tool.flange_pose(&hover), branch)
        .and_then(|q| ur5e::unwrap_near(&q, current))
        .ok_or(ApproachError::HoverUnreachable {
            height_cm: height * 100.0,
        })?;
    let joint_move = joint_move(current, &hover_joints, settings.joint_speed_rad_s);
    for q in &joint_move {
        check_joint_limits(q, cell)?;
        check_clearance(q, tool, cell)?;
    }
    let descent = descent(&hover, entry, &hover_joints, tool, settings.descent_speed_m_s)?;
    for (_, q) in &descent {
        check_joint_limits(q, cell)?;
    }
    let last = descent.last().map_or(hover_joints, |(_, q)| *q);
    if ur5e::joint_distance(&last, entry_joints) > ENTRY_MATCH {
        return Err(ApproachError::DescentBranch { height_cm: 0.0 });
    }
    Ok(Approach {
        hover,
        joint_move,
        descent,
    })
}

/// s(τ) for τ ∈ [0, 1].
fn quintic(tau: f64) -> f64 {
    tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
}

/// Periods for a motion of `distance` at peak `speed`.
fn periods(distance: f64, speed: f64) -> usize {
    let duration = (QUINTIC_PEAK * distance / speed).max(MIN_DURATION);
    crate::trajectory::periods_for(duration)
}

fn joint_move(from: &Joints, to: &Joints, speed: f64) -> Vec<Joints> {
    let n = periods(ur5e::joint_distance(from, to), speed);
    (1..=n)
        .map(|k| {
            let s = quintic(k as f64 / n as f64);
            std::array::from_fn(|j| from[j] + s * (to[j] - from[j]))
        })
        .collect()
}

fn descent(
    hover: &Pose,
    entry: &Pose,
    hover_joints: &Joints,
    tool: &Tool,
    speed: f64,
) -> Result<Vec<(Pose, Joints)>, ApproachError> {
    let from = hover.translation.vector;
    let to = entry.translation.vector;
    let n = periods((to - from).norm(), speed);
    let mut previous = *hover_joints;
    let mut out = Vec::with_capacity(n);
    for k in 1..=n {
        let s = quintic(k as f64 / n as f64);
        let position = from + s * (to - from);
        let pose = Pose::from_parts(position.into(), entry.rotation);
        let q = ur5e::inverse_on_branch(&tool.flange_pose(&pose), Branch::of(&previous))
            .and_then(|q| ur5e::unwrap_near(&q, &previous))
            .filter(|q| ur5e::joint_distance(q, &previous) < BRANCH_JUMP)
            .ok_or(ApproachError::DescentBranch {
                height_cm: (position.z - to.z) * 100.0,
            })?;
        out.push((pose, q));
        previous = q;
    }
    Ok(out)
}

fn check_joint_limits(q: &Joints, cell: &Cell) -> Result<(), ApproachError> {
    match q.iter().position(|v| v.abs() > cell.joint_limit) {
        Some(j) => Err(ApproachError::JointLimit {
            joint: j + 1,
            value: q[j],
            limit: cell.joint_limit,
        }),
        None => Ok(()),
    }
}

/// Over the box footprint, the scoop's edge and the flange stay above the surface.
fn check_clearance(q: &Joints, tool: &Tool, cell: &Cell) -> Result<(), ApproachError> {
    let flange = forward(q);
    let edge = flange * tool.flange.inverse();
    let surface = cell.surface_z();
    for (part, point) in [
        ("scoop's cutting edge", edge.translation.vector),
        ("flange", flange.translation.vector),
    ] {
        let over_box = (cell.box_min.x..=cell.box_max.x).contains(&point.x)
            && (cell.box_min.y..=cell.box_max.y).contains(&point.y);
        if over_box && point.z < surface + SWEEP_CLEARANCE {
            return Err(ApproachError::SweepsThroughBox {
                part,
                z: point.z,
                surface,
                clearance_cm: SWEEP_CLEARANCE * 100.0,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::compile::test_routines::stdlib_paper_routine;
    use crate::robot::preflight::{HOME, preflight};
    use crate::trajectory::DT;

    const SETTINGS: ApproachSettings = ApproachSettings {
        hover_height_m: 0.05,
        joint_speed_rad_s: 0.5,
        descent_speed_m_s: 0.02,
    };

    fn entry() -> (crate::routine::Routine, Pose, Joints) {
        let routine = stdlib_paper_routine();
        let trajectory = compile(&routine).expect("compiles");
        let passed = preflight(&trajectory.samples, &routine.tool, &routine.cell, &HOME).expect("preflight");
        (routine, trajectory.samples[0].pose, passed.joints[0])
    }

    /// The paper routine's approach from HOME.
    fn planned() -> (crate::routine::Routine, Pose, Joints, Approach) {
        let (routine, entry, entry_joints) = entry();
        let approach = plan(
            &HOME,
            &entry,
            &entry_joints,
            &routine.tool,
            &routine.cell,
            &SETTINGS,
        )
        .expect("plans");
        (routine, entry, entry_joints, approach)
    }

    #[test]
    fn the_approach_ends_exactly_on_the_joints_preflight_proved_and_hovers_above_the_entry() {
        let (routine, entry, entry_joints, approach) = planned();
        let (last_pose, last_q) = approach.descent.last().expect("a descent");
        assert!(ur5e::joint_distance(last_q, &entry_joints) < 1e-9);
        assert!((last_pose.translation.vector - entry.translation.vector).norm() < 1e-12);
        let rise = approach.hover.translation.vector - entry.translation.vector;
        assert!((rise - Vector3::new(0.0, 0.0, 0.05)).norm() < 1e-12);
        // The hover joints put the scoop at the hover pose (forward kinematics, independently).
        let at_hover = forward(&approach.hover_joints(&HOME)) * routine.tool.flange.inverse();
        assert!((at_hover.translation.vector - approach.hover.translation.vector).norm() < 1e-9);
    }

    #[test]
    fn the_joint_move_starts_and_ends_at_rest_and_keeps_to_the_peak_joint_speed() {
        let (_, _, _, approach) = planned();
        let mut previous = HOME;
        let mut peak: f64 = 0.0;
        for q in &approach.joint_move {
            peak = peak.max(ur5e::joint_distance(q, &previous) / DT);
            previous = *q;
        }
        assert!(peak <= SETTINGS.joint_speed_rad_s * (1.0 + 1e-3), "{peak}");
        assert!(peak > 0.9 * SETTINGS.joint_speed_rad_s, "{peak}");
        let first_step = ur5e::joint_distance(&approach.joint_move[0], &HOME) / DT;
        assert!(first_step < 1e-3, "starts at rest: {first_step}");
        // The descent: peak speed as configured, straight down.
        let mut peak_speed: f64 = 0.0;
        let mut previous = approach.hover.translation.vector;
        for (pose, _) in &approach.descent {
            let step = pose.translation.vector - previous;
            assert!(step.x.abs() < 1e-12 && step.y.abs() < 1e-12 && step.z <= 0.0);
            peak_speed = peak_speed.max(step.norm() / DT);
            previous = pose.translation.vector;
        }
        assert!(
            peak_speed <= SETTINGS.descent_speed_m_s * (1.0 + 1e-3),
            "{peak_speed}"
        );
    }

    #[test]
    fn a_joint_move_from_below_the_surface_is_refused() {
        let (routine, entry, entry_joints) = entry();
        // Start from the entry joints themselves: the scoop's edge sits on the surface at the
        // start of the move, below the sweep clearance.
        let lowered = {
            let below = Translation3::from(Vector3::new(0.0, 0.0, -0.02)) * entry;
            ur5e::nearest(&routine.tool.flange_pose(&below), &entry_joints).expect("reachable")
        };
        let refused = plan(
            &lowered,
            &entry,
            &entry_joints,
            &routine.tool,
            &routine.cell,
            &SETTINGS,
        );
        assert!(
            matches!(refused, Err(ApproachError::SweepsThroughBox { .. })),
            "{refused:?}"
        );
    }
}
