//! The end of the cycle in the compiler (checked routine → sampled trajectory): the scoop
//! rotation about the tool's pivot, then the vertical lift.
//!
//! The rotation turns the scoop about its pivot — a scoop-frame point whose world position is
//! held at its value at t2 — from the attitude at t2 to yaw θ_base, pitch −β, roll 0. The three
//! Euler angles move linearly in one shared rest-to-rest time scaling σ(τ) ∈ [0, 1]: a trapezoid
//! over the largest of the three angle changes at `scoop.rate` with the cell's angular
//! acceleration, so no angle changes faster than `rate`. Every modifier's offset at t2 (swivel,
//! twist, user primitives, including a translation) unwinds as offset(t2)·(1 − σ). Then the
//! edge rises vertically at `scoop.speed`, rest to rest, until it is `scoop.lift` above p.

use super::error::CompileError;
use super::modifier::Offset;
use super::pds::lerp;
use super::profile::SpeedProfile;
use crate::geometry::{Pose, rotation_ypr};
use crate::routine::Routine;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The rotation from the attitude at t2 to the closed attitude about the fixed pivot.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ScoopRotation {
    heading: f64,
    /// Pitch at t2, path and modifiers together, and −β.
    start_pitch: f64,
    close_pitch: f64,
    /// The modifiers' summed offset at t2; its pitch is already in `start_pitch`.
    unwind: Offset,
    pivot_local: Vector3<f64>,
    pivot_world: Vector3<f64>,
    /// σ·Δ in radians of the largest angle change Δ.
    profile: SpeedProfile,
}

impl ScoopRotation {
    /// `edge` is the primitive's edge position at t2 (before any modifier translation),
    /// `path_pitch` the path's pitch there and `offset` the modifiers' summed offset at t2.
    pub(super) fn new(
        routine: &Routine,
        edge: &Vector3<f64>,
        path_pitch: f64,
        offset: Offset,
    ) -> Result<Self, CompileError> {
        let heading = routine.start.heading;
        let start_pitch = path_pitch + offset.pitch;
        let close_pitch = -routine.scoop.close;
        let start_rotation = rotation_ypr(heading + offset.yaw, start_pitch, offset.roll);
        let pivot_local = routine.tool.pivot;
        let largest_change = offset
            .yaw
            .abs()
            .max((close_pitch - start_pitch).abs())
            .max(offset.roll.abs());
        let profile = SpeedProfile::rest_to_rest(
            "scoop rotation",
            largest_change,
            routine.scoop.rate,
            routine.cell.angular_accel,
        )?;
        Ok(ScoopRotation {
            heading,
            start_pitch,
            close_pitch,
            unwind: offset,
            pivot_local,
            pivot_world: edge + start_rotation * pivot_local,
            profile,
        })
    }

    pub(super) fn periods(&self) -> usize {
        self.profile.periods()
    }

    /// σ after `k` periods: 0 at t2, exactly 1 at t3.
    fn progress(&self, k: usize) -> f64 {
        let length = self.profile.length();
        if length > 0.0 {
            self.profile.distance_at(k) / length
        } else {
            1.0
        }
    }

    /// The tool pose `k` periods after t2.
    pub(super) fn at(&self, k: usize) -> Pose {
        let sigma = self.progress(k);
        let remaining = 1.0 - sigma;
        let offset = self.unwind * remaining;
        let pitch = self.start_pitch * remaining + self.close_pitch * sigma;
        let rotation: UnitQuaternion<f64> = rotation_ypr(self.heading + offset.yaw, pitch, offset.roll);
        let edge = self.pivot_world - rotation * self.pivot_local + rotation * offset.translation;
        Isometry3::from_parts(Translation3::from(edge), rotation)
    }

    /// The edge at t3, at the closed attitude.
    pub(super) fn end_edge(&self) -> Vector3<f64> {
        self.pivot_world - rotation_ypr(self.heading, self.close_pitch, 0.0) * self.pivot_local
    }

    pub(super) fn closed_attitude(&self) -> UnitQuaternion<f64> {
        rotation_ypr(self.heading, self.close_pitch, 0.0)
    }
}

/// The rotation alone must keep the edge below h above p: `highest` is the edge's highest
/// point during the rotation (world z, m).
pub(crate) fn check_rotation_height(routine: &Routine, highest: f64) -> Result<(), CompileError> {
    let entry_z = routine.start.entry.z;
    let lift = routine.scoop.lift;
    if highest.is_nan() || highest >= entry_z + lift {
        return Err(CompileError::RotationAboveLift {
            reached: highest - entry_z,
            lift,
        });
    }
    Ok(())
}

/// The vertical rise from the end of the rotation to h above p, at the closed attitude.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Lift {
    start: Vector3<f64>,
    end: Vector3<f64>,
    attitude: UnitQuaternion<f64>,
    profile: SpeedProfile,
}

impl Lift {
    /// From the end of `rotation`; an error if the rotation already ends at the lift height.
    pub(super) fn new(routine: &Routine, rotation: &ScoopRotation) -> Result<Self, CompileError> {
        let start = rotation.end_edge();
        check_rotation_height(routine, start.z)?;
        let target = routine.start.entry.z + routine.scoop.lift;
        let profile = SpeedProfile::rest_to_rest(
            "lift",
            target - start.z,
            routine.scoop.speed,
            routine.cell.linear_accel,
        )?;
        Ok(Lift {
            start,
            end: Vector3::new(start.x, start.y, target),
            attitude: rotation.closed_attitude(),
            profile,
        })
    }

    pub(super) fn periods(&self) -> usize {
        self.profile.periods()
    }

    /// The pose `k` periods after t3; exactly h above p at the end.
    pub(super) fn at(&self, k: usize) -> Pose {
        let length = self.profile.length();
        let f = if length > 0.0 {
            self.profile.distance_at(k) / length
        } else {
            1.0
        };
        Isometry3::from_parts(Translation3::from(lerp(&self.start, &self.end, f)), self.attitude)
    }
}
