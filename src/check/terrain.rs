//! Reading a terrain (`std::terrains::gravel`, or a script's `terrain wet = gravel { ... }`) out
//! of its value tree into [`Terrain`], with the ranges the simulator relies on. Optional parts —
//! `jamming`, `fibres`, `rock`, `bedrock` — may be `off` or omitted.

use super::equipment::item_parts;
use super::fields::{Bound, Fields};
use super::tree::{Map, Node};
use crate::diag::Diagnostic;
use crate::source::Span;
use crate::terrain::spec::{Bedrock, Fibres, Jamming, Material, Rock, Terrain};
use crate::units::Dim;
use std::f64::consts::FRAC_PI_2;

const POSITIVE: &[Bound] = &[Bound::Above(0.0)];
const NON_NEGATIVE: &[Bound] = &[Bound::AtLeast(0.0)];
const RATIO: &[Bound] = &[Bound::AtLeast(0.0), Bound::AtMost(1.0)];
const SHARE: &[Bound] = &[Bound::Above(0.0), Bound::AtMost(1.0)];
const ACUTE: &[Bound] = &[Bound::Above(0.0), Bound::Below(FRAC_PI_2)];
const WALL: &[Bound] = &[Bound::AtLeast(0.0), Bound::Below(FRAC_PI_2)];
/// SPEC §6: 5 mm cells or finer; below 1 mm the box would need millions of cells.
const RESOLUTION: &[Bound] = &[Bound::AtLeast(0.001), Bound::AtMost(0.005)];
/// Penalty contact with the controller's unit mass is stable in the 2 ms explicit loop only
/// while ω·dt = √k · 0.002 < 2, i.e. k < 10⁶ N/m; half of that keeps a margin.
const CONTACT: &[Bound] = &[Bound::Above(0.0), Bound::AtMost(5.0e5)];

pub fn read_terrain(node: &Node, diags: &mut Vec<Diagnostic>) -> Option<Terrain> {
    let (name, map) = item_parts(node);
    let map = map?;
    let owner = |part: &str| format!("`{part}` of terrain `{name}`");
    let mut f = Fields::new(format!("terrain `{name}`"), map, node.span);
    let density = f.quantity("density", Dim::DENSITY, POSITIVE, diags);
    let friction = f.quantity("friction", Dim::ANGLE, ACUTE, diags);
    let wall_friction = f.quantity("wall_friction", Dim::ANGLE, WALL, diags);
    let cohesion = f.quantity("cohesion", Dim::PRESSURE, NON_NEGATIVE, diags);
    let grain = f.quantity("grain", Dim::LENGTH, POSITIVE, diags);
    let repose = f.quantity("repose", Dim::ANGLE, ACUTE, diags);
    let penetration = f.quantity("penetration", Dim::PRESSURE_GRADIENT, NON_NEGATIVE, diags);
    let resolution = f.quantity("resolution", Dim::LENGTH, RESOLUTION, diags);

    let jamming = part(&mut f, "jamming", &owner, diags, |g, diags| {
        let stiffness = g.quantity("stiffness", Dim::LINEAR_STIFFNESS, POSITIVE, diags);
        let strength = g.quantity("strength", Dim::NONE, POSITIVE, diags);
        let scatter = g.quantity("scatter", Dim::NONE, RATIO, diags);
        let drop = g.quantity("drop", Dim::NONE, SHARE, diags);
        let reversal = g.quantity("reversal", Dim::LENGTH, POSITIVE, diags);
        Some(Jamming {
            stiffness: stiffness?,
            strength: strength?,
            scatter: scatter?,
            drop: drop?,
            reversal: reversal?,
        })
    });
    let fibres = part(&mut f, "fibres", &owner, diags, |g, diags| {
        let strength = g.quantity("strength", Dim::PRESSURE, NON_NEGATIVE, diags);
        let pullback = g.quantity("pullback", Dim::NONE, RATIO, diags);
        let reach = g.quantity("reach", Dim::LENGTH, POSITIVE, diags);
        Some(Fibres {
            strength: strength?,
            pullback: pullback?,
            reach: reach?,
        })
    });
    let rock = part(&mut f, "rock", &owner, diags, |g, diags| {
        let center = g.vector3("center", Dim::LENGTH, diags);
        let radius = g.quantity("radius", Dim::LENGTH, POSITIVE, diags);
        let stiffness = g.quantity("stiffness", Dim::LINEAR_STIFFNESS, CONTACT, diags);
        Some(Rock {
            center: center?,
            radius: radius?,
            stiffness: stiffness?,
        })
    });
    let bedrock = part(&mut f, "bedrock", &owner, diags, |g, diags| {
        let from = g.point_xz("from", Dim::LENGTH, diags);
        let to = g.point_xz("to", Dim::LENGTH, diags);
        let stiffness = g.quantity("stiffness", Dim::LINEAR_STIFFNESS, CONTACT, diags);
        let (from, to) = (from?, to?);
        if (from.x - to.x).abs() < 1e-6 {
            diags.push(
                Diagnostic::error(g.span, "`from` and `to` of a bedrock plane need different x")
                    .with_label("a vertical plane")
                    .with_hint("give two points along the drag direction, e.g. x = 0.55 m and x = 0.25 m"),
            );
            return None;
        }
        Some(Bedrock {
            from,
            to,
            stiffness: stiffness?,
        })
    });
    f.finish(diags);
    let material = Material {
        density: density?,
        friction: friction?,
        wall_friction: wall_friction?,
        cohesion: cohesion?,
        grain: grain?,
        repose: repose?,
        penetration: penetration?,
        jamming: jamming?,
        fibres: fibres?,
    };
    Some(Terrain {
        name,
        material,
        resolution: resolution?,
        rock: rock?,
        bedrock: bedrock?,
    })
}

/// An optional part: `Some(None)` when off or omitted, `Some(Some(_))` when read cleanly,
/// `None` when it had errors.
fn part<T>(
    f: &mut Fields<'_>,
    key: &'static str,
    owner: &dyn Fn(&str) -> String,
    diags: &mut Vec<Diagnostic>,
    read: impl FnOnce(&mut Fields<'_>, &mut Vec<Diagnostic>) -> Option<T>,
) -> Option<Option<T>> {
    let block: Option<(&Map, Span)> = f.optional_block(key, diags)?;
    let Some((map, span)) = block else {
        return Some(None);
    };
    let mut g = Fields::new(owner(key), map, span);
    let value = read(&mut g, diags);
    g.finish(diags);
    value.map(Some)
}

/// A stdlib terrain (`std::terrains::NAME`) read into [`Terrain`]: what tests, benchmarks and
/// callers without a script of their own start from. `None` when there is no such item.
pub fn stdlib_terrain(name: &str) -> Option<Terrain> {
    let mut ws = super::scope::Workspace::new();
    let node = ws.std_item("terrains", name)?;
    read_terrain(&node, &mut Vec::new())
}
