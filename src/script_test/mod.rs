//! Script tests: the `test` items of a `.dig` file, run in the simulator. The
//! checker reads an item into a [`TestSpec`] (plain data, [`crate::check::test_spec`]); [`run`]
//! simulates its trials in parallel and compares each expectation with what the trials measured;
//! [`junit`] writes the results for CI systems. Measuring ([`Metric::measure`]) and the comparison
//! ([`Expectation::judge`]) are pure.

pub mod junit;
pub mod run;

pub use crate::check::test_spec::{Expectation, Metric, TestSpec};
use crate::parse::ast::CompareOp;
use crate::run::job::JobTrial;
use crate::run::metrics::{Summary, TrialMetrics};

/// The runner's side of a metric: its value over what the trials measured.
impl Metric {
    /// The metric over trials, in SI (ratios as fractions). NaN when no trial measured it (the
    /// volume of robot runs), which no comparison accepts.
    pub fn measure(self, trials: &[TrialMetrics]) -> f64 {
        let summary = Summary::of(trials);
        match self {
            Metric::PstopRate => summary.pstop_rate / 100.0,
            Metric::Completion => summary.completion.mean / 100.0,
            Metric::Volume => summary.volume_cm3.mean * 1e-6,
            Metric::VolumePstopZero => summary.volume_pstop_zero_cm3.mean * 1e-6,
            Metric::PeakForce => summary.max_peak_force_n,
            Metric::PeakTorque => trials.iter().map(|t| t.peak_torque_nm).fold(f64::NAN, f64::max),
            Metric::Duration => summary.duration_s.mean,
            // A job's metrics are measured over jobs ([`Metric::measure_jobs`]).
            Metric::TotalVolume | Metric::Scoops | Metric::Pstops | Metric::JobTime => f64::NAN,
        }
    }

    /// The metric over whole jobs, in SI: the mean over trials of the job's total. A routine's
    /// metric is measured over every scoop of every trial.
    pub fn measure_jobs(self, trials: &[JobTrial]) -> f64 {
        let mean =
            |value: &dyn Fn(&JobTrial) -> f64| trials.iter().map(value).sum::<f64>() / trials.len() as f64;
        match self {
            Metric::TotalVolume => mean(&|t| t.total_volume_cm3 * 1e-6),
            Metric::Scoops => mean(&|t| t.scoops.len() as f64),
            Metric::Pstops => mean(&|t| t.pstops as f64),
            Metric::JobTime => mean(&|t| t.duration_s),
            routine_metric => {
                let scoops: Vec<TrialMetrics> = trials
                    .iter()
                    .flat_map(|t| t.scoops.iter().map(|s| s.metrics.clone()))
                    .collect();
                routine_metric.measure(&scoops)
            }
        }
    }
}

/// An expectation against what the trials measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    pub expectation: Expectation,
    pub measured: f64,
    pub holds: bool,
}

impl Expectation {
    /// Compares the measured value with the bound; NaN never holds.
    pub fn judge(&self, trials: &[TrialMetrics]) -> Verdict {
        self.verdict(self.metric.measure(trials))
    }

    /// The same over whole jobs.
    pub fn judge_jobs(&self, trials: &[JobTrial]) -> Verdict {
        self.verdict(self.metric.measure_jobs(trials))
    }

    fn verdict(&self, measured: f64) -> Verdict {
        let holds = match self.op {
            CompareOp::Less => measured < self.bound,
            CompareOp::LessEqual => measured <= self.bound,
            CompareOp::Greater => measured > self.bound,
            CompareOp::GreaterEqual => measured >= self.bound,
        };
        Verdict {
            expectation: *self,
            measured,
            holds,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::Span;

    fn trial(pstop: bool, completion: f64, volume_cm3: f64, force: f64) -> TrialMetrics {
        TrialMetrics {
            routine: "r".into(),
            terrain: "pebbles".into(),
            controller: "raic_paper".into(),
            seed: 0,
            volume_cm3: Some(volume_cm3),
            pstop,
            completion,
            peak_force_n: force,
            peak_torque_nm: force / 10.0,
            duration_s: 20.0,
            ending: if pstop { "pstop" } else { "completed" },
        }
    }

    fn expect(metric: Metric, op: CompareOp, bound: f64) -> Expectation {
        Expectation {
            metric,
            op,
            bound,
            span: Span::default(),
        }
    }

    #[test]
    fn ratios_are_fractions_and_volumes_cubic_metres() {
        let trials = [trial(true, 40.0, 600.0, 61.0), trial(false, 100.0, 800.0, 52.0)];
        assert_eq!(Metric::PstopRate.measure(&trials), 0.5);
        assert_eq!(Metric::Completion.measure(&trials), 0.7);
        assert!((Metric::Volume.measure(&trials) - 700e-6).abs() < 1e-15);
        assert!((Metric::VolumePstopZero.measure(&trials) - 400e-6).abs() < 1e-15);
        assert_eq!(Metric::PeakForce.measure(&trials), 61.0);
        assert_eq!(Metric::PeakTorque.measure(&trials), 6.1);
    }

    #[test]
    fn each_operator_compares_as_written_and_the_bound_itself_is_inclusive_only_for_or_equal() {
        let trials = [trial(false, 100.0, 800.0, 60.0)];
        use CompareOp::*;
        assert!(expect(Metric::PeakForce, LessEqual, 60.0).judge(&trials).holds);
        assert!(!expect(Metric::PeakForce, Less, 60.0).judge(&trials).holds);
        assert!(expect(Metric::PeakForce, GreaterEqual, 60.0).judge(&trials).holds);
        assert!(!expect(Metric::PeakForce, Greater, 60.0).judge(&trials).holds);
        assert!(
            expect(Metric::Completion, GreaterEqual, 0.95)
                .judge(&trials)
                .holds
        );
    }

    #[test]
    fn an_unmeasured_metric_never_holds() {
        let mut robot = trial(false, 100.0, 0.0, 50.0);
        robot.volume_cm3 = None;
        let verdict = expect(Metric::Volume, CompareOp::GreaterEqual, 0.0).judge(&[robot]);
        assert!(verdict.measured.is_nan());
        assert!(!verdict.holds);
    }
}
