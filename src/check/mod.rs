//! Stage 2, check: syntax tree → resolved, unit-checked [`Routine`]s. Names resolve across
//! `use` and the embedded stdlib ([`scope`]), expressions get dimensions ([`eval`]), items
//! derive by deep merge ([`tree`]), and typed reads apply the structural rules, the defaults and
//! the range checks ([`routine`], [`controller`], [`equipment`], [`terrain`]). Every problem is a
//! [`Diagnostic`]; one run reports them all.

pub mod calibration;
pub mod controller;
pub mod equipment;
pub mod eval;
pub mod fields;
pub mod flags;
pub mod job_item;
pub mod memo;
pub mod reference;
pub mod routine;
pub mod scope;
pub mod stdlib;
pub mod terrain;
pub mod test_item;
pub mod test_spec;
pub mod tree;

use crate::check::scope::{ItemKind, ModuleId};
use crate::diag::Diagnostic;
use crate::job::Job;
use crate::routine::Routine;
use scope::Workspace;
use test_spec::TestSpec;
use tree::{Map, Node, NodeKind};

/// The routine item's expanded tree, before defaults (what `--set` and `--controller` edit).
pub fn routine_tree(ws: &mut Workspace, module: ModuleId, name: &str) -> Option<Node> {
    ws.resolve_item(module, name).map(std::rc::Rc::unwrap_or_clone)
}

/// Defaults filled in and every field read: the routine the compiler gets, or `None` with the
/// reasons in `ws.diagnostics`.
pub fn finish_routine(ws: &mut Workspace, tree: &Node) -> Option<Routine> {
    let NodeKind::Item { name, fields, .. } = &tree.kind else {
        return None;
    };
    // Parts that are not built in may name user primitives in scope where the routine is defined.
    let primitives: Vec<_> = fields
        .entries
        .iter()
        .filter(|e| !routine::PARTS.iter().any(|(p, _)| *p == &*e.key))
        .filter_map(|e| {
            ws.primitive_for_part(tree.span.file, &e.key)
                .map(|script| (e.key.to_string(), script))
        })
        .collect();
    let merged: Map = routine::apply_defaults(fields, ws.routine_defaults());
    let mut diags = Vec::new();
    let result = routine::read_routine(
        name,
        tree.span,
        &merged,
        &primitives,
        &mut ws.shared_reads,
        &mut diags,
    );
    ws.diagnostics.append(&mut diags);
    result
}

/// Checks every item a module defines; returns its routines (those that checked cleanly).
pub fn check_module(ws: &mut Workspace, module: ModuleId) -> Vec<Routine> {
    check_module_items(ws, module).routines
}

/// The items of a module that a command can run, those that checked cleanly, in order.
#[derive(Debug, Clone, Default)]
pub struct ModuleItems {
    pub routines: Vec<Routine>,
    pub tests: Vec<TestSpec>,
    pub jobs: Vec<Job>,
}

/// Checks every item a module defines; returns its routines, tests and jobs.
pub fn check_module_items(ws: &mut Workspace, module: ModuleId) -> ModuleItems {
    let definitions: Vec<(ItemKind, String)> = ws.modules[module]
        .definitions
        .iter()
        .map(|d| (d.kind, d.syntax.name.name.clone()))
        .collect();
    let mut items = ModuleItems::default();
    for (kind, name) in definitions {
        let Some(node) = ws.resolve_item(module, &name) else {
            continue;
        };
        let mut diags: Vec<Diagnostic> = Vec::new();
        match kind {
            ItemKind::Routine => {
                if let Some(r) = finish_routine(ws, &node) {
                    items.routines.push(r);
                }
            }
            ItemKind::Controller => {
                controller::read_controller(&node, &mut diags);
            }
            ItemKind::Tool => {
                equipment::read_tool(&node, &mut diags);
            }
            ItemKind::Cell => {
                equipment::read_cell(&node, &mut diags);
            }
            ItemKind::Terrain => {
                terrain::read_terrain(&node, &mut diags);
            }
            ItemKind::Model => {
                terrain::read_model(&node, &mut diags);
            }
            ItemKind::Test => {
                if let Some(test) = test_item::read_test(ws, &node) {
                    items.tests.push(test);
                }
            }
            ItemKind::Job => {
                if let Some(job) = job_item::read_job(ws, &node) {
                    items.jobs.push(job);
                }
            }
            ItemKind::Calibration => {
                calibration::read_calibration(ws, &node);
            }
            _ => {}
        }
        ws.diagnostics.append(&mut diags);
    }
    items
}

/// Names of the routines a module defines, in order.
pub fn routine_names(ws: &Workspace, module: ModuleId) -> Vec<String> {
    ws.modules[module]
        .names_of(ItemKind::Routine)
        .map(str::to_owned)
        .collect()
}
