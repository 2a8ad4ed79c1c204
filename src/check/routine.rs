//! Reading a routine out of its merged value tree: the structural rules (exactly
//! one `start`, `penetrate` and `scoop`; `off` only for optional parts), the stdlib defaults,
//! every range check, and the parameters of user primitives checked against the dimensions
//! their scripts declare, giving the SI [`Routine`] the compiler consumes.

use super::controller::read_controller;
use super::equipment::{read_cell, read_tool};
use super::fields::{Bound, Fields, is_off};
use super::memo::Memo;
use super::tree::{Map, Node, NodeKind, merge};
use crate::diag::{Diagnostic, suggest};
use crate::primitive::{Script, UserPrimitive};
use crate::routine::{Cell, Controller, Dive, Drag, Oscillation, Penetrate, Routine, Scoop, Start, Tool};
use crate::source::Span;
use crate::units::Dim;
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::Arc;

/// Parts a routine may have, and whether it must.
pub const PARTS: &[(&str, bool)] = &[
    ("start", true),
    ("penetrate", true),
    ("drag", false),
    ("scoop", true),
    ("swivel", false),
    ("twist", false),
    ("dive", false),
    ("controller", false),
    ("tool", false),
    ("cell", false),
];

/// Fills the stdlib's defaults into a routine's tree: a part's defaults merge under it when
/// the routine has that part; whole-item defaults (`controller`, `tool`, `cell`) fill in when
/// it has none.
pub fn apply_defaults(routine: &Map, defaults: &Map) -> Map {
    let mut out = routine.clone();
    for entry in &defaults.entries {
        match routine.entry(&entry.key) {
            Some(own) if own.value.fields().is_some() => {
                // The part is the routine's own: diagnostics about it point there.
                let merged = Node {
                    span: own.value.span,
                    ..merge(&entry.value, &own.value)
                };
                out.insert(&entry.key, own.key_span, merged);
            }
            Some(_) => {}
            None if matches!(entry.value.kind, NodeKind::Item { .. }) => {
                out.insert(&entry.key, entry.key_span, entry.value.clone());
            }
            None => {}
        }
    }
    out
}

/// The cells, tools and controllers routines have named so far, read once each
/// ([`Memo`]): a library's routines share a few.
#[derive(Debug, Default)]
pub struct SharedReads {
    cells: Memo<Cell>,
    tools: Memo<Tool>,
    controllers: Memo<Controller>,
}

/// Reads a routine; every problem goes to `diags` and the result is `None` if any was an error.
/// `primitives` are the user primitives in scope that the routine names as parts, by part name
/// (`None`: the script failed to load and was reported; the routine is not produced).
pub fn read_routine(
    name: &str,
    span: Span,
    map: &Map,
    primitives: &[(String, Option<Arc<Script>>)],
    shared: &mut SharedReads,
    diags: &mut Vec<Diagnostic>,
) -> Option<Routine> {
    let before = diags.len();
    let suggested = check_part_names(name, map, primitives, diags);
    check_required_parts(name, span, map, &suggested, diags);

    let cell = map
        .get("cell")
        .and_then(|n| shared.cells.read(n, diags, read_cell));
    let tool = map
        .get("tool")
        .and_then(|n| shared.tools.read(n, diags, read_tool));
    let controller = map
        .get("controller")
        .and_then(|n| shared.controllers.read(n, diags, read_controller));
    let limits = cell.as_ref();

    let start = part(map, "start", diags).and_then(|f| read_start(f, diags));
    let penetrate = part(map, "penetrate", diags).and_then(|f| read_penetrate(f, limits, diags));
    let drag = optional_part(map, "drag", diags).map(|f| read_drag(f, limits, diags));
    let scoop = part(map, "scoop", diags).and_then(|f| read_scoop(f, limits, diags));
    let swivel = optional_part(map, "swivel", diags).map(|f| oscillation(f, diags));
    let twist = optional_part(map, "twist", diags).map(|f| oscillation(f, diags));
    let dive = optional_part(map, "dive", diags).map(|f| read_dive(f, &penetrate, &drag, diags));
    let user: Vec<Option<UserPrimitive>> = primitives
        .iter()
        .filter_map(|(key, script)| {
            let fields = optional_part(map, key, diags)?;
            Some(
                script
                    .as_ref()
                    .and_then(|script| user_primitive(key, script, fields, diags)),
            )
        })
        .collect();

    if diags[before..].iter().any(Diagnostic::is_error) {
        return None;
    }
    Some(Routine {
        name: name.to_string(),
        span,
        start: start?,
        penetrate: penetrate?,
        drag: flatten(drag)?,
        scoop: scoop?,
        swivel: flatten(swivel)?,
        twist: flatten(twist)?,
        dive: flatten(dive)?,
        primitives: user.into_iter().collect::<Option<Vec<_>>>()?,
        controller: controller?,
        tool: tool?,
        cell: cell?,
    })
}

/// Every key names a built-in part or a user primitive in scope. Returns the parts suggested
/// for misspelt keys (`penetrat` → `penetrate`).
fn check_part_names<'p>(
    name: &str,
    map: &Map,
    primitives: &'p [(String, Option<Arc<Script>>)],
    diags: &mut Vec<Diagnostic>,
) -> Vec<&'p str> {
    let mut suggested = Vec::new();
    for entry in &map.entries {
        let is_primitive = primitives.iter().any(|(p, _)| *p == *entry.key);
        if is_primitive || PARTS.iter().any(|(p, _)| *p == &*entry.key) {
            continue;
        }
        let mut diag = Diagnostic::error(
            entry.key_span,
            format!("routine `{name}` has no part `{}`", entry.key),
        )
        .with_label("unknown part");
        let names = PARTS
            .iter()
            .map(|(p, _)| *p)
            .chain(primitives.iter().map(|(p, _)| p.as_str()));
        if let Some(s) = suggest(&entry.key, names) {
            diag = diag.with_hint(format!("did you mean `{s}`?"));
            suggested.push(s);
        } else {
            diag = diag.with_hint(format!(
                "a user primitive must be in scope: `use std::primitives::{0};` or `use \"{0}.rhai\" as {0};`",
                entry.key
            ));
        }
        diags.push(diag);
    }
    suggested
}

/// The required parts are there, and only the optional ones are `off`. A required part that a
/// misspelt key was taken for (`suggested`) is not reported missing as well: the "did you mean"
/// says it.
fn check_required_parts(name: &str, span: Span, map: &Map, suggested: &[&str], diags: &mut Vec<Diagnostic>) {
    for (part, required) in PARTS {
        let node = map.get(part);
        if *required && node.is_none() && !suggested.contains(part) {
            diags.push(
                Diagnostic::error(span, format!("routine `{name}` has no `{part}`"))
                    .with_label(format!("missing `{part}`"))
                    .with_hint(format!("every routine needs one `start`, one `penetrate` and one `scoop`; add `{part} {{ ... }}`")),
            );
        }
        if let Some(node) = node.filter(|n| n.kind == NodeKind::Off)
            && (*required || matches!(*part, "controller" | "tool" | "cell"))
        {
            diags.push(
                Diagnostic::error(node.span, format!("`{part}` cannot be `off`"))
                    .with_label("required")
                    .with_hint("only `drag`, `swivel`, `twist` and `dive` can be switched off"),
            );
        }
    }
}

fn read_start(mut f: Fields<'_>, diags: &mut Vec<Diagnostic>) -> Option<Start> {
    let entry = f.vector3("at", Dim::LENGTH, diags);
    let heading = f.quantity("heading", Dim::ANGLE, &[], diags);
    f.finish(diags);
    Some(Start {
        entry: entry?,
        heading: heading?,
    })
}

fn read_penetrate(
    mut f: Fields<'_>,
    limits: Option<&Cell>,
    diags: &mut Vec<Diagnostic>,
) -> Option<Penetrate> {
    let attack = f.quantity(
        "attack",
        Dim::ANGLE,
        &[Bound::Above(FRAC_PI_2), Bound::Below(PI)],
        diags,
    );
    let depth = f.quantity("depth", Dim::LENGTH, &[Bound::Above(0.0)], diags);
    let speed = f.quantity("speed", Dim::SPEED, &speed_bounds(limits), diags);
    f.finish(diags);
    Some(Penetrate {
        attack: attack?,
        depth: depth?,
        speed: speed?,
    })
}

fn read_drag(mut f: Fields<'_>, limits: Option<&Cell>, diags: &mut Vec<Diagnostic>) -> Option<Drag> {
    let length = f.quantity("length", Dim::LENGTH, &[Bound::AtLeast(0.0)], diags);
    let speed = f.quantity("speed", Dim::SPEED, &speed_bounds(limits), diags);
    f.finish(diags);
    Some(Drag {
        length: length?,
        speed: speed?,
    })
}

fn read_scoop(mut f: Fields<'_>, limits: Option<&Cell>, diags: &mut Vec<Diagnostic>) -> Option<Scoop> {
    let close = f.quantity(
        "close",
        Dim::ANGLE,
        &[Bound::AtLeast(-FRAC_PI_2), Bound::AtMost(FRAC_PI_2)],
        diags,
    );
    let lift = f.quantity("lift", Dim::LENGTH, &[Bound::Above(0.0)], diags);
    let mut rate_bounds = vec![Bound::Above(0.0)];
    rate_bounds.extend(limits.map(|c| Bound::AtMost(c.max_rate)));
    let rate = f.quantity("rate", Dim::ANGULAR_RATE, &rate_bounds, diags);
    let speed = f.quantity("speed", Dim::SPEED, &speed_bounds(limits), diags);
    f.finish(diags);
    Some(Scoop {
        close: close?,
        lift: lift?,
        rate: rate?,
        speed: speed?,
    })
}

/// The dive's curve, refused here with a span where the compiler would refuse it: a bend below
/// f64's resolution of the path (that needs the penetration and the drag read first).
fn read_dive(
    mut f: Fields<'_>,
    penetrate: &Option<Penetrate>,
    drag: &Option<Option<Drag>>,
    diags: &mut Vec<Diagnostic>,
) -> Option<Dive> {
    let curve = f.quantity(
        "curve",
        Dim::NONE,
        &[Bound::AtLeast(0.0), Bound::AtMost(1.0)],
        diags,
    );
    let curve_span = f.map.get("curve").map_or(f.span, |n| n.span);
    f.finish(diags);
    let curve = curve?;
    if let (Some(p), Some(Some(drag))) = (penetrate, drag) {
        let penetration_length = p.depth / (PI - p.attack).sin();
        if !Dive::bend_resolvable(curve, drag.length, penetration_length) {
            diags.push(
                Diagnostic::error(
                    curve_span,
                    format!("`curve` is {curve:e}: the dive would bend within less than f64 can resolve along this path"),
                )
                .with_label("too small to resolve")
                .with_hint("use `dive: off` (plain PDS), or a `curve` of 1e-6 or more"),
            );
            return None;
        }
    }
    Some(Dive { curve })
}

/// `None` (absent or off) is fine; `Some(None)` means the part had an error.
fn flatten<T>(part: Option<Option<T>>) -> Option<Option<T>> {
    match part {
        None => Some(None),
        Some(Some(value)) => Some(Some(value)),
        Some(None) => None,
    }
}

fn speed_bounds(cell: Option<&Cell>) -> Vec<Bound> {
    let mut bounds = vec![Bound::Above(0.0)];
    bounds.extend(cell.map(|c| Bound::AtMost(c.max_speed)));
    bounds
}

fn oscillation(mut f: Fields<'_>, diags: &mut Vec<Diagnostic>) -> Option<Oscillation> {
    let amplitude = f.quantity(
        "amplitude",
        Dim::ANGLE,
        &[Bound::AtLeast(0.0), Bound::Below(FRAC_PI_2)],
        diags,
    );
    let omega = f.angular_rate("frequency", &[Bound::Above(0.0)], diags);
    f.finish(diags);
    Some(Oscillation {
        amplitude: amplitude?,
        omega: omega?,
    })
}

/// A user primitive's part: every parameter its script declares, with that dimension (an
/// angular rate also as Hz, ω = 2π f, like the built-in `frequency`); no other field.
fn user_primitive<'a>(
    key: &str,
    script: &'a Arc<Script>,
    mut f: Fields<'a>,
    diags: &mut Vec<Diagnostic>,
) -> Option<UserPrimitive> {
    let span = f.span;
    let values: Vec<Option<(String, f64)>> = script
        .params
        .iter()
        .map(|param| {
            let value = if param.dim == Dim::ANGULAR_RATE {
                f.angular_rate(&param.name, &[], diags)
            } else {
                f.quantity(&param.name, param.dim, &[], diags)
            };
            value.map(|v| (param.name.clone(), v))
        })
        .collect();
    f.finish(diags);
    Some(UserPrimitive {
        name: key.to_string(),
        script: Arc::clone(script),
        values: values.into_iter().collect::<Option<Vec<_>>>()?,
        span,
    })
}

fn part<'a>(map: &'a Map, key: &str, diags: &mut Vec<Diagnostic>) -> Option<Fields<'a>> {
    let node = map.get(key)?;
    as_fields(key, node, diags)
}

/// An optional part: `None` when absent or `off`.
fn optional_part<'a>(map: &'a Map, key: &str, diags: &mut Vec<Diagnostic>) -> Option<Fields<'a>> {
    let node = map.get(key);
    if node.is_none() || is_off(node) {
        return None;
    }
    node.and_then(|n| as_fields(key, n, diags))
}

fn as_fields<'a>(key: &str, node: &'a Node, diags: &mut Vec<Diagnostic>) -> Option<Fields<'a>> {
    match &node.kind {
        NodeKind::Map(m) => Some(Fields::new(format!("`{key}`"), m, node.span)),
        NodeKind::Error | NodeKind::Off => None,
        _ => {
            diags.push(
                Diagnostic::error(node.span, format!("`{key}` needs a block of fields"))
                    .with_label("not a block")
                    .with_hint(format!("write `{key} {{ ... }}`")),
            );
            None
        }
    }
}
