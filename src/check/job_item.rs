//! Reading a `job` item out of its value tree into a [`Job`]: its routines (each checked as a
//! routine, at the routine), the entry points a `line`, a `grid` or a list of `points` lays out
//! inside the box, the surface (`touch { ... }`, or assumed), the `dump`, how it ends
//! (`end`, `until { ... }`) and what a protective stop does (`after_stop`, `retry`). The grammar
//! and the defaults are in docs/jobs.md.

use super::fields::{Bound, Fields};
use super::scope::Workspace;
use super::test_item::{count, item_field, whole};
use super::tree::{Map, Node, NodeKind};
use crate::check::tree::ItemKind;
use crate::diag::Diagnostic;
use crate::job::{AfterStop, Dump, Job, JobEnd, Shake, Surface, Touch};
use crate::routine::{Routine, Start};
use crate::source::Span;
use crate::units::Dim;
use nalgebra::{Vector2, Vector3};

/// Most scoops and most entry points a job may have: a job is a shift's work, not a survey.
pub const MAX_SCOOPS: u64 = 1000;

/// The fastest touch descent (m/s): contact is found by force, so the descent must be slow
/// enough to stop before the force builds (issue: "a guarded descent at ≤ 1 cm/s").
pub const MAX_TOUCH_SPEED: f64 = 0.01;

/// Reads a job item; every problem goes to `ws.diagnostics` and the result is `None` if any was
/// an error.
pub fn read_job(ws: &mut Workspace, node: &Node) -> Option<Job> {
    let NodeKind::Item { name, fields, .. } = &node.kind else {
        return None;
    };
    let mut diags = Vec::new();
    let mut f = Fields::new(format!("job `{name}`"), fields, node.span);
    let owner_text = f.owner.clone();
    let routine_nodes = routine_nodes(&mut f, &mut diags);
    let pattern = read_pattern(&mut f, &mut diags);
    let surface = match f.optional_block("touch", &mut diags) {
        Some(None) => Some(Surface::Assume),
        Some(Some((map, span))) => read_touch(&f.owner, map, span, &mut diags).map(Surface::Touch),
        None => None,
    };
    let dump = f
        .block("dump", &mut diags)
        .and_then(|(map, span)| read_dump(&owner_text, map, span, &mut diags));
    let end = f.choice("end", &["home", "stay"], &mut diags);
    let until = match f.optional_block("until", &mut diags) {
        Some(None) => Some(Until::default()),
        Some(Some((map, span))) => read_until(&owner_text, map, span, &mut diags),
        None => None,
    };
    let after_stop = f.choice("after_stop", &["stop", "skip", "retry"], &mut diags);
    let retry_node = match f.map.get("retry") {
        Some(_) => item_field(&mut f, "retry", ItemKind::Routine, &mut diags),
        None => {
            f.node("retry");
            None
        }
    };
    let owner = f.owner.clone();
    match (after_stop, f.key_span("retry")) {
        (Some("retry"), None) => diags.push(
            Diagnostic::error(
                f.key_span("after_stop").unwrap_or(node.span),
                format!("{owner} retries after a stop, but names no routine to retry with"),
            )
            .with_label("`retry` needs a routine")
            .with_hint("add `retry: name` (e.g. the swivel variant of the job's routine)"),
        ),
        (Some(policy), Some(span)) if policy != "retry" => diags.push(
            Diagnostic::error(
                span,
                format!("{owner} names a `retry` routine, but `after_stop` is \"{policy}\""),
            )
            .with_label("never used")
            .with_hint("write `after_stop: \"retry\"`, or remove `retry`"),
        ),
        _ => {}
    }
    let dump_span = f.key_span("dump").unwrap_or(node.span);
    f.finish(&mut diags);

    // Each routine's own problems are reported by the routine's reader, at the routine.
    let routines: Vec<Option<Routine>> = routine_nodes
        .iter()
        .map(|n| super::finish_routine(ws, n))
        .collect();
    let retry = retry_node.map(|n| super::finish_routine(ws, n));
    let failed = diags.iter().any(Diagnostic::is_error);
    ws.diagnostics.append(&mut diags);
    let routines: Vec<Routine> = routines.into_iter().collect::<Option<_>>()?;
    let retry = retry.map_or(Some(None), |r| r.map(Some))?;
    if failed || routines.is_empty() {
        return None;
    }
    let (pattern, until, dump) = (pattern?, until?, dump?);
    let first = &routines[0];
    let entries = pattern.entries(&first.start);
    let mut problems = Vec::new();
    check_inside_box(&pattern, &entries, first, &mut problems);
    check_dump_outside_box(&dump, first, dump_span, &mut problems);
    if let Surface::Touch(touch) = surface? {
        check_touch_force(&touch, first, fields, &mut problems);
    }
    let failed = !problems.is_empty();
    ws.diagnostics.append(&mut problems);
    if failed {
        return None;
    }
    let scoops = until.scoops.map_or(entries.len(), |n| n as usize);
    Some(Job {
        name: name.to_string(),
        span: node.span,
        routines,
        entries,
        scoops,
        surface: surface?,
        dump,
        end: if end? == "stay" {
            JobEnd::Stay
        } else {
            JobEnd::Home
        },
        after_stop: match (after_stop?, retry) {
            ("skip", _) => AfterStop::Skip,
            ("retry", Some(routine)) => AfterStop::Retry(Box::new(routine)),
            _ => AfterStop::Stop,
        },
        target_volume_cm3: until.volume_m3.map(|v| v * 1e6),
        time_budget_s: until.time_s,
    })
}

/// `routine: name`, or `routines { first: a, then: b }` (used in turn, in the order written).
fn routine_nodes<'a>(f: &mut Fields<'a>, diags: &mut Vec<Diagnostic>) -> Vec<&'a Node> {
    let owner = f.owner.clone();
    match (f.map.get("routine"), f.map.get("routines")) {
        (Some(_), Some(_)) => {
            let span = f.key_span("routines").unwrap_or(f.span);
            f.node("routine");
            f.node("routines");
            diags.push(
                Diagnostic::error(span, format!("{owner} names both `routine` and `routines`"))
                    .with_label("one or the other")
                    .with_hint(
                        "one routine: `routine: name`; several in turn: `routines { a: one, b: two }`",
                    ),
            );
            Vec::new()
        }
        (_, Some(_)) => {
            f.node("routine");
            let Some((map, span)) = f.block("routines", diags) else {
                return Vec::new();
            };
            if map.entries.is_empty() {
                diags.push(
                    Diagnostic::error(span, format!("{owner} has an empty `routines`"))
                        .with_label("no routine")
                        .with_hint("name the routines used in turn: `routines { a: one, b: two }`"),
                );
                return Vec::new();
            }
            let mut inner = Fields::new(format!("`routines` of {owner}"), map, span);
            let nodes = map
                .entries
                .iter()
                .filter_map(|e| item_field(&mut inner, &e.key, ItemKind::Routine, diags))
                .collect();
            inner.finish(diags);
            nodes
        }
        _ => {
            f.node("routines");
            item_field(f, "routine", ItemKind::Routine, diags)
                .into_iter()
                .collect()
        }
    }
}

/// How the entry points are laid out.
enum Pattern {
    Line {
        from: Vector2<f64>,
        to: Vector2<f64>,
        spacing: f64,
        heading: Option<f64>,
        span: Span,
    },
    Grid {
        corner: Vector2<f64>,
        rows: u64,
        columns: u64,
        spacing: Vector2<f64>,
        heading: Option<f64>,
        span: Span,
    },
    Points {
        points: Vec<Vector3<f64>>,
        span: Span,
    },
}

impl Pattern {
    fn span(&self) -> Span {
        match self {
            Pattern::Line { span, .. } | Pattern::Grid { span, .. } | Pattern::Points { span, .. } => *span,
        }
    }

    fn name(&self) -> &'static str {
        match self {
            Pattern::Line { .. } => "line",
            Pattern::Grid { .. } => "grid",
            Pattern::Points { .. } => "points",
        }
    }

    /// The entry points in digging order. A line's and a grid's are at the height of the
    /// template's entry, with the pattern's heading (the template's when it names none); a
    /// point list's are where written, at the template's heading.
    fn entries(&self, template: &Start) -> Vec<Start> {
        let at = |xy: Vector2<f64>, heading: Option<f64>| Start {
            entry: Vector3::new(xy.x, xy.y, template.entry.z),
            heading: heading.unwrap_or(template.heading),
        };
        match self {
            Pattern::Line {
                from,
                to,
                spacing,
                heading,
                ..
            } => {
                let length = (to - from).norm();
                let steps = line_steps(length, *spacing);
                let direction = (to - from) / length;
                (0..=steps)
                    .map(|k| at(from + direction * (*spacing * k as f64), *heading))
                    .collect()
            }
            Pattern::Grid {
                corner,
                rows,
                columns,
                spacing,
                heading,
                ..
            } => (0..*rows)
                .flat_map(|row| {
                    (0..*columns).map(move |column| {
                        Vector2::new(
                            corner.x + spacing.x * column as f64,
                            corner.y + spacing.y * row as f64,
                        )
                    })
                })
                .map(|xy| at(xy, *heading))
                .collect(),
            Pattern::Points { points, .. } => points
                .iter()
                .map(|p| Start {
                    entry: *p,
                    heading: template.heading,
                })
                .collect(),
        }
    }
}

/// Whole spacings along a line of `length` (the last entry is at or before its end).
fn line_steps(length: f64, spacing: f64) -> usize {
    // A hair of slack so a line written as a whole number of spacings keeps its end point.
    ((length / spacing) + 1e-9).floor() as usize
}

fn read_pattern(f: &mut Fields<'_>, diags: &mut Vec<Diagnostic>) -> Option<Pattern> {
    let owner = f.owner.clone();
    let written: Vec<&str> = ["line", "grid", "points"]
        .into_iter()
        .filter(|k| f.map.get(k).is_some())
        .collect();
    match written.as_slice() {
        [] => {
            for key in ["line", "grid", "points"] {
                f.node(key);
            }
            diags.push(
                Diagnostic::error(f.span, format!("{owner} has no entry points"))
                    .with_label("where does it dig?")
                    .with_hint("lay them out with `line { ... }`, `grid { ... }` or `points { ... }`"),
            );
            None
        }
        [_, second, ..] => {
            let span = f.key_span(second).unwrap_or(f.span);
            for key in ["line", "grid", "points"] {
                f.node(key);
            }
            diags.push(
                Diagnostic::error(span, format!("{owner} lays out its entry points twice"))
                    .with_label(format!("a second pattern, `{second}`"))
                    .with_hint("keep one of `line`, `grid` and `points`"),
            );
            None
        }
        ["line"] => {
            let (map, span) = f.block("line", diags)?;
            read_line(&owner, map, span, diags)
        }
        ["grid"] => {
            let (map, span) = f.block("grid", diags)?;
            read_grid(&owner, map, span, diags)
        }
        _ => {
            let (map, span) = f.block("points", diags)?;
            read_points(&owner, map, span, diags)
        }
    }
}

fn read_line(owner: &str, map: &Map, span: Span, diags: &mut Vec<Diagnostic>) -> Option<Pattern> {
    let mut f = Fields::new(format!("`line` of {owner}"), map, span);
    let from = f.point_xy("from", Dim::LENGTH, diags);
    let to = f.point_xy("to", Dim::LENGTH, diags);
    let spacing = f.quantity("spacing", Dim::LENGTH, &[Bound::Above(0.0)], diags);
    let heading = f.optional_quantity("heading", Dim::ANGLE, &[], diags);
    f.finish(diags);
    let (from, to, spacing, heading) = (from?, to?, spacing?, heading?);
    let length = (to - from).norm();
    if length == 0.0 {
        diags.push(
            Diagnostic::error(span, format!("the `line` of {owner} starts where it ends"))
                .with_label("no length")
                .with_hint("one entry point is `points { a: (x, y, z) }`"),
        );
        return None;
    }
    if line_steps(length, spacing) as u64 + 1 > MAX_SCOOPS {
        diags.push(too_many(owner, span, "line"));
        return None;
    }
    Some(Pattern::Line {
        from,
        to,
        spacing,
        heading,
        span,
    })
}

fn read_grid(owner: &str, map: &Map, span: Span, diags: &mut Vec<Diagnostic>) -> Option<Pattern> {
    let mut f = Fields::new(format!("`grid` of {owner}"), map, span);
    let corner = f.point_xy("corner", Dim::LENGTH, diags);
    let rows = count(&mut f, "rows", 1, (1, MAX_SCOOPS), diags);
    let columns = count(&mut f, "columns", 1, (1, MAX_SCOOPS), diags);
    let spacing = f.point_xy("spacing", Dim::LENGTH, diags);
    let heading = f.optional_quantity("heading", Dim::ANGLE, &[], diags);
    f.finish(diags);
    let (corner, rows, columns, spacing, heading) = (corner?, rows?, columns?, spacing?, heading?);
    if rows * columns > MAX_SCOOPS {
        diags.push(too_many(owner, span, "grid"));
        return None;
    }
    Some(Pattern::Grid {
        corner,
        rows,
        columns,
        spacing,
        heading,
        span,
    })
}

fn read_points(owner: &str, map: &Map, span: Span, diags: &mut Vec<Diagnostic>) -> Option<Pattern> {
    let mut f = Fields::new(format!("`points` of {owner}"), map, span);
    if map.entries.is_empty() {
        diags.push(
            Diagnostic::error(span, format!("the `points` of {owner} are empty"))
                .with_label("no entry point")
                .with_hint("name each: `points { first: (0.55 m, -0.05 m, -0.10 m) }`"),
        );
        return None;
    }
    if map.entries.len() as u64 > MAX_SCOOPS {
        diags.push(too_many(owner, span, "points"));
        return None;
    }
    let points: Vec<Option<Vector3<f64>>> = map
        .entries
        .iter()
        .map(|e| f.vector3(&e.key, Dim::LENGTH, diags))
        .collect();
    f.finish(diags);
    Some(Pattern::Points {
        points: points.into_iter().collect::<Option<_>>()?,
        span,
    })
}

fn too_many(owner: &str, span: Span, pattern: &str) -> Diagnostic {
    Diagnostic::error(
        span,
        format!("the `{pattern}` of {owner} lays out more than {MAX_SCOOPS} entry points"),
    )
    .with_label("too many")
}

fn read_touch(owner: &str, map: &Map, span: Span, diags: &mut Vec<Diagnostic>) -> Option<Touch> {
    let mut f = Fields::new(format!("`touch` of {owner}"), map, span);
    let speed_m_s = f.quantity_or(
        "speed",
        Dim::SPEED,
        &[Bound::Above(0.0), Bound::AtMost(MAX_TOUCH_SPEED)],
        0.005,
        diags,
    );
    let force_n = f.quantity_or("force", Dim::FORCE, &[Bound::Above(0.0)], 5.0, diags);
    let above_m = f.quantity_or(
        "above",
        Dim::LENGTH,
        &[Bound::Above(0.0), Bound::AtMost(0.2)],
        0.03,
        diags,
    );
    let depth_m = f.quantity_or(
        "depth",
        Dim::LENGTH,
        &[Bound::AtLeast(0.0), Bound::AtMost(0.3)],
        0.10,
        diags,
    );
    f.finish(diags);
    Some(Touch {
        speed_m_s: speed_m_s?,
        force_n: force_n?,
        above_m: above_m?,
        depth_m: depth_m?,
    })
}

fn read_dump(owner: &str, map: &Map, span: Span, diags: &mut Vec<Diagnostic>) -> Option<Dump> {
    let mut f = Fields::new(format!("`dump` of {owner}"), map, span);
    let at = f.vector3("at", Dim::LENGTH, diags);
    let tilt_rad = f.quantity(
        "tilt",
        Dim::ANGLE,
        &[Bound::Above(0.0), Bound::AtMost(std::f64::consts::PI)],
        diags,
    );
    let hold_s = f.quantity_or(
        "hold",
        Dim::TIME,
        &[Bound::AtLeast(0.0), Bound::AtMost(60.0)],
        1.0,
        diags,
    );
    let shake = match f.optional_block("shake", diags) {
        Some(None) => Some(None),
        Some(Some((map, span))) => read_shake(&f.owner, map, span, diags).map(Some),
        None => None,
    };
    f.finish(diags);
    Some(Dump {
        at: at?,
        tilt_rad: tilt_rad?,
        hold_s: hold_s?,
        shake: shake?,
    })
}

fn read_shake(owner: &str, map: &Map, span: Span, diags: &mut Vec<Diagnostic>) -> Option<Shake> {
    let mut f = Fields::new(format!("`shake` of {owner}"), map, span);
    let amplitude_rad = f.quantity(
        "amplitude",
        Dim::ANGLE,
        &[Bound::Above(0.0), Bound::AtMost(30f64.to_radians())],
        diags,
    );
    let two_pi = std::f64::consts::TAU;
    let omega = f.angular_rate(
        "frequency",
        &[Bound::Above(0.0), Bound::AtMost(5.0 * two_pi)],
        diags,
    );
    let cycles = count(&mut f, "cycles", 3, (1, 20), diags);
    f.finish(diags);
    Some(Shake {
        amplitude_rad: amplitude_rad?,
        frequency_hz: omega? / two_pi,
        cycles: u32::try_from(cycles?).ok()?,
    })
}

/// When the job ends, besides running out of scoops.
#[derive(Default)]
struct Until {
    scoops: Option<u64>,
    volume_m3: Option<f64>,
    time_s: Option<f64>,
}

fn read_until(owner: &str, map: &Map, span: Span, diags: &mut Vec<Diagnostic>) -> Option<Until> {
    let mut f = Fields::new(format!("`until` of {owner}"), map, span);
    let bounds = [Bound::AtLeast(1.0), Bound::AtMost(MAX_SCOOPS as f64)];
    let scoops = match f.optional_quantity("scoops", Dim::NONE, &bounds, diags) {
        Some(Some(n)) => whole(&f, "scoops", n, diags).map(Some),
        Some(None) => Some(None),
        None => None,
    };
    let volume_m3 = f.optional_quantity("volume", Dim::VOLUME, &[Bound::Above(0.0)], diags);
    let time_s = f.optional_quantity("time", Dim::TIME, &[Bound::Above(0.0)], diags);
    f.finish(diags);
    Some(Until {
        scoops: scoops?,
        volume_m3: volume_m3?,
        time_s: time_s?,
    })
}

/// Every entry point over the box footprint: a scoop outside it would dig the cell's floor.
fn check_inside_box(pattern: &Pattern, entries: &[Start], routine: &Routine, diags: &mut Vec<Diagnostic>) {
    let (min, max) = (routine.cell.box_min, routine.cell.box_max);
    let outside = entries
        .iter()
        .enumerate()
        .find(|(_, s)| !(min.x..=max.x).contains(&s.entry.x) || !(min.y..=max.y).contains(&s.entry.y));
    if let Some((k, start)) = outside {
        diags.push(
            Diagnostic::error(
                pattern.span(),
                format!(
                    "entry {} of the `{}` is at ({:.3} m, {:.3} m), outside the box of cell `{}` (x {:.3} to {:.3} m, y {:.3} to {:.3} m)",
                    k + 1,
                    pattern.name(),
                    start.entry.x,
                    start.entry.y,
                    routine.cell.name,
                    min.x,
                    max.x,
                    min.y,
                    max.y
                ),
            )
            .with_label("leaves the box")
            .with_hint("move the pattern, or make it smaller"),
        );
    }
}

/// The bin is beside the box: a load tipped over the box falls back into the bed.
fn check_dump_outside_box(dump: &Dump, routine: &Routine, span: Span, diags: &mut Vec<Diagnostic>) {
    let (min, max) = (routine.cell.box_min, routine.cell.box_max);
    if (min.x..=max.x).contains(&dump.at.x) && (min.y..=max.y).contains(&dump.at.y) {
        diags.push(
            Diagnostic::error(
                span,
                format!(
                    "the dump at ({:.3} m, {:.3} m) is over the box of cell `{}`: the load would fall back into the bed",
                    dump.at.x, dump.at.y, routine.cell.name
                ),
            )
            .with_label("over the box")
            .with_hint("put `at` over the bin, outside the box's footprint"),
        );
    }
}

/// The touch must stop before the cell's safety system does.
fn check_touch_force(touch: &Touch, routine: &Routine, fields: &Map, diags: &mut Vec<Diagnostic>) {
    let limit = routine.cell.limits.force;
    if touch.force_n >= limit {
        let span = fields.get("touch").map_or(routine.span, |n| n.span);
        diags.push(
            Diagnostic::error(
                span,
                format!(
                    "the touch's force threshold {:.1} N is not below cell `{}`'s protective-stop force {limit:.1} N",
                    touch.force_n, routine.cell.name
                ),
            )
            .with_label("the arm would stop first")
            .with_hint("a few newtons find a granular surface: `force: 5 N`"),
        );
    }
}

#[cfg(test)]
#[path = "job_item_tests.rs"]
mod tests;
