//! From the grid to checked routines: each `--set` value is evaluated like any dig value (names
//! resolve in the script's scope, then the stdlib's; units and dimensions are checked), placed
//! into the routine's tree at its path (a block value deep-merges, as an override does), and the
//! routine is finished by the checker — defaults, structure and ranges — so a value the
//! language would refuse is refused here too, with the diagnostic pointing into the `--set` text.

use super::grid::{self, Axis};
use crate::check::scope::ModuleId;
use crate::check::scope::Workspace;
use crate::check::tree::{Node, NodeKind, merge, set_path};
use crate::check::{self};
use crate::diag::has_errors;
use crate::routine::Routine;

/// One point of the sweep: a checked routine and how it came about.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// `baseline`, a value (`pi/8 rad`) or `key=value` pairs for a grid.
    pub label: String,
    /// One per axis, in axis order; empty for the baseline.
    pub values: Vec<Value>,
    pub routine: Routine,
}

impl Setting {
    pub fn is_baseline(&self) -> bool {
        self.values.is_empty()
    }
}

/// A swept value as written and, when it is a quantity, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Value {
    pub text: String,
    pub si: Option<f64>,
    /// Where it is written (its `--set` source), so that a refusal can point at it.
    pub span: crate::source::Span,
}

/// The baseline first, then every grid point. `swept` and `baseline` are routine trees
/// ([`check::routine_tree`]); `controller`, when given, replaces both routines' controller
/// before the values are placed (so `--set controller.stiffness.linear=...` edits it). `None`
/// when anything failed to check; the reasons are in `ws.diagnostics`.
pub fn build(
    ws: &mut Workspace,
    module: ModuleId,
    swept: &Node,
    baseline: &Node,
    controller: Option<&Node>,
    axes: &[Axis],
) -> Option<Vec<Setting>> {
    let before = ws.diagnostics.len();
    let with_controller = |tree: &Node| {
        let mut tree = tree.clone();
        if let Some(controller) = controller {
            set_path(&mut tree, &["controller"], controller.clone());
        }
        tree
    };
    let evaluated: Vec<Vec<Option<Node>>> = axes
        .iter()
        .map(|axis| {
            axis.values
                .iter()
                .enumerate()
                .map(|(i, text)| {
                    let origin = grid::origin(&format!("--set {}", axis.key), i, axis.values.len());
                    ws.eval_text_in(module, &origin, text)
                })
                .collect()
        })
        .collect();
    if has_errors(&ws.diagnostics[before..]) {
        return None;
    }
    let mut settings = Vec::new();
    if let Some(routine) = check::finish_routine(ws, &with_controller(baseline)) {
        settings.push(Setting {
            label: grid::BASELINE.to_owned(),
            values: Vec::new(),
            routine,
        });
    }
    let swept = with_controller(swept);
    for choice in grid::combinations(axes) {
        let mut tree = swept.clone();
        let mut values = Vec::with_capacity(axes.len());
        for ((axis, nodes), &v) in axes.iter().zip(&evaluated).zip(&choice) {
            let Some(node) = &nodes[v] else { continue };
            place(&mut tree, &axis.path(), node);
            values.push(Value {
                text: axis.values[v].clone(),
                si: match node.kind {
                    NodeKind::Quantity(q) => Some(q.value),
                    _ => None,
                },
                span: node.span,
            });
        }
        let errors_before = ws.diagnostics.len();
        let routine = check::finish_routine(ws, &tree);
        // A bad value fails every grid point it is part of: report each problem once.
        dedup_new(ws, errors_before);
        if let Some(routine) = routine {
            settings.push(Setting {
                label: grid::label(axes, &choice),
                values,
                routine,
            });
        }
    }
    (!has_errors(&ws.diagnostics[before..])).then_some(settings)
}

/// Sets `value` at `path`; a block merges into what is there (keeping the fields it does not
/// name), anything else replaces it.
pub fn place(tree: &mut Node, path: &[&str], value: &Node) {
    let existing = path.iter().try_fold(&*tree, |node, key| node.fields()?.get(key));
    let placed = match (existing, &value.kind) {
        (Some(existing), NodeKind::Map(_)) => merge(existing, value),
        _ => value.clone(),
    };
    set_path(tree, path, placed);
}

fn dedup_new(ws: &mut Workspace, from: usize) {
    let new = ws.diagnostics.split_off(from);
    for d in new {
        let seen = ws
            .diagnostics
            .iter()
            .any(|x| x.span == d.span && x.message == d.message);
        if !seen {
            ws.diagnostics.push(d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::routine_tree;
    use crate::diag::Severity;

    const SCRIPT: &str = "routine pds {
    start     { at: (0.62 m, 0 m, -0.10 m), heading: 180 deg },
    penetrate { attack: 5*pi/6 rad, depth: 7 cm },
    drag      { length: 25 cm },
    scoop     { close: 30 deg, lift: 10 cm },
}
routine swivel_low = pds { swivel: { amplitude: pi/16 rad, frequency: pi rad/s } };
";

    fn workspace() -> (Workspace, ModuleId) {
        let mut ws = Workspace::new();
        let file = ws.sources.add("sweep.dig", None, SCRIPT);
        let module = ws.load_module(file, "sweep", false);
        (ws, module)
    }

    fn axes(args: &[&str]) -> Vec<Axis> {
        let args: Vec<String> = args.iter().map(|s| (*s).to_owned()).collect();
        grid::parse_axes(&args).expect("valid --set")
    }

    fn settings(args: &[&str], controller: Option<&str>) -> (Workspace, Option<Vec<Setting>>) {
        let (mut ws, module) = workspace();
        let swept = routine_tree(&mut ws, module, "swivel_low").expect("swivel_low");
        let baseline = routine_tree(&mut ws, module, "pds").expect("pds");
        let controller = controller.and_then(|text| ws.eval_text_in(module, "--controller", text));
        let result = build(
            &mut ws,
            module,
            &swept,
            &baseline,
            controller.as_ref(),
            &axes(args),
        );
        (ws, result)
    }

    #[test]
    fn the_baseline_comes_first_then_each_value_placed_at_its_path() {
        let (ws, settings) = settings(&["swivel.amplitude=pi/8 rad, 3*pi/16 rad"], None);
        assert!(ws.diagnostics.is_empty(), "{:?}", ws.diagnostics);
        let settings = settings.expect("checks");
        let labels: Vec<&str> = settings.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(labels, ["baseline", "pi/8 rad", "3*pi/16 rad"]);
        assert_eq!(
            settings[0].routine.swivel, None,
            "the baseline is the PDS routine"
        );
        let pi = std::f64::consts::PI;
        let swivel = settings[2].routine.swivel.expect("swivel on");
        assert!((swivel.amplitude - 3.0 * pi / 16.0).abs() < 1e-12);
        // The frequency the routine wrote is kept.
        assert!((swivel.omega - pi).abs() < 1e-12);
        assert_eq!(settings[1].values[0].si, Some(pi / 8.0));
    }

    #[test]
    fn a_block_value_deep_merges_and_a_grid_is_every_combination() {
        let (ws, settings) = settings(
            &["swivel={ frequency: 2*pi rad/s }, off", "dive.curve=0.5, 1.0"],
            None,
        );
        assert!(ws.diagnostics.is_empty(), "{:?}", ws.diagnostics);
        let settings = settings.expect("checks");
        assert_eq!(settings.len(), 5);
        let first = &settings[1];
        assert_eq!(first.label, "swivel={ frequency: 2*pi rad/s }, dive.curve=0.5");
        let swivel = first.routine.swivel.expect("merged, not replaced");
        assert!((swivel.amplitude - std::f64::consts::PI / 16.0).abs() < 1e-12);
        assert!((swivel.omega - 2.0 * std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(settings[4].routine.swivel, None);
        assert_eq!(settings[4].routine.dive.map(|d| d.curve), Some(1.0));
        assert_eq!(first.values[0].si, None, "a block has no single SI value");
    }

    #[test]
    fn values_are_checked_like_the_language_and_point_into_the_set_text() {
        let (ws, settings) = settings(&["swivel.amplitude=pi/8 rad, 2 rad"], None);
        assert!(settings.is_none());
        let errors: Vec<_> = ws
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .collect();
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert_eq!(
            ws.sources.get(errors[0].span.file).name,
            "--set swivel.amplitude (value 2)"
        );
        assert_eq!(ws.sources.slice(errors[0].span), "2 rad");
        let (ws, settings) = settings_dim();
        assert!(settings.is_none());
        assert!(
            ws.diagnostics.iter().any(|d| d.message.contains("length")),
            "{:?}",
            ws.diagnostics
        );
    }

    fn settings_dim() -> (Workspace, Option<Vec<Setting>>) {
        settings(&["dive.curve=0.5, 1.0", "swivel.amplitude=3 cm"], None)
    }

    #[test]
    fn a_controller_override_applies_to_every_setting_and_set_edits_it() {
        let (ws, settings) = settings(&["controller.stiffness.linear=600 N/m"], Some("impedance_paper"));
        assert!(ws.diagnostics.is_empty(), "{:?}", ws.diagnostics);
        let settings = settings.expect("checks");
        assert!(
            settings
                .iter()
                .all(|s| s.routine.controller.name == "impedance_paper")
        );
        assert_eq!(settings[1].routine.controller.stiffness.linear, 600.0);
        assert_ne!(settings[0].routine.controller.stiffness.linear, 600.0);
    }
}
