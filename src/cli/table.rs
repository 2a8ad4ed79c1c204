//! The human metrics table `sim` and `run` print: one row per metric, mean ± sd over trials.

use crate::run::job::JobTrial;
use crate::run::metrics::{Spread, Summary, TrialMetrics};

/// `trials` must not be empty; `origin` ends the heading (`from seed 0`, `on 127.0.0.1`).
pub(super) fn metrics(trials: &[TrialMetrics], origin: &str) -> String {
    let s = Summary::of(trials);
    let Some(first) = trials.first() else {
        return String::new();
    };
    let spread = |x: Spread, unit: &str, digits: usize| {
        if x.mean.is_nan() {
            "— (not measured)".to_owned()
        } else if s.trials > 1 {
            format!("{:.digits$} ± {:.digits$} {unit}", x.mean, x.sd)
        } else {
            format!("{:.digits$} {unit}", x.mean)
        }
    };
    let stops = trials.iter().filter(|t| t.pstop).count();
    let rows = [
        (
            "P-stop rate",
            format!("{:.0} % ({stops} of {})", s.pstop_rate, s.trials),
        ),
        ("completion", spread(s.completion, "%", 1)),
        ("volume", spread(s.volume_cm3, "cm³", 0)),
        ("volume, P-stop = 0", spread(s.volume_pstop_zero_cm3, "cm³", 0)),
        (
            "peak force",
            format!(
                "{}  (max {:.1} N)",
                spread(s.peak_force_n, "N", 1),
                s.max_peak_force_n
            ),
        ),
        ("peak torque", spread(s.peak_torque_nm, "N·m", 2)),
        ("duration", spread(s.duration_s, "s", 2)),
    ];
    let interrupted = trials.iter().filter(|t| t.ending == "interrupted").count();
    let mut out = format!(
        "routine `{}` · terrain `{}` · controller `{}` · {} trial{} {origin}{}\n",
        first.routine,
        first.terrain,
        first.controller,
        s.trials,
        if s.trials == 1 { "" } else { "s" },
        if interrupted > 0 {
            " (the last one interrupted)"
        } else {
            ""
        }
    );
    for (name, value) in rows {
        out.push_str(&format!("  {name:<20} {value}\n"));
    }
    out
}

/// A job's scoops (its first trial's) and the job's totals over `trials` (not empty).
pub(super) fn job(trials: &[JobTrial], origin: &str) -> String {
    let Some(first) = trials.first() else {
        return String::new();
    };
    let mut out = format!(
        "job `{}` · terrain `{}` · {} trial{} {origin}\n",
        first.job,
        first.terrain,
        trials.len(),
        if trials.len() == 1 { "" } else { "s" }
    );
    out.push_str(&format!("scoops of trial 0 (seed {}):\n", first.seed));
    out.push_str("  scoop  routine            entry x, y (m)   touch   volume    stop  completion  peak force  job time\n");
    for s in &first.scoops {
        let which = format!("{}{}", s.scoop, if s.retry { "r" } else { "" });
        let touch = s
            .touch_depth_m
            .map_or("—".to_owned(), |d| format!("{:+.1} cm", -d * 100.0));
        let (volume, stop) = match &s.refused {
            Some(_) => ("refused".to_owned(), ""),
            None => (
                format!("{:.0} cm³", s.metrics.volume_cm3.unwrap_or(f64::NAN)),
                if s.metrics.pstop { "P-stop" } else { "" },
            ),
        };
        out.push_str(&format!(
            "  {which:<6} {:<18} {:>6.3}, {:>6.3}  {touch:>8} {volume:>9} {stop:>7} {:>9.0} % {:>9.1} N {:>7.1} s\n",
            s.metrics.routine,
            s.entry[0],
            s.entry[1],
            s.metrics.completion,
            s.metrics.peak_force_n,
            s.job_time_s
        ));
    }
    if let Some(why) = &first.ended_early {
        out.push_str(&format!("  ended early: {why}\n"));
    }
    let spread = |values: Vec<f64>, unit: &str, digits: usize| {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        if values.len() < 2 {
            return format!("{mean:.digits$} {unit}");
        }
        let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        format!("{mean:.digits$} ± {sd:.digits$} {unit}")
    };
    let rows = [
        (
            "total volume",
            spread(trials.iter().map(|t| t.total_volume_cm3).collect(), "cm³", 0),
        ),
        (
            "scoops",
            spread(trials.iter().map(|t| t.scoops.len() as f64).collect(), "", 1),
        ),
        (
            "P-stops",
            spread(trials.iter().map(|t| t.pstops as f64).collect(), "", 1),
        ),
        (
            "job time",
            spread(trials.iter().map(|t| t.duration_s).collect(), "s", 0),
        ),
    ];
    out.push_str("the job:\n");
    for (name, value) in rows {
        out.push_str(&format!("  {name:<20} {}\n", value.trim_end()));
    }
    out
}
