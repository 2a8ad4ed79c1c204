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
