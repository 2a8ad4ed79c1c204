//! The approach to a routine's entry point on the robot, planned before anything moves
//! and checked like the routine itself: from wherever the arm is, a straight rise to the cell's
//! clearance height if the scoop is below it ([`super::retract::rise`]), a joint move to a hover
//! pose a few centimetres above the entry (on the IK branch preflight proved, nearest the
//! current joints), then a slow straight descent to the entry. All are sampled at the control
//! period ([`super::motion`]), so the robot path streams them through the same servo program as
//! the routine.

use super::motion::{self, MotionError};
use super::retract;
use crate::geometry::Pose;
use crate::robot::ur5e::{self, Branch, Joints};
use crate::routine::{Cell, Tool};
use nalgebra::{Translation3, Vector3};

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
    /// Peak speed of the rise to the clearance height, when the arm starts below it (m/s).
    pub rise_speed_m_s: f64,
}

/// The planned approach, one sample per control period.
#[derive(Debug, Clone)]
pub struct Approach {
    /// The scoop-frame pose above the entry.
    pub hover: Pose,
    /// Joints of the straight rise from the current ones (excluded) to the clearance height;
    /// empty when the scoop starts above it.
    pub rise: Vec<Joints>,
    /// Joints from the top of the rise (excluded) to the hover joints (included).
    pub joint_move: Vec<Joints>,
    /// Scoop poses and joints from the hover (excluded) to the entry (included).
    pub descent: Vec<(Pose, Joints)>,
}

impl Approach {
    /// Joints at the hover pose (where the bias is measured).
    pub fn hover_joints(&self, current: &Joints) -> Joints {
        self.joint_move
            .last()
            .or(self.rise.last())
            .copied()
            .unwrap_or(*current)
    }

    /// The rise and the joint move, in the order they are streamed.
    pub fn to_hover(&self) -> Vec<Joints> {
        self.rise.iter().chain(&self.joint_move).copied().collect()
    }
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
) -> Result<Approach, MotionError> {
    if !motion::positive(&[
        settings.hover_height_m,
        settings.joint_speed_rad_s,
        settings.descent_speed_m_s,
        settings.rise_speed_m_s,
    ]) {
        return Err(MotionError::Settings(format!("{settings:?}")));
    }
    let rise = retract::rise_joints(current, tool, cell, settings.rise_speed_m_s)?;
    let top = rise.last().copied().unwrap_or(*current);
    let height = settings.hover_height_m;
    let hover = Translation3::from(Vector3::new(0.0, 0.0, height)) * entry;
    let branch = Branch::of(entry_joints);
    let hover_joints = ur5e::inverse_on_branch(&tool.flange_pose(&hover), branch)
        .and_then(|q| ur5e::unwrap_near(&q, &top))
        .ok_or(MotionError::Unreachable {
            what: format!("the hover pose {:.0} cm above the entry point", height * 100.0),
        })?;
    let joint_move = motion::joint_move(&top, &hover_joints, settings.joint_speed_rad_s);
    for q in &joint_move {
        motion::check_joint_limits(q, cell, "approach")?;
        motion::check_clearance(q, tool, cell, "to the hover pose")?;
    }
    let descent = motion::straight_line(
        &hover,
        entry,
        &hover_joints,
        tool,
        settings.descent_speed_m_s,
        "descent to the entry point",
    )?;
    for (_, q) in &descent {
        motion::check_joint_limits(q, cell, "approach")?;
    }
    let last = descent.last().map_or(hover_joints, |(_, q)| *q);
    if ur5e::joint_distance(&last, entry_joints) > ENTRY_MATCH {
        return Err(MotionError::LeavesBranch {
            motion: "descent to the entry point",
            z: entry.translation.vector.z,
        });
    }
    Ok(Approach {
        hover,
        rise,
        joint_move,
        descent,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::compile::test_routines::stdlib_paper_routine;
    use crate::robot::preflight::{HOME, preflight};
    use crate::robot::ur5e::forward;
    use crate::trajectory::DT;

    const SETTINGS: ApproachSettings = ApproachSettings {
        hover_height_m: 0.05,
        joint_speed_rad_s: 0.5,
        descent_speed_m_s: 0.02,
        rise_speed_m_s: 0.05,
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
    fn an_approach_from_below_the_surface_rises_straight_up_before_its_joint_move() {
        let (routine, entry, entry_joints) = entry();
        // Start with the scoop 2 cm below the entry, in the terrain: a joint move from there
        // would sweep through the box.
        let lowered = {
            let below = Translation3::from(Vector3::new(0.0, 0.0, -0.02)) * entry;
            ur5e::nearest(&routine.tool.flange_pose(&below), &entry_joints).expect("reachable")
        };
        let approach = plan(
            &lowered,
            &entry,
            &entry_joints,
            &routine.tool,
            &routine.cell,
            &SETTINGS,
        )
        .expect("plans, rising first");
        let top = approach.rise.last().expect("a rise");
        assert!(retract::rise_needed(top, &routine.tool, &routine.cell) < 1e-9);
        // The joint move starts from the top of the rise, and the streamed order is rise first.
        let streamed = approach.to_hover();
        assert_eq!(streamed.len(), approach.rise.len() + approach.joint_move.len());
        assert_eq!(streamed[approach.rise.len() - 1], *top);
        let first_step = ur5e::joint_distance(&approach.joint_move[0], top) / DT;
        assert!(
            first_step < 1e-3,
            "the joint move starts at rest at the top: {first_step}"
        );
        // From HOME, above the clearance height, nothing rises.
        let (_, _, _, from_home) = planned();
        assert!(from_home.rise.is_empty());
    }

    #[test]
    fn a_joint_move_that_dips_into_the_box_is_refused() {
        let (mut routine, entry, entry_joints) = entry();
        // No clearance to rise to: the joint move starts on the surface itself.
        routine.cell.clearance = 1e-6;
        let on_surface = ur5e::nearest(&routine.tool.flange_pose(&entry), &entry_joints).expect("reachable");
        let refused = plan(
            &on_surface,
            &entry,
            &entry_joints,
            &routine.tool,
            &routine.cell,
            &SETTINGS,
        );
        assert!(
            matches!(refused, Err(MotionError::SweepsThroughBox { .. })),
            "{refused:?}"
        );
    }
}
