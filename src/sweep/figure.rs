//! The sweep's figure as numbers, in the style of the paper's Fig. 4: one panel per terrain, one
//! bar per setting (the baseline first), its height the mean volume over the trials with a
//! P-stopped trial counted as 0 cm³ (the paper's convention), ± one sample standard deviation;
//! P-stops and settings refused by preflight are marked. Pure, so the numbers are tested here
//! and [`super::svg`] only draws them.

use crate::run::metrics::Spread;

/// One row of the results, as the figure sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    pub setting: usize,
    pub terrain: usize,
    pub outcome: Outcome,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    Refused,
    Trial { volume_cm3: Option<f64>, pstop: bool },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub title: String,
    pub caption: String,
    /// The y axis' top (cm³), shared by the panels so they compare at a glance.
    pub y_max_cm3: f64,
    pub panels: Vec<Panel>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub terrain: String,
    pub bars: Vec<Bar>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    pub label: String,
    pub baseline: bool,
    pub value: BarValue,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BarValue {
    /// Preflight refused the setting: no bar, a mark.
    Refused,
    /// No trial of this setting and terrain finished (an interrupted sweep).
    Missing,
    Ran {
        /// Volume with P-stops as 0 (cm³).
        volume: Spread,
        trials: usize,
        pstops: usize,
    },
}

/// Builds the figure; `settings[0]` is the baseline.
pub fn figure(title: &str, settings: &[String], terrains: &[String], observations: &[Observation]) -> Figure {
    let panels: Vec<Panel> = terrains
        .iter()
        .enumerate()
        .map(|(t, terrain)| Panel {
            terrain: terrain.clone(),
            bars: settings
                .iter()
                .enumerate()
                .map(|(s, label)| Bar {
                    label: label.clone(),
                    baseline: s == 0,
                    value: bar_value(observations.iter().filter(|o| o.setting == s && o.terrain == t)),
                })
                .collect(),
        })
        .collect();
    let top = panels
        .iter()
        .flat_map(|p| &p.bars)
        .filter_map(|b| match b.value {
            BarValue::Ran { volume, .. } if volume.mean.is_finite() => Some(volume.mean + volume.sd.max(0.0)),
            _ => None,
        })
        .fold(0.0, f64::max);
    let trials: Vec<usize> = panels
        .iter()
        .flat_map(|p| &p.bars)
        .filter_map(|b| match b.value {
            BarValue::Ran { trials, .. } => Some(trials),
            _ => None,
        })
        .collect();
    let trials_text = match (trials.iter().min(), trials.iter().max()) {
        (Some(a), Some(b)) if a == b => format!("{a} trials"),
        (Some(a), Some(b)) => format!("{a}–{b} trials"),
        _ => "no trials".to_owned(),
    };
    Figure {
        title: title.to_owned(),
        caption: format!(
            "Mean scooped volume ± sd over {trials_text} per setting and terrain; a P-stopped trial counts as 0 cm³ (as in the paper). \"P k/n\": k of n trials P-stopped; \"refused\": preflight refused the setting."
        ),
        y_max_cm3: nice_ceiling(top * 1.1),
        panels,
    }
}

fn bar_value<'a>(observations: impl Iterator<Item = &'a Observation>) -> BarValue {
    let mut volumes = Vec::new();
    let mut pstops = 0;
    let mut refused = false;
    for o in observations {
        match o.outcome {
            Outcome::Refused => refused = true,
            Outcome::Trial { pstop: true, .. } => {
                pstops += 1;
                volumes.push(0.0);
            }
            Outcome::Trial {
                volume_cm3: Some(v), ..
            } => volumes.push(v),
            Outcome::Trial { volume_cm3: None, .. } => {}
        }
    }
    if refused {
        BarValue::Refused
    } else if volumes.is_empty() {
        BarValue::Missing
    } else {
        BarValue::Ran {
            trials: volumes.len(),
            pstops,
            volume: Spread::of(volumes),
        }
    }
}

/// The figure as a table for the terminal: a row per setting, a column per terrain, each cell
/// the bar's mean ± sd (cm³, P-stops as 0) and its P-stop count. A cell with fewer trials than
/// the fullest one (an interrupted sweep, a shard) says how many it has.
pub fn summary(figure: &Figure) -> String {
    let Some(first) = figure.panels.first() else {
        return String::new();
    };
    let most = figure
        .panels
        .iter()
        .flat_map(|p| &p.bars)
        .filter_map(|b| match b.value {
            BarValue::Ran { trials, .. } => Some(trials),
            _ => None,
        })
        .max()
        .unwrap_or(0);
    let cell = |value: &BarValue| match *value {
        BarValue::Refused => "refused".to_owned(),
        BarValue::Missing => "—".to_owned(),
        BarValue::Ran {
            volume,
            trials,
            pstops,
        } => {
            let stops = if pstops > 0 {
                format!(" P {pstops}/{trials}")
            } else {
                String::new()
            };
            let short = if trials < most {
                format!(", {trials} of {most} trials")
            } else {
                String::new()
            };
            format!("{:.0} ± {:.0}{stops}{short}", volume.mean, volume.sd)
        }
    };
    let mut rows: Vec<Vec<String>> = vec![
        std::iter::once("setting".to_owned())
            .chain(figure.panels.iter().map(|p| p.terrain.clone()))
            .collect(),
    ];
    for (s, bar) in first.bars.iter().enumerate() {
        let mut row = vec![bar.label.clone()];
        row.extend(
            figure
                .panels
                .iter()
                .map(|p| p.bars.get(s).map_or_else(String::new, |b| cell(&b.value))),
        );
        rows.push(row);
    }
    let width = |c: usize| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0);
    let widths: Vec<usize> = (0..rows[0].len()).map(width).collect();
    let mut out = String::from("volume (cm³, mean ± sd, a P-stop counts as 0):\n");
    for row in &rows {
        let line: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(text, w)| format!("{text}{}", " ".repeat(w - text.chars().count())))
            .collect();
        out.push_str(&format!("  {}\n", line.join("   ").trim_end()));
    }
    out
}

/// The smallest of 1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8 × 10^k at or above `value` (at least 1): a
/// readable axis top that wastes at most a quarter of the panel.
pub fn nice_ceiling(value: f64) -> f64 {
    if !(value.is_finite() && value > 1.0) {
        return 1.0;
    }
    let scale = 10f64.powf(value.log10().floor());
    [1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0]
        .into_iter()
        .map(|m| m * scale)
        .find(|&v| v >= value * (1.0 - 1e-12))
        .unwrap_or(10.0 * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(setting: usize, terrain: usize, volume: f64, pstop: bool) -> Observation {
        Observation {
            setting,
            terrain,
            outcome: Outcome::Trial {
                volume_cm3: Some(volume),
                pstop,
            },
        }
    }

    fn labels(names: &[&str]) -> Vec<String> {
        names.iter().map(|s| (*s).to_owned()).collect()
    }

    #[test]
    fn a_bar_is_the_mean_volume_with_pstops_as_zero_and_the_sample_sd() {
        let observations = [
            trial(0, 0, 100.0, false),
            trial(0, 0, 140.0, false),
            // A P-stopped trial's own volume (here 90 cm³) is not what the paper counts.
            trial(0, 0, 90.0, true),
            trial(1, 0, 50.0, false),
        ];
        let fig = figure(
            "t",
            &labels(&["baseline", "pi/8 rad"]),
            &labels(&["gravel"]),
            &observations,
        );
        let bar = &fig.panels[0].bars[0];
        assert!(bar.baseline);
        let BarValue::Ran {
            volume,
            trials,
            pstops,
        } = bar.value
        else {
            panic!("{bar:?}")
        };
        assert_eq!((trials, pstops), (3, 1));
        assert!((volume.mean - 80.0).abs() < 1e-12);
        // Sample sd of 100, 140, 0 around 80: sqrt((400 + 3600 + 6400) / 2).
        assert!((volume.sd - 5200f64.sqrt()).abs() < 1e-9);
        assert!(!fig.panels[0].bars[1].baseline);
        assert!(fig.caption.contains("counts as 0"));
        let text = summary(&fig);
        assert!(text.contains("baseline   80 ± 72 P 1/3"), "{text}");
        assert!(text.contains("pi/8 rad   50 ± 0"), "{text}");
        // The setting cut short says how many trials it has; the full one does not.
        assert!(text.contains("50 ± 0, 1 of 3 trials"), "{text}");
        assert!(!text.contains("P 1/3, "), "{text}");
    }

    #[test]
    fn panels_follow_the_terrains_and_bars_the_settings_baseline_first() {
        let observations = [trial(1, 1, 10.0, false), trial(0, 1, 20.0, false)];
        let fig = figure(
            "t",
            &labels(&["baseline", "a", "b"]),
            &labels(&["pebbles", "slate"]),
            &observations,
        );
        let terrains: Vec<&str> = fig.panels.iter().map(|p| p.terrain.as_str()).collect();
        assert_eq!(terrains, ["pebbles", "slate"]);
        let bars: Vec<&str> = fig.panels[1].bars.iter().map(|b| b.label.as_str()).collect();
        assert_eq!(bars, ["baseline", "a", "b"]);
        assert_eq!(fig.panels[0].bars[0].value, BarValue::Missing);
        assert_eq!(fig.panels[1].bars[2].value, BarValue::Missing);
    }

    #[test]
    fn refused_settings_are_marked_not_drawn_as_zero() {
        let refused = Observation {
            setting: 1,
            terrain: 0,
            outcome: Outcome::Refused,
        };
        let fig = figure("t", &labels(&["baseline", "x"]), &labels(&["mulch"]), &[refused]);
        assert_eq!(fig.panels[0].bars[1].value, BarValue::Refused);
        assert_eq!(fig.y_max_cm3, 1.0);
    }

    #[test]
    fn the_axis_top_clears_every_error_bar_and_is_a_round_number() {
        let observations = [trial(0, 0, 100.0, false), trial(0, 0, 300.0, false)];
        let fig = figure("t", &labels(&["baseline"]), &labels(&["gravel"]), &observations);
        // Mean 200, sd 141.4: the top must clear 341 (with a 10 % margin, 376) and be round.
        assert_eq!(fig.y_max_cm3, 400.0);
        assert_eq!(nice_ceiling(0.3), 1.0);
        assert_eq!(nice_ceiling(20.0), 20.0);
        assert_eq!(nice_ceiling(21.0), 25.0);
        assert_eq!(nice_ceiling(1076.0), 1200.0);
        assert_eq!(nice_ceiling(801.0), 1000.0);
    }
}
