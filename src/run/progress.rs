//! Completion %: how far along the planned cutting-edge path the measured tool got,
//! as monotone nearest-point progress — the plan index only moves forward, to a nearer sample —
//! so a tool that stalls, oscillates or lags is credited with where it really is, not with the
//! wall time that passed.

use crate::trajectory::Trajectory;
use nalgebra::Vector3;

/// How many samples ahead one update looks past a sample that is not nearer: enough to cross
/// the rests at phase corners (a few identical samples) without scanning the whole plan.
const LOOKAHEAD: usize = 16;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    index: usize,
}

impl Progress {
    pub fn new() -> Progress {
        Progress { index: 0 }
    }

    /// Advances to the nearest plan sample at or after the current one, within the lookahead.
    pub fn update(&mut self, trajectory: &Trajectory, edge: &Vector3<f64>) {
        let samples = &trajectory.samples;
        let distance = |i: usize| (samples[i].pose.translation.vector - edge).norm_squared();
        let mut best = distance(self.index);
        let mut probe = self.index + 1;
        let mut misses = 0;
        while probe < samples.len() && misses < LOOKAHEAD {
            let d = distance(probe);
            if d <= best {
                best = d;
                self.index = probe;
                misses = 0;
            } else {
                misses += 1;
            }
            probe += 1;
        }
    }

    /// The share of the path reached, 0–100.
    pub fn percent(&self, trajectory: &Trajectory) -> f64 {
        let total = trajectory.arc_length.last().copied().unwrap_or(0.0);
        if total <= 0.0 {
            return 100.0;
        }
        let reached = trajectory.arc_length.get(self.index).copied().unwrap_or(total);
        100.0 * reached / total
    }
}

impl Default for Progress {
    fn default() -> Self {
        Progress::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::compile::test_routines::paper_routine;

    #[test]
    fn a_tool_on_the_plan_is_credited_with_the_plan_s_arc_length() {
        let trajectory = compile(&paper_routine()).expect("compiles");
        let mut progress = Progress::new();
        let halfway = trajectory.samples.len() / 2;
        for sample in &trajectory.samples[..=halfway] {
            progress.update(&trajectory, &sample.pose.translation.vector);
        }
        let expected = 100.0 * trajectory.arc_length[halfway] / trajectory.arc_length.last().unwrap();
        assert!((progress.percent(&trajectory) - expected).abs() < 1e-9);
        for sample in &trajectory.samples {
            progress.update(&trajectory, &sample.pose.translation.vector);
        }
        assert!((progress.percent(&trajectory) - 100.0).abs() < 1e-9);
    }

    #[test]
    fn progress_never_goes_back() {
        let trajectory = compile(&paper_routine()).expect("compiles");
        let mut progress = Progress::new();
        let late = trajectory.samples[trajectory.samples.len() / 3]
            .pose
            .translation
            .vector;
        for _ in 0..200 {
            progress.update(&trajectory, &late);
        }
        let reached = progress.percent(&trajectory);
        progress.update(&trajectory, &trajectory.samples[0].pose.translation.vector);
        assert_eq!(progress.percent(&trajectory), reached);
        assert!(reached > 0.0);
    }
}
