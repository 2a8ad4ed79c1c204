//! `DIR/fitted.dig`: the fitted items as `.dig` derivations that `shovel check` accepts and any
//! script can `use`. Every item with a free parameter that is not a terrain (a `model`) becomes
//! `KIND NAME_fitted = NAME { fitted fields };`; every cell terrain the fit changes — its own
//! fields, or an item it uses — becomes `terrain NAME_fitted = NAME { ... };` with the fitted
//! fields and `model: MODEL_fitted` where a model it uses was fitted. A cell whose terrain was
//! written with inline overrides (`terrain: gravel { density: ... }`) keeps them in its fitted
//! item. Names resolve as in the calibration's file: its own items through `use "…" as source;`,
//! the stdlib's as `std::module::name`.

use crate::check::calibration::params::{format_value, item_paths};
use crate::check::calibration::spec::{Calibration, FreeParam};
use crate::check::scope::{ModuleId, Workspace};
use crate::check::tree::ItemKind;
use crate::check::tree::{Node, NodeKind};
use crate::units::Dim;
use std::path::{Path, PathBuf};
use std::rc::Rc;

pub const FILE: &str = "fitted.dig";

/// An override block being built: fields in order, each a value's text or a nested block.
#[derive(Debug, Default, Clone, PartialEq)]
struct Block(Vec<(String, Field)>);

#[derive(Debug, Clone, PartialEq)]
enum Field {
    Text(String),
    Block(Block),
}

impl Block {
    /// Sets the text at `path`, creating blocks on the way (replacing what was there).
    fn set(&mut self, path: &[String], text: String) {
        let Some((first, rest)) = path.split_first() else {
            return;
        };
        let at = match self.0.iter().position(|(k, _)| k == first) {
            Some(i) => i,
            None => {
                self.0.push((first.clone(), Field::Block(Block::default())));
                self.0.len() - 1
            }
        };
        if rest.is_empty() {
            self.0[at].1 = Field::Text(text);
            return;
        }
        if !matches!(self.0[at].1, Field::Block(_)) {
            self.0[at].1 = Field::Block(Block::default());
        }
        if let Field::Block(inner) = &mut self.0[at].1 {
            inner.set(rest, text);
        }
    }

    fn render(&self, indent: usize) -> String {
        if self.0.is_empty() {
            return "{}".to_owned();
        }
        let pad = "    ".repeat(indent + 1);
        let mut out = String::from("{\n");
        for (key, field) in &self.0 {
            let value = match field {
                Field::Text(text) => text.clone(),
                Field::Block(block) => block.render(indent + 1),
            };
            out.push_str(&format!("{pad}{key}: {value},\n"));
        }
        out.push_str(&"    ".repeat(indent));
        out.push('}');
        out
    }
}

/// How fitted.dig names items of the scripts the calibration read.
struct Names<'w> {
    ws: &'w mut Workspace,
    /// The calibration's own module.
    home: ModuleId,
    /// The modules fitted.dig `use`s, in the order first needed (the first is `source`).
    uses: Vec<ModuleId>,
    out_dir: PathBuf,
}

impl Names<'_> {
    /// The module that defines the item `kind` `name` as the calibration's file sees it: its
    /// own items and `use` bindings first, then other scripts', then the stdlib's.
    fn module_of(&self, kind: ItemKind, name: &str) -> Option<ModuleId> {
        let modules = &self.ws.modules;
        let defines = |m: ModuleId| modules[m].definition(name).is_some_and(|d| d.kind == kind);
        if let Some((m, item)) = self.ws.item_home(self.home, name)
            && item == name
            && defines(m)
        {
            return Some(m);
        }
        let users = self
            .ws
            .module_ids()
            .filter(|&m| m != self.home && !modules[m].is_std);
        let stds = self.ws.module_ids().filter(|&m| modules[m].is_std);
        users.chain(stds).find(|&m| defines(m))
    }

    /// `source::wet`, `std::terrains::pebbles`.
    fn reference(&mut self, kind: ItemKind, name: &str) -> String {
        let Some(m) = self.module_of(kind, name) else {
            return name.to_owned();
        };
        if self.ws.modules[m].is_std {
            return format!("std::{}::{name}", self.ws.modules[m].name);
        }
        let index = match self.uses.iter().position(|&u| u == m) {
            Some(i) => i,
            None => {
                self.uses.push(m);
                self.uses.len() - 1
            }
        };
        format!("{}::{name}", alias(index))
    }

    /// The item's own expanded tree.
    fn tree(&mut self, kind: ItemKind, name: &str) -> Option<Node> {
        let m = self.module_of(kind, name)?;
        self.ws.resolve_item(m, name).map(Rc::unwrap_or_clone)
    }

    fn use_lines(&self) -> String {
        let mut out = String::new();
        for (i, &m) in self.uses.iter().enumerate() {
            let file = PathBuf::from(&self.ws.sources.get(self.ws.modules[m].file).name);
            let path = relative(&self.out_dir, &file);
            let text = path.display().to_string().replace('\\', "/").replace('"', "\\\"");
            out.push_str(&format!("use \"{text}\" as {};\n", alias(i)));
        }
        out
    }
}

fn alias(index: usize) -> String {
    if index == 0 {
        "source".to_owned()
    } else {
        format!("source{}", index + 1)
    }
}

/// `to` as a path relative to the directory `from` (both made absolute first); `to` made
/// absolute when they share nothing.
fn relative(from: &Path, to: &Path) -> PathBuf {
    let (Ok(from), Ok(to)) = (from.canonicalize(), to.canonicalize()) else {
        return to.to_path_buf();
    };
    let from: Vec<_> = from.components().collect();
    let target: Vec<_> = to.components().collect();
    let common = from.iter().zip(&target).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return to;
    }
    let mut out = PathBuf::new();
    for _ in common..from.len() {
        out.push("..");
    }
    for part in &target[common..] {
        out.push(part);
    }
    out
}

/// Two value trees hold the same values (spans aside).
fn same(a: &Node, b: &Node) -> bool {
    match (&a.kind, &b.kind) {
        (NodeKind::Quantity(x), NodeKind::Quantity(y)) => x == y,
        (NodeKind::Tuple(x), NodeKind::Tuple(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| p.0 == q.0)
        }
        (NodeKind::Str(x), NodeKind::Str(y)) => x == y,
        (NodeKind::Off, NodeKind::Off) | (NodeKind::Error, NodeKind::Error) => true,
        (NodeKind::Compare(o, x), NodeKind::Compare(p, y)) => o == p && x == y,
        (NodeKind::Map(_), NodeKind::Map(_)) | (NodeKind::Item { .. }, NodeKind::Item { .. }) => {
            let names = match (&a.kind, &b.kind) {
                (
                    NodeKind::Item {
                        kind: k1, name: n1, ..
                    },
                    NodeKind::Item {
                        kind: k2, name: n2, ..
                    },
                ) => k1 == k2 && n1 == n2,
                _ => true,
            };
            let (Some(x), Some(y)) = (a.fields(), b.fields()) else {
                return false;
            };
            names
                && x.entries.len() == y.entries.len()
                && x.entries
                    .iter()
                    .all(|e| y.get(&e.key).is_some_and(|v| same(&e.value, v)))
        }
        _ => false,
    }
}

/// A value as `.dig` text, exactly (SI units, angles in radians); a nested item as its name
/// with what differs from the item's own fields.
fn print(node: &Node, depth: usize, names: &mut Names<'_>) -> Option<String> {
    let quantity = |q: &crate::units::Quantity| match q.dim {
        Dim::NONE => q.value.to_string(),
        Dim::ANGLE => format!("{} rad", q.value),
        d => format!("{} {}", q.value, d.si_unit()),
    };
    Some(match &node.kind {
        NodeKind::Quantity(q) => quantity(q),
        NodeKind::Tuple(items) => format!(
            "({})",
            items
                .iter()
                .map(|(q, _)| quantity(q))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        NodeKind::Str(s) => format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\"")),
        NodeKind::Off => "off".to_owned(),
        NodeKind::Map(_) => {
            let mut block = Block::default();
            diff(
                &Node::new(NodeKind::Map(Default::default()), node.span),
                node,
                depth,
                &mut Vec::new(),
                &mut block,
                names,
            );
            block.render(depth)
        }
        NodeKind::Item { kind, name, .. } => {
            let reference = names.reference(*kind, name);
            let base = names.tree(*kind, name)?;
            let mut block = Block::default();
            diff(&base, node, depth, &mut Vec::new(), &mut block, names);
            if block.0.is_empty() {
                reference
            } else {
                format!("{reference} {}", block.render(depth))
            }
        }
        NodeKind::Compare(..) | NodeKind::Error => return None,
    })
}

/// Adds to `out` every field in which `fitted` differs from `base`, at its path.
fn diff(
    base: &Node,
    fitted: &Node,
    depth: usize,
    path: &mut Vec<String>,
    out: &mut Block,
    names: &mut Names<'_>,
) {
    let Some(fields) = fitted.fields() else { return };
    for entry in &fields.entries {
        let old = base.fields().and_then(|f| f.get(&entry.key));
        if old.is_some_and(|o| same(o, &entry.value)) {
            continue;
        }
        // A block over a block, or over the same item: only what changed.
        let recurse = match (old.map(|o| &o.kind), &entry.value.kind) {
            (Some(NodeKind::Map(_) | NodeKind::Item { .. }), NodeKind::Map(_)) => true,
            (Some(NodeKind::Item { kind: a, name: b, .. }), NodeKind::Item { kind: c, name: d, .. }) => {
                a == c && b == d
            }
            _ => false,
        };
        path.push(entry.key.to_string());
        match old {
            Some(o) if recurse => diff(o, &entry.value, depth, path, out, names),
            _ => {
                if let Some(text) = print(&entry.value, depth + path.len(), names) {
                    out.set(path, text);
                }
            }
        }
        path.pop();
    }
}

/// The text of `fitted.dig` for the fitted values `values` (SI, as printed), written into
/// `out_dir`; `header` is its opening comment.
pub fn text(
    ws: &mut Workspace,
    calibration: &Calibration,
    values: &[f64],
    out_dir: &Path,
    header: &str,
) -> String {
    // The calibration's own module (the first, the stdlib's, if it is not loaded: names then
    // resolve as the stdlib sees them).
    let home = ws
        .module_of_file(calibration.span.file)
        .or_else(|| ws.module_ids().next());
    let Some(home) = home else {
        return header.to_owned();
    };
    let mut names = Names {
        ws,
        home,
        uses: Vec::new(),
        out_dir: out_dir.to_path_buf(),
    };
    let free: Vec<(&FreeParam, f64)> = calibration.free.iter().zip(values.iter().copied()).collect();
    let mut items = String::new();
    // The fitted items terrains use (models): each derived once, every terrain refers to it.
    let mut nested: Vec<(ItemKind, &str)> = Vec::new();
    for (p, _) in &free {
        if p.kind != ItemKind::Terrain && !nested.contains(&(p.kind, p.item.as_str())) {
            nested.push((p.kind, &p.item));
        }
    }
    for &(kind, item) in &nested {
        let mut block = Block::default();
        for (p, v) in free.iter().filter(|(p, _)| p.kind == kind && p.item == item) {
            block.set(&p.path, format_value(p, *v));
        }
        let reference = names.reference(kind, item);
        items.push_str(&format!(
            "{kind} {item}_fitted = {reference} {};\n\n",
            block.render(0)
        ));
    }
    // Every distinct cell terrain the fit changes.
    let mut done: Vec<&Node> = Vec::new();
    let mut taken: Vec<String> = Vec::new();
    for cell in &calibration.cells {
        let tree = &cell.terrain;
        let touched = free
            .iter()
            .any(|(p, _)| !item_paths(tree, p.kind, &p.item).is_empty());
        if !touched || done.iter().any(|t| same(t, tree)) {
            continue;
        }
        done.push(tree);
        let mut name = format!("{}_fitted", cell.terrain_name);
        let mut n = 2;
        while taken.contains(&name) {
            name = format!("{}_fitted{n}", cell.terrain_name);
            n += 1;
        }
        taken.push(name.clone());
        let mut block = Block::default();
        // What the cell wrote over the item (`terrain: gravel { density: ... }`).
        if let Some(base) = names.tree(ItemKind::Terrain, &cell.terrain_name) {
            diff(&base, tree, 0, &mut Vec::new(), &mut block, &mut names);
        }
        for &(kind, item) in &nested {
            for prefix in item_paths(tree, kind, item).into_iter().filter(|p| !p.is_empty()) {
                let Some(at) = prefix.iter().try_fold(tree, |n, k| n.fields()?.get(k)) else {
                    continue;
                };
                let mut inner = Block::default();
                if let Some(base) = names.tree(kind, item) {
                    diff(&base, at, prefix.len(), &mut Vec::new(), &mut inner, &mut names);
                }
                let path: Vec<String> = prefix.iter().map(|k| k.to_string()).collect();
                let text = if inner.0.is_empty() {
                    format!("{item}_fitted")
                } else {
                    format!("{item}_fitted {}", inner.render(prefix.len()))
                };
                block.set(&path, text);
            }
        }
        let own = item_paths(tree, ItemKind::Terrain, &cell.terrain_name)
            .iter()
            .any(Vec::is_empty);
        for (p, v) in &free {
            if own && p.kind == ItemKind::Terrain && p.item == cell.terrain_name {
                block.set(&p.path, format_value(p, *v));
            }
        }
        let reference = names.reference(ItemKind::Terrain, &cell.terrain_name);
        items.push_str(&format!("terrain {name} = {reference} {};\n\n", block.render(0)));
    }
    let uses = names.use_lines();
    let mut out = String::from(header);
    if !uses.is_empty() {
        out.push_str(&uses);
        out.push('\n');
    }
    out.push_str(items.trim_end());
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::calibration::read_calibration;
    use crate::check::terrain::read_terrain;

    const SCRIPT: &str = "routine cut {
    start     { at: (0.62 m, 0 m, -0.10 m), heading: 180 deg },
    penetrate { attack: 150 deg, depth: 3 cm },
    drag      { length: 5 cm },
    scoop     { lift: 10 cm },
}
terrain wet = std::terrains::pebbles { density: 1800 kg/m^3 };
calibration own {
    cells: {
        a: { routine: cut, terrain: wet, measured: { volume: 600 cm^3 } },
        b: { routine: cut, terrain: gravel { grain: 30 mm, fibres: { strength: 2 kPa, scatter: 50 %, pullback: 10 %, reach: 5 cm } }, measured: { volume: 600 cm^3 } },
        c: { routine: cut, terrain: gravel, measured: { volume: 250 cm^3 } },
        d: { routine: cut, terrain: slate, measured: { volume: 250 cm^3 } },
    },
    free: { wet: { friction: (30 deg, 40 deg) }, gravel: { repose: (30 deg, 40 deg) } },
}
";

    #[test]
    fn fitted_items_derive_from_the_scripts_own_and_the_stdlibs_and_keep_inline_overrides() {
        let dir = std::env::temp_dir().join(format!("shovel-fitted-{}", std::process::id()));
        let out = dir.join("out");
        std::fs::create_dir_all(&out).expect("dir");
        let script = dir.join("own.dig");
        std::fs::write(&script, SCRIPT).expect("script");
        let mut ws = Workspace::new();
        let module = ws.load_path(&script).expect("loads");
        let node = ws.resolve_item(module, "own").expect("the calibration");
        let calibration = read_calibration(&mut ws, &node).expect("checks");
        assert!(ws.diagnostics.is_empty(), "{:?}", ws.diagnostics);
        let values = [34.5f64.to_radians(), 38.25f64.to_radians()];
        let text = text(&mut ws, &calibration, &values, &out, "// fitted\n");
        assert!(text.contains("use \"../own.dig\" as source;"), "{text}");
        assert!(
            text.contains("terrain wet_fitted = source::wet {\n    friction: 34.5 deg,\n};"),
            "{text}"
        );
        // The inline overrides of cell `b` stay; cell `c`'s plain gravel gets its own item; slate
        // is not touched by the fit.
        assert!(
            text.contains("terrain gravel_fitted = std::terrains::gravel {\n    grain: 0.03 m,"),
            "{text}"
        );
        assert!(
            text.contains("    fibres: {\n        strength: 2000 Pa,\n        scatter: 0.5,"),
            "{text}"
        );
        assert!(
            text.contains("terrain gravel_fitted2 = std::terrains::gravel {\n    repose: 38.25 deg,\n};"),
            "{text}"
        );
        assert!(!text.contains("slate"), "{text}");
        // It checks, and reads back what was fitted.
        let fitted = out.join(FILE);
        std::fs::write(&fitted, &text).expect("write");
        let mut ws = Workspace::new();
        let module = ws.load_path(&fitted).expect("loads");
        let node = ws.resolve_item(module, "gravel_fitted").expect("gravel_fitted");
        let gravel = read_terrain(&node, &mut ws.diagnostics).expect("a terrain");
        assert!((gravel.material.repose - values[1]).abs() < 1e-12);
        assert!((gravel.material.grain - 0.03).abs() < 1e-15);
        let node = ws.resolve_item(module, "wet_fitted").expect("wet_fitted");
        let wet = read_terrain(&node, &mut ws.diagnostics).expect("a terrain");
        assert!((wet.material.friction - values[0]).abs() < 1e-12);
        assert_eq!(wet.material.density, 1800.0);
        assert!(ws.diagnostics.is_empty(), "{:?}", ws.diagnostics);
    }

    #[test]
    fn relative_paths_climb_to_the_common_folder() {
        let dir = std::env::temp_dir().join(format!("shovel-relative-{}", std::process::id()));
        let (a, b) = (dir.join("a/b"), dir.join("c"));
        std::fs::create_dir_all(&a).expect("dir");
        std::fs::create_dir_all(&b).expect("dir");
        std::fs::write(b.join("x.dig"), "").expect("file");
        assert_eq!(relative(&a, &b.join("x.dig")), PathBuf::from("../../c/x.dig"));
    }
}
