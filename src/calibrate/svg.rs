//! `DIR/fit.svg`: measured against simulated for every cell, one panel per metric (P-stop rate,
//! completion, volume with P-stops as 0). Each cell is a pair of bars — measured in grey,
//! simulated ± its standard error in blue (orange for a predicted cell) — with `out` over a
//! simulated bar outside its tolerance band. Drawn with plotters from the report's numbers.

use super::report::{CellRow, Report};
use crate::calibrate::evaluate::CellOutcome;
use crate::check::calibration::spec::Role;
use crate::plot::{bars, style};
use plotters::prelude::*;

pub const FILE: &str = "fit.svg";

const PANEL_HEIGHT: u32 = 330;
const TITLE_HEIGHT: u32 = 34;
const CAPTION_HEIGHT: u32 = 40;
const LABEL_LINE: u32 = 12;
const MEASURED: RGBColor = bars::rgb(style::BAR_REFERENCE);
const FITTED: RGBColor = bars::rgb(style::BAR);
const PREDICTED: RGBColor = bars::rgb(style::BAR_OTHER);
const MARK: RGBColor = bars::rgb(style::BAR_MARK);

/// One metric of one cell: the measured value, the simulated mean and standard error, whether it
/// is within tolerance.
struct Bars {
    measured: Option<f64>,
    simulated: Option<(f64, f64)>,
    within: Option<bool>,
}

struct Metric {
    title: &'static str,
    /// The metric of a cell, in the panel's unit.
    of: fn(&CellRow) -> Bars,
}

fn simulated(c: &CellRow) -> Option<&super::objective::Simulated> {
    match &c.outcome {
        Some(CellOutcome::Ran(s)) => Some(s),
        _ => None,
    }
}

const METRICS: [Metric; 3] = [
    Metric {
        title: "P-stop rate (%)",
        of: |c| Bars {
            measured: c.measured.and_then(|m| m.pstop_rate).map(|r| 100.0 * r),
            simulated: simulated(c).map(|s| (100.0 * s.pstop_rate(), 100.0 * s.pstop_se())),
            within: c.within.pstop,
        },
    },
    Metric {
        title: "completion (%)",
        of: |c| Bars {
            measured: c.measured.and_then(|m| m.completion).map(|r| 100.0 * r),
            simulated: simulated(c).map(|s| (100.0 * s.completion, 100.0 * s.completion_se)),
            within: c.within.completion,
        },
    },
    Metric {
        title: "volume (cm³, P-stop = 0)",
        of: |c| Bars {
            measured: c.measured.and_then(|m| m.volume_cm3),
            simulated: simulated(c).map(|s| (s.volume_cm3, s.volume_se_cm3)),
            within: c.within.volume,
        },
    },
];

/// A cell's name under its bars, broken at underscores into lines of about 14 characters.
fn label_lines(name: &str) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for part in name.split('_') {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + part.chars().count() <= 14 => {
                line.push('_');
                line.push_str(part);
            }
            _ => lines.push(part.to_owned()),
        }
    }
    lines
}

/// The figure as an SVG document.
pub fn render(report: &Report) -> Result<String, String> {
    let n = report.cells.len().max(1);
    let width = (120 + 70 * n as u32).max(540);
    let lines = report
        .cells
        .iter()
        .map(|c| label_lines(&c.name).len())
        .max()
        .unwrap_or(1) as u32;
    let height = TITLE_HEIGHT + 3 * (PANEL_HEIGHT + LABEL_LINE * lines) + CAPTION_HEIGHT;
    let mut svg = String::new();
    draw(report, lines, (width, height), &mut svg).map_err(|e| e.to_string())?;
    Ok(svg)
}

fn draw(
    report: &Report,
    lines: u32,
    size: (u32, u32),
    svg: &mut String,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, size).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, rest) = root.split_vertically(TITLE_HEIGHT);
    let (body, bottom) = rest.split_vertically(size.1 - TITLE_HEIGHT - CAPTION_HEIGHT);
    let mut title = format!("calibration `{}`: measured and simulated", report.calibration);
    if report.interrupted.is_some() {
        title.push_str(" (interrupted: best so far)");
    }
    top.draw_text(&title, &("sans-serif", 17).into_font().color(&BLACK), (12, 9))?;
    let caption = [
        format!(
            "grey: measured; blue: simulated at the fitted values, ± the standard error over {} trials;",
            report.trials
        ),
        "orange: a predicted cell (not fitted); `out`: outside the tolerance band.".to_owned(),
    ];
    for (i, line) in caption.iter().enumerate() {
        bottom.draw_text(
            line,
            &("sans-serif", 11).into_font().color(&BLACK),
            (12, 6 + 15 * i as i32),
        )?;
    }
    let panels = body.split_evenly((3, 1));
    for (metric, area) in METRICS.iter().zip(&panels) {
        let cells: Vec<Bars> = report.cells.iter().map(metric.of).collect();
        let top_value = cells
            .iter()
            .flat_map(|b| [b.measured, b.simulated.map(|(m, se)| m + se)])
            .flatten()
            .fold(0.0f64, f64::max);
        let y_max = if metric.title.starts_with("volume") {
            (top_value * 1.15).max(10.0)
        } else {
            110.0
        };
        let layout = bars::Layout {
            caption: metric.title,
            caption_px: 14,
            bars: cells.len(),
            y_max,
            label_area: 10 + LABEL_LINE * lines,
            y_desc: "",
        };
        let mut chart = bars::panel(area, &layout)?;
        for (i, (bar, cell)) in cells.iter().zip(&report.cells).enumerate() {
            let x = i as f64 + 0.5;
            let names = label_lines(&cell.name);
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            bars::label(&root, &chart, x, &names, (LABEL_LINE, 10))?;
            if let Some(measured) = bar.measured {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(x - 0.34, 0.0), (x - 0.02, measured.max(0.0))],
                    MEASURED.filled(),
                )))?;
            }
            let Some((mean, se)) = bar.simulated else {
                continue;
            };
            let color = if cell.role == Role::Predict {
                PREDICTED
            } else {
                FITTED
            };
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x + 0.02, 0.0), (x + 0.34, mean.max(0.0))],
                color.filled(),
            )))?;
            let (low, high) = ((mean - se).max(0.0), mean + se);
            bars::whisker(&mut chart, x + 0.18, (low, high), 0.06)?;
            if bar.within == Some(false) {
                bars::note(&mut chart, "out", (x + 0.18, high + 0.02 * y_max), (MARK, 10))?;
            }
        }
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_cell_names_break_at_underscores() {
        assert_eq!(label_lines("pebbles_impedance_pds"), ["pebbles", "impedance_pds"]);
        assert_eq!(label_lines("a"), ["a"]);
    }
}
