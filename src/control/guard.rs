//! The last step of every tick: a command that is not finite, leaves the cell through its floor,
//! or jumps faster than the arm may move is not sent; the loop holds the last good pose instead
//! and reports why. It is the controller's own sanity check, independent of the robot's safety
//! system and of the terrain.

use crate::geometry::{Pose, diff};
use crate::routine::Cell;
use std::fmt;

/// Bounds on one commanded step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guard {
    /// Largest tool speed a command may imply (m/s).
    pub max_speed: f64,
    /// Largest attitude rate (rad/s).
    pub max_rate: f64,
    /// Lowest height the cutting edge may be commanded to: the bottom of the terrain box (m).
    pub floor_z: f64,
}

/// Why a command was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Trip {
    NotFinite,
    Speed { speed: f64, limit: f64 },
    Rate { rate: f64, limit: f64 },
    Floor { z: f64, floor: f64 },
}

impl fmt::Display for Trip {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Trip::NotFinite => f.write_str("the controller produced a non-finite pose"),
            Trip::Speed { speed, limit } => write!(
                f,
                "the command implies a tool speed of {speed:.3} m/s, above the guard's {limit:.3} m/s"
            ),
            Trip::Rate { rate, limit } => write!(
                f,
                "the command implies an attitude rate of {rate:.3} rad/s, above the guard's {limit:.3} rad/s"
            ),
            Trip::Floor { z, floor } => write!(
                f,
                "the command would put the cutting edge at z = {z:.3} m, below the box floor at {floor:.3} m"
            ),
        }
    }
}

impl Guard {
    /// Bounds no legitimate command comes near — 1 m/s (the UR5e's typical top TCP speed) and
    /// 2π rad/s (twice its wrist joint speed) — and the cell's floor. Joint speeds themselves
    /// are preflight's and the arm's to check; the guard catches a controller gone wrong.
    pub fn for_cell(cell: &Cell) -> Guard {
        Guard {
            max_speed: 1.0,
            max_rate: std::f64::consts::TAU,
            floor_z: cell.box_min.z,
        }
    }

    /// Checks the step from the last commanded pose to the next one over `dt`.
    pub fn check(&self, last: &Pose, next: &Pose, dt: f64) -> Result<(), Trip> {
        let finite = next.translation.vector.iter().all(|v| v.is_finite())
            && next.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            return Err(Trip::NotFinite);
        }
        let step = diff(next, last);
        let speed = step.fixed_rows::<3>(0).norm() / dt;
        if speed > self.max_speed {
            return Err(Trip::Speed {
                speed,
                limit: self.max_speed,
            });
        }
        let rate = step.fixed_rows::<3>(3).norm() / dt;
        if rate > self.max_rate {
            return Err(Trip::Rate {
                rate,
                limit: self.max_rate,
            });
        }
        let z = next.translation.vector.z;
        if z < self.floor_z {
            return Err(Trip::Floor {
                z,
                floor: self.floor_z,
            });
        }
        Ok(())
    }
}
