//! The figure of a job (`shovel plot FILE --job J`): a top view of the box with the entry points
//! in digging order, each first scoop's cutting-edge path and the dump; after a simulated run
//! (`--simulate`), the dug surface as two sections through the first entry point — along its
//! drag and across it — against the surface before the job. Input: the checked job, its plan and
//! optionally the height map the simulated job left.

use super::figure::{Figure, Panel, Region, Series};
use super::routine::{EDGE_PATH, TERRAIN_BOX, axis, fit};
use super::style;
use crate::job::Job;
use crate::record::GridSnapshot;
use crate::run::job::JobPlan;
use nalgebra::Vector2;

pub const TOP_VIEW: &str = "top view: entry points in digging order";
pub const ENTRIES: &str = "entry points";
pub const DUMP: &str = "dump";
pub const ALONG: &str = "surface after the job, along the first scoop's drag";
pub const ACROSS: &str = "surface after the job, across the first scoop's drag";
pub const BEFORE: &str = "before";
pub const AFTER: &str = "after";

/// The job's figure; `surface`, the height map after a simulated run, adds the sections.
pub fn figure(job: &Job, plan: &JobPlan, surface: Option<&GridSnapshot>) -> Figure {
    let mut panels = vec![top_view(job, plan)];
    if let (Some(grid), Some(first)) = (surface, job.entries.first()) {
        let origin = Vector2::new(first.entry.x, first.entry.y);
        let along = Vector2::new(first.heading.cos(), first.heading.sin());
        let across = Vector2::new(-along.y, along.x);
        let surface_z = job.routines.first().map_or(0.0, |r| r.cell.surface_z());
        panels.push(section(ALONG, grid, origin, along, surface_z));
        panels.push(section(
            ACROSS,
            grid,
            origin + along * drag_midpoint(plan),
            across,
            surface_z,
        ));
    }
    let columns = panels.len();
    Figure {
        title: format!(
            "job `{}`: {} entry points, {} scoops",
            job.name,
            job.entries.len(),
            job.scoops
        ),
        columns,
        panel_size: (560, 520),
        panels,
    }
}

/// How far along the heading the first scoop's path is halfway (m): where the section across
/// cuts its kerf.
fn drag_midpoint(plan: &JobPlan) -> f64 {
    let Some(first) = plan.scoops.first() else {
        return 0.0;
    };
    let samples = &first.scoop.planned.trajectory().samples;
    let (Some(start), Some(middle)) = (samples.first(), samples.get(samples.len() / 2)) else {
        return 0.0;
    };
    (middle.pose.translation.vector - start.pose.translation.vector)
        .xy()
        .norm()
}

fn top_view(job: &Job, plan: &JobPlan) -> Panel {
    let mut panel = Panel::new(TOP_VIEW, axis("x (m)"), axis("y (m)"));
    panel.equal_scale = true;
    if let Some(routine) = job.routines.first() {
        let (lo, hi) = (routine.cell.box_min, routine.cell.box_max);
        panel.regions.push(Region {
            label: TERRAIN_BOX.to_owned(),
            points: vec![(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)],
            color: style::TERRAIN,
        });
    }
    // Each entry's first scoop: later passes follow the same paths.
    for scoop in plan.scoops.iter().take(job.entries.len()) {
        let path = scoop
            .scoop
            .planned
            .trajectory()
            .samples
            .iter()
            .map(|s| (s.pose.translation.x, s.pose.translation.y))
            .collect();
        panel.series.push(Series::new(EDGE_PATH, path, style::EDGE_PATH));
    }
    let entries = job.entries.iter().map(|s| (s.entry.x, s.entry.y)).collect();
    panel
        .series
        .push(Series::new(ENTRIES, entries, style::PLAN).dashed());
    let d = job.dump.at;
    let mark = 0.02;
    panel.series.push(Series::new(
        DUMP,
        vec![
            (d.x - mark, d.y),
            (d.x + mark, d.y),
            (d.x, d.y),
            (d.x, d.y - mark),
            (d.x, d.y + mark),
        ],
        style::PSTOP,
    ));
    fit(&mut panel);
    panel
}

/// The height map along the line through `origin` in `direction`, from box edge to box edge.
fn section(
    title: &str,
    grid: &GridSnapshot,
    origin: Vector2<f64>,
    direction: Vector2<f64>,
    surface_z: f64,
) -> Panel {
    let mut panel = Panel::new(title, axis("distance from the entry point (m)"), axis("z (m)"));
    let height = |p: Vector2<f64>| -> Option<f64> {
        let column = ((p.x - grid.origin_x) / grid.cell_size).floor();
        let row = ((p.y - grid.origin_y) / grid.cell_size).floor();
        let inside =
            column >= 0.0 && row >= 0.0 && column < f64::from(grid.columns) && row < f64::from(grid.rows);
        inside
            .then(|| {
                grid.heights
                    .get(row as usize * grid.columns as usize + column as usize)
            })
            .flatten()
            .map(|h| f64::from(*h))
    };
    let step = grid.cell_size.max(1e-3);
    let reach = grid.cell_size * f64::from(grid.columns.max(grid.rows)) * 1.5;
    let steps = (reach / step) as i64;
    let after: Vec<(f64, f64)> = (-steps..=steps)
        .filter_map(|k| {
            let s = k as f64 * step;
            height(origin + direction * s).map(|z| (s, z))
        })
        .collect();
    if let (Some(first), Some(last)) = (after.first(), after.last()) {
        panel.series.push(
            Series::new(
                BEFORE,
                vec![(first.0, surface_z), (last.0, surface_z)],
                style::PLAN,
            )
            .dashed(),
        );
    }
    panel.series.push(Series::new(AFTER, after, style::SURFACE));
    fit(&mut panel);
    panel
}
