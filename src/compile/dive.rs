//! The paper's dive path, the smooth alternative to the PDS corner in the compiler (checked
//! routine → sampled trajectory). For s > 0 penetration and drag are one motion along the
//! quadratic Bézier B(u) with P0 = p, P1 = p_ds, P2 = p_ds + s·l·ĥ, then straight from P2 to
//! p_de. The motion is timed by arc length: the Bézier's arc length is tabulated adaptively
//! (Gauss–Legendre per interval) and inverted per sample by Newton's method, and the position
//! is B(u) at the parameter found, so every sample lies exactly on the curve. Pitch follows the
//! tangent, −atan2(p'_z, |p'_xy|), 0 on the straight drag.
//!
//! The speed profile: penetrate speed until the share |p_ds − p| / (|p_ds − p| + l) of the arc
//! length, drag speed after; the speed change happens on the faster phase's side of the
//! boundary, so neither phase exceeds its own speed. On the bend the speed is also held to
//! v²κ ≤ a/2 (half the acceleration budget for turning, the other half-circle for speeding up)
//! and v·κ ≤ the cell's attitude rate limit (pitch turns with the tangent).

use super::bezier::{Bezier, tangent_pitch};
use super::cutting::PathPoint;
use super::error::CompileError;
use super::pds::{PdsPoints, lerp};
use super::profile::{PathSegment, SpeedProfile};
use crate::routine::{Dive, Routine};
use nalgebra::Vector3;

/// Largest turn of the tangent (rad) and largest ratio of the speeds |B'| at the two ends across
/// one arc-length table interval (so a cubic guess of u(s) is already close).
const MAX_TURN: f64 = 0.01;
const MAX_SPEED_RATIO: f64 = 1.02;
/// Longest arc of one table interval (m), unless the curve is longer than 20 m (a path the
/// checker would never pass, still tabulated in a bounded number of intervals).
const MAX_INTERVAL: f64 = 1e-3;
/// Deepest bisection of the Bézier parameter and most table intervals before giving up.
const MAX_DEPTH: u32 = 60;
const MAX_NODES: usize = 100_000;
/// Share of the acceleration bound the bend may use for turning (normal acceleration).
const NORMAL_ACCEL_SHARE: f64 = 0.5;

/// A table entry: arc length from u = 0 to `u`, and the speed |B'(u)| there.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ArcNode {
    u: f64,
    distance: f64,
    speed: f64,
}

/// Residual arc length (m) at which the inversion stops: far below what timing can notice.
const INVERSION_TOLERANCE: f64 = 1e-12;

/// The Bézier followed by the straight drag, addressed by arc length.
#[derive(Debug, Clone, PartialEq)]
pub struct DivePath {
    curve: Bezier,
    table: Vec<ArcNode>,
    curve_length: f64,
    /// p_de, where the straight drag from P2 ends.
    end: Vector3<f64>,
    straight_length: f64,
}

impl DivePath {
    /// The dive path for curve parameter `curve` = s ∈ (0, 1] over a drag of `drag_length` > 0.
    pub fn new(points: &PdsPoints, curve: f64, drag_length: f64) -> Result<Self, CompileError> {
        let bezier = Bezier::new(
            points.p,
            points.p_ds,
            points.p_ds + points.heading_vector * (curve * drag_length),
        );
        // The bend is about (s·l)² / |p_ds − p| long; arc lengths along it must stay far above
        // f64 resolution (~1e-16 of the path) for the inversion to step through it.
        let too_sharp = CompileError::DiveTooSharp { curve, drag_length };
        if !Dive::bend_resolvable(curve, drag_length, points.penetration_length()) {
            return Err(too_sharp);
        }
        let table = tabulate(&bezier).ok_or(too_sharp)?;
        let curve_length = table.last().map_or(0.0, |n| n.distance);
        Ok(DivePath {
            curve: bezier,
            table,
            curve_length,
            end: points.p_de,
            straight_length: (1.0 - curve) * drag_length,
        })
    }

    pub fn curve(&self) -> &Bezier {
        &self.curve
    }

    /// Total arc length: the Bézier's plus (1 − s)·l.
    pub fn length(&self) -> f64 {
        self.curve_length + self.straight_length
    }

    pub fn curve_length(&self) -> f64 {
        self.curve_length
    }

    /// The point at arc length `distance` and the tangent pitch there; exactly p_de at the end.
    pub fn point_at(&self, distance: f64) -> PathPoint {
        if distance >= self.length() {
            return PathPoint {
                position: self.end,
                pitch: if self.straight_length > 0.0 {
                    0.0
                } else {
                    self.curve_pitch(1.0)
                },
            };
        }
        if distance < self.curve_length || self.straight_length <= 0.0 {
            let u = self.parameter_at(distance);
            PathPoint {
                position: self.curve.point(u),
                pitch: self.curve_pitch(u),
            }
        } else {
            let f = (distance - self.curve_length) / self.straight_length;
            PathPoint {
                position: lerp(&self.curve.control_points()[2], &self.end, f),
                pitch: 0.0,
            }
        }
    }

    fn curve_pitch(&self, u: f64) -> f64 {
        tangent_pitch(&self.curve.derivative(u))
    }

    /// The Bézier parameter at arc length `distance`: the table's interval, a cubic Hermite
    /// guess from the nodes' du/ds = 1/|B'|, then Newton on s(u) = s_i + ∫_{u_i}^{u} |B'| — the
    /// quadrature that built the table — until the residual is below 1e-12 m.
    fn parameter_at(&self, distance: f64) -> f64 {
        let last = self.table.len().saturating_sub(2);
        let i = self
            .table
            .partition_point(|n| n.distance <= distance)
            .saturating_sub(1)
            .min(last);
        let (Some(a), Some(b)) = (self.table.get(i), self.table.get(i + 1)) else {
            return 0.0;
        };
        let span = b.distance - a.distance;
        if span <= 0.0 {
            return a.u;
        }
        let t = ((distance - a.distance) / span).clamp(0.0, 1.0);
        let (t2, t3) = (t * t, t * t * t);
        let guess = (2.0 * t3 - 3.0 * t2 + 1.0) * a.u
            + (t3 - 2.0 * t2 + t) * span / a.speed
            + (-2.0 * t3 + 3.0 * t2) * b.u
            + (t3 - t2) * span / b.speed;
        let mut u = guess.clamp(a.u, b.u);
        for _ in 0..8 {
            let error = a.distance + self.curve.arc_length(a.u, u) - distance;
            if error.abs() <= INVERSION_TOLERANCE {
                break;
            }
            u = (u - error / self.curve.speed(u)).clamp(a.u, b.u);
        }
        u
    }
}

/// Bisects [0, 1] until each interval's quadrature agrees with its two halves' to 1e-15 of the
/// curve's size, the tangent turns by at most [`MAX_TURN`] across it, the speed changes by at
/// most [`MAX_SPEED_RATIO`] and the arc is at most [`MAX_INTERVAL`] long. `None` when that
/// needs more than [`MAX_DEPTH`] levels or [`MAX_NODES`] intervals.
fn tabulate(curve: &Bezier) -> Option<Vec<ArcNode>> {
    let size = curve.control_polygon_length();
    let tolerance = 1e-15 * size;
    let max_interval = MAX_INTERVAL.max(size / 20_000.0);
    let node = |u: f64, distance: f64| ArcNode {
        u,
        distance,
        speed: curve.speed(u),
    };
    let mut nodes = vec![node(0.0, 0.0)];
    // (start, end, depth, quadrature over the interval), taken left to right.
    let mut pending = vec![(0.0f64, 1.0f64, 0u32, curve.arc_length(0.0, 1.0))];
    while let Some((a, b, depth, whole)) = pending.pop() {
        let mid = (a + b) / 2.0;
        let (left, right) = (curve.arc_length(a, mid), curve.arc_length(mid, b));
        let (speed_a, speed_b) = (curve.speed(a), curve.speed(b));
        let fine = whole <= max_interval
            && speed_a.max(speed_b) <= MAX_SPEED_RATIO * speed_a.min(speed_b)
            && curve.derivative(a).angle(&curve.derivative(b)) <= MAX_TURN
            && (whole - (left + right)).abs() <= tolerance;
        if fine {
            let previous = nodes.last().map_or(0.0, |n| n.distance);
            let distance = previous + whole;
            if distance <= previous {
                return None;
            }
            nodes.push(node(b, distance));
            if nodes.len() > MAX_NODES {
                return None;
            }
        } else if depth >= MAX_DEPTH || !(a < mid && mid < b) || !whole.is_finite() {
            return None;
        } else {
            pending.push((mid, b, depth + 1, right));
            pending.push((a, mid, depth + 1, left));
        }
    }
    Some(nodes)
}

/// Penetration and drag as one motion along the dive path.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DiveMotion {
    path: DivePath,
    profile: SpeedProfile,
    drag_start: usize,
}

impl DiveMotion {
    /// `curve` = s > 0; the routine has a drag of positive length.
    pub(crate) fn new(
        routine: &Routine,
        points: &PdsPoints,
        curve: f64,
        drag_length: f64,
        drag_speed: f64,
    ) -> Result<Self, CompileError> {
        // The path is at least as long as its chord: refuse hopeless ones before tabulating.
        let shortest = (points.p_de - points.p).norm() / routine.penetrate.speed.max(drag_speed);
        if shortest.is_nan() || shortest > super::MAX_DURATION {
            return Err(CompileError::TooLong {
                motion: "penetration and drag",
                duration: shortest,
            });
        }
        let path = DivePath::new(points, curve, drag_length)?;
        let penetration = points.penetration_length();
        let boundary = path.length() * (penetration / (penetration + drag_length));
        let segments = speed_plan(routine, &path, boundary, drag_speed)?;
        let profile = SpeedProfile::along_path("penetration and drag", &segments)?;
        let drag_start = profile.first_period_reaching(boundary);
        Ok(DiveMotion {
            path,
            profile,
            drag_start,
        })
    }

    /// Index of the first sample past the penetrate share of the arc length.
    pub(crate) fn drag_start(&self) -> usize {
        self.drag_start
    }

    pub(crate) fn end(&self) -> usize {
        self.profile.periods()
    }

    pub(crate) fn at(&self, k: usize) -> PathPoint {
        self.path.point_at(self.profile.distance_at(k))
    }
}

/// The path as segments for the speed profile: one per arc-length table interval, one for the
/// straight drag, split where penetrate turns into drag. A segment's speed limit is its phase's
/// speed, held further to v²κ ≤ a/2 and v·κ ≤ the cell's rate with κ its largest curvature
/// (at its ends and middle); its tangential acceleration is what the circle |a| ≤ a_max leaves
/// after the normal acceleration v²κ.
fn speed_plan(
    routine: &Routine,
    path: &DivePath,
    boundary: f64,
    drag_speed: f64,
) -> Result<Vec<PathSegment>, CompileError> {
    let accel = routine.cell.linear_accel;
    let penetrate_speed = routine.penetrate.speed;
    let length = path.length();
    let rate = routine.cell.max_rate;
    let curve = path.curve();
    let segment = |length: f64, bend: f64, phase_speed: f64| {
        let speed_limit = if bend > 0.0 {
            phase_speed
                .min((NORMAL_ACCEL_SHARE * accel / bend).sqrt())
                .min(rate / bend)
        } else {
            phase_speed
        };
        let normal = (bend * speed_limit * speed_limit).min(NORMAL_ACCEL_SHARE * accel);
        PathSegment {
            length,
            speed_limit,
            accel: (accel * accel - normal * normal).sqrt(),
        }
    };
    // (start, end, largest curvature)
    let pieces = path
        .table
        .windows(2)
        .map(|pair| {
            let (a, b) = (pair[0], pair[1]);
            let bend = curve
                .curvature(a.u)
                .max(curve.curvature(b.u))
                .max(curve.curvature((a.u + b.u) / 2.0));
            (a.distance, b.distance, bend)
        })
        .chain(std::iter::once((path.curve_length, length, 0.0)));
    let mut segments = Vec::with_capacity(path.table.len() + 2);
    for (start, end, bend) in pieces {
        if end <= boundary {
            segments.push(segment(end - start, bend, penetrate_speed));
        } else if start >= boundary {
            segments.push(segment(end - start, bend, drag_speed));
        } else {
            segments.push(segment(boundary - start, bend, penetrate_speed));
            segments.push(segment(end - boundary, bend, drag_speed));
        }
    }
    Ok(segments)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::pds::entry_points;
    use crate::compile::test_routines::paper_routine;

    fn paper_path(curve: f64) -> DivePath {
        DivePath::new(&entry_points(&paper_routine()), curve, 0.25).unwrap()
    }

    /// The table's arc length matches a brute-force polyline of the curve.
    #[test]
    fn arc_length_matches_a_fine_polyline() {
        let path = paper_path(0.5);
        let n = 200_000;
        let polyline: f64 = (0..n)
            .map(|i| {
                let (a, b) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
                (path.curve().point(b) - path.curve().point(a)).norm()
            })
            .sum();
        assert!((path.curve_length() - polyline).abs() < 1e-10);
    }

    /// Inverting the arc length is exact: the arc length from 0 to the parameter found is the
    /// distance asked for, and the point is B(u) itself.
    #[test]
    fn arc_length_inversion_is_exact() {
        let path = paper_path(1.0);
        // Composite quadrature over 4096 pieces, independent of the table.
        let reference = |u: f64| -> f64 {
            let n = 4096;
            (0..n)
                .map(|i| {
                    path.curve()
                        .arc_length(u * i as f64 / n as f64, u * (i + 1) as f64 / n as f64)
                })
                .sum()
        };
        for i in 0..=100 {
            let distance = path.curve_length() * i as f64 / 100.0;
            let u = path.parameter_at(distance);
            let back = reference(u);
            assert!((back - distance).abs() < 1e-13, "{distance}: {back}");
        }
    }

    /// The curve starts tangent to u (pitch π − α) and meets the drag level (pitch 0).
    #[test]
    fn tangent_pitch_runs_from_attack_to_level() {
        let path = paper_path(0.5);
        assert!((path.point_at(0.0).pitch - std::f64::consts::PI / 6.0).abs() < 1e-12);
        assert!(path.point_at(path.curve_length() - 1e-12).pitch.abs() < 1e-9);
        assert_eq!(
            path.point_at(path.length()).position,
            entry_points(&paper_routine()).p_de
        );
    }

    /// Every interval of the table keeps the bisection's promises: at most max(1 mm, size/20,000)
    /// of arc, a tangent turning by at most 0.01 rad, a speed changing by at most 2 %; and the
    /// distances are the quadrature's, node to node.
    #[test]
    fn each_interval_of_the_table_keeps_the_bisections_bounds() {
        for curve in [1.0, 0.5, 1e-3] {
            let path = paper_path(curve);
            let bezier = path.curve();
            let size = bezier.control_polygon_length();
            let longest = MAX_INTERVAL.max(size / 20_000.0);
            for pair in path.table.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                let arc = b.distance - a.distance;
                assert!(
                    arc > 0.0 && arc <= longest,
                    "curve {curve}: an interval of {arc} m"
                );
                assert!((arc - bezier.arc_length(a.u, b.u)).abs() <= 1e-15 * size * 4.0);
                let turn = bezier.derivative(a.u).angle(&bezier.derivative(b.u));
                assert!(turn <= MAX_TURN, "curve {curve}: turns {turn} rad");
                let ratio = a.speed.max(b.speed) / a.speed.min(b.speed);
                assert!(ratio <= MAX_SPEED_RATIO, "curve {curve}: speed ratio {ratio}");
                assert_eq!((a.speed, b.speed), (bezier.speed(a.u), bezier.speed(b.u)));
            }
        }
    }

    /// A curve with a cusp (P2 = P0: the speed vanishes at u = 1/2) cannot be tabulated to those
    /// bounds: the bisection gives up at its depth limit instead of running on.
    #[test]
    fn a_cusp_is_not_tabulated() {
        let cusp = Bezier::new(Vector3::zeros(), Vector3::new(0.1, 0.0, 0.0), Vector3::zeros());
        assert!(tabulate(&cusp).is_none());
    }

    /// A tiny curve parameter is tabulated (the bend is then very sharp, but resolved); one
    /// whose bend is below f64's resolution is an error.
    #[test]
    fn tiny_curves_are_resolved_or_refused() {
        let path = paper_path(1e-6);
        assert!(path.table.len() < 5000);
        assert!((path.curve_length() - (0.14 + 0.25e-6)).abs() < 1e-6);
        assert!(path.table.windows(2).all(|w| w[1].distance > w[0].distance));
        let refused = DivePath::new(&entry_points(&paper_routine()), 1e-9, 0.25);
        assert!(matches!(refused, Err(CompileError::DiveTooSharp { .. })));
    }

    /// The speed plan's bend limits, on a dive fast enough for them to bind: a segment of the
    /// curve goes no faster than the phase's speed, than v²κ ≤ a/2 allows (the normal
    /// acceleration takes at most half the cell's), or than v·κ ≤ the cell's rate allows (the
    /// tangent turns no faster than the scoop may pitch), with κ the largest curvature at the
    /// interval's ends and middle; its tangential acceleration is what the circle |a| ≤ a_max
    /// leaves after v²κ. The rate is set from the path's own curvatures so that each bend limit
    /// binds somewhere (the test counts both), and the straight drag keeps the phase's speed.
    #[test]
    fn the_bend_limits_the_speed_where_the_dive_turns() {
        let path = paper_path(0.5);
        let curve = path.curve();
        let bends: Vec<f64> = path
            .table
            .windows(2)
            .map(|pair| {
                let (a, b) = (pair[0].u, pair[1].u);
                curve
                    .curvature(a)
                    .max(curve.curvature(b))
                    .max(curve.curvature((a + b) / 2.0))
            })
            .collect();
        let mut sorted = bends.clone();
        sorted.sort_by(f64::total_cmp);
        let median_bend = sorted[sorted.len() / 2];
        assert!(sorted[0] < median_bend && median_bend < sorted[sorted.len() - 1]);

        let mut routine = paper_routine();
        routine.penetrate.speed = 1.0;
        let accel = routine.cell.linear_accel;
        // Where κ = rate²/(a/2) the two bend limits are equal: put that at the median.
        routine.cell.max_rate = (NORMAL_ACCEL_SHARE * accel * median_bend).sqrt();
        let rate = routine.cell.max_rate;
        // The whole path in the penetrate phase, so segment i is table interval i.
        let segments = speed_plan(&routine, &path, path.length(), 1.0).unwrap();
        assert_eq!(segments.len(), bends.len() + 1);

        let (mut by_accel, mut by_rate) = (0, 0);
        for (segment, &bend) in segments.iter().zip(&bends) {
            let accel_limit = (NORMAL_ACCEL_SHARE * accel / bend).sqrt();
            let rate_limit = rate / bend;
            let expected = 1.0_f64.min(accel_limit).min(rate_limit);
            assert!(
                (segment.speed_limit - expected).abs() <= 1e-12 * expected,
                "{segment:?} κ = {bend}"
            );
            assert!(
                segment.speed_limit * segment.speed_limit * bend
                    <= NORMAL_ACCEL_SHARE * accel * (1.0 + 1e-12)
            );
            assert!(segment.speed_limit * bend <= rate * (1.0 + 1e-12));
            let normal = bend * segment.speed_limit * segment.speed_limit;
            let circle = segment.accel * segment.accel + normal * normal;
            assert!(
                (circle - accel * accel).abs() <= 1e-12 * accel * accel,
                "{segment:?}"
            );
            if accel_limit < rate_limit.min(1.0) {
                by_accel += 1;
            } else if rate_limit < accel_limit.min(1.0) {
                by_rate += 1;
            }
        }
        assert!(by_accel > 0 && by_rate > 0, "{by_accel} by v²κ, {by_rate} by v·κ");
        let drag = segments.last().unwrap();
        assert_eq!((drag.speed_limit, drag.accel), (1.0, accel));
    }
}
