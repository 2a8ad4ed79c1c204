//! Getting the scoop out of the terrain and the arm home, planned before anything moves: the
//! rule is that the scoop rises straight up — orientation held, on the arm's own IK branch — to
//! the cell's clearance height above the box before any joint move. The robot path retracts this
//! way after every routine and after Ctrl-C, the approach starts with the same rise when the
//! arm is below the clearance height, and `shovel robot home` rises and then makes a joint move
//! to the cell's home joints.

use super::motion::{self, MotionError};
use crate::geometry::Pose;
use crate::robot::ur5e::{self, Joints};
use crate::routine::{Cell, Tool};
use nalgebra::{Translation3, Vector3};

/// Below this (m) the scoop counts as at the clearance height: no rise is planned.
const AT_HEIGHT: f64 = 1e-4;

/// How far the scoop must rise from joints `q` for its cutting edge and its flange to be at
/// least the cell's clearance above the box's surface (0 when they are).
pub fn rise_needed(q: &Joints, tool: &Tool, cell: &Cell) -> f64 {
    let (edge, flange) = motion::edge_and_flange(q, tool);
    (cell.surface_z() + cell.clearance - edge.z.min(flange.z)).max(0.0)
}

/// The straight rise from `current` (excluded) to the clearance height (included), scoop poses
/// and joints at peak speed `speed_m_s`; empty when the scoop is already there.
pub fn rise(
    current: &Joints,
    tool: &Tool,
    cell: &Cell,
    speed_m_s: f64,
) -> Result<Vec<(Pose, Joints)>, MotionError> {
    if !motion::positive(&[speed_m_s]) {
        return Err(MotionError::Settings(format!("rise speed {speed_m_s} m/s")));
    }
    let height = rise_needed(current, tool, cell);
    if height < AT_HEIGHT {
        return Ok(Vec::new());
    }
    let from = ur5e::forward(current) * tool.flange.inverse();
    let to = Translation3::from(Vector3::new(0.0, 0.0, height)) * from;
    let line = motion::straight_line(
        &from,
        &to,
        current,
        tool,
        speed_m_s,
        "rise to the clearance height",
    )?;
    for (_, q) in &line {
        motion::check_joint_limits(q, cell, "rise to the clearance height")?;
    }
    Ok(line)
}

/// The joints of [`rise`] alone, what the moves that start with it stream.
pub fn rise_joints(
    current: &Joints,
    tool: &Tool,
    cell: &Cell,
    speed_m_s: f64,
) -> Result<Vec<Joints>, MotionError> {
    Ok(rise(current, tool, cell, speed_m_s)?
        .into_iter()
        .map(|(_, q)| q)
        .collect())
}

/// The move home: the rise, then a joint move to the cell's home joints.
#[derive(Debug, Clone)]
pub struct Homing {
    pub rise: Vec<Joints>,
    pub joint_move: Vec<Joints>,
}

impl Homing {
    /// Every target, in the order they are streamed.
    pub fn targets(&self) -> Vec<Joints> {
        self.rise.iter().chain(&self.joint_move).copied().collect()
    }
}

/// Plans the move from `current` to the cell's home joints: rise at `rise_speed_m_s`, then a
/// joint move at `joint_speed_rad_s` kept clear of the box.
pub fn home(
    current: &Joints,
    tool: &Tool,
    cell: &Cell,
    rise_speed_m_s: f64,
    joint_speed_rad_s: f64,
) -> Result<Homing, MotionError> {
    if !motion::positive(&[joint_speed_rad_s]) {
        return Err(MotionError::Settings(format!(
            "joint speed {joint_speed_rad_s} rad/s"
        )));
    }
    let rise = rise_joints(current, tool, cell, rise_speed_m_s)?;
    let top = rise.last().copied().unwrap_or(*current);
    let joint_move = motion::joint_move(&top, &cell.home, joint_speed_rad_s);
    for q in &joint_move {
        motion::check_joint_limits(q, cell, "move home")?;
        motion::check_clearance(q, tool, cell, "home")?;
    }
    Ok(Homing { rise, joint_move })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::test_routines::stdlib_paper_routine;
    use crate::trajectory::DT;

    /// Joints that put the paper routine's scoop `depth` below the box's surface at its entry.
    fn buried(depth: f64) -> (crate::routine::Routine, Joints) {
        let routine = stdlib_paper_routine();
        let trajectory = crate::compile::compile(&routine).expect("compiles");
        let entry = trajectory.samples[0].pose;
        let below = Translation3::from(Vector3::new(0.0, 0.0, -depth)) * entry;
        let home = routine.cell.home;
        let q = ur5e::nearest(&routine.tool.flange_pose(&below), &home).expect("reachable");
        (routine, q)
    }

    #[test]
    fn a_buried_scoop_rises_straight_up_at_its_orientation_to_the_clearance_height() {
        let (routine, q) = buried(0.07);
        let start = ur5e::forward(&q) * routine.tool.flange.inverse();
        let line = rise(&q, &routine.tool, &routine.cell, 0.05).expect("rises");
        let mut previous = start.translation.vector;
        let mut peak: f64 = 0.0;
        for (pose, joints) in &line {
            let step = pose.translation.vector - previous;
            assert!(
                step.x.abs() < 1e-12 && step.y.abs() < 1e-12 && step.z >= 0.0,
                "{step:?}"
            );
            assert!(pose.rotation.angle_to(&start.rotation) < 1e-12);
            // The joints put the scoop where the line says (forward kinematics, independently).
            let at = ur5e::forward(joints) * routine.tool.flange.inverse();
            assert!((at.translation.vector - pose.translation.vector).norm() < 1e-9);
            peak = peak.max(step.norm() / DT);
            previous = pose.translation.vector;
        }
        assert!(peak <= 0.05 * (1.0 + 1e-3) && peak > 0.045, "{peak}");
        let end = line.last().expect("a rise").1;
        let (edge, flange) = motion::edge_and_flange(&end, &routine.tool);
        let lowest = edge.z.min(flange.z);
        let clear = routine.cell.surface_z() + routine.cell.clearance;
        assert!((lowest - clear).abs() < 1e-9, "{lowest} vs {clear}");
        assert!(rise_needed(&end, &routine.tool, &routine.cell) < AT_HEIGHT);
    }

    /// The stdlib scoop's mount is its own inverse (a half turn with an offset across its axis),
    /// so it cannot tell the scoop frame from the flange frame; a mount shifted sideways can.
    #[test]
    fn the_rise_starts_from_the_scoop_frame_of_a_mount_that_is_not_its_own_inverse() {
        let (mut routine, _) = buried(0.07);
        crate::compile::test_routines::offset_mount(&mut routine.tool);
        let trajectory = crate::compile::compile(&routine).expect("compiles");
        let below = Translation3::from(Vector3::new(0.0, 0.0, -0.07)) * trajectory.samples[0].pose;
        let q = ur5e::nearest(&routine.tool.flange_pose(&below), &routine.cell.home).expect("reachable");
        let line = rise(&q, &routine.tool, &routine.cell, 0.05).expect("rises");
        let (first, _) = line.first().expect("a rise");
        assert!((first.translation.vector - below.translation.vector).norm() < 1e-3);
        assert!(first.rotation.angle_to(&below.rotation) < 1e-9);
    }

    #[test]
    fn a_scoop_above_the_clearance_height_does_not_rise() {
        let routine = stdlib_paper_routine();
        let home = routine.cell.home;
        assert_eq!(rise_needed(&home, &routine.tool, &routine.cell), 0.0);
        assert!(
            rise(&home, &routine.tool, &routine.cell, 0.05)
                .expect("plans")
                .is_empty()
        );
    }

    #[test]
    fn the_move_home_rises_first_and_ends_on_the_cells_home_joints_clear_of_the_box() {
        let (routine, q) = buried(0.05);
        let homing = home(&q, &routine.tool, &routine.cell, 0.05, 0.5).expect("plans");
        assert!(!homing.rise.is_empty());
        assert_eq!(homing.joint_move.last(), Some(&routine.cell.home));
        // The joint move starts where the rise ended: at the clearance height.
        let top = homing.rise.last().expect("a rise");
        assert!(rise_needed(top, &routine.tool, &routine.cell) < AT_HEIGHT);
        assert_eq!(
            homing.targets().len(),
            homing.rise.len() + homing.joint_move.len()
        );
    }

    #[test]
    fn a_home_inside_the_box_is_refused_before_anything_moves() {
        let (mut routine, q) = buried(0.05);
        routine.cell.home = q;
        let refused = home(&q, &routine.tool, &routine.cell, 0.05, 0.5);
        assert!(
            matches!(refused, Err(MotionError::SweepsThroughBox { motion: "home", .. })),
            "{refused:?}"
        );
        assert!(matches!(
            home(&q, &routine.tool, &routine.cell, 0.0, 0.5),
            Err(MotionError::Settings(_))
        ));
    }
}
