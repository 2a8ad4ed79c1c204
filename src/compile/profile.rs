//! Time scalings, the clock of the compiler (checked routine → sampled trajectory): how far along
//! a motion the tool is at each control period. Every motion — a straight translation, the dive
//! path, the scoop rotation (in radians of its largest angle change) — is a rest-to-rest
//! [`SpeedProfile`] with piecewise-constant acceleration, so velocity is continuous and bounded
//! by the acceleration limit. Its duration is then stretched uniformly to a whole number of
//! periods [`DT`], which only lowers peak speed (by the stretch factor c ≤ 1) and acceleration
//! (by c²), so samples fall exactly DT apart and the last one is exactly the end of the motion.

use super::error::CompileError;
use crate::trajectory::DT;

/// The longest motion the compiler accepts (s): ten minutes, 300 000 samples.
pub const MAX_DURATION: f64 = 600.0;

/// One stretch of constant acceleration, starting at `start_time`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    start_time: f64,
    start_distance: f64,
    start_speed: f64,
    accel: f64,
}

/// A stretch of a path along which [`SpeedProfile::along_path`] plans: its length, the speed
/// the tool may have anywhere on it, and the tangential acceleration allowed on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSegment {
    pub length: f64,
    pub speed_limit: f64,
    pub accel: f64,
}

/// s(t): distance travelled (m, or rad for a rotation) at each control period, from rest to
/// rest, with piecewise-constant acceleration and a whole number of periods.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    pieces: Vec<Piece>,
    length: f64,
    periods: usize,
}

impl SpeedProfile {
    /// The time-optimal trapezoid (triangle when `length` is too short to reach `speed`) over
    /// `length` at cruise `speed` with acceleration bound `accel`, then stretched to whole periods.
    /// `motion` names the motion in the error when it would last too long.
    pub fn rest_to_rest(
        motion: &'static str,
        length: f64,
        speed: f64,
        accel: f64,
    ) -> Result<Self, CompileError> {
        if !(speed > 0.0 && accel > 0.0 && speed.is_finite() && accel.is_finite()) {
            return Err(CompileError::Untimeable { motion });
        }
        if length <= 0.0 {
            return Ok(Self::still());
        }
        let ramp_length = speed * speed / accel; // accelerating and braking at full speed
        let (pieces, duration) = if length >= ramp_length {
            let ramp_time = speed / accel;
            let cruise_time = (length - ramp_length) / speed;
            let pieces = vec![
                piece(0.0, 0.0, 0.0, accel),
                piece(ramp_time, ramp_length / 2.0, speed, 0.0),
                piece(ramp_time + cruise_time, length - ramp_length / 2.0, speed, -accel),
            ];
            (pieces, 2.0 * ramp_time + cruise_time)
        } else {
            let peak_speed = (length * accel).sqrt();
            let ramp_time = peak_speed / accel;
            let pieces = vec![
                piece(0.0, 0.0, 0.0, accel),
                piece(ramp_time, length / 2.0, peak_speed, -accel),
            ];
            (pieces, 2.0 * ramp_time)
        };
        Self::stretched(motion, pieces, length, duration)
    }

    /// The fastest profile along a path of segments, each with its own speed limit and
    /// acceleration bound (the dive path): from rest to rest, never above a segment's limit on
    /// it. The speed where two segments meet is at most the lower of their limits; a forward
    /// pass bounds it by what the previous segments can reach, a backward pass by what the next
    /// can brake from. Each segment then speeds up at its bound, cruises at its limit if there
    /// is room, and slows down to its end speed: a trapezoid with non-zero end speeds.
    pub fn along_path(motion: &'static str, segments: &[PathSegment]) -> Result<Self, CompileError> {
        if !segments
            .iter()
            .all(|s| s.length >= 0.0 && s.speed_limit > 0.0 && s.accel > 0.0)
        {
            return Err(CompileError::Untimeable { motion });
        }
        let segments: Vec<PathSegment> = segments.iter().copied().filter(|s| s.length > 0.0).collect();
        let n = segments.len();
        if n == 0 {
            return Ok(Self::still());
        }
        // speeds[j]: where segment j starts; speeds[n]: the end.
        let mut speeds = vec![0.0; n + 1];
        for j in 1..n {
            speeds[j] = segments[j - 1].speed_limit.min(segments[j].speed_limit);
        }
        for (j, segment) in segments.iter().enumerate() {
            speeds[j + 1] = speeds[j + 1].min(reachable(speeds[j], segment));
        }
        for (j, segment) in segments.iter().enumerate().rev() {
            speeds[j] = speeds[j].min(reachable(speeds[j + 1], segment));
        }
        let mut pieces = Vec::with_capacity(3 * n);
        let (mut time, mut segment_start) = (0.0, 0.0);
        for (j, segment) in segments.iter().enumerate() {
            let mut distance = segment_start;
            let (v0, v1, a) = (speeds[j], speeds[j + 1], segment.accel);
            let peak = ((v0 * v0 + v1 * v1 + 2.0 * a * segment.length) / 2.0)
                .sqrt()
                .min(segment.speed_limit)
                .max(v0.max(v1));
            let speeding_up = (peak * peak - v0 * v0) / (2.0 * a);
            let slowing_down = (peak * peak - v1 * v1) / (2.0 * a);
            let cruise = (segment.length - speeding_up - slowing_down).max(0.0);
            let stretches = [
                ((peak - v0) / a, speeding_up, v0, a),
                (cruise / peak, cruise, peak, 0.0),
                ((peak - v1) / a, slowing_down, peak, -a),
            ];
            for (duration, length, speed, accel) in stretches {
                if duration > 0.0 {
                    pieces.push(piece(time, distance, speed, accel));
                    time += duration;
                    distance += length;
                }
            }
            if !time.is_finite() {
                return Err(CompileError::Untimeable { motion });
            }
            segment_start += segment.length;
        }
        Self::stretched(motion, pieces, segment_start, time)
    }

    /// A motion of length zero: no periods.
    pub fn still() -> Self {
        SpeedProfile {
            pieces: Vec::new(),
            length: 0.0,
            periods: 0,
        }
    }

    /// Stretches a nominal profile of `duration` to the next whole number of periods.
    fn stretched(
        motion: &'static str,
        mut pieces: Vec<Piece>,
        length: f64,
        duration: f64,
    ) -> Result<Self, CompileError> {
        if duration.is_nan() || duration > MAX_DURATION || !length.is_finite() {
            return Err(CompileError::TooLong { motion, duration });
        }
        let periods = crate::trajectory::periods_for(duration).max(1);
        let factor = duration / (periods as f64 * DT); // c ≤ 1
        for p in &mut pieces {
            p.start_time /= factor;
            p.start_speed *= factor;
            p.accel *= factor * factor;
        }
        Ok(SpeedProfile {
            pieces,
            length,
            periods,
        })
    }

    /// Number of periods; the motion has `periods() + 1` samples, the last one at its end.
    pub fn periods(&self) -> usize {
        self.periods
    }

    pub fn length(&self) -> f64 {
        self.length
    }

    pub fn duration(&self) -> f64 {
        self.periods as f64 * DT
    }

    /// Distance travelled after `k` periods; exactly `length()` from the last period on.
    pub fn distance_at(&self, k: usize) -> f64 {
        if k >= self.periods {
            return self.length;
        }
        let t = k as f64 * DT;
        let index = self
            .pieces
            .partition_point(|p| p.start_time <= t)
            .saturating_sub(1);
        let Some(p) = self.pieces.get(index) else {
            return 0.0;
        };
        let end = self
            .pieces
            .get(index + 1)
            .map_or(self.length, |next| next.start_distance);
        let tau = t - p.start_time;
        (p.start_distance + p.start_speed * tau + 0.5 * p.accel * tau * tau).clamp(p.start_distance, end)
    }

    /// The first period at which the distance travelled reaches `distance`.
    pub fn first_period_reaching(&self, distance: f64) -> usize {
        let (mut low, mut high) = (0, self.periods);
        while low < high {
            let mid = low + (high - low) / 2;
            if self.distance_at(mid) >= distance {
                high = mid;
            } else {
                low = mid + 1;
            }
        }
        low
    }

    /// Largest speed (after stretching), for tests and reports.
    pub fn peak_speed(&self) -> f64 {
        let mut peak: f64 = 0.0;
        for (i, p) in self.pieces.iter().enumerate() {
            let end_time = self.pieces.get(i + 1).map_or(self.duration(), |n| n.start_time);
            peak = peak
                .max(p.start_speed)
                .max(p.start_speed + p.accel * (end_time - p.start_time));
        }
        peak
    }
}

fn piece(start_time: f64, start_distance: f64, start_speed: f64, accel: f64) -> Piece {
    Piece {
        start_time,
        start_distance,
        start_speed,
        accel,
    }
}

/// The speed reachable at one end of `segment` from `speed` at the other.
fn reachable(speed: f64, segment: &PathSegment) -> f64 {
    (speed * speed + 2.0 * segment.accel * segment.length).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Speeds and accelerations of a profile by finite differences of its samples.
    fn differences(profile: &SpeedProfile) -> (Vec<f64>, Vec<f64>) {
        let s: Vec<f64> = (0..=profile.periods()).map(|k| profile.distance_at(k)).collect();
        let v: Vec<f64> = s.windows(2).map(|w| (w[1] - w[0]) / DT).collect();
        let a: Vec<f64> = v.windows(2).map(|w| (w[1] - w[0]) / DT).collect();
        (v, a)
    }

    /// A motion without a positive, finite speed and acceleration cannot be timed: each of the
    /// four conditions alone refuses it.
    #[test]
    fn a_motion_needs_a_positive_finite_speed_and_acceleration() {
        assert!(SpeedProfile::rest_to_rest("drag", 0.25, 0.04, 0.5).is_ok());
        for (speed, accel) in [
            (0.0, 0.5),
            (0.04, 0.0),
            (f64::INFINITY, 0.5),
            (0.04, f64::INFINITY),
        ] {
            assert!(
                matches!(
                    SpeedProfile::rest_to_rest("drag", 0.25, speed, accel),
                    Err(CompileError::Untimeable { motion: "drag" })
                ),
                "speed {speed}, accel {accel}"
            );
        }
        // Along a path, one segment without a length, a speed limit or an acceleration bound is
        // enough to refuse the whole.
        let good = PathSegment {
            length: 0.1,
            speed_limit: 0.04,
            accel: 0.5,
        };
        assert!(SpeedProfile::along_path("dive", &[good, good]).is_ok());
        let bad = [
            PathSegment { length: -0.1, ..good },
            PathSegment {
                speed_limit: 0.0,
                ..good
            },
            PathSegment { accel: 0.0, ..good },
        ];
        for segment in bad {
            assert!(
                matches!(
                    SpeedProfile::along_path("dive", &[good, segment]),
                    Err(CompileError::Untimeable { motion: "dive" })
                ),
                "{segment:?}"
            );
        }
    }

    /// One motion may last exactly [`MAX_DURATION`] (a 299.5 m trapezoid at 0.5 m/s and
    /// 0.5 m/s²: 1 + 598 + 1 s) and no more.
    #[test]
    fn a_motion_may_last_exactly_the_longest_duration() {
        let longest = SpeedProfile::rest_to_rest("drag", 299.5, 0.5, 0.5).expect("600 s is allowed");
        assert_eq!(longest.periods() as f64 * DT, MAX_DURATION);
        assert!(matches!(
            SpeedProfile::rest_to_rest("drag", 299.5 + 0.5 * DT, 0.5, 0.5),
            Err(CompileError::TooLong { motion: "drag", .. })
        ));
    }

    /// A path cut into pieces with the same limits is the same motion as the uncut one: no stop
    /// and no slowing where the pieces meet (the fastest profile is the one trapezoid).
    #[test]
    fn pieces_with_equal_limits_move_like_one_trapezoid() {
        let whole = SpeedProfile::rest_to_rest("drag", 0.25, 0.04, 0.5).unwrap();
        let piece = |length| PathSegment {
            length,
            speed_limit: 0.04,
            accel: 0.5,
        };
        for cuts in [vec![0.125, 0.125], vec![0.001, 0.2, 0.049], vec![0.0004, 0.2496]] {
            let segments: Vec<PathSegment> = cuts.iter().map(|&l| piece(l)).collect();
            let cut = SpeedProfile::along_path("drag", &segments).unwrap();
            assert_eq!(cut.periods(), whole.periods(), "{cuts:?}");
            for k in 0..=whole.periods() {
                assert!(
                    (cut.distance_at(k) - whole.distance_at(k)).abs() < 1e-12,
                    "{cuts:?} at {k}"
                );
            }
        }
    }

    /// A short segment with a high limit between two slow ones is a triangle from the junction
    /// speed v and back: it peaks where speeding up and slowing down meet, at √(v² + a·L)
    /// (the mid-length speed of constant acceleration from v), not at its limit.
    #[test]
    fn a_short_fast_segment_between_slow_ones_peaks_at_the_triangle_speed() {
        let (v, a, length) = (0.05, 0.5, 0.01);
        let slow = PathSegment {
            length: 0.1,
            speed_limit: v,
            accel: a,
        };
        let fast = PathSegment {
            length,
            speed_limit: 10.0,
            accel: a,
        };
        let profile = SpeedProfile::along_path("dive", &[slow, fast, slow]).unwrap();
        let triangle = (v * v + a * length).sqrt();
        let peak = profile.peak_speed();
        // Stretching to whole periods slows the motion by well under 0.1 %.
        assert!(
            (peak - triangle).abs() < 1e-3 * triangle,
            "peak {peak}, triangle {triangle}"
        );
    }

    /// A trapezoid starts at 0, ends exactly at its length, and never exceeds speed or accel.
    #[test]
    fn trapezoid_reaches_its_end_within_its_bounds() {
        let profile = SpeedProfile::rest_to_rest("test", 0.25, 0.04, 0.25).unwrap();
        assert_eq!(profile.distance_at(0), 0.0);
        assert_eq!(profile.distance_at(profile.periods()), 0.25);
        let (v, a) = differences(&profile);
        assert!(v.iter().all(|&v| (0.0..=0.04 * (1.0 + 1e-9)).contains(&v)));
        assert!(a.iter().all(|a| a.abs() <= 0.25 * (1.0 + 1e-6)));
        // Nominal duration 0.25/0.04 + 0.04/0.25 = 6.41 s = 3205 periods.
        assert_eq!(profile.periods(), 3205);
    }

    /// The first period reaching a distance is the one at or past it whose predecessor is short
    /// of it; and the peak speed is the largest finite-difference speed, to within one period's
    /// acceleration (a trapezoid cruises at its speed, stretched by less than 0.1 %).
    #[test]
    fn the_first_period_reaching_a_distance_and_the_peak_speed() {
        let profile = SpeedProfile::rest_to_rest("drag", 0.25, 0.04, 0.25).unwrap();
        for i in 1..=100 {
            let distance = 0.25 * i as f64 / 100.0;
            let k = profile.first_period_reaching(distance);
            assert!(profile.distance_at(k) >= distance, "{distance}");
            assert!(k == 0 || profile.distance_at(k - 1) < distance, "{distance}");
        }
        assert_eq!(profile.first_period_reaching(0.0), 0);
        let (v, _) = differences(&profile);
        let fastest = v.iter().copied().fold(0.0, f64::max);
        let peak = profile.peak_speed();
        assert!(
            (peak - fastest).abs() <= 0.25 * DT,
            "peak {peak}, sampled {fastest}"
        );
        assert!(peak > 0.04 * 0.999 && peak <= 0.04, "{peak}");
    }

    /// A distance too short to reach cruise speed gives a triangle within the accel bound.
    #[test]
    fn short_motion_is_a_triangle() {
        let profile = SpeedProfile::rest_to_rest("test", 1e-3, 0.05, 0.25).unwrap();
        assert!(profile.peak_speed() < (1e-3f64 * 0.25).sqrt() + 1e-12);
        let (_, a) = differences(&profile);
        assert!(a.iter().all(|a| a.abs() <= 0.25 * (1.0 + 1e-6)));
        assert_eq!(profile.distance_at(profile.periods()), 1e-3);
    }

    /// Stretching to whole periods only lowers the peak speed.
    #[test]
    fn stretching_never_speeds_up() {
        for length in [0.0123, 0.07, 0.1401, 0.333] {
            let profile = SpeedProfile::rest_to_rest("test", length, 0.02, 0.25).unwrap();
            assert!(profile.peak_speed() <= 0.02 * (1.0 + 1e-12));
        }
    }

    /// A zero-length motion has no periods; impossible durations are errors, not hangs.
    #[test]
    fn degenerate_motions() {
        assert_eq!(
            SpeedProfile::rest_to_rest("test", 0.0, 0.02, 0.25)
                .unwrap()
                .periods(),
            0
        );
        assert!(SpeedProfile::rest_to_rest("test", 1.0, 1e-9, 0.25).is_err());
        assert!(SpeedProfile::rest_to_rest("test", 1.0, f64::NAN, 0.25).is_err());
        assert!(SpeedProfile::rest_to_rest("test", 1.0, 0.02, 0.0).is_err());
    }

    /// Along a path with a speed step, each side keeps its own limit and accel stays bounded;
    /// a long slow stretch between fast ones is crossed at its own limit.
    #[test]
    fn along_path_respects_limits_and_accel() {
        let segment = |length, speed_limit| PathSegment {
            length,
            speed_limit,
            accel: 0.25,
        };
        let segments = [
            segment(0.15, 0.02),
            segment(0.1, 0.04),
            segment(1e-4, 1e-6),
            segment(0.15, 0.04),
        ];
        let profile = SpeedProfile::along_path("test", &segments).unwrap();
        assert!((profile.distance_at(profile.periods()) - 0.4001).abs() < 1e-15);
        let (v, a) = differences(&profile);
        assert!(a.iter().all(|a| a.abs() <= 0.25 * (1.0 + 1e-6)));
        for (k, v) in v.iter().enumerate() {
            let reached = profile.distance_at(k + 1);
            if reached <= 0.15 {
                assert!(*v <= 0.02 * (1.0 + 1e-9));
            }
            if profile.distance_at(k) >= 0.25 && reached <= 0.2501 {
                assert!(*v <= 1e-6 * (1.0 + 1e-9));
            }
        }
        assert!(profile.peak_speed() > 0.039);
        // 0.1 mm at 1 µm/s is 100 s of the total.
        assert!(profile.duration() > 100.0 && profile.duration() < 120.0);
    }
}
