//! The metrics of a trial and their summary over trials: what `shovel sim`
//! prints as a table and as JSON lines, and what `test` items' expectations compare against.

use super::Outcome;
use crate::routine::Routine;
use serde::Serialize;

/// One trial, as a `sim --format json` line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialMetrics {
    pub routine: String,
    pub terrain: String,
    pub controller: String,
    pub seed: u64,
    /// In-situ (bank) volume the scoop holds at the end (cm³); `None` (JSON `null`) on the robot,
    /// which cannot see into the scoop.
    pub volume_cm3: Option<f64>,
    pub pstop: bool,
    /// 0–100.
    pub completion: f64,
    pub peak_force_n: f64,
    pub peak_torque_nm: f64,
    /// Simulated time of the run (s).
    pub duration_s: f64,
    /// `completed`, `settle_timeout`, `pstop`, `estop`, `guard`, `failed` or `interrupted`.
    pub ending: &'static str,
}

impl TrialMetrics {
    /// The line for `routine`'s run on `terrain` (the robot's runs say `robot`), ending in
    /// `outcome`; `volume_cm3` is `None` where nothing can see into the scoop.
    pub fn of(
        routine: &Routine,
        terrain: &str,
        seed: u64,
        volume_cm3: Option<f64>,
        outcome: &Outcome,
    ) -> TrialMetrics {
        TrialMetrics {
            routine: routine.name.clone(),
            terrain: terrain.to_owned(),
            controller: routine.controller.name.clone(),
            seed,
            volume_cm3,
            pstop: outcome.ending.is_pstop(),
            completion: outcome.completion,
            peak_force_n: outcome.peak_force,
            peak_torque_nm: outcome.peak_torque,
            duration_s: outcome.duration(),
            ending: outcome.ending.name(),
        }
    }
}

/// Mean and sample standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    pub mean: f64,
    pub sd: f64,
}

impl Spread {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Spread {
        let values: Vec<f64> = values.into_iter().collect();
        let n = values.len() as f64;
        if values.is_empty() {
            return Spread {
                mean: f64::NAN,
                sd: f64::NAN,
            };
        }
        let mean = values.iter().sum::<f64>() / n;
        let sd = if values.len() > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        Spread { mean, sd }
    }
}

/// The summary over trials (the table `shovel sim` prints).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    pub trials: usize,
    /// Share of trials that P-stopped, 0–100.
    pub pstop_rate: f64,
    pub completion: Spread,
    pub volume_cm3: Spread,
    /// Volume with P-stopped trials counted as 0 (the paper's sweep convention).
    pub volume_pstop_zero_cm3: Spread,
    pub peak_force_n: Spread,
    pub peak_torque_nm: Spread,
    pub duration_s: Spread,
    /// Largest peak force over trials (N).
    pub max_peak_force_n: f64,
}

impl Summary {
    pub fn of(trials: &[TrialMetrics]) -> Summary {
        let stops = trials.iter().filter(|t| t.pstop).count();
        Summary {
            trials: trials.len(),
            pstop_rate: if trials.is_empty() {
                0.0
            } else {
                100.0 * stops as f64 / trials.len() as f64
            },
            completion: Spread::of(trials.iter().map(|t| t.completion)),
            volume_cm3: Spread::of(trials.iter().filter_map(|t| t.volume_cm3)),
            volume_pstop_zero_cm3: Spread::of(
                trials
                    .iter()
                    .filter_map(|t| if t.pstop { Some(0.0) } else { t.volume_cm3 }),
            ),
            peak_force_n: Spread::of(trials.iter().map(|t| t.peak_force_n)),
            peak_torque_nm: Spread::of(trials.iter().map(|t| t.peak_torque_nm)),
            duration_s: Spread::of(trials.iter().map(|t| t.duration_s)),
            max_peak_force_n: trials.iter().map(|t| t.peak_force_n).fold(0.0, f64::max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_is_the_mean_and_the_sample_standard_deviation() {
        let s = Spread::of([2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(s.mean, 5.0);
        assert!((s.sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(Spread::of([3.0]).sd, 0.0);
    }

    fn trial(pstop: bool, volume_cm3: f64, peak_force_n: f64) -> TrialMetrics {
        TrialMetrics {
            routine: "r".into(),
            terrain: "gravel".into(),
            controller: "raic_paper".into(),
            seed: 0,
            volume_cm3: Some(volume_cm3),
            pstop,
            completion: if pstop { 20.0 } else { 100.0 },
            peak_force_n,
            peak_torque_nm: 1.0,
            duration_s: 18.0,
            ending: if pstop { "pstop" } else { "completed" },
        }
    }

    /// The P-stop rate is the stopped share in %; the volume is what each scoop held, and the
    /// paper's convention counts a stopped one as 0; the largest peak force is the maximum.
    #[test]
    fn a_summary_counts_the_stopped_share_and_zeroes_only_the_stopped_volumes() {
        let trials = [
            trial(true, 10.0, 61.0),
            trial(false, 100.0, 40.0),
            trial(true, 20.0, 60.5),
            trial(false, 120.0, 30.0),
        ];
        let summary = Summary::of(&trials);
        assert_eq!(summary.trials, 4);
        assert_eq!(summary.pstop_rate, 50.0);
        assert_eq!(summary.volume_cm3.mean, 62.5);
        assert_eq!(summary.volume_pstop_zero_cm3.mean, 55.0);
        assert_eq!(summary.completion.mean, 60.0);
        assert_eq!(summary.max_peak_force_n, 61.0);
        assert_eq!(Summary::of(&trials[1..2]).pstop_rate, 0.0);
        assert_eq!(Summary::of(&[]).pstop_rate, 0.0);
    }
}
