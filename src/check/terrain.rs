//! Reading a terrain (`std::terrains::gravel`, or a script's `terrain wet = gravel { ... }`) and
//! the `model` item it names out of their value trees into [`Terrain`] and [`Model`], with the
//! ranges the simulator relies on. Optional parts — `penetration`, `fibres`, `rock`, `bedrock` —
//! may be `off` or omitted.

use super::equipment::item_parts;
use super::fields::{Bound, Fields};
use super::tree::{Map, Node};
use crate::diag::Diagnostic;
use crate::source::Span;
use crate::terrain::spec::{Bedrock, ChainConstants, Fibres, Material, Model, Rock, Terrain};
use crate::units::Dim;
use std::f64::consts::FRAC_PI_2;

const POSITIVE: &[Bound] = &[Bound::Above(0.0)];
const NON_NEGATIVE: &[Bound] = &[Bound::AtLeast(0.0)];
const RATIO: &[Bound] = &[Bound::AtLeast(0.0), Bound::AtMost(1.0)];
const SHARE: &[Bound] = &[Bound::Above(0.0), Bound::AtMost(1.0)];
const ACUTE: &[Bound] = &[Bound::Above(0.0), Bound::Below(FRAC_PI_2)];
const WALL: &[Bound] = &[Bound::AtLeast(0.0), Bound::Below(FRAC_PI_2)];
/// 5 mm cells (`docs/simulator.md`) or finer; below 1 mm the box would need millions of cells.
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
    let thickness = f.optional_quantity("thickness", Dim::LENGTH, POSITIVE, diags);
    let roundness = f.quantity("roundness", Dim::NONE, RATIO, diags);
    let repose = f.quantity("repose", Dim::ANGLE, ACUTE, diags);
    let penetration = f.optional_quantity("penetration", Dim::PRESSURE_GRADIENT, POSITIVE, diags);
    let resolution = f.quantity("resolution", Dim::LENGTH, RESOLUTION, diags);
    let model = match f.block("model", diags) {
        Some((model_map, span)) => read_model_fields(&owner("model"), model_map, span, diags),
        None => None,
    };
    let fibres = part(&mut f, "fibres", &owner, diags, |g, diags| {
        let strength = g.quantity("strength", Dim::PRESSURE, NON_NEGATIVE, diags);
        let scatter = g.share("scatter", NON_NEGATIVE, diags);
        let pullback = g.share("pullback", RATIO, diags);
        let reach = g.quantity("reach", Dim::LENGTH, POSITIVE, diags);
        Some(Fibres {
            strength: strength?,
            scatter: scatter?,
            pullback: pullback?,
            reach: reach?,
        })
    });
    let rock = part(&mut f, "rock", &owner, diags, |g, diags| {
        let center = g.vector3("center", Dim::LENGTH, diags);
        let radius = g.quantity("radius", Dim::LENGTH, POSITIVE, diags);
        let stiffness = g.quantity("stiffness", Dim::LINEAR_STIFFNESS, CONTACT, diags);
        let bedding = g.quantity("bedding", Dim::LINEAR_STIFFNESS, POSITIVE, diags);
        let friction = g.quantity("friction", Dim::NONE, NON_NEGATIVE, diags);
        Some(Rock {
            center: center?,
            radius: radius?,
            stiffness: stiffness?,
            bedding: bedding?,
            friction: friction?,
        })
    });
    let bedrock = part(&mut f, "bedrock", &owner, diags, |g, diags| {
        let from = g.point_xz("from", Dim::LENGTH, diags);
        let to = g.point_xz("to", Dim::LENGTH, diags);
        let stiffness = g.quantity("stiffness", Dim::LINEAR_STIFFNESS, CONTACT, diags);
        let friction = g.quantity("friction", Dim::NONE, NON_NEGATIVE, diags);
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
            friction: friction?,
        })
    });
    f.finish(diags);
    let material = Material {
        density: density?,
        friction: friction?,
        wall_friction: wall_friction?,
        cohesion: cohesion?,
        grain: grain?,
        // Left out, the grains are equant: as thick as they are large.
        thickness: thickness?.or(grain).unwrap_or(0.0),
        roundness: roundness?,
        repose: repose?,
        penetration: penetration?,
        fibres: fibres?,
    };
    Some(Terrain {
        name,
        material,
        model: model?,
        resolution: resolution?,
        rock: rock?,
        bedrock: bedrock?,
    })
}

/// A `model` item (the shared constants of the granular model) read into [`Model`].
pub fn read_model(node: &Node, diags: &mut Vec<Diagnostic>) -> Option<Model> {
    let (name, map) = item_parts(node);
    read_model_fields(&format!("model `{name}`"), map?, node.span, diags)
}

/// The bounds keep every constant where the model stays meaningful: a relative density is a
/// share, a buckling angle a fraction of a right angle, build and reversal travels positive.
fn read_model_fields(owner: &str, map: &Map, span: Span, diags: &mut Vec<Diagnostic>) -> Option<Model> {
    let mut f = Fields::new(owner.to_string(), map, span);
    let rft_scale = f.quantity("rft_scale", Dim::NONE, POSITIVE, diags);
    let dilatancy = f.quantity("dilatancy", Dim::NONE, NON_NEGATIVE, diags);
    let packing = f.block("packing", diags).and_then(|(m, span)| {
        let mut g = Fields::new(format!("`packing` of {owner}"), m, span);
        let mean = g.share("mean", RATIO, diags);
        let scatter = g.share("scatter", RATIO, diags);
        g.finish(diags);
        Some((mean?, scatter?))
    });
    let chains = f.block("chains", diags).and_then(|(m, span)| {
        let mut g = Fields::new(format!("`chains` of {owner}"), m, span);
        let build = g.quantity("build", Dim::NONE, POSITIVE, diags);
        let scatter = g.share("scatter", NON_NEGATIVE, diags);
        let drop = g.share("drop", SHARE, diags);
        let reversal = g.quantity("reversal", Dim::NONE, POSITIVE, diags);
        let buckling = g.quantity("buckling", Dim::ANGLE, ACUTE, diags);
        let interlock = g.quantity("interlock", Dim::NONE, NON_NEGATIVE, diags);
        g.finish(diags);
        Some(ChainConstants {
            build: build?,
            scatter: scatter?,
            drop: drop?,
            reversal: reversal?,
            buckling: buckling?,
            interlock: interlock?,
        })
    });
    let clogging = f.quantity("clogging", Dim::NONE, NON_NEGATIVE, diags);
    f.finish(diags);
    let (packing, packing_scatter) = packing?;
    Some(Model {
        rft_scale: rft_scale?,
        dilatancy: dilatancy?,
        packing,
        packing_scatter,
        chains: chains?,
        clogging: clogging?,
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
