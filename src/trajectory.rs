//! The compiler's output, shared by every later stage: the scoop-tip pose every control period
//! ([`DT`]), labelled with its phase. Everything later stages need travels with it — phase times,
//! the edge's cumulative arc length (for completion %), the tool geometry — so preflight, the loop
//! and recording read one value. Preflight wraps it with the joint path it proved
//! ([`crate::robot::preflight::Planned`]); only that runs.

use crate::geometry::Pose;
use crate::routine::Tool;
use serde::Serialize;

/// The control period: 500 Hz, the UR e-Series RTDE rate.
pub const DT: f64 = 0.002;

/// Whole control periods a motion of `duration_s` needs: the next whole number, except that a
/// duration one rounding error away from a whole number is that number. A phase of 7.08 s summed
/// from its pieces comes out as 7.080000000000001 s, 3540.0000000000005 periods; a plain `ceil`
/// would add a period the user never wrote (t = 7.082 s), so quotients within a relative 1e-9 of
/// an integer count as that integer.
pub fn periods_for(duration_s: f64) -> usize {
    let exact = duration_s / DT;
    let nearest = exact.round();
    let periods = if (exact - nearest).abs() <= 1e-9 * nearest.abs().max(1.0) {
        nearest
    } else {
        exact.ceil()
    };
    periods.max(0.0) as usize
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    Penetrate,
    Drag,
    Scoop,
    Lift,
}

impl Phase {
    pub const ALL: [Phase; 4] = [Phase::Penetrate, Phase::Drag, Phase::Scoop, Phase::Lift];

    pub fn name(self) -> &'static str {
        match self {
            Phase::Penetrate => "penetrate",
            Phase::Drag => "drag",
            Phase::Scoop => "scoop",
            Phase::Lift => "lift",
        }
    }
}

impl std::fmt::Display for Phase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One sample: t = index · DT.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub pose: Pose,
    pub phase: Phase,
}

/// Phase boundaries (s): t0 start of penetration (0), t1 penetrate→drag, t2 drag→scoop,
/// t3 scoop→lift, t_end the last sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PhaseTimes {
    pub t0: f64,
    pub t1: f64,
    pub t2: f64,
    pub t3: f64,
    pub t_end: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub routine: String,
    pub samples: Vec<Sample>,
    pub phases: PhaseTimes,
    /// Cumulative path length of the cutting edge at each sample (m), starting at 0.
    pub arc_length: Vec<f64>,
    pub tool: Tool,
}

impl Trajectory {
    pub fn duration(&self) -> f64 {
        self.phases.t_end
    }

    pub fn len(&self) -> usize {
        self.samples.len()
    }

    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    pub fn poses(&self) -> impl Iterator<Item = &Pose> + '_ {
        self.samples.iter().map(|s| &s.pose)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_duration_written_in_whole_periods_takes_exactly_that_many() {
        // Durations summed from pieces land an ulp above the whole number.
        let summed = 0.1 + 0.2;
        assert!(summed / DT > 150.0);
        assert_eq!(periods_for(summed), 150);
        assert_eq!(periods_for(7.080000000000001), 3540);
        assert_eq!(periods_for(6.25), 3125);
        assert_eq!(periods_for(0.002), 1);
        assert_eq!(periods_for(0.0), 0);
    }

    #[test]
    fn a_duration_between_periods_rounds_up_to_the_next() {
        assert_eq!(periods_for(7.0801), 3541);
        assert_eq!(periods_for(0.0021), 2);
        assert_eq!(periods_for(0.0001), 1);
        // Far beyond the tolerance: a thousandth of a period is still a period more.
        assert_eq!(periods_for(1.0 + DT / 1000.0), 501);
    }
}
