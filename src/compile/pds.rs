//! The paper's penetrate–drag path, the geometry at the start of the compiler (checked
//! routine → sampled trajectory): the entry point p, the end of penetration p_ds at depth d, the
//! end of the drag p_de, and the plain-PDS motion through them — a straight penetration that
//! comes to rest at the corner p_ds, then a straight drag, each rest to rest.

use super::cutting::PathPoint;
use super::error::CompileError;
use super::profile::SpeedProfile;
use crate::routine::Routine;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The corners of the PDS path (world frame, m) and its two directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdsPoints {
    /// p: where the cutting edge meets the surface.
    pub p: Vector3<f64>,
    /// p_ds = p + (d / sin(π − α))·u: end of penetration, depth d below p.
    pub p_ds: Vector3<f64>,
    /// p_de = p_ds + l·ĥ: end of the drag (= p_ds without a drag).
    pub p_de: Vector3<f64>,
    /// ĥ = (cos θ_base, sin θ_base, 0).
    pub heading_vector: Vector3<f64>,
    /// u = cos(π − α)·ĥ − sin(π − α)·ẑ: forward and down at π − α below horizontal.
    pub penetration_direction: Vector3<f64>,
}

impl PdsPoints {
    /// |p_ds − p|, the penetration's length.
    pub fn penetration_length(&self) -> f64 {
        (self.p_ds - self.p).norm()
    }
}

/// The PDS corners of a routine (the paper's eq. 1).
pub fn entry_points(routine: &Routine) -> PdsPoints {
    let p = routine.start.entry;
    let heading = routine.start.heading;
    let heading_vector = Vector3::new(heading.cos(), heading.sin(), 0.0);
    let below_horizontal = PI - routine.penetrate.attack;
    let penetration_direction =
        heading_vector * below_horizontal.cos() - Vector3::z() * below_horizontal.sin();
    let p_ds = p + penetration_direction * (routine.penetrate.depth / below_horizontal.sin());
    let drag_length = routine.drag.map_or(0.0, |drag| drag.length);
    let p_de = p_ds + heading_vector * drag_length;
    PdsPoints {
        p,
        p_ds,
        p_de,
        heading_vector,
        penetration_direction,
    }
}

/// `a` at f = 0, `b` at f = 1, both exactly.
pub(crate) fn lerp(a: &Vector3<f64>, b: &Vector3<f64>, f: f64) -> Vector3<f64> {
    a * (1.0 - f) + b * f
}

/// Plain PDS (no dive): penetration p → p_ds, at rest at the corner, then drag p_ds → p_de.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PdsMotion {
    points: PdsPoints,
    /// π − α, held through penetration and drag.
    pitch: f64,
    penetration: SpeedProfile,
    drag: SpeedProfile,
}

impl PdsMotion {
    pub(crate) fn new(routine: &Routine, points: PdsPoints) -> Result<Self, CompileError> {
        let accel = routine.cell.linear_accel;
        let penetration = SpeedProfile::rest_to_rest(
            "penetration",
            points.penetration_length(),
            routine.penetrate.speed,
            accel,
        )?;
        let drag = match routine.drag {
            Some(drag) => SpeedProfile::rest_to_rest("drag", drag.length, drag.speed, accel)?,
            None => SpeedProfile::still(),
        };
        Ok(PdsMotion {
            points,
            pitch: PI - routine.penetrate.attack,
            penetration,
            drag,
        })
    }

    /// Index of the first drag sample (the one at rest at p_ds).
    pub(crate) fn drag_start(&self) -> usize {
        self.penetration.periods()
    }

    /// Index of the last sample (at p_de).
    pub(crate) fn end(&self) -> usize {
        self.penetration.periods() + self.drag.periods()
    }

    pub(crate) fn at(&self, k: usize) -> PathPoint {
        let n1 = self.penetration.periods();
        let position = if k <= n1 {
            let f = fraction(self.penetration.distance_at(k), self.penetration.length());
            lerp(&self.points.p, &self.points.p_ds, f)
        } else {
            let f = fraction(self.drag.distance_at(k - n1), self.drag.length());
            lerp(&self.points.p_ds, &self.points.p_de, f)
        };
        PathPoint {
            position,
            pitch: self.pitch,
        }
    }
}

fn fraction(distance: f64, length: f64) -> f64 {
    if length > 0.0 { distance / length } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::test_routines::paper_routine;

    /// p_ds lies d below p along u, and p_de l further along ĥ (paper geometry).
    #[test]
    fn corners_of_the_paper_path() {
        let points = entry_points(&paper_routine());
        let p = Vector3::new(0.62, 0.0, -0.10);
        assert_eq!(points.p, p);
        assert!((points.p_ds.z - (p.z - 0.07)).abs() < 1e-15);
        // Heading 180°: forward is −x; 0.07 / tan 30° = 0.1212 m forward.
        assert!((points.p_ds.x - (0.62 - 0.07 / (PI / 6.0).tan())).abs() < 1e-12);
        assert!((points.penetration_length() - 0.14).abs() < 1e-12);
        assert!((points.p_de - points.p_ds - points.heading_vector * 0.25).norm() < 1e-15);
        assert!((points.penetration_direction.norm() - 1.0).abs() < 1e-15);
    }
}
