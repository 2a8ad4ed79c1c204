//! The human metrics table `sim` and `run` print: one row per metric, mean ± sd over trials.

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
