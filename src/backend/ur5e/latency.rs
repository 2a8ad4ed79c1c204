//! How fast the robot loop answers the robot (goal: p99 < 100 µs from a state package
//! received to its command sent, no missed cycles). A fixed histogram of 1 µs buckets filled on
//! the tick path — no allocation, no lock — and the cycles the controller ran without a fresh
//! command from us, counted two ways: gaps in the controller's timestamps (state packages we
//! never saw) and the program's echo of the sequence number (a command that arrived too late for
//! its cycle).

use serde::Serialize;
use std::time::Duration;

/// Buckets of 1 µs up to 10 ms; slower answers go into the last bucket (and `max`).
const BUCKETS: usize = 10_000;

#[derive(Clone)]
pub struct Latency {
    counts: Box<[u32; BUCKETS]>,
    samples: u64,
    max: Duration,
    total: Duration,
    /// Cycles without a fresh command (see the module docs).
    pub missed_cycles: u64,
    /// State packages the controller sent that the loop skipped or never received.
    pub skipped_packages: u64,
}

/// The numbers the README and the run's summary report.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LatencySummary {
    pub samples: u64,
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
    pub mean_us: f64,
    pub missed_cycles: u64,
    pub skipped_packages: u64,
}

impl Default for Latency {
    fn default() -> Latency {
        Latency::new()
    }
}

impl Latency {
    pub fn new() -> Latency {
        Latency {
            counts: Box::new([0; BUCKETS]),
            samples: 0,
            max: Duration::ZERO,
            total: Duration::ZERO,
            missed_cycles: 0,
            skipped_packages: 0,
        }
    }

    /// One answer: the time from a state package received to its command sent.
    pub fn add(&mut self, answer: Duration) {
        let bucket = (answer.as_micros() as usize).min(BUCKETS - 1);
        self.counts[bucket] += 1;
        self.samples += 1;
        self.max = self.max.max(answer);
        self.total += answer;
    }

    /// The upper edge (µs) of the bucket holding quantile `q` (0–1): an upper bound, good to 1 µs.
    pub fn quantile_us(&self, q: f64) -> f64 {
        if self.samples == 0 {
            return f64::NAN;
        }
        let rank = ((q * self.samples as f64).ceil() as u64).clamp(1, self.samples);
        let mut seen = 0u64;
        for (bucket, &count) in self.counts.iter().enumerate() {
            seen += u64::from(count);
            if seen >= rank {
                return (bucket + 1) as f64;
            }
        }
        self.max.as_secs_f64() * 1e6
    }

    pub fn summary(&self) -> LatencySummary {
        let mean = if self.samples == 0 {
            f64::NAN
        } else {
            self.total.as_secs_f64() * 1e6 / self.samples as f64
        };
        LatencySummary {
            samples: self.samples,
            p50_us: self.quantile_us(0.5),
            p99_us: self.quantile_us(0.99),
            max_us: self.max.as_secs_f64() * 1e6,
            mean_us: mean,
            missed_cycles: self.missed_cycles,
            skipped_packages: self.skipped_packages,
        }
    }
}

impl std::fmt::Display for LatencySummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "state → command p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs over {} cycles; {} missed cycles, {} skipped state packages",
            self.p50_us, self.p99_us, self.max_us, self.samples, self.missed_cycles, self.skipped_packages
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_the_bucket_upper_edges_of_the_ranked_samples() {
        let mut latency = Latency::new();
        // 98 answers of 10.4 µs, one of 50 µs, one of 20 ms (beyond the histogram).
        for _ in 0..98 {
            latency.add(Duration::from_nanos(10_400));
        }
        latency.add(Duration::from_micros(50));
        latency.add(Duration::from_millis(20));
        let summary = latency.summary();
        assert_eq!(summary.samples, 100);
        assert_eq!(summary.p50_us, 11.0);
        assert_eq!(summary.p99_us, 51.0);
        assert_eq!(summary.max_us, 20_000.0);
        assert!((summary.mean_us - (98.0 * 10.4 + 50.0 + 20_000.0) / 100.0).abs() < 1e-9);
    }

    #[test]
    fn no_samples_give_no_numbers() {
        assert!(Latency::new().summary().p99_us.is_nan());
    }
}
