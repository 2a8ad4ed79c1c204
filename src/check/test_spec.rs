//! What a checked `test` item is, as plain data: the checker ([`super::test_item`]) produces it,
//! the script-test runner (`crate::script_test`) consumes it and adds the measuring and judging.

use crate::parse::ast::CompareOp;
use crate::routine::Routine;
use crate::source::Span;
use crate::terrain::spec::Terrain;
use crate::units::Dim;

/// A checked `test` item: the routine (with the test's controller, if it names one), the terrain,
/// the trials and what they must show.
#[derive(Debug, Clone)]
pub struct TestSpec {
    pub name: String,
    /// The test item's name (failures point here).
    pub span: Span,
    pub routine: Routine,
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
}

impl Metric {
    pub const ALL: [Metric; 7] = [
        Metric::PstopRate,
        Metric::Completion,
        Metric::Volume,
        Metric::VolumePstopZero,
        Metric::PeakForce,
        Metric::PeakTorque,
        Metric::Duration,
    ];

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
        }
    }

    pub fn from_key(key: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.key() == key)
    }

    pub fn dim(self) -> Dim {
        match self {
            Metric::PstopRate | Metric::Completion => Dim::NONE,
            Metric::Volume | Metric::VolumePstopZero => Dim::VOLUME,
            Metric::PeakForce => Dim::FORCE,
            Metric::PeakTorque => Dim::TORQUE,
            Metric::Duration => Dim::TIME,
        }
    }

    /// How reports show the metric: the factor from SI and the unit.
    fn display_unit(self) -> (f64, &'static str) {
        match self {
            Metric::PstopRate | Metric::Completion => (100.0, "%"),
            Metric::Volume | Metric::VolumePstopZero => (1e6, "cm³"),
            Metric::PeakForce => (1.0, "N"),
            Metric::PeakTorque => (1.0, "N·m"),
            Metric::Duration => (1.0, "s"),
        }
    }

    /// `812 cm³`, `100 %`, `52.1 N`.
    pub fn show(self, si_value: f64) -> String {
        let (factor, unit) = self.display_unit();
        let value = si_value * factor;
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
