//! Hidden rigid obstacles: a buried stone (a sphere) and a bedrock plane. Contact is a stiff
//! penalty per element: every element (and edge sample) inside an obstacle is pushed out along
//! the obstacle's outward normal, plus Coulomb friction against its sliding. A stone is bedded
//! in soil: the soil under it yields, a spring in series with the tool's own contact stiffness
//! (Winkler bedding; Bowles' subgrade moduli for loose sand, 4.8–16 MN/m³, over the stone's
//! section). Friction is an elastic–plastic (Dahl) stick that slides at 1 mm of tangential
//! travel, so a contact that stalls keeps its friction instead of switching it with the
//! tick's velocity.
//!
//! **Stiffness distribution.** The spec's stiffness is the whole tool's (scoop, wrist and sensor
//! compliance in series), so the total normal force is `k × (deepest penetration)` whether one
//! corner or the whole flat bottom touches, and it is shared among the touching elements in
//! proportion to their penetration: a flat contact then has effective stiffness exactly k, and the
//! force is continuous and monotone in penetration.
//!
//! **Stability.** The arm is kinematic but the controller integrates M ẍ = … + f explicitly at
//! dt = 2 ms with M = 1 kg: contact stiffness above about 5·10⁵ N/m makes ω·dt = √(k/M)·dt > 2 and
//! the loop unstable. The stdlib scenes use 2·10⁵ N/m.

use crate::terrain::spec::{Bedrock, Rock};
use nalgebra::Vector3;

/// Tangential travel (m) over which contact friction builds to its sliding value.
pub const STICK_TRAVEL: f64 = 1e-3;

/// Slack on [`Obstacle::may_touch`] (m): far above rounding, far below a step's travel.
const TOUCH_MARGIN: f64 = 1e-3;

/// One obstacle's outward normal and penetration at a point, if the point is inside it.
#[derive(Debug, Clone, Copy)]
pub enum Obstacle {
    Rock(Rock),
    /// A plane with an upward unit normal through `point`, limited to the box footprint.
    Bedrock {
        point: Vector3<f64>,
        normal: Vector3<f64>,
        stiffness: f64,
        friction: f64,
        footprint_min: [f64; 2],
        footprint_max: [f64; 2],
    },
}

impl Obstacle {
    /// The bedrock plane through `from` and `to` (x, z), across the whole width; `None` when the
    /// two points coincide.
    pub fn bedrock(bedrock: &Bedrock, footprint_min: [f64; 2], footprint_max: [f64; 2]) -> Option<Self> {
        let dx = bedrock.to.x - bedrock.from.x;
        let dz = bedrock.to.y - bedrock.from.y;
        let length = (dx * dx + dz * dz).sqrt();
        if !(length > 1e-9) {
            return None;
        }
        // Perpendicular to (dx, 0, dz), pointing up.
        let mut normal = Vector3::new(-dz, 0.0, dx) / length;
        if normal.z < 0.0 {
            normal = -normal;
        }
        Some(Self::Bedrock {
            point: Vector3::new(bedrock.from.x, 0.0, bedrock.from.y),
            normal,
            stiffness: bedrock.stiffness,
            friction: bedrock.friction,
            footprint_min,
            footprint_max,
        })
    }

    /// The contact's stiffness (N/m): the tool's in series with a stone's bedding.
    pub fn stiffness(&self) -> f64 {
        match self {
            Obstacle::Rock(rock) => 1.0 / (1.0 / rock.stiffness + 1.0 / rock.bedding),
            Obstacle::Bedrock { stiffness, .. } => *stiffness,
        }
    }

    /// The steel–rock friction coefficient.
    pub fn friction(&self) -> f64 {
        match self {
            Obstacle::Rock(rock) => rock.friction,
            Obstacle::Bedrock { friction, .. } => *friction,
        }
    }

    /// Whether any point within `radius` of `centre` can be inside the obstacle: the scoop's
    /// bounding sphere, so a step far from the obstacle skips the per-point tests (which would
    /// all find nothing). Conservative by a millimetre (`TOUCH_MARGIN`).
    #[inline]
    pub fn may_touch(&self, centre: &Vector3<f64>, radius: f64) -> bool {
        let reach = radius + TOUCH_MARGIN;
        match self {
            Obstacle::Rock(rock) => (centre - rock.center).norm_squared() < (rock.radius + reach).powi(2),
            Obstacle::Bedrock { point, normal, .. } => (centre - point).dot(normal) < reach,
        }
    }

    /// (penetration depth > 0, outward unit normal) when `p` is inside the obstacle.
    #[inline]
    pub fn penetration(&self, p: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
        match self {
            Obstacle::Rock(rock) => {
                let offset = p - rock.center;
                let d2 = offset.norm_squared();
                if d2 >= rock.radius * rock.radius {
                    return None;
                }
                let distance = d2.sqrt();
                let normal = if distance > 1e-12 {
                    offset / distance
                } else {
                    Vector3::z()
                };
                Some((rock.radius - distance, normal))
            }
            Obstacle::Bedrock {
                point,
                normal,
                footprint_min,
                footprint_max,
                ..
            } => {
                let inside = p.x >= footprint_min[0]
                    && p.x <= footprint_max[0]
                    && p.y >= footprint_min[1]
                    && p.y <= footprint_max[1];
                let signed = (p - point).dot(normal);
                (inside && signed < 0.0).then_some((-signed, *normal))
            }
        }
    }
}

/// Accumulates one obstacle's contact over the elements of a step, then scales it so the normal
/// force is k × (deepest penetration).
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactSum {
    deepest: f64,
    total_penetration: f64,
    normal_force: Vector3<f64>,
    normal_torque: Vector3<f64>,
    /// Penetration-weighted sums of the lever arms and of this step's displacements.
    arm: Vector3<f64>,
    slip: Vector3<f64>,
}

impl ContactSum {
    /// Adds an element at lever arm `arm` (from the TCP) that moved by `displacement` this step.
    #[inline]
    pub fn add(
        &mut self,
        penetration: f64,
        normal: &Vector3<f64>,
        arm: &Vector3<f64>,
        displacement: &Vector3<f64>,
    ) {
        self.deepest = self.deepest.max(penetration);
        self.total_penetration += penetration;
        let push = normal * penetration;
        self.normal_force += push;
        self.normal_torque += arm.cross(&push);
        self.arm += arm * penetration;
        self.slip += displacement * penetration;
    }

    /// The wrench [f; τ] (N, N·m about the TCP) for contact stiffness `stiffness` (N/m) and
    /// friction coefficient `friction`; `stick` is the contact's friction state (tangential
    /// travel, m), carried from step to step and reset when the contact ends.
    pub fn wrench(
        &self,
        stiffness: f64,
        friction: f64,
        stick: &mut Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        if !(self.total_penetration > 0.0) {
            *stick = Vector3::zeros();
            return (Vector3::zeros(), Vector3::zeros());
        }
        let scale = stiffness * self.deepest / self.total_penetration;
        let normal = self.normal_force * scale;
        let pressing = normal.norm();
        let mut force = normal;
        let mut torque = self.normal_torque * scale;
        if pressing > 1e-12 {
            let n = normal / pressing;
            let slip = self.slip / self.total_penetration;
            *stick += slip - n * n.dot(&slip);
            *stick -= n * n.dot(stick);
            let travel = stick.norm();
            if travel > STICK_TRAVEL {
                *stick *= STICK_TRAVEL / travel;
            }
            let drag = -*stick * (friction.max(0.0) * pressing / STICK_TRAVEL);
            force += drag;
            torque += (self.arm / self.total_penetration).cross(&drag);
        }
        (force, torque)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// A bedrock plane through (x, z) points `from` and `to` over the lab box's footprint.
    fn plane(from: (f64, f64), to: (f64, f64)) -> Obstacle {
        Obstacle::bedrock(
            &Bedrock {
                from: Vector2::new(from.0, from.1),
                to: Vector2::new(to.0, to.1),
                stiffness: 2e5,
                friction: 0.5,
            },
            [0.15, -0.45],
            [0.75, 0.45],
        )
        .expect("plane")
    }

    fn rock() -> Obstacle {
        Obstacle::Rock(Rock {
            center: Vector3::new(0.38, 0.0, -0.20),
            radius: 0.05,
            stiffness: 2e5,
            bedding: f64::INFINITY,
            friction: 0.5,
        })
    }

    /// Pressing into the rock's top: the force points out along the surface normal (up) and
    /// grows linearly with penetration at the given stiffness.
    #[test]
    fn rock_force_grows_with_penetration_along_the_normal() {
        let obstacle = rock();
        let mut previous = 0.0;
        for mm in 1..=5 {
            let p = Vector3::new(0.38, 0.0, -0.15 - mm as f64 * 1e-3);
            let (depth, normal) = obstacle.penetration(&p).expect("inside");
            let mut sum = ContactSum::default();
            sum.add(depth, &normal, &Vector3::zeros(), &Vector3::zeros());
            let (force, _) = sum.wrench(obstacle.stiffness(), obstacle.friction(), &mut Vector3::zeros());
            assert!(
                (force - Vector3::z() * 2e5 * mm as f64 * 1e-3).norm() < 1e-6,
                "{force}"
            );
            assert!(force.z > previous);
            previous = force.z;
        }
        assert!(obstacle.penetration(&Vector3::new(0.38, 0.0, -0.149)).is_none());
    }

    /// A flat contact of many elements at the same penetration has the tool's stiffness, not a
    /// multiple of it.
    #[test]
    fn flat_contact_has_the_given_stiffness() {
        let plane = plane((0.55, -0.18), (0.25, -0.18));
        let mut sum = ContactSum::default();
        for k in 0..24 {
            let p = Vector3::new(0.40 + 0.005 * k as f64, 0.0, -0.182);
            let (depth, normal) = plane.penetration(&p).expect("below the plane");
            sum.add(depth, &normal, &Vector3::zeros(), &Vector3::zeros());
        }
        let (force, _) = sum.wrench(plane.stiffness(), plane.friction(), &mut Vector3::zeros());
        assert!((force.z - 2e5 * 0.002).abs() < 1e-6, "{force}");
    }

    /// The stdlib's `slope_in_gravel` slope is 8 cm below the surface at x = 0.55 m and 3 cm below
    /// at 0.25 m; its normal tilts toward +x (up the slope is toward the robot).
    #[test]
    fn slope_geometry() {
        let plane = plane((0.55, -0.18), (0.25, -0.13));
        assert!(plane.penetration(&Vector3::new(0.25, 0.3, -0.131)).is_some());
        assert!(plane.penetration(&Vector3::new(0.25, 0.3, -0.129)).is_none());
        assert!(plane.penetration(&Vector3::new(0.55, 0.0, -0.179)).is_none());
        assert!(
            plane.penetration(&Vector3::new(0.80, 0.0, -0.5)).is_none(),
            "outside the box"
        );
        let Obstacle::Bedrock { normal, .. } = plane else {
            unreachable!()
        };
        assert!(normal.x > 0.0 && normal.z > 0.9);
    }

    /// Sliding along the rock builds friction against the sliding over 1 mm of travel, then
    /// holds μ times the normal force; a stalled contact keeps it.
    #[test]
    fn contact_friction_opposes_sliding_and_sticks() {
        let mut stick = Vector3::zeros();
        let step = |stick: &mut Vector3<f64>, dx: f64| {
            let mut sum = ContactSum::default();
            sum.add(
                0.001,
                &Vector3::z(),
                &Vector3::zeros(),
                &Vector3::new(dx, 0.0, 0.0),
            );
            sum.wrench(2e5, 0.5, stick).0
        };
        let half = step(&mut stick, -0.0005);
        assert!((half.x - 0.5 * 0.5 * 200.0).abs() < 1e-9 && (half.z - 200.0).abs() < 1e-9);
        let sliding = step(&mut stick, -0.003);
        assert!((sliding.x - 0.5 * 200.0).abs() < 1e-9, "{sliding}");
        let stalled = step(&mut stick, 0.0);
        assert_eq!(stalled, sliding, "a stalled contact keeps its friction");
    }

    /// A stone bedded in soft soil is a softer contact: the bedding in series with the tool.
    #[test]
    fn bedding_softens_the_contact() {
        let bedded = Obstacle::Rock(Rock {
            center: Vector3::new(0.38, 0.0, -0.20),
            radius: 0.05,
            stiffness: 2e5,
            bedding: 5e4,
            friction: 0.5,
        });
        assert!((bedded.stiffness() - 4e4).abs() < 1e-6);
    }

    /// `may_touch` only ever skips what would find nothing, and skips what is clear: for scoop
    /// spheres all around each obstacle, every point of a sphere that is inside the obstacle has
    /// its sphere reported as touching, and every sphere clear of it by more than the margin is
    /// reported as not.
    #[test]
    fn may_touch_skips_what_is_clear_and_nothing_inside() {
        let slope = plane((0.55, -0.18), (0.25, -0.10));
        let mut rng = fastrand::Rng::with_seed(3);
        let mut uniform = |low: f64, high: f64| low + (high - low) * rng.f64();
        for obstacle in [rock(), slope] {
            let (mut inside, mut skipped) = (0, 0);
            for _ in 0..20_000 {
                let centre = Vector3::new(uniform(0.2, 0.6), uniform(-0.2, 0.2), uniform(-0.35, 0.0));
                let radius = uniform(0.0, 0.12);
                let direction = Vector3::new(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0));
                let Some(direction) = direction.try_normalize(1e-9) else {
                    continue;
                };
                let point = centre + direction * radius;
                let touch = obstacle.may_touch(&centre, radius);
                if obstacle.penetration(&point).is_some() {
                    inside += 1;
                    assert!(touch, "{centre} r {radius}: {point} is inside");
                }
                // And the bound is tight: a sphere clear of the obstacle by more than the margin
                // is skipped.
                let clearance = match &obstacle {
                    Obstacle::Rock(rock) => (centre - rock.center).norm() - rock.radius - radius,
                    Obstacle::Bedrock { point, normal, .. } => (centre - point).dot(normal) - radius,
                };
                if clearance > 2.0 * TOUCH_MARGIN {
                    assert!(!touch, "{centre} r {radius} is {clearance} m clear");
                }
                skipped += usize::from(!touch);
            }
            assert!(
                inside > 100 && skipped > 1000,
                "inside {inside}, skipped {skipped}"
            );
        }
    }
}
