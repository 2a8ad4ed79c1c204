//! The figure of a routine before it runs (the paper's Figs. 2 and 3): a side view in the PDS
//! plane — distance along the heading from the entry point against height, with the terrain box,
//! the cutting edge's path and the scoop's side profile every few hundred milliseconds — and a
//! top view of the box footprint with the scoop's floor at the same instants, so a swivel shows
//! as a fan. Outlines are tinted by time. Input: the checked routine and its compiled trajectory.

use super::figure::{Axis, Figure, Outline, Panel, Region, Series, padded_range};
use super::style;
use crate::geometry::Pose;
use crate::routine::{Cell, Routine, Tool};
use crate::trajectory::{DT, Trajectory};
use nalgebra::{Point3, Vector3};
use std::ops::Range;

pub const SIDE_VIEW: &str = "side view (PDS plane)";
pub const TOP_VIEW: &str = "top view";
pub const EDGE_PATH: &str = "cutting edge";
pub const TERRAIN_BOX: &str = "terrain box";
pub const SURFACE: &str = "surface";

/// About this many scoop outlines per view: enough to read the motion, few enough to see each.
pub const OUTLINES: usize = 24;

/// Samples between outlines for a trajectory of `samples` samples: about [`OUTLINES`] of them.
pub fn outline_step(samples: usize) -> usize {
    samples.div_ceil(OUTLINES).max(1)
}

/// The sample indices that get an outline: every `step`-th from the first, and the last.
pub fn outline_indices(samples: usize, step: usize) -> Vec<usize> {
    let step = step.max(1);
    let mut indices: Vec<usize> = (0..samples).step_by(step).collect();
    if let Some(&last) = indices.last()
        && last != samples - 1
    {
        indices.push(samples - 1);
    }
    indices
}

/// The side and top views of `trajectory` (compiled from `routine`), an outline every `step`
/// samples (see [`outline_step`]).
pub fn figure(routine: &Routine, trajectory: &Trajectory, step: usize) -> Figure {
    let frame = PdsFrame::new(routine);
    let indices = outline_indices(trajectory.len(), step);
    let duration = trajectory.duration();
    let tint = |t: f64| if duration > 0.0 { t / duration } else { 0.0 };
    let every_ms = (step as f64 * DT * 1000.0).round();

    let mut side = side_view(&frame, &routine.cell, trajectory);
    let mut top = top_view(&routine.cell, trajectory);
    for &i in &indices {
        let sample = &trajectory.samples[i];
        let (t, tint) = (sample.t, tint(sample.t));
        let profile = side_profile(&trajectory.tool, &sample.pose);
        side.outlines.push(Outline {
            t,
            tint,
            points: profile.iter().map(|p| frame.project(p)).collect(),
        });
        let floor = floor_outline(&trajectory.tool, &sample.pose);
        top.outlines.push(Outline {
            t,
            tint,
            points: floor.iter().map(|p| (p.x, p.y)).collect(),
        });
    }
    for panel in [&mut side, &mut top] {
        fit(panel);
    }
    Figure {
        title: format!(
            "routine `{}`: the scoop every {every_ms} ms over {duration:.1} s, dark (start) to light (end)",
            routine.name
        ),
        columns: 2,
        panel_size: (640, 520),
        panels: vec![side, top],
    }
}

/// Coordinates of the PDS plane: distance along the heading from the entry point, and z.
#[derive(Debug, Clone, Copy)]
struct PdsFrame {
    entry: Vector3<f64>,
    heading: Vector3<f64>,
}

impl PdsFrame {
    fn new(routine: &Routine) -> PdsFrame {
        let h = routine.start.heading;
        PdsFrame {
            entry: routine.start.entry,
            heading: Vector3::new(h.cos(), h.sin(), 0.0),
        }
    }

    fn project(&self, p: &Point3<f64>) -> (f64, f64) {
        ((p.coords - self.entry).dot(&self.heading), p.z)
    }

    /// Where the line through the entry along the heading is inside the box's footprint (an
    /// interval of the distance along the heading), `None` if it misses the box.
    fn box_span(&self, cell: &Cell) -> Option<Range<f64>> {
        let mut span = f64::NEG_INFINITY..f64::INFINITY;
        for axis in 0..2 {
            let (lo, hi) = (cell.box_min[axis], cell.box_max[axis]);
            let (p, d) = (self.entry[axis], self.heading[axis]);
            if d.abs() < 1e-12 {
                if p < lo || p > hi {
                    return None;
                }
            } else {
                let (a, b) = ((lo - p) / d, (hi - p) / d);
                span = span.start.max(a.min(b))..span.end.min(a.max(b));
            }
        }
        (span.start <= span.end).then_some(span)
    }
}

/// The scoop's side plate (scoop frame: edge, back bottom, back top, top above the edge) in world
/// coordinates.
fn side_profile(tool: &Tool, pose: &Pose) -> [Point3<f64>; 4] {
    let (l, h) = (tool.length, tool.side_height);
    [(0.0, 0.0), (-l, 0.0), (-l, h), (0.0, h)].map(|(x, z)| pose * Point3::new(x, 0.0, z))
}

/// The scoop's floor plate (the cutting edge and the back's lower edge) in world coordinates.
fn floor_outline(tool: &Tool, pose: &Pose) -> [Point3<f64>; 4] {
    let (l, w) = (tool.length, tool.width / 2.0);
    [(0.0, -w), (0.0, w), (-l, w), (-l, -w)].map(|(x, y)| pose * Point3::new(x, y, 0.0))
}

fn side_view(frame: &PdsFrame, cell: &Cell, trajectory: &Trajectory) -> Panel {
    let mut panel = Panel::new(
        SIDE_VIEW,
        axis("distance along the heading from the entry (m)"),
        axis("z (m)"),
    );
    panel.equal_scale = true;
    if let Some(span) = frame.box_span(cell) {
        let (bottom, surface) = (cell.box_min.z, cell.surface_z());
        panel.regions.push(Region {
            label: TERRAIN_BOX.to_owned(),
            points: vec![
                (span.start, bottom),
                (span.end, bottom),
                (span.end, surface),
                (span.start, surface),
            ],
            color: style::TERRAIN,
        });
        panel.series.push(Series::new(
            SURFACE,
            vec![(span.start, surface), (span.end, surface)],
            style::SURFACE,
        ));
    }
    let path = trajectory
        .samples
        .iter()
        .map(|s| frame.project(&Point3::from(s.pose.translation.vector)))
        .collect();
    panel.series.push(Series::new(EDGE_PATH, path, style::EDGE_PATH));
    panel
}

fn top_view(cell: &Cell, trajectory: &Trajectory) -> Panel {
    let mut panel = Panel::new(TOP_VIEW, axis("x (m)"), axis("y (m)"));
    panel.equal_scale = true;
    let (lo, hi) = (cell.box_min, cell.box_max);
    panel.regions.push(Region {
        label: TERRAIN_BOX.to_owned(),
        points: vec![(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)],
        color: style::TERRAIN,
    });
    let path = trajectory
        .samples
        .iter()
        .map(|s| (s.pose.translation.x, s.pose.translation.y))
        .collect();
    panel.series.push(Series::new(EDGE_PATH, path, style::EDGE_PATH));
    panel
}

pub(super) fn axis(label: &str) -> Axis {
    Axis {
        label: label.to_owned(),
        range: 0.0..1.0,
    }
}

/// Sets both axes to span everything the panel draws, with a margin.
pub(super) fn fit(panel: &mut Panel) {
    let points = || {
        panel
            .regions
            .iter()
            .flat_map(|r| r.points.iter())
            .chain(panel.outlines.iter().flat_map(|o| o.points.iter()))
            .chain(panel.series.iter().flat_map(|s| s.points.iter()))
    };
    if let Some(x) = padded_range(points().map(|p| p.0), 0.05, 0.05) {
        panel.x.range = x;
    }
    if let Some(y) = padded_range(points().map(|p| p.1), 0.05, 0.05) {
        panel.y.range = y;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::compile::test_routines::{paper_routine, with_dive, with_swivel};

    fn paper_figure(routine: &Routine) -> (Figure, Trajectory) {
        let trajectory = compile(routine).expect("the paper routine compiles");
        let step = outline_step(trajectory.len());
        (figure(routine, &trajectory, step), trajectory)
    }

    fn panel<'a>(figure: &'a Figure, title: &str) -> &'a Panel {
        figure
            .panel(title)
            .unwrap_or_else(|| panic!("no panel `{title}`"))
    }

    #[test]
    fn outline_indices_start_at_zero_step_evenly_and_end_at_the_last_sample() {
        assert_eq!(outline_indices(10, 4), vec![0, 4, 8, 9]);
        assert_eq!(outline_indices(9, 4), vec![0, 4, 8]);
        assert_eq!(outline_indices(1, 4), vec![0]);
        assert!(outline_indices(0, 4).is_empty());
        let step = outline_step(9001);
        assert!(outline_indices(9001, step).len() <= OUTLINES + 1);
    }

    #[test]
    fn the_side_view_edge_reaches_entry_z_minus_depth_and_no_deeper() {
        // The drag runs at depth d below the entry; dive never goes deeper.
        for routine in [paper_routine(), with_dive(paper_routine(), 0.5)] {
            let (figure, _) = paper_figure(&routine);
            let edge = panel(&figure, SIDE_VIEW).series(EDGE_PATH).expect("edge path");
            let expected = routine.start.entry.z - routine.penetrate.depth;
            assert!(
                (edge.min_y() - expected).abs() < 1e-9,
                "{} vs {expected}",
                edge.min_y()
            );
        }
    }

    #[test]
    fn the_side_view_measures_along_the_heading_from_the_entry() {
        // Plain PDS: the edge ends the drag d/tan(π−α) + l along the heading.
        let routine = paper_routine();
        let (figure, trajectory) = paper_figure(&routine);
        let edge = panel(&figure, SIDE_VIEW).series(EDGE_PATH).expect("edge path");
        assert_eq!(edge.points.len(), trajectory.len());
        assert!(edge.points[0].0.abs() < 1e-12 && (edge.points[0].1 - routine.start.entry.z).abs() < 1e-12);
        let drag_end = trajectory
            .samples
            .iter()
            .position(|s| s.t >= trajectory.phases.t2)
            .expect("a scoop phase");
        let d = routine.penetrate.depth;
        let expected = d / (std::f64::consts::PI - routine.penetrate.attack).tan() + 0.25;
        assert!((edge.points[drag_end].0 - expected).abs() < 1e-6);
    }

    #[test]
    fn outlines_are_tinted_by_time_from_zero_to_one_in_both_views() {
        let (figure, trajectory) = paper_figure(&paper_routine());
        let count = outline_indices(trajectory.len(), outline_step(trajectory.len())).len();
        for title in [SIDE_VIEW, TOP_VIEW] {
            let outlines = &panel(&figure, title).outlines;
            assert_eq!(outlines.len(), count, "{title}");
            assert!(
                outlines.windows(2).all(|w| w[0].tint < w[1].tint),
                "{title}: tint rises with t"
            );
            assert_eq!(outlines.first().map(|o| o.tint), Some(0.0));
            assert_eq!(outlines.last().map(|o| o.tint), Some(1.0));
            assert!(outlines.iter().all(|o| o.points.len() == 4));
        }
    }

    #[test]
    fn a_level_scoop_at_the_entry_has_its_side_plate_as_tall_as_the_tool() {
        // At t = 0 the scoop is pitched π−α edge down; its side profile spans L·sin + H·cos in z.
        let routine = paper_routine();
        let (figure, trajectory) = paper_figure(&routine);
        let first = &panel(&figure, SIDE_VIEW).outlines[0];
        let (lo, hi) = first
            .points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            });
        let pitch = std::f64::consts::PI - routine.penetrate.attack;
        let tool = &trajectory.tool;
        let expected = tool.length * pitch.sin() + tool.side_height * pitch.cos();
        assert!(((hi - lo) - expected).abs() < 1e-9, "{} vs {expected}", hi - lo);
    }

    #[test]
    fn swivel_fans_the_scoop_out_in_the_top_view() {
        // Without swivel the floor's back corners stay on the heading line ± w/2; with a
        // swivel of amplitude A they swing sideways by up to about L·sin A.
        let spread = |routine: &Routine| {
            let (figure, _) = paper_figure(routine);
            panel(&figure, TOP_VIEW)
                .outlines
                .iter()
                .flat_map(|o| o.points.iter().map(|p| p.1.abs()))
                .fold(0.0, f64::max)
        };
        let plain = spread(&paper_routine());
        let half_width = paper_routine().tool.width / 2.0;
        assert!((plain - half_width).abs() < 1e-9, "{plain}");
        let swivel = spread(&with_swivel(
            paper_routine(),
            std::f64::consts::PI / 8.0,
            std::f64::consts::PI,
        ));
        assert!(swivel > half_width + 0.02, "{swivel}");
    }

    #[test]
    fn the_box_appears_in_both_views_and_the_axes_hold_everything() {
        let routine = paper_routine();
        let (figure, _) = paper_figure(&routine);
        let side = panel(&figure, SIDE_VIEW);
        let region = &side.regions[0];
        assert_eq!(region.label, TERRAIN_BOX);
        // Heading 180° from x = 0.62: the box (x ∈ [0.15, 0.75]) spans −0.13 … 0.47 along it.
        let xs: Vec<f64> = region.points.iter().map(|p| p.0).collect();
        assert!(xs.iter().any(|x| (x + 0.13).abs() < 1e-9) && xs.iter().any(|x| (x - 0.47).abs() < 1e-9));
        for panel in &figure.panels {
            for p in panel.series.iter().flat_map(|s| s.points.iter()) {
                assert!(
                    panel.x.range.contains(&p.0) && panel.y.range.contains(&p.1),
                    "{}",
                    panel.title
                );
            }
        }
        assert!(
            panel(&figure, TOP_VIEW).regions[0]
                .points
                .contains(&(0.15, -0.45))
        );
    }
}
