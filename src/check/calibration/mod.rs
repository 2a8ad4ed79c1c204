//! Reading a `calibration` item out of its value tree into a [`Calibration`]: the simulated
//! trials and seed, the cells (each a routine — checked like any routine — on a terrain, an
//! optional controller replacing the routine's, the measured trial count and the `measured`
//! means), the `predict` cells, the `free` parameters with their ranges, and the `objective`
//! and `search` settings. A free parameter `ITEM.path` must name a numeric field of a fitted
//! cell's terrain or of an item nested in one (a terrain's `model`); its range's ends have the
//! field's dimension, min below max, and both ends must be values the terrain accepts.

pub mod params;
pub mod spec;

use super::controller::read_controller;
use super::eval::eval_unit;
use super::fields::{Bound, Fields};
use super::scope::{Lookup, Workspace};
use super::terrain::read_terrain;
use super::test_item::{MAX_TRIALS, count, item_field, whole};
use super::tree::{Entry, Map, Node, NodeKind};
use crate::check::tree::ItemKind;
use crate::diag::{Diagnostic, has_errors, suggest};
use crate::parse::{self, ast};
use crate::source::{FileId, Span};
use crate::units::{Dim, Quantity};
use params::item_paths;
use spec::{Calibration, Cell, DisplayUnit, FreeParam, Measured, PstopVolume, Role, Search, Settings};

/// Simulated trials per cell when the item gives none (as many as the paper ran per setting).
pub const DEFAULT_TRIALS: u64 = 6;

const RATIO: &[Bound] = &[Bound::AtLeast(0.0), Bound::AtMost(1.0)];
const NON_NEGATIVE: &[Bound] = &[Bound::AtLeast(0.0)];
const POSITIVE: &[Bound] = &[Bound::Above(0.0)];

/// A volume (m³) in cm³, rounded to 10⁻⁶ cm³ so that `134.5 cm^3` reads back as 134.5.
fn cm3(v: f64) -> f64 {
    (v * 1e12).round() / 1e6
}

/// Reads a calibration item; every problem goes to `ws.diagnostics` and the result is `None` if
/// any was an error.
pub fn read_calibration(ws: &mut Workspace, node: &Node) -> Option<Calibration> {
    let NodeKind::Item { name, fields, .. } = &node.kind else {
        return None;
    };
    let before = ws.diagnostics.len();
    let mut diags = Vec::new();
    let mut f = Fields::new(format!("calibration `{name}`"), fields, node.span);
    let trials = count(
        &mut f,
        "trials",
        DEFAULT_TRIALS,
        (1, u64::from(MAX_TRIALS)),
        &mut diags,
    );
    let seed = count(&mut f, "seed", 0, (0, u64::MAX), &mut diags);
    let measured_trials = trials.unwrap_or(DEFAULT_TRIALS) as u32;

    let mut cells = Vec::new();
    // Cells that failed to read are left out; usage checks against the rest would mislead.
    let mut written = 0;
    if let Some((map, span)) = f.block("cells", &mut diags) {
        if map.entries.is_empty() {
            diags.push(
                Diagnostic::error(span, format!("calibration `{name}` has no cells"))
                    .with_label("empty `cells`")
                    .with_hint("a cell is `name: { routine: r, terrain: t, measured: { ... } }`"),
            );
        }
        written += map.entries.len();
        for entry in &map.entries {
            cells.extend(read_cell(ws, name, entry, Role::Fit, measured_trials, &mut diags));
        }
    }
    if let Some(Some((map, _))) = f.optional_block("predict", &mut diags) {
        written += map.entries.len();
        for entry in &map.entries {
            if let Some(first) = cells.iter().find(|c| c.name == *entry.key) {
                diags.push(
                    Diagnostic::error(entry.key_span, format!("cell `{}` is given twice", entry.key))
                        .with_label("also under `cells`")
                        .with_extra(first.span, "first given here"),
                );
                continue;
            }
            cells.extend(read_cell(
                ws,
                name,
                entry,
                Role::Predict,
                measured_trials,
                &mut diags,
            ));
        }
    }
    let all_read = cells.len() == written;
    if all_read && !cells.is_empty() && !cells.iter().any(|c| c.role == Role::Fit) {
        diags.push(
            Diagnostic::error(node.span, format!("calibration `{name}` has nothing to fit"))
                .with_label("no cell with `measured` values")
                .with_hint("give at least one cell under `cells` its `measured: { ... }` means"),
        );
    }
    let free = f
        .block("free", &mut diags)
        .map(|(map, span)| read_free(ws, name, (&cells, all_read), map, span, &mut diags));
    let objective = match f.optional_block("objective", &mut diags) {
        Some(Some((map, span))) => read_objective(name, map, span, &mut diags),
        Some(None) => Some(Settings::default()),
        None => None,
    };
    let dims = free.as_ref().map_or(1, Vec::len);
    let search = match f.optional_block("search", &mut diags) {
        Some(Some((map, span))) => read_search(name, map, span, dims, &mut diags),
        Some(None) => Some(default_search(dims)),
        None => None,
    };
    f.finish(&mut diags);
    let failed = has_errors(&diags) || has_errors(&ws.diagnostics[before..]);
    ws.diagnostics.append(&mut diags);
    if failed {
        return None;
    }
    Some(Calibration {
        name: name.to_string(),
        span: node.span,
        trials: trials? as u32,
        seed: seed?,
        cells,
        free: free?,
        objective: objective?,
        search: search?,
    })
}

/// One entry of `cells` or `predict`.
fn read_cell(
    ws: &mut Workspace,
    calibration: &str,
    entry: &Entry,
    role: Role,
    default_trials: u32,
    diags: &mut Vec<Diagnostic>,
) -> Option<Cell> {
    let name = &*entry.key;
    let map = match &entry.value.kind {
        NodeKind::Map(map) => map,
        NodeKind::Error => return None,
        _ => {
            diags.push(
                Diagnostic::error(entry.value.span, format!("cell `{name}` needs a block"))
                    .with_label("not a block")
                    .with_hint(format!(
                        "write `{name}: {{ routine: r, terrain: t, measured: {{ volume: 100 cm^3 }} }}`"
                    )),
            );
            return None;
        }
    };
    let mut f = Fields::new(
        format!("cell `{name}` of calibration `{calibration}`"),
        map,
        entry.value.span,
    );
    let routine_node = item_field(&mut f, "routine", ItemKind::Routine, diags);
    let terrain_node = item_field(&mut f, "terrain", ItemKind::Terrain, diags);
    let terrain_ok = terrain_node.and_then(|n| read_terrain(n, diags)).is_some();
    let controller = f.node("controller").map(|_| {
        item_field(&mut f, "controller", ItemKind::Controller, diags).and_then(|n| read_controller(n, diags))
    });
    let trials = count(
        &mut f,
        "trials",
        u64::from(default_trials),
        (1, u64::from(MAX_TRIALS)),
        diags,
    );
    // `None`: not given (a prediction); `Some(None)`: given with errors.
    let measured: Option<Option<Measured>> = match f.optional_block("measured", diags) {
        Some(Some((m, span))) => {
            Some(trials.and_then(|n| read_measured((name, calibration), m, span, n as u32, diags)))
        }
        Some(None) => None,
        None => Some(None),
    };
    f.finish(diags);
    // The routine's own problems are reported by the routine's reader, at the routine.
    let routine = routine_node.and_then(|n| super::finish_routine(ws, n));
    let mut routine = routine?;
    if let Some(controller) = controller {
        routine.controller = controller?;
    }
    let measured = match measured {
        Some(m) => Some(m?),
        None => None,
    };
    let terrain = terrain_node.filter(|_| terrain_ok)?.clone();
    let terrain_name = match &terrain.kind {
        NodeKind::Item { name, .. } => name.to_string(),
        _ => String::new(),
    };
    Some(Cell {
        name: name.to_owned(),
        span: entry.key_span,
        // A cell with nothing measured can only be predicted.
        role: if measured.is_some() { role } else { Role::Predict },
        routine,
        terrain,
        terrain_name,
        measured,
    })
}

/// An optional quantity: `Some(None)` when absent, `None` when it had errors.
fn optional<'a>(
    f: &mut Fields<'a>,
    key: &'a str,
    dim: Dim,
    bounds: &[Bound],
    diags: &mut Vec<Diagnostic>,
) -> Option<Option<f64>> {
    if f.node(key).is_none() {
        return Some(None);
    }
    f.quantity(key, dim, bounds, diags).map(Some)
}

/// A share that may be left out (written in `%` or as a ratio).
fn optional_share<'a>(
    f: &mut Fields<'a>,
    key: &'a str,
    bounds: &[Bound],
    diags: &mut Vec<Diagnostic>,
) -> Option<Option<f64>> {
    if f.node(key).is_none() {
        return Some(None);
    }
    f.share(key, bounds, diags).map(Some)
}

fn read_measured(
    (cell, calibration): (&str, &str),
    map: &Map,
    span: Span,
    trials: u32,
    diags: &mut Vec<Diagnostic>,
) -> Option<Measured> {
    let mut f = Fields::new(
        format!("`measured` of cell `{cell}` of calibration `{calibration}`"),
        map,
        span,
    );
    let pstop_rate = optional_share(&mut f, "pstop_rate", RATIO, diags);
    let completion = optional_share(&mut f, "completion", RATIO, diags);
    let volume = optional(&mut f, "volume", Dim::VOLUME, NON_NEGATIVE, diags);
    f.finish(diags);
    let measured = Measured {
        trials,
        pstop_rate: pstop_rate?,
        completion: completion?,
        volume_cm3: volume?.map(cm3),
    };
    if measured.pstop_rate.is_none() && measured.completion.is_none() && measured.volume_cm3.is_none() {
        if map.entries.is_empty() {
            diags.push(
                Diagnostic::error(span, format!("cell `{cell}` measured nothing"))
                    .with_label("empty `measured`")
                    .with_hint("give the means over the trials: `pstop_rate: 25 %, completion: 85 %, volume: 134.5 cm^3`; or move the cell to `predict`"),
            );
        }
        return None;
    }
    Some(measured)
}

/// The `free` block: items, then paths into them, down to ranges.
fn read_free(
    ws: &mut Workspace,
    calibration: &str,
    (cells, all_read): (&[Cell], bool),
    map: &Map,
    span: Span,
    diags: &mut Vec<Diagnostic>,
) -> Vec<FreeParam> {
    let mut out = Vec::new();
    if map.entries.is_empty() {
        diags.push(
            Diagnostic::error(span, format!("calibration `{calibration}` frees no parameter"))
                .with_label("empty `free`")
                .with_hint(
                    "name a terrain and a range for a field of it: `pebbles: { friction: (30 deg, 36 deg) }`",
                ),
        );
    }
    for entry in &map.entries {
        let Some((kind, item)) = resolve_item(ws, entry) else {
            continue;
        };
        // Where the item stands in each cell's terrain: the terrain itself or nested in it.
        let uses: Vec<(usize, Vec<String>)> = cells
            .iter()
            .enumerate()
            .flat_map(|(i, cell)| {
                item_paths(&cell.terrain, kind, &item)
                    .into_iter()
                    .map(move |p| (i, p.iter().map(|k| k.to_string()).collect()))
            })
            .collect();
        let Some((first_cell, prefix)) = uses.iter().find(|(i, _)| cells[*i].role == Role::Fit) else {
            if !all_read {
                continue;
            }
            let fitted: Vec<String> = cells
                .iter()
                .filter(|c| c.role == Role::Fit)
                .map(|c| format!("`{}`", c.terrain_name))
                .collect();
            let what = if kind == ItemKind::Terrain {
                format!("no fitted cell runs on the terrain `{item}`")
            } else {
                format!("no fitted cell's terrain uses the {kind} `{item}`")
            };
            let mut diag = Diagnostic::error(entry.key_span, what).with_label("changes nothing fitted");
            if !fitted.is_empty() {
                diag = diag.with_hint(format!(
                    "the fitted cells run on {}; free a field of one of those or of an item they use (such as a terrain's `model`)",
                    fitted.join(", ")
                ));
            }
            diags.push(diag);
            continue;
        };
        let target = Target {
            kind,
            item: &item,
            root: &cells[*first_cell].terrain,
            prefix,
        };
        let mut path = Vec::new();
        leaves(ws, &target, &entry.value, &mut path, &mut out, diags);
    }
    // Both ends of every range must be values each terrain it moves accepts.
    for param in &out {
        let moved = cells
            .iter()
            .filter(|cell| !item_paths(&cell.terrain, param.kind, &param.item).is_empty());
        let problem = moved.into_iter().find_map(|cell| {
            [param.low, param.high]
                .into_iter()
                .find_map(|end| params::terrain(&cell.terrain, std::slice::from_ref(param), &[end]).err())
                .map(|message| (cell, message))
        });
        if let Some((cell, message)) = problem {
            diags.push(
                Diagnostic::error(
                    param.span,
                    format!(
                        "the range of `{}` leaves what terrain `{}` accepts: {message}",
                        param.key, cell.terrain_name
                    ),
                )
                .with_label("out of range")
                .with_extra(cell.span, format!("cell `{}` runs on it", cell.name)),
            );
        }
    }
    out
}

/// The item a `free` key names, looked up like a name written in the file (its scope first,
/// then the stdlib): its kind and name.
fn resolve_item(ws: &mut Workspace, entry: &Entry) -> Option<(ItemKind, String)> {
    let module = ws.module_of_file(entry.key_span.file)?;
    let path = ast::Path {
        segments: vec![ast::Ident {
            name: entry.key.to_string(),
            span: entry.key_span,
        }],
        span: entry.key_span,
    };
    match ws.lookup(module, &path) {
        Lookup::Item(node) => match node.kind {
            NodeKind::Item { kind, name, .. } => Some((kind, name.to_string())),
            _ => None,
        },
        Lookup::Value(_) => {
            ws.diagnostics.push(
                Diagnostic::error(entry.key_span, format!("`{}` is a value, not an item", entry.key))
                    .with_label("a `let` binding")
                    .with_hint("free parameters are fields of a terrain (or of an item a terrain uses)"),
            );
            None
        }
        Lookup::Failed => None,
    }
}

/// The item a free block describes, as it stands in the first fitted cell that uses it.
struct Target<'a> {
    kind: ItemKind,
    item: &'a str,
    /// That cell's terrain tree and the path from it to the item.
    root: &'a Node,
    prefix: &'a [String],
}

impl Target<'_> {
    fn owner(&self) -> String {
        format!("{} `{}`", self.kind, self.item)
    }

    fn key(&self, path: &[(String, Span)]) -> String {
        let mut key = self.item.to_owned();
        for (k, _) in path {
            key.push('.');
            key.push_str(k);
        }
        key
    }
}

/// Walks a free block down to its ranges, each checked against the field it frees.
fn leaves(
    ws: &Workspace,
    target: &Target<'_>,
    value: &Node,
    path: &mut Vec<(String, Span)>,
    out: &mut Vec<FreeParam>,
    diags: &mut Vec<Diagnostic>,
) {
    match &value.kind {
        NodeKind::Map(map) => {
            if map.entries.is_empty() {
                diags.push(
                    Diagnostic::error(value.span, format!("`{}` frees nothing", target.key(path)))
                        .with_label("empty block")
                        .with_hint("give a field and its range: `friction: (30 deg, 36 deg)`"),
                );
            }
            for entry in &map.entries {
                path.push((entry.key.to_string(), entry.key_span));
                leaves(ws, target, &entry.value, path, out, diags);
                path.pop();
            }
        }
        NodeKind::Error => {}
        _ => {
            if path.is_empty() {
                diags.push(
                    Diagnostic::error(
                        value.span,
                        format!("`{}` needs a block of its fields and their ranges", target.item),
                    )
                    .with_label("not a block")
                    .with_hint(format!("write `{}: {{ field: (min, max) }}`", target.item)),
                );
                return;
            }
            if let Some(param) = range(ws, target, value, path, diags) {
                out.push(param);
            }
        }
    }
}

/// The field a path names in the target item, or a diagnostic at the path's first wrong key.
fn field<'n>(target: &Target<'n>, path: &[(String, Span)], diags: &mut Vec<Diagnostic>) -> Option<&'n Node> {
    let item = target
        .prefix
        .iter()
        .try_fold(target.root, |n, k| n.fields()?.get(k))?;
    let mut node = item;
    for (depth, (key, span)) in path.iter().enumerate() {
        let at = target.key(&path[..depth]);
        let Some(fields) = node.fields() else {
            let what = if node.kind == NodeKind::Off {
                format!("`{at}` is `off`, so it has no field `{key}`")
            } else {
                format!("`{at}` is a value, not a block with a field `{key}`")
            };
            diags.push(Diagnostic::error(*span, what).with_label("nothing to free here"));
            return None;
        };
        match fields.get(key) {
            Some(next) => node = next,
            None => {
                let owner = if depth == 0 {
                    target.owner()
                } else {
                    format!("`{at}`")
                };
                let mut diag = Diagnostic::error(*span, format!("{owner} has no field `{key}`"))
                    .with_label("unknown field");
                let keys = fields.entries.iter().map(|e| &*e.key);
                if let Some(s) = suggest(key, keys) {
                    diag = diag.with_hint(format!("did you mean `{s}`?"));
                } else {
                    let names: Vec<String> = fields.entries.iter().map(|e| format!("`{}`", e.key)).collect();
                    diag = diag.with_hint(format!("fields: {}", names.join(", ")));
                }
                diags.push(diag);
                return None;
            }
        }
    }
    Some(node)
}

/// One range `(min, max)` for the field at `path`.
fn range(
    ws: &Workspace,
    target: &Target<'_>,
    value: &Node,
    path: &[(String, Span)],
    diags: &mut Vec<Diagnostic>,
) -> Option<FreeParam> {
    let key = target.key(path);
    let field_node = field(target, path, diags)?;
    let current = match &field_node.kind {
        NodeKind::Quantity(q) => *q,
        NodeKind::Error => return None,
        other => {
            let what = match other {
                NodeKind::Off => "is `off`".to_owned(),
                NodeKind::Map(_) | NodeKind::Item { .. } => "is a block; free one of its fields".to_owned(),
                NodeKind::Tuple(_) => "is a tuple; only single numbers can be free".to_owned(),
                _ => "is not a number".to_owned(),
            };
            let span = path.last().map_or(value.span, |(_, s)| *s);
            diags.push(
                Diagnostic::error(span, format!("`{key}` {what}"))
                    .with_label("not a numeric field")
                    .with_hint(
                        "free parameters are numeric fields: a quantity such as `friction` or `grain`",
                    ),
            );
            return None;
        }
    };
    let dim = current.dim;
    let (low, high) = match current.value {
        0.0 => (0.0, 1.0),
        v => (v * 0.8, v * 1.2),
    };
    let example = format!("`({}, {})`", Quantity::new(low, dim), Quantity::new(high, dim));
    let ends = match &value.kind {
        NodeKind::Tuple(items) if items.len() == 2 => items,
        NodeKind::Tuple(items) => {
            diags.push(
                Diagnostic::error(
                    value.span,
                    format!(
                        "the range of `{key}` needs 2 values (min, max), found {}",
                        items.len()
                    ),
                )
                .with_label(format!("{} values", items.len())),
            );
            return None;
        }
        _ => {
            diags.push(
                Diagnostic::error(value.span, format!("`{key}` needs a range `(min, max)`"))
                    .with_label("not a range")
                    .with_hint(format!("write e.g. {example}")),
            );
            return None;
        }
    };
    if let Some((q, span)) = ends.iter().find(|(q, _)| q.dim != dim) {
        diags.push(
            Diagnostic::error(
                *span,
                format!(
                    "the range of `{key}` is {}, but the field is {}",
                    q.dim.describe(),
                    dim.describe()
                ),
            )
            .with_label(q.dim.describe())
            .with_hint(format!(
                "give both ends in units of {}, e.g. {example}",
                dim.describe()
            )),
        );
        return None;
    }
    let (low, high) = (ends[0].0, ends[1].0);
    if low.value >= high.value {
        diags.push(
            Diagnostic::error(
                value.span,
                format!("the range of `{key}` is empty: {high} is not above {low}"),
            )
            .with_label("min is not below max")
            .with_hint("write the range as `(min, max)`"),
        );
        return None;
    }
    Some(FreeParam {
        key,
        kind: target.kind,
        item: target.item.to_owned(),
        path: path.iter().map(|(k, _)| k.clone()).collect(),
        dim,
        low: low.value,
        high: high.value,
        start: current.value,
        unit: written_unit(ws, ends[1].1, dim),
        span: value.span,
    })
}

/// The unit a range end was written in (`36 deg` → deg), or the usual one for the dimension.
fn written_unit(ws: &Workspace, span: Span, dim: Dim) -> DisplayUnit {
    let text = ws.sources.slice(span);
    match parse::parse_expr(FileId::default(), text) {
        Ok(ast::Expr {
            kind: ast::ExprKind::Quantity(_, unit),
            ..
        }) => match eval_unit(&unit) {
            Ok((scale, d)) if d == dim && scale > 0.0 => DisplayUnit {
                text: unit.text(),
                scale,
            },
            _ => DisplayUnit::default_for(dim),
        },
        _ => DisplayUnit::default_for(dim),
    }
}

fn read_objective(calibration: &str, map: &Map, span: Span, diags: &mut Vec<Diagnostic>) -> Option<Settings> {
    let d = Settings::default();
    let mut f = Fields::new(format!("`objective` of calibration `{calibration}`"), map, span);
    let pstop = optional(&mut f, "pstop", Dim::NONE, NON_NEGATIVE, diags);
    let completion = optional(&mut f, "completion", Dim::NONE, NON_NEGATIVE, diags);
    let volume = optional(&mut f, "volume", Dim::NONE, NON_NEGATIVE, diags);
    let completion_scale = optional_share(&mut f, "completion_scale", POSITIVE, diags);
    let volume_floor = optional(&mut f, "volume_floor", Dim::VOLUME, POSITIVE, diags);
    let volume_factor = optional(&mut f, "volume_factor", Dim::NONE, &[Bound::Above(1.0)], diags);
    let pstop_volume = match f.map.get("pstop_volume") {
        Some(_) => f
            .choice("pstop_volume", &["zero", "held"], diags)
            .map(|c| match c {
                "held" => PstopVolume::Held,
                _ => PstopVolume::Zero,
            }),
        None => {
            f.node("pstop_volume");
            Some(d.pstop_volume)
        }
    };
    f.finish(diags);
    let settings = Settings {
        pstop: pstop?.unwrap_or(d.pstop),
        completion: completion?.unwrap_or(d.completion),
        volume: volume?.unwrap_or(d.volume),
        completion_scale: completion_scale?.unwrap_or(d.completion_scale),
        volume_floor_cm3: volume_floor?.map_or(d.volume_floor_cm3, cm3),
        volume_factor: volume_factor?.unwrap_or(d.volume_factor),
        pstop_volume: pstop_volume?,
    };
    if settings.pstop + settings.completion + settings.volume <= 0.0 {
        diags.push(
            Diagnostic::error(span, "the objective weighs nothing: every weight is 0")
                .with_label("all weights 0")
                .with_hint("give `pstop`, `completion` or `volume` a weight above 0"),
        );
        return None;
    }
    Some(settings)
}

fn default_search(dims: usize) -> Search {
    Search {
        generations: Search::DEFAULT_GENERATIONS,
        population: Search::default_population(dims),
        seed: 0,
        step: Search::DEFAULT_STEP,
        max_evaluations: None,
    }
}

fn read_search(
    calibration: &str,
    map: &Map,
    span: Span,
    dims: usize,
    diags: &mut Vec<Diagnostic>,
) -> Option<Search> {
    let d = default_search(dims);
    let mut f = Fields::new(format!("`search` of calibration `{calibration}`"), map, span);
    let generations = count(
        &mut f,
        "generations",
        u64::from(d.generations),
        (1, 100_000),
        diags,
    );
    let population = count(&mut f, "population", u64::from(d.population), (2, 10_000), diags);
    let seed = count(&mut f, "seed", d.seed, (0, u64::MAX), diags);
    let step = optional(
        &mut f,
        "step",
        Dim::NONE,
        &[Bound::Above(0.0), Bound::AtMost(1.0)],
        diags,
    );
    let bounds = [Bound::AtLeast(1.0), Bound::AtMost(u64::MAX as f64)];
    let max_evaluations = match f.optional_quantity("max_evaluations", Dim::NONE, &bounds, diags) {
        Some(Some(n)) => whole(&f, "max_evaluations", n, diags).map(Some),
        Some(None) => Some(None),
        None => None,
    };
    f.finish(diags);
    Some(Search {
        generations: generations? as u32,
        population: population? as u32,
        seed: seed?,
        step: step?.unwrap_or(d.step),
        max_evaluations: max_evaluations?,
    })
}
