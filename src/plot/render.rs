//! Drawing a [`Figure`] as SVG with plotters: one chart per panel, drawn in the order bands,
//! terrain regions, scoop outlines, series, rules, then the legend. Nothing here decides what a
//! figure shows; it only maps the model's world units onto pixels.
//!
//! In the SVG, each panel's title is a `<text>` element, every series and rule has a legend
//! entry (`<text>` with its label), and each scoop outline is a `<polygon>` filled with its time
//! tint (translucent) and stroked with a `<polyline>` of the same colour.

use super::error::PlotError;
use super::figure::{Corner, Direction, Figure, Panel};
use super::style::{self, Rgb};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;

const TITLE_HEIGHT: u32 = 36;
const MARGIN: u32 = 8;
const CAPTION: u32 = 24;
const X_LABELS: u32 = 36;
const Y_LABELS: u32 = 64;
const FONT: &str = "sans-serif";

fn color(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn render_error(e: impl std::fmt::Display) -> PlotError {
    PlotError::Render {
        message: e.to_string(),
    }
}

/// The figure as an SVG document.
pub fn to_svg(figure: &Figure) -> Result<String, PlotError> {
    let columns = figure.columns.max(1);
    let rows = figure.panels.len().div_ceil(columns).max(1);
    let (panel_w, panel_h) = figure.panel_size;
    let size = (panel_w * columns as u32, panel_h * rows as u32 + TITLE_HEIGHT);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(render_error)?;
        let (title, body) = root.split_vertically(TITLE_HEIGHT);
        title
            .draw(&Text::new(
                figure.title.clone(),
                (MARGIN as i32, 10),
                (FONT, 18).into_font(),
            ))
            .map_err(render_error)?;
        let areas = body.split_evenly((rows, columns));
        for (panel, area) in figure.panels.iter().zip(&areas) {
            draw_panel(panel, area, (panel_w, panel_h))?;
        }
        root.present().map_err(render_error)?;
    }
    Ok(svg)
}

/// Ranges that give one world unit the same pixel length on both axes (the views), each grown
/// about its centre; otherwise the model's ranges.
fn ranges(panel: &Panel, (w, h): (u32, u32)) -> (Range<f64>, Range<f64>) {
    let (x, y) = (panel.x.range.clone(), panel.y.range.clone());
    if !panel.equal_scale {
        return (x, y);
    }
    let width = f64::from(w.saturating_sub(Y_LABELS + 2 * MARGIN).max(1));
    let height = f64::from(h.saturating_sub(CAPTION + X_LABELS + 2 * MARGIN).max(1));
    let scale = ((x.end - x.start) / width).max((y.end - y.start) / height);
    let grow = |r: Range<f64>, pixels: f64| {
        let (mid, half) = (0.5 * (r.start + r.end), 0.5 * scale * pixels);
        mid - half..mid + half
    };
    (grow(x, width), grow(y, height))
}

/// Decimals that tell apart ticks about a tenth of the span apart.
fn decimals(range: &Range<f64>) -> usize {
    let step = (range.end - range.start).abs() / 10.0;
    if !step.is_finite() || step <= 0.0 {
        return 2;
    }
    (-step.log10()).ceil().clamp(0.0, 6.0) as usize
}

/// A tick label at `decimals` places, without a minus sign on zero.
fn tick_label(value: f64, decimals: usize) -> String {
    let text = format!("{value:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => text,
    }
}

fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
    size: (u32, u32),
) -> Result<(), PlotError> {
    let (x_range, y_range) = ranges(panel, size);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 16))
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(x_range.clone(), y_range.clone())
        .map_err(render_error)?;
    let (x_decimals, y_decimals) = (decimals(&x_range), decimals(&y_range));
    let x_tick = move |v: &f64| tick_label(*v, x_decimals);
    let y_tick = move |v: &f64| tick_label(*v, y_decimals);
    chart
        .configure_mesh()
        .x_desc(panel.x.label.as_str())
        .y_desc(panel.y.label.as_str())
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .light_line_style(RGBColor(0xf4, 0xf4, 0xf4))
        .draw()
        .map_err(render_error)?;

    for band in &panel.bands {
        let rect = Rectangle::new(
            [(band.from, y_range.start), (band.to, y_range.end)],
            color(band.color).mix(0.7).filled(),
        );
        chart.draw_series(std::iter::once(rect)).map_err(render_error)?;
        if !band.label.is_empty() {
            let text = Text::new(
                band.label.clone(),
                (band.from, y_range.end),
                (FONT, 12).into_font(),
            );
            chart.draw_series(std::iter::once(text)).map_err(render_error)?;
        }
    }
    for region in &panel.regions {
        let fill = color(region.color);
        chart
            .draw_series(std::iter::once(Polygon::new(
                region.points.clone(),
                fill.filled(),
            )))
            .map_err(render_error)?
            .label(region.label.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], fill.filled()));
    }
    for outline in &panel.outlines {
        let tint = color(style::tint_color(outline.tint));
        let mut closed = outline.points.clone();
        closed.extend(outline.points.first().copied());
        chart
            .draw_series([
                Polygon::new(outline.points.clone(), tint.mix(0.15).filled()).into_dyn(),
                PathElement::new(closed, tint.stroke_width(1)).into_dyn(),
            ])
            .map_err(render_error)?;
    }
    for series in &panel.series {
        let line = color(series.color);
        let style = line.stroke_width(if series.dashed { 1 } else { 2 });
        let drawn = if series.dashed {
            chart.draw_series(DashedLineSeries::new(series.points.iter().copied(), 6, 4, style))
        } else {
            chart.draw_series(LineSeries::new(series.points.iter().copied(), style))
        };
        drawn
            .map_err(render_error)?
            .label(series.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], line.stroke_width(2)));
    }
    for rule in &panel.rules {
        let points = match rule.direction {
            Direction::Vertical => vec![(rule.at, y_range.start), (rule.at, y_range.end)],
            Direction::Horizontal => vec![(x_range.start, rule.at), (x_range.end, rule.at)],
        };
        let line = color(rule.color);
        chart
            .draw_series(std::iter::once(PathElement::new(points, line.stroke_width(2))))
            .map_err(render_error)?
            .label(rule.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], line.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(match panel.legend {
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
            Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
            Corner::LowerRight => SeriesLabelPosition::LowerRight,
        })
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(0xaa, 0xaa, 0xaa))
        .label_font((FONT, 12))
        .draw()
        .map_err(render_error)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::figure::{Axis, Outline, Series};

    fn panel() -> Panel {
        let axis = |label: &str| Axis {
            label: label.to_owned(),
            range: 0.0..1.0,
        };
        let mut panel = Panel::new("a panel", axis("x (m)"), axis("y (m)"));
        panel
            .series
            .push(Series::new("a series", vec![(0.0, 0.0), (1.0, 1.0)], style::PLAN));
        panel.outlines.push(Outline {
            t: 0.0,
            tint: 0.0,
            points: vec![(0.1, 0.1), (0.2, 0.1), (0.2, 0.2)],
        });
        panel
    }

    #[test]
    fn the_svg_names_the_panel_and_its_series_and_fills_outlines_with_their_tint() {
        let figure = Figure {
            title: "the title".into(),
            columns: 1,
            panel_size: (400, 300),
            panels: vec![panel()],
        };
        let svg = to_svg(&figure).expect("renders");
        for text in ["the title", "a panel", "a series", "x (m)"] {
            assert!(svg.contains(text), "`{text}` missing");
        }
        let tint = style::tint_color(0.0).hex().to_uppercase();
        assert!(svg.contains(&format!("fill=\"{tint}\"")), "{svg}");
    }

    #[test]
    fn tick_labels_fit_the_span_and_never_read_minus_zero() {
        assert_eq!(decimals(&(0.0..1.0)), 1);
        assert_eq!(decimals(&(-0.3..0.1)), 2);
        assert_eq!(decimals(&(0.0..60.0)), 0);
        assert_eq!(tick_label(-0.0001, 2), "0.00");
        assert_eq!(tick_label(-0.05, 2), "-0.05");
        assert_eq!(tick_label(60.0, 0), "60");
    }

    #[test]
    fn equal_scale_gives_both_axes_the_same_metres_per_pixel() {
        let mut p = panel();
        p.equal_scale = true;
        p.x.range = 0.0..2.0;
        p.y.range = 0.0..0.1;
        let size = (640, 520);
        let (x, y) = ranges(&p, size);
        let width = f64::from(size.0 - Y_LABELS - 2 * MARGIN);
        let height = f64::from(size.1 - CAPTION - X_LABELS - 2 * MARGIN);
        let (sx, sy) = ((x.end - x.start) / width, (y.end - y.start) / height);
        assert!((sx - sy).abs() < 1e-12 && x.start <= 0.0 && x.end >= 2.0 && y.start <= 0.0 && y.end >= 0.1);
    }
}
