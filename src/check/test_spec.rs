//! What a checked `test` item is, as plain data: the checker ([`super::test_item`]) produces it,
//! the script-test runner (`crate::script_test`) consumes it and adds the measuring and judging.

use crate::job::Job;
use crate::parse::ast::CompareOp;
use crate::routine::Routine;
use crate::source::Span;
use crate::terrain::spec::Terrain;
use crate::units::Dim;

/// What a test runs: a routine (a trial is one scoop) or a job (a trial is the whole job).
#[derive(Debug, Clone)]
pub enum Subject {
    Routine(Box<Routine>),
    Job(Box<Job>),
}

/// A checked `test` item: the routine (with the test's controller, if it names one) or the job,
/// the terrain, the trials and what they must show.
#[derive(Debug, Clone)]
pub struct TestSpec {
    pub name: String,
    /// The test item's name (failures point here).
    pub span: Span,
    pub subject: Subject,
    pub terrain: Terrain,
    pub trials: u32,
    /// Trial k uses seed `seed + k`, as `shovel sim` does.
    pub seed: u64,
    pub expectations: Vec<Expectation>,
}

/// What a test can ask of its trials.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Share of trials that P-stopped (a ratio: `10 %` = 0.1).
    PstopRate,
    /// Mean completion over trials (a ratio).
    Completion,
    /// Mean held volume over trials (m³), P-stopped trials with what they held.
    Volume,
    /// Mean volume with P-stopped trials counted as 0 (the paper's sweep convention, m³).
    VolumePstopZero,
    /// Largest peak force over trials (N, the norm of the force).
    PeakForce,
    /// Largest peak torque over trials (N·m).
    PeakTorque,
    /// Mean simulated duration (s).
    Duration,
    /// A job's: mean bank volume dumped over the job (m³).
    TotalVolume,
    /// A job's: mean number of scoops run (retries count as scoops).
    Scoops,
    /// A job's: mean number of scoops that ended in a protective stop.
    Pstops,
    /// A job's: mean job time, transits and dumps included (s).
    JobTime,
}

impl Metric {
    pub const ALL: [Metric; 11] = [
        Metric::PstopRate,
        Metric::Completion,
        Metric::Volume,
        Metric::VolumePstopZero,
        Metric::PeakForce,
        Metric::PeakTorque,
        Metric::Duration,
        Metric::TotalVolume,
        Metric::Scoops,
        Metric::Pstops,
        Metric::JobTime,
    ];

    /// Whether the metric measures jobs (and not single routines).
    pub fn of_jobs(self) -> bool {
        matches!(
            self,
            Metric::TotalVolume | Metric::Scoops | Metric::Pstops | Metric::JobTime
        )
    }

    /// The key written in `expect { ... }`.
    pub fn key(self) -> &'static str {
        match self {
            Metric::PstopRate => "pstop_rate",
            Metric::Completion => "completion",
            Metric::Volume => "volume",
            Metric::VolumePstopZero => "volume_pstop_zero",
            Metric::PeakForce => "peak_force",
            Metric::PeakTorque => "peak_torque",
            Metric::Duration => "duration",
            Metric::TotalVolume => "total_volume",
            Metric::Scoops => "scoops",
            Metric::Pstops => "pstops",
            Metric::JobTime => "job_time",
        }
    }

    pub fn from_key(key: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.key() == key)
    }

    pub fn dim(self) -> Dim {
        match self {
            Metric::PstopRate | Metric::Completion => Dim::NONE,
            Metric::Volume | Metric::VolumePstopZero | Metric::TotalVolume => Dim::VOLUME,
            Metric::PeakForce => Dim::FORCE,
            Metric::PeakTorque => Dim::TORQUE,
            Metric::Duration | Metric::JobTime => Dim::TIME,
            Metric::Scoops | Metric::Pstops => Dim::NONE,
        }
    }

    /// How reports show the metric: the factor from SI and the unit.
    fn display_unit(self) -> (f64, &'static str) {
        match self {
            Metric::PstopRate | Metric::Completion => (100.0, "%"),
            Metric::Volume | Metric::VolumePstopZero | Metric::TotalVolume => (1e6, "cm³"),
            Metric::PeakForce => (1.0, "N"),
            Metric::PeakTorque => (1.0, "N·m"),
            Metric::Duration | Metric::JobTime => (1.0, "s"),
            Metric::Scoops | Metric::Pstops => (1.0, ""),
        }
    }

    /// `812 cm³`, `100 %`, `52.1 N`.
    pub fn show(self, si_value: f64) -> String {
        let (factor, unit) = self.display_unit();
        let value = si_value * factor;
        if unit.is_empty() {
            // Counts per job: as few digits as the value needs (`0.25`, `9`).
            let text = format!("{value:.2}");
            return text.trim_end_matches('0').trim_end_matches('.').to_owned();
        }
        let digits = if value.abs() >= 100.0 { 0 } else { 1 };
        format!("{value:.digits$} {unit}")
    }
}

/// One line of `expect`: `volume: >= 40 cm^3`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expectation {
    pub metric: Metric,
    pub op: CompareOp,
    /// The bound in SI (ratios as fractions).
    pub bound: f64,
    /// Where it was written.
    pub span: Span,
}

impl Expectation {
    /// `volume >= 40.0 cm³`.
    pub fn describe(&self) -> String {
        format!(
            "{} {} {}",
            self.metric.key(),
            self.op.symbol(),
            self.metric.show(self.bound)
        )
    }
}
