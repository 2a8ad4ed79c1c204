//! The figure model every plot is built as before it is drawn: panels of series in world units
//! (metres, seconds, newtons), shaded bands, reference rules and time-tinted outlines. Building
//! one is pure, so the tests check the numbers a figure shows (the deepest edge point, the
//! number of outlines, the phase bands) without reading pixels; [`super::render`] only draws.

use super::style::Rgb;
use std::ops::Range;

/// A whole figure: panels laid out row by row in `columns` columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub title: String,
    pub columns: usize,
    /// Pixel size of one panel.
    pub panel_size: (u32, u32),
    pub panels: Vec<Panel>,
}

impl Figure {
    /// The panel titled `title`, if any.
    pub fn panel(&self, title: &str) -> Option<&Panel> {
        self.panels.iter().find(|p| p.title == title)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The description, with its unit, e.g. `z (m)`.
    pub label: String,
    pub range: Range<f64>,
}

/// One chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    /// One metre on x is drawn as long as one metre on y (the side and top views).
    pub equal_scale: bool,
    /// Shaded x intervals (phases), drawn first.
    pub bands: Vec<Band>,
    /// Filled areas (the terrain box), drawn over the bands.
    pub regions: Vec<Region>,
    /// Closed outlines tinted by time (the scoop), drawn in time order.
    pub outlines: Vec<Outline>,
    /// Polylines with a legend entry.
    pub series: Vec<Series>,
    /// Reference lines across the panel (limits, the P-stop).
    pub rules: Vec<Rule>,
    /// Where the legend goes: the corner the data leaves free.
    pub legend: Corner,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    UpperLeft,
    UpperRight,
    LowerLeft,
    LowerRight,
}

impl Panel {
    pub fn new(title: &str, x: Axis, y: Axis) -> Panel {
        Panel {
            title: title.to_owned(),
            x,
            y,
            equal_scale: false,
            bands: Vec::new(),
            regions: Vec::new(),
            outlines: Vec::new(),
            series: Vec::new(),
            rules: Vec::new(),
            legend: Corner::UpperRight,
        }
    }

    /// The series labelled `label`, if any.
    pub fn series(&self, label: &str) -> Option<&Series> {
        self.series.iter().find(|s| s.label == label)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: Rgb,
    pub dashed: bool,
}

impl Series {
    pub fn new(label: &str, points: Vec<(f64, f64)>, color: Rgb) -> Series {
        Series {
            label: label.to_owned(),
            points,
            color,
            dashed: false,
        }
    }

    pub fn dashed(mut self) -> Series {
        self.dashed = true;
        self
    }

    /// The smallest y of the series (+∞ when empty).
    pub fn min_y(&self) -> f64 {
        self.points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min)
    }

    /// The largest y of the series (−∞ when empty).
    pub fn max_y(&self) -> f64 {
        self.points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// A shaded interval of x, e.g. a phase `from`..`to` seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    pub label: String,
    pub from: f64,
    pub to: f64,
    pub color: Rgb,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: Rgb,
}

/// The scoop's outline at time `t`; `tint` ∈ [0, 1] is `t` over the routine's duration.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    pub t: f64,
    pub tint: f64,
    pub points: Vec<(f64, f64)>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// x = at (a time, e.g. the P-stop).
    Vertical,
    /// y = at (a level, e.g. a force limit).
    Horizontal,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    pub label: String,
    pub direction: Direction,
    pub at: f64,
    pub color: Rgb,
}

/// `min..max` of the values widened by `margin` of its span on each side (and to at least
/// `min_span`, centred, so a flat series still gets a readable axis). `None` when no value is
/// finite.
pub fn padded_range(values: impl IntoIterator<Item = f64>, margin: f64, min_span: f64) -> Option<Range<f64>> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return None;
    }
    let pad = (hi - lo) * margin;
    let (lo, hi) = (lo - pad, hi + pad);
    if hi - lo < min_span {
        let mid = 0.5 * (lo + hi);
        return Some(mid - 0.5 * min_span..mid + 0.5 * min_span);
    }
    Some(lo..hi)
}

/// At most about `max_points` points of a time series that keep its extremes: the series is cut
/// into `max_points / 2` buckets, and each keeps its smallest and largest y in time order. A
/// P-stop's force spike survives, where keeping every k-th point could skip it.
pub fn decimate(points: &[(f64, f64)], max_points: usize) -> Vec<(f64, f64)> {
    let buckets = (max_points / 2).max(1);
    if points.len() <= max_points.max(2) {
        return points.to_vec();
    }
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for chunk in points.chunks(per) {
        let mut lo = 0;
        let mut hi = 0;
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (first, second) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[first]);
        if second != first {
            out.push(chunk[second]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padded_range_widens_and_never_collapses() {
        assert_eq!(padded_range([0.0, 10.0], 0.1, 0.0), Some(-1.0..11.0));
        let flat = padded_range([2.0, 2.0, f64::NAN], 0.1, 1.0).expect("a range");
        assert_eq!(flat, 1.5..2.5);
        assert_eq!(padded_range([f64::NAN], 0.1, 1.0), None);
        assert_eq!(padded_range(std::iter::empty(), 0.1, 1.0), None);
    }

    #[test]
    fn decimation_bounds_the_count_and_keeps_the_peak_in_time_order() {
        let mut points: Vec<(f64, f64)> = (0..10_000).map(|i| (f64::from(i) * 0.002, 1.0)).collect();
        points[4321].1 = 61.0; // a one-tick spike
        points[777].1 = -5.0;
        let out = decimate(&points, 1000);
        assert!(out.len() <= 1000, "{} points", out.len());
        assert!(out.contains(&points[4321]) && out.contains(&points[777]));
        assert!(out.windows(2).all(|w| w[0].0 < w[1].0), "time order kept");
        assert_eq!(out[0], points[0]);
    }

    #[test]
    fn short_series_are_kept_whole() {
        let points = [(0.0, 1.0), (1.0, 3.0), (2.0, 2.0)];
        assert_eq!(decimate(&points, 1000), points.to_vec());
    }
}
