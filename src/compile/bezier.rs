//! The quadratic Bézier of the dive path (the paper's eq. 4), the curve the compiler (checked
//! routine → sampled trajectory) bends penetration into drag with: its points, tangent, speed
//! |B'|, curvature and arc length by Gauss–Legendre quadrature, and the pitch that follows a
//! tangent (eq. 5, in the project's sign: positive puts the edge down).

use nalgebra::Vector3;

/// Five-point Gauss–Legendre nodes and weights on [−1, 1].
const GAUSS: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// A quadratic Bézier curve B(u) = (1−u)² P0 + 2u(1−u) P1 + u² P2, u ∈ [0, 1], with the
/// constants its speed and curvature need. With A = P1 − P0 and C = P2 − P1,
/// |B'(u)| = 2·√((1−u)²|A|² + 2u(1−u) A·C + u²|C|²) — every term ≥ 0 on a dive path, so it
/// stays accurate where the curve slows to a crawl near a sharp bend — and, since B'' = 2(C − A)
/// is constant, |B' × B''| = 4|A × C| and κ(u) = 4|A × C| / |B'(u)|³.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bezier {
    p0: Vector3<f64>,
    p1: Vector3<f64>,
    p2: Vector3<f64>,
    a_squared: f64,
    a_dot_c: f64,
    c_squared: f64,
    derivatives_cross: f64,
}

impl Bezier {
    pub fn new(p0: Vector3<f64>, p1: Vector3<f64>, p2: Vector3<f64>) -> Self {
        let (a, c) = (p1 - p0, p2 - p1);
        Bezier {
            p0,
            p1,
            p2,
            a_squared: a.norm_squared(),
            a_dot_c: a.dot(&c),
            c_squared: c.norm_squared(),
            derivatives_cross: 4.0 * a.cross(&c).norm(),
        }
    }

    pub fn control_points(&self) -> [Vector3<f64>; 3] {
        [self.p0, self.p1, self.p2]
    }

    /// |P1 − P0| + |P2 − P1|, an upper bound of the arc length.
    pub fn control_polygon_length(&self) -> f64 {
        self.a_squared.sqrt() + self.c_squared.sqrt()
    }

    /// B(u); exactly P0 at u = 0 and P2 at u = 1.
    pub fn point(&self, u: f64) -> Vector3<f64> {
        let w = 1.0 - u;
        self.p0 * (w * w) + self.p1 * (2.0 * u * w) + self.p2 * (u * u)
    }

    /// B'(u) = 2(1−u)(P1 − P0) + 2u(P2 − P1).
    pub fn derivative(&self, u: f64) -> Vector3<f64> {
        (self.p1 - self.p0) * (2.0 * (1.0 - u)) + (self.p2 - self.p1) * (2.0 * u)
    }

    /// |B'(u)| (m per unit u).
    pub fn speed(&self, u: f64) -> f64 {
        let w = 1.0 - u;
        let squared = w * w * self.a_squared + 2.0 * u * w * self.a_dot_c + u * u * self.c_squared;
        2.0 * squared.max(0.0).sqrt()
    }

    /// κ(u) = |B' × B''| / |B'|³ (1/m).
    pub fn curvature(&self, u: f64) -> f64 {
        self.derivatives_cross / self.speed(u).powi(3)
    }

    /// Arc length from `a` to `b` by five-point Gauss–Legendre.
    pub fn arc_length(&self, a: f64, b: f64) -> f64 {
        let (mid, half) = ((a + b) / 2.0, (b - a) / 2.0);
        half * GAUSS
            .iter()
            .map(|(x, w)| w * self.speed(mid + half * x))
            .sum::<f64>()
    }
}

/// −atan2(t_z, |t_xy|): the pitch that points x̂ along the tangent `t`.
pub fn tangent_pitch(tangent: &Vector3<f64>) -> f64 {
    -tangent
        .z
        .atan2((tangent.x * tangent.x + tangent.y * tangent.y).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn dive_like() -> Bezier {
        Bezier::new(
            Vector3::new(0.62, 0.0, -0.10),
            Vector3::new(0.50, 0.0, -0.17),
            Vector3::new(0.375, 0.0, -0.17),
        )
    }

    /// The closed forms of speed and curvature match |B'| and |B' × B''| / |B'|³ directly.
    #[test]
    fn speed_and_curvature_match_their_definitions() {
        let curve = dive_like();
        let [p0, p1, p2] = curve.control_points();
        let second = (p0 - p1 * 2.0 + p2) * 2.0;
        for i in 0..=10 {
            let u = i as f64 / 10.0;
            let d = curve.derivative(u);
            assert!((curve.speed(u) - d.norm()).abs() < 1e-15);
            let kappa = d.cross(&second).norm() / d.norm().powi(3);
            assert!((curve.curvature(u) - kappa).abs() < 1e-12 * kappa);
        }
        assert_eq!(curve.point(0.0), p0);
        assert_eq!(curve.point(1.0), p2);
    }

    /// The control polygon |P1 − P0| + |P2 − P1| bounds the arc from above, the chord |P2 − P0|
    /// from below (a 3-4-5 leg and a 12 leg: 17 and 13).
    #[test]
    fn the_arc_lies_between_the_chord_and_the_control_polygon() {
        let curve = Bezier::new(
            Vector3::zeros(),
            Vector3::new(3.0, 4.0, 0.0),
            Vector3::new(3.0, 4.0, 12.0),
        );
        assert_eq!(curve.control_polygon_length(), 17.0);
        let arc = curve.arc_length(0.0, 1.0);
        assert!(arc > 13.0 && arc < 17.0, "arc {arc}");
    }

    /// The quadrature over a sub-interval matches the polyline through 20,000 points of it (to
    /// 1e-9 of its length) on the dive-shaped curve.
    #[test]
    fn the_arc_length_of_a_piece_matches_a_fine_polyline() {
        let curve = dive_like();
        let (a, b) = (0.2, 0.7);
        let n = 20_000;
        let polyline: f64 = (0..n)
            .map(|i| {
                let u = |j: usize| a + (b - a) * j as f64 / n as f64;
                (curve.point(u(i + 1)) - curve.point(u(i))).norm()
            })
            .sum();
        let arc = curve.arc_length(a, b);
        assert!((arc - polyline).abs() < 1e-9 * polyline, "{arc} vs {polyline}");
    }

    /// Pitch along a tangent: down-forward is positive, level is zero.
    #[test]
    fn tangent_pitch_sign() {
        let down_forward = Vector3::new(-(PI / 6.0).cos(), 0.0, -(PI / 6.0).sin());
        assert!((tangent_pitch(&down_forward) - PI / 6.0).abs() < 1e-15);
        assert_eq!(tangent_pitch(&Vector3::new(0.0, -1.0, 0.0)), 0.0);
    }
}
