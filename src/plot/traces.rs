//! The figure of a recorded run: stacked panels over one time axis — the plan, the attractor and
//! the tool on x, y and z; the norms of the force and torque against the P-stop limits; the
//! diagonals of the RAIC gains D (feedforward) and F (feedback) — with the phases shaded and a
//! P-stop (or E-stop) marked in every panel. Input: a [`Recording`] read back from MCAP.

use super::figure::{Axis, Band, Corner, Direction, Figure, Panel, Rule, Series, decimate, padded_range};
use super::recording::{Event, Recording};
use super::style;
use crate::trajectory::DT;

pub const POSITION: [&str; 3] = ["position x", "position y", "position z"];
pub const FORCE: &str = "force";
pub const TORQUE: &str = "torque";
pub const FEEDFORWARD: &str = "feedforward gains D";
pub const FEEDBACK: &str = "feedback gains F";
pub const PLAN: &str = "plan";
pub const ATTRACTOR: &str = "attractor";
pub const TOOL: &str = "tool";
pub const FORCE_NORM: &str = "|f|";
pub const TORQUE_NORM: &str = "|τ|";
pub const AXES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];
pub const PSTOP: &str = "P-stop";
pub const ESTOP: &str = "E-stop";

/// Points per drawn series at most (extremes kept, see [`decimate`]).
pub const MAX_POINTS: usize = 1500;

/// The figure of `recording`; `name` (the file name) goes into the title.
pub fn figure(recording: &Recording, name: &str) -> Figure {
    let end = recording.plan.last().map_or(DT, |(t, _)| t + DT).max(DT);
    // A little room after the end, so a stop on the last tick stays visible.
    let time = || Axis {
        label: "t (s)".to_owned(),
        range: 0.0..end * 1.02,
    };
    let bands = phase_bands(&recording.phases, end);
    let stops = stop_rules(&recording.events);

    let mut panels = Vec::new();
    for (axis, title) in POSITION.iter().enumerate() {
        let mut panel = Panel::new(
            title,
            time(),
            Axis {
                label: format!("{} (m)", AXES[axis]),
                range: 0.0..1.0,
            },
        );
        for (label, poses, color, dashed) in [
            (PLAN, &recording.plan, style::PLAN, false),
            (ATTRACTOR, &recording.attractor, style::ATTRACTOR, true),
            (TOOL, &recording.tool, style::TOOL, false),
        ] {
            let points: Vec<(f64, f64)> = poses.iter().map(|(t, p)| (*t, p[axis])).collect();
            let series = Series::new(label, decimate(&points, MAX_POINTS), color);
            panel.series.push(if dashed { series.dashed() } else { series });
        }
        panel.y.range = fit_series(&panel, 0.005);
        // The edge moves along x and down in z from the upper left; y starts at the entry's.
        panel.legend = if axis == 1 {
            Corner::LowerLeft
        } else {
            Corner::UpperRight
        };
        panels.push(panel);
    }

    let limits = recording.pstop_limits();
    for (title, label, offset, unit, limit) in [
        (FORCE, FORCE_NORM, 0, "N", limits.map(|l| l.force)),
        (TORQUE, TORQUE_NORM, 3, "N·m", limits.map(|l| l.torque)),
    ] {
        let mut panel = Panel::new(
            title,
            time(),
            Axis {
                label: format!("{label} ({unit})"),
                range: 0.0..1.0,
            },
        );
        let points: Vec<(f64, f64)> = recording
            .wrench
            .iter()
            .map(|(t, f)| (*t, norm3(&f[offset..offset + 3])))
            .collect();
        panel.series.push(Series::new(
            label,
            decimate(&points, MAX_POINTS),
            style::EDGE_PATH,
        ));
        if let Some(limit) = limit {
            panel.rules.push(Rule {
                label: format!("P-stop limit {limit} {unit}"),
                direction: Direction::Horizontal,
                at: limit,
                color: style::LIMIT,
            });
        }
        // The wrench grows from zero as the scoop bites.
        panel.legend = Corner::UpperLeft;
        let peak = panel.series[0].max_y().max(limit.unwrap_or(0.0));
        panel.y.range = 0.0..if peak.is_finite() && peak > 0.0 {
            peak * 1.1
        } else {
            1.0
        };
        panels.push(panel);
    }

    for (title, pick) in [(FEEDFORWARD, 0usize), (FEEDBACK, 1)] {
        let mut panel = Panel::new(
            title,
            time(),
            Axis {
                label: if pick == 0 { "diag D" } else { "diag F" }.to_owned(),
                range: -0.05..1.05,
            },
        );
        // Gains start at 1 and fall under load.
        panel.legend = Corner::LowerLeft;
        for (axis, label) in AXES.iter().enumerate() {
            let points: Vec<(f64, f64)> = recording
                .gains
                .iter()
                .map(|(t, d, f)| (*t, if pick == 0 { d[axis] } else { f[axis] }))
                .collect();
            let series = Series::new(label, decimate(&points, MAX_POINTS), style::AXES[axis]);
            // Rotation axes dashed, so the two triples tell apart where they overlap.
            panel
                .series
                .push(if axis >= 3 { series.dashed() } else { series });
        }
        panels.push(panel);
    }

    for (i, panel) in panels.iter_mut().enumerate() {
        panel.bands = bands.clone();
        if i > 0 {
            // Name the phases once, in the top panel.
            panel.bands.iter_mut().for_each(|b| b.label.clear());
        }
        panel.rules.extend(stops.iter().cloned());
    }

    let routine = recording.routine().unwrap_or("?");
    let ending = match stops.first() {
        Some(stop) => format!("{} at t = {:.3} s", stop.label, stop.at),
        None => "no stop".to_owned(),
    };
    let limits_note = if limits.is_some() {
        ""
    } else {
        "; P-stop limits not recorded"
    };
    Figure {
        title: format!("{name}: routine `{routine}`, {ending}{limits_note}"),
        columns: 1,
        panel_size: (960, 230),
        panels,
    }
}

fn norm3(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The y range of a panel's series, padded, at least `min_span` tall.
fn fit_series(panel: &Panel, min_span: f64) -> std::ops::Range<f64> {
    let values = panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    padded_range(values, 0.08, min_span).unwrap_or(0.0..1.0)
}

/// One band per run of equal `/phase` messages: from the run's first tick to the next run's
/// first tick (the last run ends at `end`).
pub fn phase_bands(phases: &[(f64, String)], end: f64) -> Vec<Band> {
    let mut bands: Vec<Band> = Vec::new();
    for (t, phase) in phases {
        match bands.last_mut() {
            Some(band) if band.label == *phase => {}
            last => {
                if let Some(band) = last {
                    band.to = *t;
                }
                bands.push(Band {
                    label: phase.clone(),
                    from: *t,
                    to: end,
                    color: style::phase_color(phase),
                });
            }
        }
    }
    bands
}

/// A vertical rule at the first P-stop and the first E-stop on `/events`. The run loop logs them
/// as `protective stop …` and `emergency stop …`.
pub fn stop_rules(events: &[Event]) -> Vec<Rule> {
    let mut rules: Vec<Rule> = Vec::new();
    for (prefix, label) in [("protective stop", PSTOP), ("emergency stop", ESTOP)] {
        if let Some(event) = events
            .iter()
            .filter(|e| e.message.starts_with(prefix))
            .min_by(|a, b| a.t.total_cmp(&b.t))
        {
            rules.push(Rule {
                label: label.to_owned(),
                direction: Direction::Vertical,
                at: event.t,
                color: style::PSTOP,
            });
        }
    }
    rules
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::{FORCE_LIMIT_KEY, TORQUE_LIMIT_KEY};

    /// A made-up run of 1000 ticks: penetrate, drag, then a P-stop at tick 700 with a force spike.
    fn recording() -> Recording {
        let mut r = Recording::default();
        r.metadata.insert("routine".into(), "synthetic".into());
        r.metadata.insert(FORCE_LIMIT_KEY.into(), "60".into());
        r.metadata.insert(TORQUE_LIMIT_KEY.into(), "10".into());
        for k in 0..1000u32 {
            let t = f64::from(k) * DT;
            let x = 0.62 - 0.04 * t;
            r.plan.push((t, [x, 0.0, -0.1]));
            r.attractor.push((t, [x + 0.001, 0.0, -0.1]));
            r.tool.push((t, [x + 0.002, 0.0, -0.1]));
            let force = if k == 700 { 61.0 } else { 20.0 };
            r.wrench.push((t, [force * 0.6, 0.0, force * 0.8, 0.0, 3.0, 4.0]));
            r.gains.push((t, [1.0, 1.0, 0.5, 1.0, 1.0, 1.0], [0.2; 6]));
            let phase = if k < 400 { "penetrate" } else { "drag" };
            r.phases.push((t, phase.into()));
        }
        r.events.push(Event {
            t: 1.4,
            level: 3,
            message: "protective stop: |f| = 61.0 N, |τ| = 5.00 N·m (cell limits 60 N, 10 N·m)".into(),
        });
        r.events.push(Event {
            t: 1.998,
            level: 2,
            message: "metrics {}".into(),
        });
        r
    }

    #[test]
    fn phases_become_contiguous_bands_in_order() {
        let phases: Vec<(f64, String)> = [
            (0.0, "penetrate"),
            (0.002, "penetrate"),
            (0.004, "drag"),
            (0.006, "settle"),
        ]
        .map(|(t, p)| (t, p.to_owned()))
        .to_vec();
        let bands = phase_bands(&phases, 0.008);
        let spans: Vec<(&str, f64, f64)> = bands.iter().map(|b| (b.label.as_str(), b.from, b.to)).collect();
        assert_eq!(
            spans,
            [
                ("penetrate", 0.0, 0.004),
                ("drag", 0.004, 0.006),
                ("settle", 0.006, 0.008)
            ]
        );
        assert!(phase_bands(&[], 1.0).is_empty());
    }

    #[test]
    fn the_pstop_is_marked_at_its_event_in_every_panel() {
        let figure = figure(&recording(), "run.mcap");
        assert_eq!(figure.panels.len(), 7);
        for panel in &figure.panels {
            let stop = panel
                .rules
                .iter()
                .find(|r| r.label == PSTOP)
                .expect("a P-stop rule");
            assert_eq!((stop.direction, stop.at), (Direction::Vertical, 1.4));
            assert_eq!(panel.bands.len(), 2, "{}", panel.title);
        }
        assert!(figure.title.contains("P-stop at t = 1.400 s"), "{}", figure.title);
        assert_eq!(figure.panels[0].bands[0].label, "penetrate");
        assert!(figure.panels[1].bands[0].label.is_empty(), "phases named once");
    }

    #[test]
    fn the_wrench_panels_show_the_norms_against_the_limits_and_keep_the_spike() {
        let figure = figure(&recording(), "run.mcap");
        let force = figure.panel(FORCE).expect("force panel");
        let norm = force.series(FORCE_NORM).expect("|f|");
        assert!(
            (norm.max_y() - 61.0).abs() < 1e-9,
            "the one-tick spike survives decimation"
        );
        assert!((norm.min_y() - 20.0).abs() < 1e-9);
        let limit = force
            .rules
            .iter()
            .find(|r| r.direction == Direction::Horizontal)
            .expect("limit");
        assert_eq!(limit.at, 60.0);
        assert!(force.y.range.end > 61.0);
        let torque = figure.panel(TORQUE).expect("torque panel");
        assert!((torque.series(TORQUE_NORM).expect("|τ|").max_y() - 5.0).abs() < 1e-9);
        assert!(torque.rules.iter().any(|r| r.at == 10.0));
    }

    #[test]
    fn positions_and_gains_carry_every_axis_in_world_units() {
        let rec = recording();
        let figure = figure(&rec, "run.mcap");
        let x = figure.panel(POSITION[0]).expect("x panel");
        for label in [PLAN, ATTRACTOR, TOOL] {
            let series = x.series(label).expect(label);
            assert_eq!(series.points.len(), 1000, "short series are not decimated");
        }
        assert_eq!(x.series(TOOL).map(|s| s.points[0].1), Some(0.622));
        assert!(x.y.range.start < 0.62 - 0.04 * 1.998 && x.y.range.end > 0.622);
        let d = figure.panel(FEEDFORWARD).expect("D panel");
        assert_eq!(d.series.len(), 6);
        assert_eq!(d.series("z").map(|s| s.points[10].1), Some(0.5));
        let f = figure.panel(FEEDBACK).expect("F panel");
        assert_eq!(f.series("rz").map(|s| s.points[10].1), Some(0.2));
        assert!(x.x.range.start == 0.0 && x.x.range.end > 1000.0 * DT && x.x.range.end < 1000.0 * DT * 1.05);
    }

    #[test]
    fn a_run_without_limits_or_stops_says_so() {
        let mut rec = recording();
        rec.metadata.remove(FORCE_LIMIT_KEY);
        rec.events.retain(|e| !e.message.starts_with("protective"));
        let figure = figure(&rec, "run.mcap");
        assert!(figure.panels.iter().all(|p| p.rules.is_empty()));
        assert!(
            figure.title.contains("no stop") && figure.title.contains("limits not recorded"),
            "{}",
            figure.title
        );
    }
}
