//! Items named or written on the command line — `--terrain gravel`, `--terrain 'gravel { density:
//! 1900 kg/m^3 }'`, `--controller stiff` — checked like a script's own text: names resolve in the
//! file's scope, then the stdlib's, and every problem is a diagnostic pointing into the flag's
//! text. One entry point for every subcommand (`sim`, `run`, `emulate`, `sweep`, …), so the same
//! flag means the same thing, and fails the same way, everywhere.

use super::controller::read_controller;
use super::scope::ModuleId;
use super::scope::Workspace;
use super::terrain::read_terrain;
use super::tree::{Node, NodeKind};
use crate::check::tree::ItemKind;
use crate::diag::{Diagnostic, has_errors};
use crate::routine::Controller;
use crate::terrain::spec::Terrain;

/// Runs one step of checking and hands back what it produced: the value when no error was
/// reported, else every diagnostic the step added (warnings stay in `ws.diagnostics`).
pub fn attempt<T>(
    ws: &mut Workspace,
    step: impl FnOnce(&mut Workspace) -> Option<T>,
) -> Result<T, Vec<Diagnostic>> {
    let before = ws.diagnostics.len();
    let value = step(ws);
    if value.is_some() && !has_errors(&ws.diagnostics[before..]) {
        return value.ok_or_else(Vec::new);
    }
    Err(ws.diagnostics.split_off(before))
}

/// The item of `kind` that `text` (given as `flag`) names or derives, read by `read`, with names
/// resolving in `module`'s scope (a script's), or the stdlib's alone when `module` is `None`.
pub fn item<T>(
    ws: &mut Workspace,
    module: Option<ModuleId>,
    flag: &str,
    text: &str,
    kind: ItemKind,
    read: impl FnOnce(&Node, &mut Vec<Diagnostic>) -> Option<T>,
) -> Result<T, Vec<Diagnostic>> {
    attempt(ws, |ws| {
        let node = match module {
            Some(module) => ws.eval_text_in(module, flag, text),
            None => ws.eval_text(flag, text),
        }?;
        let is_kind = matches!(&node.kind, NodeKind::Item { kind: k, .. } if *k == kind);
        if !is_kind {
            ws.diagnostics.push(
                Diagnostic::error(
                    node.span,
                    format!("`{flag}` needs a {kind}, and `{text}` is not one"),
                )
                .with_label(format!("not a {kind}")),
            );
            return None;
        }
        let mut diags = Vec::new();
        let value = read(&node, &mut diags);
        ws.diagnostics.append(&mut diags);
        value
    })
}

/// `--terrain TEXT`.
pub fn terrain(
    ws: &mut Workspace,
    module: Option<ModuleId>,
    flag: &str,
    text: &str,
) -> Result<Terrain, Vec<Diagnostic>> {
    let mut terrain = item(ws, module, flag, text, ItemKind::Terrain, read_terrain)?;
    terrain.name = named_as_written(terrain.name, text);
    Ok(terrain)
}

/// The name results report for an item given on the command line: its own name when the flag
/// names it, else the text as written (blanks collapsed), so that a run on
/// `gravel { density: 1900 kg/m^3 }` never reports itself as a run on `gravel`.
fn named_as_written(name: String, text: &str) -> String {
    let written = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if written == name { name } else { written }
}

/// `--controller TEXT`.
pub fn controller(
    ws: &mut Workspace,
    module: Option<ModuleId>,
    text: &str,
) -> Result<Controller, Vec<Diagnostic>> {
    let mut controller = item(
        ws,
        module,
        "--controller",
        text,
        ItemKind::Controller,
        read_controller,
    )?;
    controller.name = named_as_written(controller.name, text);
    Ok(controller)
}

/// `--controller TEXT` as its checked value tree (a sweep merges it into every setting).
pub fn controller_tree(
    ws: &mut Workspace,
    module: Option<ModuleId>,
    text: &str,
) -> Result<Node, Vec<Diagnostic>> {
    item(
        ws,
        module,
        "--controller",
        text,
        ItemKind::Controller,
        |node, diags| read_controller(node, diags).map(|_| node.clone()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stdlib_terrain_and_an_override_of_it_resolve_without_a_script() {
        let mut ws = Workspace::new();
        let plain = terrain(&mut ws, None, "--terrain", "gravel").expect("a stdlib terrain");
        let heavier =
            terrain(&mut ws, None, "--terrain", "gravel { density: 1900 kg/m^3 }").expect("an override");
        assert_eq!(plain.name, "gravel");
        assert_eq!(
            heavier.name, "gravel { density: 1900 kg/m^3 }",
            "the override is in the name"
        );
        assert_eq!(heavier.material.density, 1900.0);
        assert_ne!(plain.material.density, heavier.material.density);
        assert!(ws.diagnostics.is_empty());
    }

    #[test]
    fn a_wrong_kind_or_name_is_a_diagnostic_in_the_flag_and_leaves_nothing_behind() {
        let mut ws = Workspace::new();
        let wrong_kind = terrain(&mut ws, None, "--terrain", "raic_paper").expect_err("a controller");
        assert_eq!(wrong_kind.len(), 1);
        assert!(
            wrong_kind[0].message.contains("needs a terrain"),
            "{}",
            wrong_kind[0].message
        );
        assert_eq!(ws.sources.get(wrong_kind[0].span.file).name, "--terrain");
        let unknown = controller(&mut ws, None, "stif").expect_err("no such controller");
        assert!(!unknown.is_empty() && unknown.iter().all(|d| d.is_error()));
        assert!(
            ws.diagnostics.is_empty(),
            "the failures' diagnostics are handed back, not left in the sink"
        );
    }
}
