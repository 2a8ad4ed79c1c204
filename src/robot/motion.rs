//! The pieces every move outside a routine is made of — the approach to an entry point, the
//! retract after a routine and the move home ([`super::approach`], [`super::retract`]): joint
//! moves and straight scoop lines sampled at the control period, and the checks each sample
//! passes before anything moves (joint limits, the IK branch, the box's clearance).
//!
//! Each motion uses a quintic time scaling s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero velocity and
//! acceleration at both ends), stretched so that its peak speed, 1.875 · distance / duration,
//! is the configured one.

use crate::geometry::Pose;
use crate::robot::ur5e::{self, Branch, Joints, forward};
use crate::routine::{Cell, Tool};
use thiserror::Error;

/// The peak of ds/dτ for the quintic scaling.
const QUINTIC_PEAK: f64 = 1.875;
/// The shortest motion (s): a tiny move still starts and stops smoothly.
const MIN_DURATION: f64 = 0.2;
/// Above the box footprint, the scoop's edge and the flange stay this far above the surface
/// during a joint move (its ends are higher; the sweep between them may dip a little).
pub const SWEEP_CLEARANCE: f64 = 0.01;
/// A line sample's joints may differ from the previous one's by at most this (rad): larger is a
/// branch switch.
const BRANCH_JUMP: f64 = 0.05;

/// Why a move is refused before it starts.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MotionError {
    #[error("{what} is out of reach on the arm's IK branch")]
    Unreachable { what: String },
    #[error(
        "the joint move {motion} would bring the {part} to z = {z:.3} m, below the terrain surface at {surface:.3} m plus {clearance_cm:.0} cm"
    )]
    SweepsThroughBox {
        motion: &'static str,
        part: &'static str,
        z: f64,
        surface: f64,
        clearance_cm: f64,
    },
    #[error("the {motion} leaves the arm's IK branch at z = {z:.3} m")]
    LeavesBranch { motion: &'static str, z: f64 },
    #[error("joint {joint} would reach {value:.3} rad during the {motion}, beyond ±{limit:.3} rad")]
    JointLimit {
        motion: &'static str,
        joint: usize,
        value: f64,
        limit: f64,
    },
    #[error(
        "joint {joint} would turn at {speed:.2} rad/s during the {motion}, beyond its {limit:.2} rad/s (near a wrist singularity the scoop's turn asks a joint for more)"
    )]
    JointSpeed {
        motion: &'static str,
        joint: usize,
        speed: f64,
        limit: f64,
    },
    #[error("the settings are not usable: {0}")]
    Settings(String),
}

/// Whether every speed or height of a move's settings is a positive number.
pub fn positive(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite() && *v > 0.0)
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

/// Joints from `from` (excluded) to `to` (included), at peak joint-space speed `speed`.
pub fn joint_move(from: &Joints, to: &Joints, speed: f64) -> Vec<Joints> {
    let n = periods(ur5e::joint_distance(from, to), speed);
    (1..=n)
        .map(|k| {
            let s = quintic(k as f64 / n as f64);
            std::array::from_fn(|j| from[j] + s * (to[j] - from[j]))
        })
        .collect()
}

/// The scoop on a straight line from `from` (excluded) to `to` (included) at `to`'s
/// orientation, peak speed `speed`, following the IK branch of `from_joints` sample by sample.
pub fn straight_line(
    from: &Pose,
    to: &Pose,
    from_joints: &Joints,
    tool: &Tool,
    speed: f64,
    motion: &'static str,
) -> Result<Vec<(Pose, Joints)>, MotionError> {
    let start = from.translation.vector;
    let end = to.translation.vector;
    let n = periods((end - start).norm(), speed);
    let mut previous = *from_joints;
    let mut out = Vec::with_capacity(n);
    for k in 1..=n {
        let s = quintic(k as f64 / n as f64);
        let position = start + s * (end - start);
        let pose = Pose::from_parts(position.into(), to.rotation);
        let q = ur5e::inverse_on_branch(&tool.flange_pose(&pose), Branch::of(&previous))
            .and_then(|q| ur5e::unwrap_near(&q, &previous))
            .filter(|q| ur5e::joint_distance(q, &previous) < BRANCH_JUMP)
            .ok_or(MotionError::LeavesBranch {
                motion,
                z: position.z,
            })?;
        out.push((pose, q));
        previous = q;
    }
    Ok(out)
}

/// The scoop turned about the horizontal `axis` through its frame's origin, from `from_angle`
/// to `to_angle` (rad, about `level`, the pose at angle 0) over `duration_s`, position held,
/// following the IK branch of `from_joints`; `from_joints` (excluded) to the end (included).
#[allow(clippy::too_many_arguments)]
pub fn turn(
    level: &Pose,
    axis: &nalgebra::Unit<nalgebra::Vector3<f64>>,
    (from_angle, to_angle): (f64, f64),
    duration_s: f64,
    from_joints: &Joints,
    tool: &Tool,
    motion: &'static str,
) -> Result<Vec<(Pose, Joints)>, MotionError> {
    // The duration as asked (a shake's quarter swing is shorter than a move's shortest).
    let n = crate::trajectory::periods_for(duration_s).max(1);
    let mut previous = *from_joints;
    let mut out = Vec::with_capacity(n);
    for k in 1..=n {
        let angle = from_angle + quintic(k as f64 / n as f64) * (to_angle - from_angle);
        let rotation = nalgebra::UnitQuaternion::from_axis_angle(axis, angle) * level.rotation;
        let pose = Pose::from_parts(level.translation, rotation);
        let q = ur5e::inverse_on_branch(&tool.flange_pose(&pose), Branch::of(&previous))
            .and_then(|q| ur5e::unwrap_near(&q, &previous))
            .filter(|q| ur5e::joint_distance(q, &previous) < BRANCH_JUMP)
            .ok_or(MotionError::LeavesBranch {
                motion,
                z: level.translation.vector.z,
            })?;
        out.push((pose, q));
        previous = q;
    }
    Ok(out)
}

/// The duration of a turn through `angle` (rad) at peak rate `rate` (rad/s).
pub fn turn_duration(angle: f64, rate: f64) -> f64 {
    QUINTIC_PEAK * angle.abs() / rate
}

/// Every joint's speed from `previous` to `q` (one control period) within the cell's limit.
pub fn check_joint_speed(
    previous: &Joints,
    q: &Joints,
    cell: &Cell,
    motion: &'static str,
) -> Result<(), MotionError> {
    let dt = crate::trajectory::DT;
    match (0..6).find(|&j| (q[j] - previous[j]).abs() / dt > cell.joint_speed) {
        Some(j) => Err(MotionError::JointSpeed {
            motion,
            joint: j + 1,
            speed: (q[j] - previous[j]).abs() / dt,
            limit: cell.joint_speed,
        }),
        None => Ok(()),
    }
}

/// Every joint within the cell's position limit.
pub fn check_joint_limits(q: &Joints, cell: &Cell, motion: &'static str) -> Result<(), MotionError> {
    match q.iter().position(|v| v.abs() > cell.joint_limit) {
        Some(j) => Err(MotionError::JointLimit {
            motion,
            joint: j + 1,
            value: q[j],
            limit: cell.joint_limit,
        }),
        None => Ok(()),
    }
}

/// Over the box footprint, the scoop's edge and the flange stay above the surface plus
/// [`SWEEP_CLEARANCE`].
pub fn check_clearance(
    q: &Joints,
    tool: &Tool,
    cell: &Cell,
    motion: &'static str,
) -> Result<(), MotionError> {
    let surface = cell.surface_z();
    match lowest_over_box(q, tool, cell) {
        Some((part, z)) if z < surface + SWEEP_CLEARANCE => Err(MotionError::SweepsThroughBox {
            motion,
            part,
            z,
            surface,
            clearance_cm: SWEEP_CLEARANCE * 100.0,
        }),
        _ => Ok(()),
    }
}

/// The lower of the scoop's cutting edge and the flange that is over the box footprint, with
/// its height; `None` when neither is over the box.
fn lowest_over_box(q: &Joints, tool: &Tool, cell: &Cell) -> Option<(&'static str, f64)> {
    let (edge, flange) = edge_and_flange(q, tool);
    [("scoop's cutting edge", edge), ("flange", flange)]
        .into_iter()
        .filter(|(_, p)| {
            (cell.box_min.x..=cell.box_max.x).contains(&p.x)
                && (cell.box_min.y..=cell.box_max.y).contains(&p.y)
        })
        .map(|(part, p)| (part, p.z))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The cutting edge's and the flange's positions at joints `q`.
pub fn edge_and_flange(q: &Joints, tool: &Tool) -> (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>) {
    let flange = forward(q);
    let edge = flange * tool.flange.inverse();
    (edge.translation.vector, flange.translation.vector)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::DT;

    #[test]
    fn the_quintic_scaling_rests_at_both_ends_and_peaks_at_its_documented_rate() {
        assert_eq!(quintic(0.0), 0.0);
        assert!((quintic(1.0) - 1.0).abs() < 1e-15);
        assert!((quintic(0.5) - 0.5).abs() < 1e-15);
        let h = 1e-6;
        let rate = |t: f64| (quintic(t + h) - quintic(t - h)) / (2.0 * h);
        assert!((rate(0.5) - QUINTIC_PEAK).abs() < 1e-6);
        assert!(rate(h) < 1e-6 && rate(1.0 - h) < 1e-6);
    }

    #[test]
    fn a_joint_move_ends_on_its_target_at_no_more_than_its_peak_speed() {
        let from = [0.0; 6];
        let to = [0.5, -0.5, 0.25, 0.0, 0.0, 1.0];
        let moved = joint_move(&from, &to, 0.5);
        assert_eq!(moved.last(), Some(&to));
        let mut previous = from;
        let mut peak: f64 = 0.0;
        for q in &moved {
            peak = peak.max(ur5e::joint_distance(q, &previous) / DT);
            previous = *q;
        }
        assert!(peak <= 0.5 * (1.0 + 1e-3) && peak > 0.45, "{peak}");
        // A move of nothing still takes the shortest duration, standing still.
        let still = joint_move(&from, &from, 0.5);
        assert_eq!(still.len(), crate::trajectory::periods_for(MIN_DURATION));
        assert!(still.iter().all(|q| *q == from));
    }
}
