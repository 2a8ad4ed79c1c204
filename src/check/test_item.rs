//! Reading a `test` item out of its value tree into a [`TestSpec`]: the routine it
//! runs (defaults filled in and checked like any routine), an optional controller replacing the
//! routine's, the terrain (default `pebbles`, as `shovel sim`), the trials and seed, and the
//! `expect` block, where every value must be a comparison of the metric's dimension.

use super::controller::read_controller;
use super::fields::{Bound, Fields};
use super::scope::Workspace;
use super::terrain::read_terrain;
use super::test_spec::{Expectation, Metric, Subject, TestSpec};
use super::tree::{Map, Node, NodeKind};
use crate::check::tree::ItemKind;
use crate::diag::{Diagnostic, suggest};
use crate::units::Dim;

/// Most trials a test may ask for: a test is a check, not a study (`shovel sweep` is for those).
pub const MAX_TRIALS: u32 = 1000;

/// Reads a test item; every problem goes to `ws.diagnostics` and the result is `None` if any was
/// an error.
pub fn read_test(ws: &mut Workspace, node: &Node) -> Option<TestSpec> {
    let NodeKind::Item { name, fields, .. } = &node.kind else {
        return None;
    };
    let mut diags = Vec::new();
    let mut f = Fields::new(format!("test `{name}`"), fields, node.span);

    let job_node = match f.map.get("job") {
        Some(_) => item_field(&mut f, "job", ItemKind::Job, &mut diags),
        None => {
            f.node("job");
            None
        }
    };
    let routine_node = match (f.map.get("routine"), f.map.get("job")) {
        (None, Some(_)) => {
            f.node("routine");
            None
        }
        (Some(_), Some(_)) => {
            f.node("routine");
            diags.push(
                Diagnostic::error(
                    f.key_span("job").unwrap_or(node.span),
                    format!("test `{name}` names both a `routine` and a `job`"),
                )
                .with_label("one or the other")
                .with_hint("a test runs one routine, or one job"),
            );
            None
        }
        _ => item_field(&mut f, "routine", ItemKind::Routine, &mut diags),
    };
    if job_node.is_some() && f.map.get("controller").is_some() {
        diags.push(
            Diagnostic::error(
                f.key_span("controller").unwrap_or(node.span),
                format!("test `{name}` runs a job, whose routines name their controllers"),
            )
            .with_label("not for a job")
            .with_hint("derive the job's routine with the controller instead"),
        );
    }
    let controller = f
        .map
        .get("controller")
        .and_then(|_| item_field(&mut f, "controller", ItemKind::Controller, &mut diags))
        .and_then(|n| read_controller(n, &mut diags));
    let terrain_node = match f.map.get("terrain") {
        Some(_) => item_field(&mut f, "terrain", ItemKind::Terrain, &mut diags).cloned(),
        None => ws.std_item("terrains", "pebbles"),
    };
    let terrain = terrain_node.and_then(|n| read_terrain(&n, &mut diags));
    let trials = count(&mut f, "trials", 1, (1, u64::from(MAX_TRIALS)), &mut diags);
    let seed = count(&mut f, "seed", 0, (0, u64::MAX), &mut diags);
    let of_job = f.map.get("job").is_some();
    let expectations = f
        .block("expect", &mut diags)
        .and_then(|(map, span)| read_expect(name, map, span, of_job, &mut diags));
    f.finish(&mut diags);

    // The routine's (or the job's) own problems are reported by its reader, at the item.
    let subject = match job_node {
        Some(n) => super::job_item::read_job(ws, n).map(|job| Subject::Job(Box::new(job))),
        None => routine_node
            .and_then(|n| super::finish_routine(ws, n))
            .map(|mut routine| {
                if let Some(controller) = controller.clone() {
                    routine.controller = controller;
                }
                Subject::Routine(Box::new(routine))
            }),
    };
    let failed = diags.iter().any(Diagnostic::is_error);
    ws.diagnostics.append(&mut diags);
    if failed {
        return None;
    }
    Some(TestSpec {
        name: name.to_string(),
        span: node.span,
        subject: subject?,
        terrain: terrain?,
        trials: u32::try_from(trials?).ok()?,
        seed: seed?,
        expectations: expectations?,
    })
}

/// A field naming an item of `kind` (`routine: slate_best`, `terrain: gravel { ... }`).
pub(super) fn item_field<'a>(
    f: &mut Fields<'a>,
    key: &'a str,
    kind: ItemKind,
    diags: &mut Vec<Diagnostic>,
) -> Option<&'a Node> {
    let owner = f.owner.clone();
    let span = f.span;
    let Some(node) = f.node(key) else {
        diags.push(
            Diagnostic::error(span, format!("{owner} is missing `{key}`"))
                .with_label(format!("needs `{key}`"))
                .with_hint(format!("name the {kind} to run: `{key}: name,`")),
        );
        return None;
    };
    match &node.kind {
        NodeKind::Item { kind: k, .. } if *k == kind => Some(node),
        NodeKind::Error => None,
        NodeKind::Item { kind: k, name, .. } => {
            diags.push(
                Diagnostic::error(
                    node.span,
                    format!("`{key}` needs a {kind}, and `{name}` is a {k}"),
                )
                .with_label(format!("a {k}")),
            );
            None
        }
        _ => {
            diags.push(
                Diagnostic::error(node.span, format!("`{key}` needs the name of a {kind}"))
                    .with_label(format!("not a {kind}"))
                    .with_hint(format!("write `{key}: name` or `{key}: name {{ overrides }}`")),
            );
            None
        }
    }
}

/// An optional whole number within `range` (inclusive), `default` when absent.
pub(super) fn count<'a>(
    f: &mut Fields<'a>,
    key: &'a str,
    default: u64,
    (low, high): (u64, u64),
    diags: &mut Vec<Diagnostic>,
) -> Option<u64> {
    let bounds = [Bound::AtLeast(low as f64), Bound::AtMost(high as f64)];
    let value = f.quantity_or(key, Dim::NONE, &bounds, default as f64, diags)?;
    whole(f, key, value, diags)
}

/// `value` of field `key` as a whole number, or an error at the field.
pub(super) fn whole(f: &Fields<'_>, key: &str, value: f64, diags: &mut Vec<Diagnostic>) -> Option<u64> {
    if value.fract() != 0.0 {
        let span = f.map.get(key).map_or(f.span, |n| n.span);
        diags.push(
            Diagnostic::error(span, format!("`{key}` must be a whole number, not {value}"))
                .with_label("not a whole number"),
        );
        return None;
    }
    Some(value as u64)
}

fn read_expect(
    test: &str,
    map: &Map,
    span: crate::source::Span,
    of_job: bool,
    diags: &mut Vec<Diagnostic>,
) -> Option<Vec<Expectation>> {
    let before = diags.len();
    let mut out = Vec::with_capacity(map.entries.len());
    if map.entries.is_empty() {
        diags.push(
            Diagnostic::error(span, format!("test `{test}` expects nothing"))
                .with_label("empty `expect`")
                .with_hint("state what the trials must show, e.g. `completion: >= 95 %`"),
        );
    }
    for entry in &map.entries {
        let Some(metric) = Metric::from_key(&entry.key) else {
            let mut diag =
                Diagnostic::error(entry.key_span, format!("`expect` has no metric `{}`", entry.key))
                    .with_label("unknown metric");
            diag = match suggest(&entry.key, Metric::ALL.iter().map(|m| m.key())) {
                Some(s) => diag.with_hint(format!("did you mean `{s}`?")),
                None => diag.with_hint(format!(
                    "metrics: {}",
                    Metric::ALL
                        .iter()
                        .map(|m| format!("`{}`", m.key()))
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
            };
            diags.push(diag);
            continue;
        };
        if metric.of_jobs() && !of_job {
            diags.push(
                Diagnostic::error(entry.key_span, format!("`{}` measures a job, and test `{test}` runs a routine", entry.key))
                    .with_label("a job's metric")
                    .with_hint("a routine's metrics: `pstop_rate`, `completion`, `volume`, `volume_pstop_zero`, `peak_force`, `peak_torque`, `duration`"),
            );
            continue;
        }
        match &entry.value.kind {
            NodeKind::Compare(op, bound) if bound.dim == metric.dim() => out.push(Expectation {
                metric,
                op: *op,
                bound: bound.value,
                span: entry.value.span,
            }),
            NodeKind::Compare(_, bound) => diags.push(
                Diagnostic::error(
                    entry.value.span,
                    format!(
                        "`{}` is {}, but the bound is {}",
                        metric.key(),
                        metric.dim().describe(),
                        bound.dim.describe()
                    ),
                )
                .with_label(format!("{} here", bound.dim.describe()))
                .with_hint(format!("write e.g. `{}`", example(metric))),
            ),
            NodeKind::Error => {}
            _ => diags.push(
                Diagnostic::error(entry.value.span, format!("`{}` needs a comparison", metric.key()))
                    .with_label("not a comparison")
                    .with_hint(format!(
                        "expectations compare with `<`, `<=`, `>` or `>=`: `{}`",
                        example(metric)
                    )),
            ),
        }
    }
    (!diags[before..].iter().any(Diagnostic::is_error)).then_some(out)
}

fn example(metric: Metric) -> String {
    let bound = match metric {
        Metric::PstopRate => "<= 10 %".to_owned(),
        Metric::Completion => ">= 95 %".to_owned(),
        Metric::Volume | Metric::VolumePstopZero => ">= 400 cm^3".to_owned(),
        Metric::PeakForce => "< 60 N".to_owned(),
        Metric::PeakTorque => "< 10 N*m".to_owned(),
        Metric::Duration => "<= 30 s".to_owned(),
        Metric::TotalVolume => ">= 1000 cm^3".to_owned(),
        Metric::Scoops => ">= 10".to_owned(),
        Metric::Pstops => "<= 1".to_owned(),
        Metric::JobTime => "<= 15 min".to_owned(),
    };
    format!("{}: {bound}", metric.key())
}
