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

#[cfg(test)]
mod tests {
    use super::*;

    fn lab_guard() -> Guard {
        Guard {
            max_speed: 1.0,
            max_rate: std::f64::consts::TAU,
            floor_z: -0.3,
        }
    }

    fn at(x: f64, z: f64, yaw: f64) -> Pose {
        crate::geometry::pose(nalgebra::Vector3::new(x, 0.0, z), yaw, 0.0, 0.0)
    }

    /// Each bound holds up to and at its value and trips beyond it; a non-finite pose trips
    /// whichever part is not finite.
    #[test]
    fn the_guard_passes_steps_up_to_its_bounds_and_refuses_beyond() {
        let guard = lab_guard();
        let start = at(0.0, -0.2, 0.0);
        let dt = 0.002;
        assert_eq!(
            guard.check(&start, &at(0.002, -0.2, 0.0), dt),
            Ok(()),
            "exactly 1 m/s"
        );
        assert!(matches!(
            guard.check(&start, &at(0.0021, -0.2, 0.0), dt),
            Err(Trip::Speed { speed, .. }) if (speed - 1.05).abs() < 1e-9
        ));
        let turn = std::f64::consts::TAU * dt;
        assert_eq!(guard.check(&start, &at(0.0, -0.2, 0.99 * turn), dt), Ok(()));
        assert!(matches!(
            guard.check(&start, &at(0.0, -0.2, 1.01 * turn), dt),
            Err(Trip::Rate { rate, .. }) if (rate - 1.01 * std::f64::consts::TAU).abs() < 1e-6
        ));
        let low = at(0.0, -0.3, 0.0);
        assert_eq!(guard.check(&low, &low, dt), Ok(()), "on the floor itself");
        let below = at(0.0, -0.3001, 0.0);
        assert!(matches!(guard.check(&below, &below, dt), Err(Trip::Floor { .. })));
        let mut nan_position = start;
        nan_position.translation.vector.x = f64::NAN;
        assert_eq!(guard.check(&start, &nan_position, dt), Err(Trip::NotFinite));
        let nan_rotation = Pose::from_parts(
            start.translation,
            nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(f64::NAN, 0.0, 0.0, 0.0)),
        );
        assert_eq!(guard.check(&start, &nan_rotation, dt), Err(Trip::NotFinite));
    }

    /// Each refusal says what it measured and the bound it broke, in SI units.
    #[test]
    fn a_trip_names_the_quantity_and_both_values() {
        let speed = Trip::Speed {
            speed: 1.25,
            limit: 1.0,
        }
        .to_string();
        assert!(
            speed.contains("tool speed of 1.250 m/s") && speed.contains("1.000 m/s"),
            "{speed}"
        );
        let rate = Trip::Rate {
            rate: 7.0,
            limit: std::f64::consts::TAU,
        }
        .to_string();
        assert!(rate.contains("attitude rate of 7.000 rad/s"), "{rate}");
        let floor = Trip::Floor {
            z: -0.35,
            floor: -0.3,
        }
        .to_string();
        assert!(
            floor.contains("z = -0.350 m") && floor.contains("-0.300 m"),
            "{floor}"
        );
        assert!(Trip::NotFinite.to_string().contains("non-finite"));
    }
}
