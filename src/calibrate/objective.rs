//! The objective a calibration minimises, and the verdicts reported beside it: pure functions of
//! what a cell measured and what its simulated trials showed. Nothing here runs a simulation.
//!
//! Per fitted cell with n measured and m simulated trials, each metric the lab measured adds one
//! term (a metric it did not measure adds nothing):
//!
//! - **P-stops**: the binomial deviance of the measured P-stop rate r against the simulated rate
//!   p, D = 2n [r ln(r/p) + (1 − r) ln((1 − r)/(1 − p))] (with 0 ln 0 = 0): zero when the rates
//!   match, χ²-like otherwise. p is clamped to at least 0.5/m where r > 0 and to at most
//!   1 − 0.5/m where r < 1, so the deviance stays finite when no (or every) simulated trial
//!   P-stopped, and a match at 0 % or 100 % still costs nothing.
//! - **completion**: ((c_sim − c_meas) / s)², with s = `completion_scale` (15 points).
//! - **volume** (means with P-stops counted as 0): (ln((v_sim + v0) / (v_meas + v0)) / ln f)²,
//!   with the floor v0 = `volume_floor` (5 cm³), so near-empty scoops compare by absolute
//!   difference rather than by ratio, and f = `volume_factor` (1.33): a volume off by the factor
//!   f costs as much as a completion off by s.
//!
//! A cell costs w_p D + w_c E_c + w_v E_v with the weights of `objective`; the total is the sum
//! over the fitted cells. Tolerance verdicts ([`Within`]) use fixed bands: P-stop rate within ±20
//! points, completion within ±15 points, volume within the factor f (with the floor v0), edges
//! included. Per terrain, [`ranking`] says whether the conditions' simulated volumes come in the
//! measured order.

use crate::check::calibration::spec::Measured;
pub use crate::check::calibration::spec::{PstopVolume, Settings};
use crate::run::metrics::Spread;
use serde::{Deserialize, Serialize};

/// How far a simulated P-stop rate may be from the measured one and still be "within tolerance"
/// (ratio: 20 points).
pub const PSTOP_TOLERANCE: f64 = 0.20;
/// The same for completion (15 points).
pub const COMPLETION_TOLERANCE: f64 = 0.15;
/// Floating-point slack at the tolerance edges: a difference of exactly 20 points is within.
const EDGE: f64 = 1e-9;

/// What one cell's simulated trials showed: counts, means and their standard errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Simulated {
    pub trials: u32,
    pub pstops: u32,
    /// Mean completion (ratio) and its standard error.
    pub completion: f64,
    pub completion_se: f64,
    /// Mean volume, P-stopped trials counted as the convention says (cm³), and its standard
    /// error.
    pub volume_cm3: f64,
    pub volume_se_cm3: f64,
}

impl Simulated {
    /// From `(pstop, completion ratio, held volume cm³)` per trial, a P-stopped trial's volume
    /// counted as `pstop_volume` says. Standard errors are the sample standard deviation over
    /// the trials divided by √m (0 for one trial).
    pub fn of(trials: &[(bool, f64, f64)], pstop_volume: PstopVolume) -> Simulated {
        let m = trials.len().max(1) as f64;
        let se = |values: Vec<f64>| Spread::of(values).sd / m.sqrt();
        let completion = Spread::of(trials.iter().map(|t| t.1));
        let volumes: Vec<f64> = trials
            .iter()
            .map(|&(p, _, v)| {
                if p && pstop_volume == PstopVolume::Zero {
                    0.0
                } else {
                    v
                }
            })
            .collect();
        let volume = Spread::of(volumes.iter().copied());
        Simulated {
            trials: trials.len() as u32,
            pstops: trials.iter().filter(|t| t.0).count() as u32,
            completion: completion.mean,
            completion_se: se(trials.iter().map(|t| t.1).collect()),
            volume_cm3: volume.mean,
            volume_se_cm3: se(volumes),
        }
    }

    pub fn pstop_rate(&self) -> f64 {
        f64::from(self.pstops) / f64::from(self.trials.max(1))
    }

    /// Standard error of the P-stop rate: the sample standard deviation of the 0/1 outcomes
    /// over √m.
    pub fn pstop_se(&self) -> f64 {
        let m = f64::from(self.trials);
        if self.trials < 2 {
            return 0.0;
        }
        let p = self.pstop_rate();
        (p * (1.0 - p) * m / (m - 1.0)).sqrt() / m.sqrt()
    }
}

/// The binomial deviance of a measured rate `r` over `n` trials against a simulated rate `p`
/// over `m` trials (see the module docs for the clamp).
pub fn deviance(r: f64, n: u32, p: f64, m: u32) -> f64 {
    let floor = 0.5 / f64::from(m.max(1));
    let mut p = p;
    if r > 0.0 {
        p = p.max(floor);
    }
    if r < 1.0 {
        p = p.min(1.0 - floor);
    }
    let term = |a: f64, b: f64| if a <= 0.0 { 0.0 } else { a * (a / b).ln() };
    (2.0 * f64::from(n) * (term(r, p) + term(1.0 - r, 1.0 - p))).max(0.0)
}

/// ((sim − measured) / scale)², ratios.
pub fn completion_error(sim: f64, measured: f64, scale: f64) -> f64 {
    ((sim - measured) / scale).powi(2)
}

/// ln((sim + v0) / (measured + v0)): how many times larger the simulated volume is, floored.
fn volume_log_ratio(sim: f64, measured: f64, settings: &Settings) -> f64 {
    let v0 = settings.volume_floor_cm3;
    ((sim + v0) / (measured + v0)).ln()
}

/// (ln((sim + v0) / (measured + v0)) / ln f)², volumes in cm³.
pub fn volume_error(sim: f64, measured: f64, settings: &Settings) -> f64 {
    (volume_log_ratio(sim, measured, settings) / settings.volume_factor.ln()).powi(2)
}

/// One cell's unweighted terms (0 where the metric was not measured).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Terms {
    pub pstop: f64,
    pub completion: f64,
    pub volume: f64,
}

impl Terms {
    pub fn of(measured: &Measured, sim: &Simulated, settings: &Settings) -> Terms {
        Terms {
            pstop: measured.pstop_rate.map_or(0.0, |r| {
                deviance(r, measured.trials, sim.pstop_rate(), sim.trials)
            }),
            completion: measured.completion.map_or(0.0, |c| {
                completion_error(sim.completion, c, settings.completion_scale)
            }),
            volume: measured
                .volume_cm3
                .map_or(0.0, |v| volume_error(sim.volume_cm3, v, settings)),
        }
    }

    /// w_p D + w_c E_c + w_v E_v.
    pub fn weighted(&self, settings: &Settings) -> f64 {
        settings.pstop * self.pstop + settings.completion * self.completion + settings.volume * self.volume
    }
}

/// Whether each measured metric is within its tolerance band (`None`: not measured).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Within {
    pub pstop: Option<bool>,
    pub completion: Option<bool>,
    pub volume: Option<bool>,
}

impl Within {
    pub fn of(measured: &Measured, sim: &Simulated, settings: &Settings) -> Within {
        Within {
            pstop: measured
                .pstop_rate
                .map(|r| (sim.pstop_rate() - r).abs() <= PSTOP_TOLERANCE + EDGE),
            completion: measured
                .completion
                .map(|c| (sim.completion - c).abs() <= COMPLETION_TOLERANCE + EDGE),
            volume: measured.volume_cm3.map(|v| {
                volume_log_ratio(sim.volume_cm3, v, settings).abs() <= settings.volume_factor.ln() + EDGE
            }),
        }
    }

    /// Every measured metric within its band (`None` when nothing was measured).
    pub fn all(&self) -> Option<bool> {
        let flags: Vec<bool> = [self.pstop, self.completion, self.volume]
            .into_iter()
            .flatten()
            .collect();
        (!flags.is_empty()).then(|| flags.iter().all(|&f| f))
    }
}

/// How many pairs of a terrain's conditions come in the measured order of volume.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Ranking {
    /// Pairs whose measured volumes differ (a measured tie says nothing about order).
    pub pairs: usize,
    /// Of those, the pairs whose simulated volumes are ordered the same way.
    pub concordant: usize,
}

impl Ranking {
    pub fn matches(&self) -> bool {
        self.concordant == self.pairs
    }
}

/// The ranking of `(measured, simulated)` volumes of one terrain's conditions.
pub fn ranking(volumes: &[(f64, f64)]) -> Ranking {
    let mut pairs = 0;
    let mut concordant = 0;
    for (i, a) in volumes.iter().enumerate() {
        for b in &volumes[i + 1..] {
            let measured = a.0.total_cmp(&b.0);
            if measured.is_eq() {
                continue;
            }
            pairs += 1;
            if a.1.total_cmp(&b.1) == measured {
                concordant += 1;
            }
        }
    }
    Ranking { pairs, concordant }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sim(trials: u32, pstops: u32, completion: f64, volume_cm3: f64) -> Simulated {
        Simulated {
            trials,
            pstops,
            completion,
            completion_se: 0.0,
            volume_cm3,
            volume_se_cm3: 0.0,
        }
    }

    fn measured(pstop: f64, completion: f64, volume: f64) -> Measured {
        Measured {
            trials: 12,
            pstop_rate: Some(pstop),
            completion: Some(completion),
            volume_cm3: Some(volume),
        }
    }

    #[test]
    fn the_deviance_is_zero_when_the_rates_match_and_grows_away_from_the_match() {
        assert_eq!(deviance(0.25, 12, 0.25, 12), 0.0);
        assert_eq!(deviance(0.0, 12, 0.0, 6), 0.0, "no P-stops on either side");
        assert_eq!(
            deviance(1.0, 12, 1.0, 6),
            0.0,
            "P-stops on every trial on either side"
        );
        let near = deviance(0.25, 12, 0.35, 12);
        let far = deviance(0.25, 12, 0.6, 12);
        assert!(0.0 < near && near < far, "{near} {far}");
        // More measured trials: the same difference is better established.
        assert!(deviance(0.25, 24, 0.35, 12) > near);
    }

    #[test]
    fn the_deviance_stays_finite_where_the_simulation_saw_none_or_all() {
        // r = 25 % against p = 0 of 4 trials: p is taken as 0.5/4.
        let d = deviance(0.25, 12, 0.0, 4);
        assert!(d.is_finite());
        assert!((d - deviance(0.25, 12, 0.125, 4)).abs() < 1e-12);
        let d = deviance(0.25, 12, 1.0, 4);
        assert!((d - deviance(0.25, 12, 0.875, 4)).abs() < 1e-12);
        assert!(deviance(0.0, 12, 1.0, 4).is_finite());
    }

    #[test]
    fn completion_and_volume_errors_cost_one_at_their_scale() {
        assert!((completion_error(0.70, 0.85, 0.15) - 1.0).abs() < 1e-12);
        let settings = Settings::default();
        // (133 + 5) / (100 + 5) is not 1.33: the floor counts.
        let at_factor = 1.33 * 105.0 - 5.0;
        assert!((volume_error(at_factor, 100.0, &settings) - 1.0).abs() < 1e-12);
        assert!((volume_error(100.0, at_factor, &settings) - 1.0).abs() < 1e-12);
        assert_eq!(volume_error(0.0, 0.0, &settings), 0.0);
        // Near-empty scoops: 0 against 2 cm³ is a small error, not an infinite one.
        assert!(volume_error(0.0, 2.0, &settings) < 2.0);
    }

    #[test]
    fn a_cell_costs_its_weighted_terms_and_unmeasured_metrics_cost_nothing() {
        let settings = Settings {
            pstop: 2.0,
            completion: 3.0,
            volume: 0.5,
            ..Settings::default()
        };
        let s = sim(12, 6, 0.55, 200.0);
        let m = measured(0.25, 0.85, 134.5);
        let terms = Terms::of(&m, &s, &settings);
        assert!((terms.completion - 4.0).abs() < 1e-12);
        let total = terms.weighted(&settings);
        assert!((total - (2.0 * terms.pstop + 12.0 + 0.5 * terms.volume)).abs() < 1e-12);
        let only_volume = Measured {
            pstop_rate: None,
            completion: None,
            ..m
        };
        let terms = Terms::of(&only_volume, &s, &settings);
        assert_eq!((terms.pstop, terms.completion), (0.0, 0.0));
        assert!(terms.volume > 0.0);
    }

    #[test]
    fn tolerance_flags_hold_at_their_edges_and_fail_just_past_them() {
        let settings = Settings::default();
        let m = measured(0.25, 0.80, 100.0);
        // 45 % against 25 %: exactly 20 points. 95 % against 80 %: exactly 15 points.
        let at_factor = 1.33 * 105.0 - 5.0;
        let edge = Within::of(&m, &sim(20, 9, 0.95, at_factor), &settings);
        assert_eq!(edge.pstop, Some(true));
        assert_eq!(edge.completion, Some(true));
        assert_eq!(edge.volume, Some(true));
        assert_eq!(edge.all(), Some(true));
        let below = Within::of(&m, &sim(20, 1, 0.65, 105.0 / 1.33 - 5.0), &settings);
        assert_eq!(
            (below.pstop, below.completion, below.volume),
            (Some(true), Some(true), Some(true))
        );
        let past = Within::of(&m, &sim(100, 46, 0.951, at_factor + 0.01), &settings);
        assert_eq!(past.pstop, Some(false));
        assert_eq!(past.completion, Some(false));
        assert_eq!(past.volume, Some(false));
        assert_eq!(past.all(), Some(false));
        let nothing = Measured {
            trials: 1,
            pstop_rate: None,
            completion: None,
            volume_cm3: None,
        };
        assert_eq!(Within::of(&nothing, &sim(2, 0, 1.0, 1.0), &settings).all(), None);
    }

    #[test]
    fn simulated_means_count_pstops_as_empty_and_report_standard_errors() {
        let s = Simulated::of(&[(true, 0.4, 300.0), (false, 1.0, 500.0)], PstopVolume::Zero);
        assert_eq!((s.trials, s.pstops), (2, 1));
        assert_eq!(s.volume_cm3, 250.0);
        assert!((s.completion - 0.7).abs() < 1e-12);
        // sd of {0.4, 1.0} is 0.3·√2; over √2 trials: 0.3.
        assert!((s.completion_se - 0.3).abs() < 1e-12);
        assert!((s.pstop_se() - 0.5).abs() < 1e-12);
        assert_eq!(
            Simulated::of(&[(false, 1.0, 10.0)], PstopVolume::Zero).pstop_se(),
            0.0
        );
    }

    #[test]
    fn a_ranking_matches_when_every_measured_order_is_kept() {
        assert!(ranking(&[(100.0, 10.0), (200.0, 20.0), (300.0, 25.0)]).matches());
        let swapped = ranking(&[(100.0, 30.0), (200.0, 20.0), (300.0, 25.0)]);
        assert_eq!(
            swapped,
            Ranking {
                pairs: 3,
                concordant: 1
            }
        );
        assert!(!swapped.matches());
        // A measured tie constrains nothing; one condition has nothing to rank.
        assert_eq!(ranking(&[(100.0, 10.0), (100.0, 20.0)]).pairs, 0);
        assert!(ranking(&[(100.0, 1.0)]).matches());
    }
}
