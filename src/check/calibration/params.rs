//! Free parameters between the optimiser and the terrain: the optimiser searches an unbounded
//! space, one coordinate per parameter; [`share`] maps a coordinate to a share of the
//! parameter's range and [`value`] to the value itself. Candidate values are placed into a
//! cell's terrain tree by path ([`place`], the checker's `set_path`, as `--set` does in
//! sweeps) and the tree is read back by the checker's terrain reader ([`terrain`]), so
//! calibration knows nothing of the terrain model's internals.
//!
//! **The mapping** is the identity on [0, 1] and mirrors outside it (a triangle wave of period
//! 2: 1.2 ↦ 0.8, −0.3 ↦ 0.3, 2.5 ↦ 0.5). Inside the range the search sees the parameter
//! linearly, so its step size is a share of the range in every coordinate; any coordinate maps
//! into the range, so no candidate is ever out of bounds and none is wasted on a penalty; the
//! ends 0 and 1 map to the range's ends exactly.
//!
//! **Which nodes a parameter moves**: `ITEM.path` applies at every node of a cell's terrain tree
//! that is the expanded item of that kind and name — the terrain itself (`pebbles.friction`), or
//! an item nested in it (a terrain's `model: granular` is an item node of kind `model` named
//! `granular`, so `granular.chains.scatter` moves `model.chains.scatter` of every terrain
//! whose model is `granular`).

use super::spec::FreeParam;
use crate::check::terrain::read_terrain;
use crate::check::tree::ItemKind;
use crate::check::tree::{Node, NodeKind, set_path};
use crate::terrain::spec::Terrain;
use crate::units::Quantity;
use std::rc::Rc;

/// The share of the range a search coordinate stands for: `u` on [0, 1], mirrored outside;
/// a coordinate that is not finite stands for the middle.
pub fn share(u: f64) -> f64 {
    if !u.is_finite() {
        return 0.5;
    }
    let v = u.rem_euclid(2.0);
    if v > 1.0 { 2.0 - v } else { v }
}

/// The parameter's value (SI) at search coordinate `u`.
pub fn value(param: &FreeParam, u: f64) -> f64 {
    let s = share(u);
    // Written so that s = 0 and s = 1 give the ends exactly.
    param.low * (1.0 - s) + param.high * s
}

/// The search coordinate of a value: its share of the range, clamped to [0, 1].
pub fn coordinate(param: &FreeParam, value: f64) -> f64 {
    ((value - param.low) / (param.high - param.low)).clamp(0.0, 1.0)
}

/// Paths from `root` to every node that is the expanded item `kind` `name` (the root itself is
/// the empty path).
pub fn item_paths(root: &Node, kind: ItemKind, name: &str) -> Vec<Vec<Rc<str>>> {
    let mut out = Vec::new();
    let mut prefix = Vec::new();
    collect(root, kind, name, &mut prefix, &mut out);
    out
}

fn collect(node: &Node, kind: ItemKind, name: &str, prefix: &mut Vec<Rc<str>>, out: &mut Vec<Vec<Rc<str>>>) {
    if let NodeKind::Item { kind: k, name: n, .. } = &node.kind
        && *k == kind
        && &**n == name
    {
        out.push(prefix.clone());
    }
    let Some(fields) = node.fields() else { return };
    for entry in &fields.entries {
        prefix.push(Rc::clone(&entry.key));
        collect(&entry.value, kind, name, prefix, out);
        prefix.pop();
    }
}

/// `terrain` with each parameter set to its value (SI) wherever the parameter applies. The
/// placed values carry the range's span, so a value the terrain refuses points at the range.
pub fn place(terrain: &Node, params: &[FreeParam], values: &[f64]) -> Node {
    let mut tree = terrain.clone();
    for (param, &v) in params.iter().zip(values) {
        let value = Node::new(NodeKind::Quantity(Quantity::new(v, param.dim)), param.span);
        for prefix in item_paths(terrain, param.kind, &param.item) {
            let mut path: Vec<&str> = prefix.iter().map(|k| &**k).collect();
            path.extend(param.path.iter().map(String::as_str));
            set_path(&mut tree, &path, value.clone());
        }
    }
    tree
}

/// The terrain a candidate makes of a cell's terrain tree, read by the checker: `Err` with the
/// checker's first message when the terrain refuses the values.
pub fn terrain(tree: &Node, params: &[FreeParam], values: &[f64]) -> Result<Terrain, String> {
    let placed = place(tree, params, values);
    let mut diags = Vec::new();
    match read_terrain(&placed, &mut diags) {
        Some(terrain) if !crate::diag::has_errors(&diags) => Ok(terrain),
        _ => Err(diags
            .into_iter()
            .find(crate::diag::Diagnostic::is_error)
            .map_or_else(|| "the terrain does not read".to_owned(), |d| d.message)),
    }
}

/// A value in the parameter's display unit at a sensible precision: four significant digits,
/// and at least enough to resolve a thousandth of the range (`33.17 deg`, `5.123 mm`).
pub fn format_value(param: &FreeParam, si: f64) -> String {
    let x = si / param.unit.scale;
    let width = (param.high - param.low).abs() / param.unit.scale;
    let decimals_for = |magnitude: f64, digits: f64| {
        if magnitude > 0.0 && magnitude.is_finite() {
            (digits - magnitude.log10().floor()).max(0.0) as usize
        } else {
            0
        }
    };
    let decimals = decimals_for(x.abs(), 3.0).max(decimals_for(width, 3.0)).min(12);
    let mut text = format!("{x:.decimals$}");
    if text.contains('.') {
        text = text.trim_end_matches('0').trim_end_matches('.').to_owned();
    }
    if text == "-0" {
        text = "0".into();
    }
    if param.unit.text.is_empty() {
        text
    } else {
        format!("{text} {}", param.unit.text)
    }
}

/// The value (SI) a [`format_value`] text stands for, clamped into the range: what the fitted
/// file says, so the report simulates exactly what `fitted.dig` describes.
pub fn rounded(param: &FreeParam, si: f64) -> f64 {
    let text = format_value(param, si);
    let number = text.split(' ').next().and_then(|n| n.parse::<f64>().ok());
    number.map_or(si, |n| (n * param.unit.scale).clamp(param.low, param.high))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::spec::DisplayUnit;
    use super::*;
    use crate::check::tree::Map;
    use crate::source::Span;
    use crate::units::Dim;
    use std::f64::consts::PI;

    pub(crate) fn param(
        kind: ItemKind,
        item: &str,
        path: &[&str],
        dim: Dim,
        (low, high): (f64, f64),
    ) -> FreeParam {
        FreeParam {
            key: format!("{item}.{}", path.join(".")),
            kind,
            item: item.into(),
            path: path.iter().map(|s| (*s).to_owned()).collect(),
            dim,
            low,
            high,
            start: low,
            unit: DisplayUnit::default_for(dim),
            span: Span::default(),
        }
    }

    #[test]
    fn the_ends_map_to_the_range_ends_and_the_inside_is_linear() {
        let p = param(
            ItemKind::Terrain,
            "pebbles",
            &["friction"],
            Dim::ANGLE,
            (30f64.to_radians(), 36f64.to_radians()),
        );
        assert_eq!(value(&p, 0.0), p.low);
        assert_eq!(value(&p, 1.0), p.high);
        assert!((value(&p, 0.5) - 33f64.to_radians()).abs() < 1e-15);
        assert_eq!(coordinate(&p, p.low), 0.0);
        assert_eq!(coordinate(&p, p.high), 1.0);
        assert_eq!(coordinate(&p, 2.0 * p.high), 1.0, "clamped");
        assert!((coordinate(&p, value(&p, 0.3)) - 0.3).abs() < 1e-12);
        // Mirrored outside: 1.2 is 0.8 and -0.3 is 0.3.
        assert!((share(1.2) - 0.8).abs() < 1e-12);
        assert!((share(-0.3) - 0.3).abs() < 1e-12);
        assert_eq!(share(2.0), 0.0);
        assert_eq!(share(-1.0), 1.0);
    }

    #[test]
    fn every_coordinate_maps_into_the_range() {
        let p = param(
            ItemKind::Terrain,
            "pebbles",
            &["grain"],
            Dim::LENGTH,
            (0.003, 0.008),
        );
        let mut u = -1.0e6;
        while u < 1.0e6 {
            let v = value(&p, u);
            assert!((p.low..=p.high).contains(&v), "{u} -> {v}");
            u += 977.123;
        }
        for u in [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e300,
            -1e300,
            f64::MIN_POSITIVE,
        ] {
            let v = value(&p, u);
            assert!((p.low..=p.high).contains(&v), "{u} -> {v}");
        }
    }

    fn quantity(v: f64, dim: Dim) -> Node {
        Node::new(NodeKind::Quantity(Quantity::new(v, dim)), Span::default())
    }

    fn item(kind: ItemKind, name: &str, entries: Vec<(&str, Node)>) -> Node {
        let mut fields = Map::default();
        for (k, v) in entries {
            fields.insert(k, Span::default(), v);
        }
        Node::new(
            NodeKind::Item {
                kind,
                name: name.into(),
                fields: crate::check::tree::SharedMap::new(fields),
            },
            Span::default(),
        )
    }

    fn at<'a>(node: &'a Node, path: &[&str]) -> Option<&'a Node> {
        path.iter().try_fold(node, |n, k| n.fields()?.get(k))
    }

    #[test]
    fn a_parameter_applies_to_the_terrain_itself_and_to_every_nested_item_of_its_kind_and_name() {
        // A terrain whose `model` field is the expanded item `model granular`, and another
        // nested item of another name that must not move.
        let chains = |scatter| {
            item(
                ItemKind::Model,
                "granular",
                vec![("scatter", quantity(scatter, Dim::NONE))],
            )
        };
        let mut other = chains(0.3);
        if let NodeKind::Item { name, .. } = &mut other.kind {
            *name = "other".into();
        }
        let tree = item(
            ItemKind::Terrain,
            "pebbles",
            vec![
                ("friction", quantity(0.5, Dim::ANGLE)),
                ("model", chains(0.3)),
                ("spare", other),
            ],
        );
        let params = [
            param(
                ItemKind::Terrain,
                "pebbles",
                &["friction"],
                Dim::ANGLE,
                (0.4, 0.7),
            ),
            param(ItemKind::Model, "granular", &["scatter"], Dim::NONE, (0.2, 1.2)),
        ];
        let placed = place(&tree, &params, &[0.6, 0.9]);
        let q = |n: Option<&Node>| match n.map(|n| &n.kind) {
            Some(NodeKind::Quantity(q)) => Some(q.value),
            _ => None,
        };
        assert_eq!(q(at(&placed, &["friction"])), Some(0.6));
        assert_eq!(q(at(&placed, &["model", "scatter"])), Some(0.9));
        assert_eq!(q(at(&placed, &["spare", "scatter"])), Some(0.3));
        // The placed model is still the item `model granular` (kind and name kept).
        assert!(matches!(
            &at(&placed, &["model"]).map(|n| &n.kind),
            Some(NodeKind::Item { kind, name, .. }) if *kind == ItemKind::Model && &**name == "granular"
        ));
        assert_eq!(item_paths(&tree, ItemKind::Model, "granular").len(), 1);
        assert_eq!(
            item_paths(&tree, ItemKind::Terrain, "pebbles"),
            vec![Vec::<Rc<str>>::new()]
        );
        // A terrain of another name is not moved.
        let gravel = item(
            ItemKind::Terrain,
            "gravel",
            vec![("friction", quantity(0.5, Dim::ANGLE))],
        );
        assert_eq!(place(&gravel, &params[..1], &[0.6]), gravel);
    }

    #[test]
    fn values_print_in_the_ranges_unit_at_four_digits_or_a_thousandth_of_the_range() {
        let deg = PI / 180.0;
        // (unit, scale, range, value, printed)
        let cases = [
            ("deg", deg, (30.0 * deg, 36.0 * deg), 33.2 * deg, "33.2 deg"),
            (
                "deg",
                deg,
                (30.0 * deg, 36.0 * deg),
                33.123456 * deg,
                "33.123 deg",
            ),
            ("mm", 0.001, (0.003, 0.008), 0.005123456, "5.123 mm"),
            ("%", 0.01, (0.2, 1.2), 0.5523456, "55.23 %"),
            ("kg/m^3", 1.0, (1500.0, 1800.0), 1652.3456, "1652.3 kg/m^3"),
            ("", 1.0, (1.0, 3.0), 2.0, "2"),
        ];
        for (text, scale, range, value, printed) in cases {
            let mut p = param(ItemKind::Terrain, "pebbles", &["x"], Dim::NONE, range);
            p.unit = DisplayUnit {
                text: text.into(),
                scale,
            };
            assert_eq!(format_value(&p, value), printed);
        }
        let p = param(
            ItemKind::Terrain,
            "pebbles",
            &["friction"],
            Dim::ANGLE,
            (30.0 * deg, 36.0 * deg),
        );
        assert!((rounded(&p, 33.123456 * deg) - 33.123 * deg).abs() < 1e-15);
    }
}
