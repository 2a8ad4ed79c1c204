//! The simulated UR5e arm: kinematic (the commanded tool pose is followed exactly), with IK each
//! tick on the continuous branch it started on. A command the arm cannot follow — out of reach,
//! a branch switch, a joint beyond its position or speed limit — is an error naming the tick and
//! the joint, never a silent clamp; the simulator turns a joint's limit into the protective stop
//! a UR5e's safety system makes of it ([`super::sim`]).

use crate::geometry::Pose;
use crate::robot::ur5e::{self, Joints};
use crate::routine::{Cell, Tool};
use crate::trajectory::DT;
use thiserror::Error;

/// Largest joint step per period that is still the same branch (as in preflight).
const BRANCH_JUMP: f64 = 0.5;
/// Relative slack on the joint speed limit (preflight uses the same).
const SPEED_SLACK: f64 = 1e-6;

#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum ArmError {
    #[error("tick {tick}: the arm cannot reach the commanded pose (flange at ({x:.3}, {y:.3}, {z:.3}) m)")]
    Unreachable { tick: u64, x: f64, y: f64, z: f64 },
    #[error("tick {tick}: joint {joint} would jump by {jump:.3} rad in one period (IK branch switch)")]
    BranchSwitch { tick: u64, joint: usize, jump: f64 },
    #[error("tick {tick}: joint {joint} at {value:.3} rad, beyond its limit of ±{limit:.3} rad")]
    JointLimit {
        tick: u64,
        joint: usize,
        value: f64,
        limit: f64,
    },
    #[error("tick {tick}: joint {joint} at {speed:.3} rad/s, beyond its limit of {limit:.3} rad/s")]
    JointSpeed {
        tick: u64,
        joint: usize,
        speed: f64,
        limit: f64,
    },
}

/// The arm's joint state and the limits it enforces.
#[derive(Debug, Clone)]
pub struct Arm {
    pub tool: Tool,
    joint_limit: f64,
    joint_speed: f64,
    pub joints: Joints,
    pub joint_velocity: Joints,
    /// The IK branch of `branch_of`: a solution found on the branch is on it (the solver tags
    /// it so), which saves the five sines and cosines of [`ur5e::Branch::of`] a tick.
    branch: ur5e::Branch,
    branch_of: Joints,
}

impl Arm {
    pub fn new(tool: &Tool, cell: &Cell) -> Arm {
        Arm {
            tool: tool.clone(),
            joint_limit: cell.joint_limit,
            joint_speed: cell.joint_speed,
            joints: [0.0; 6],
            joint_velocity: [0.0; 6],
            branch: ur5e::Branch::of(&[0.0; 6]),
            branch_of: [0.0; 6],
        }
    }

    /// The branch the arm is on (cached for the joints it was last computed for).
    fn branch(&mut self) -> ur5e::Branch {
        if self.branch_of != self.joints {
            self.branch = ur5e::Branch::of(&self.joints);
            self.branch_of = self.joints;
        }
        self.branch
    }

    /// The fastest a joint may turn (rad/s, the cell's).
    pub fn joint_speed(&self) -> f64 {
        self.joint_speed
    }

    /// Places the arm at `joints`, at rest.
    pub fn place(&mut self, joints: &Joints) {
        self.joints = *joints;
        self.joint_velocity = [0.0; 6];
    }

    /// Moves the arm so the scoop frame is at `pose`, one period after the last move.
    pub fn follow(&mut self, pose: &Pose, tick: u64) -> Result<(), ArmError> {
        let flange = self.tool.flange_pose(pose);
        let previous = self.joints;
        let branch = self.branch();
        let on_branch = ur5e::inverse_on_branch(&flange, branch)
            .and_then(|q| ur5e::unwrap_near(&q, &previous))
            .filter(|q| ur5e::joint_distance(q, &previous) < BRANCH_JUMP);
        let kept_branch = on_branch.is_some();
        let q = on_branch.or_else(|| ur5e::nearest(&flange, &previous));
        let Some(q) = q else {
            let p = flange.translation.vector;
            return Err(ArmError::Unreachable {
                tick,
                x: p.x,
                y: p.y,
                z: p.z,
            });
        };
        let mut velocity = [0.0; 6];
        for joint in 0..6 {
            let step = q[joint] - previous[joint];
            if step.abs() > BRANCH_JUMP {
                return Err(ArmError::BranchSwitch {
                    tick,
                    joint: joint + 1,
                    jump: step.abs(),
                });
            }
            if q[joint].abs() > self.joint_limit {
                return Err(ArmError::JointLimit {
                    tick,
                    joint: joint + 1,
                    value: q[joint],
                    limit: self.joint_limit,
                });
            }
            velocity[joint] = step / DT;
            if velocity[joint].abs() > self.joint_speed * (1.0 + SPEED_SLACK) {
                return Err(ArmError::JointSpeed {
                    tick,
                    joint: joint + 1,
                    speed: velocity[joint].abs(),
                    limit: self.joint_speed,
                });
            }
        }
        self.joints = q;
        self.joint_velocity = velocity;
        if kept_branch {
            self.branch_of = q;
        }
        Ok(())
    }

    /// Halts: joints stay, velocities drop to zero.
    pub fn halt(&mut self) {
        self.joint_velocity = [0.0; 6];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::test_routines::stdlib_equipment;
    use crate::robot::preflight::HOME;

    /// The scoop pose that puts the flange where joints `q` put it.
    fn scoop_at(tool: &Tool, q: &Joints) -> Pose {
        ur5e::forward(q) * tool.flange.inverse()
    }

    /// Turns wrist 3 by `speed` (rad/s) for one period from `HOME`.
    fn wrist_turn(speed: f64) -> (Arm, Result<(), ArmError>) {
        let (cell, tool) = stdlib_equipment();
        let mut arm = Arm::new(&tool, &cell);
        arm.place(&HOME);
        let mut q = HOME;
        q[5] += speed * DT;
        let result = arm.follow(&scoop_at(&tool, &q), 1);
        (arm, result)
    }

    /// The speed limit is the cell's, to within its 1e-6 slack: at it and 0.1 % under it the arm
    /// follows, 0.1 % over it the command is refused and the arm stays.
    #[test]
    fn the_speed_limit_is_the_cells_to_a_part_in_a_thousand() {
        let limit = stdlib_equipment().0.joint_speed;
        let (arm, under) = wrist_turn(0.999 * limit);
        assert_eq!(under, Ok(()));
        assert!(
            (arm.joint_velocity[5] - 0.999 * limit).abs() < 1e-6 * limit,
            "{:?}",
            arm.joint_velocity
        );
        // Exactly at the limit is allowed: the slack absorbs the IK's rounding, as preflight's
        // does, so a plan preflight passed at the limit runs.
        assert_eq!(wrist_turn(limit).1, Ok(()));
        let (arm, over) = wrist_turn(1.001 * limit);
        match over {
            Err(ArmError::JointSpeed { joint: 6, speed, .. }) => assert!(speed > limit),
            other => panic!("expected wrist 3's speed limit, got {other:?}"),
        }
        assert_eq!(arm.joints, HOME, "a refused command leaves the arm where it was");
    }

    /// The branch the arm follows is the branch of its joints: kept across its own moves, and
    /// found again when it is placed elsewhere (here with the wrist flipped).
    #[test]
    fn the_branch_followed_is_the_branch_of_the_joints() {
        let (mut arm, result) = wrist_turn(1.0);
        assert_eq!(result, Ok(()));
        assert_eq!(arm.branch(), ur5e::Branch::of(&arm.joints));
        let mut flipped = HOME;
        flipped[4] = -flipped[4];
        assert_ne!(ur5e::Branch::of(&flipped), ur5e::Branch::of(&HOME));
        arm.place(&flipped);
        assert_eq!(arm.branch(), ur5e::Branch::of(&flipped));
    }
}
