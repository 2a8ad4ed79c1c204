//! Named items resolved on demand: an item's base resolved first (`controller softer = stiff {
//! … }`), the override deep-merged on top, the result cached; a derivation cycle is reported
//! once, at the item that closes it.

use super::ItemKind;
use super::{CONTROLLER_TYPES, Lookup, ModuleId, Workspace};
use crate::check::tree::{Map, Node, NodeKind, SharedMap, merge_onto};
use crate::diag::Diagnostic;
use crate::parse::ast;
use std::rc::Rc;

impl Workspace {
    /// The expanded fields of a named item (its base merged with its body), memoised; `None` if
    /// it failed (the failure is reported once). Shared: a lookup copies it only to merge.
    pub fn resolve_item(&mut self, module: ModuleId, name: &str) -> Option<Rc<Node>> {
        let key = (module, name.to_string());
        if let Some(done) = self.resolved.get(&key) {
            return done.clone();
        }
        let def = self.modules[module].definition(name)?.clone();
        let (kind, def) = (def.kind, def.syntax);
        if !self.resolving.insert(key.clone()) {
            self.diagnostics.push(
                Diagnostic::error(def.name.span, format!("`{name}` derives from itself"))
                    .with_label("part of a cycle")
                    .with_hint("follow the `= base` chain and break the loop"),
            );
            self.resolved.insert(key, None);
            return None;
        }
        let result = self.build_item(module, kind, &def).map(Rc::new);
        self.resolving.remove(&key);
        self.resolved.insert(key, result.clone());
        result
    }

    pub(super) fn build_item(
        &mut self,
        module: ModuleId,
        kind: ItemKind,
        def: &ast::Definition,
    ) -> Option<Node> {
        let base = match &def.base {
            None => {
                if kind == ItemKind::Controller {
                    self.diagnostics.push(
                        Diagnostic::error(def.name.span, format!("controller `{}` needs a base", def.name.name))
                            .with_label("no base")
                            .with_hint("write `controller name = raic { ... }`, `= impedance { ... }` or derive from another controller"),
                    );
                    return None;
                }
                Node::new(NodeKind::Map(Map::default()), def.span)
            }
            Some(base) => self.base_node(module, kind, base)?,
        };
        let merged = match &def.body {
            Some(body) => {
                let body = self.eval_block(module, body);
                merge_onto(base, &body)
            }
            None => base,
        };
        let fields = match merged.kind {
            NodeKind::Map(map) => SharedMap::new(map),
            NodeKind::Item { fields, .. } => fields,
            _ => SharedMap::default(),
        };
        Some(Node::new(
            NodeKind::Item {
                kind,
                name: def.name.name.as_str().into(),
                fields,
            },
            def.name.span,
        ))
    }

    /// The base an item derives from: a controller type (`raic`) or an item of the same kind.
    pub(super) fn base_node(&mut self, module: ModuleId, kind: ItemKind, base: &ast::Path) -> Option<Node> {
        let base_name = base.last().name.as_str();
        if kind == ItemKind::Controller && base.segments.len() == 1 && CONTROLLER_TYPES.contains(&base_name) {
            let mut map = Map::default();
            map.insert(
                "type",
                base.span,
                Node::new(NodeKind::Str(base_name.to_string()), base.span),
            );
            return Some(Node::new(NodeKind::Map(map), base.span));
        }
        match self.lookup(module, base) {
            Lookup::Item(node) => match &node.kind {
                NodeKind::Item { kind: base_kind, .. } if *base_kind == kind => Some(node),
                NodeKind::Item {
                    kind: base_kind,
                    name,
                    ..
                } => {
                    self.diagnostics.push(
                        Diagnostic::error(
                            base.span,
                            format!("a {kind} cannot derive from the {base_kind} `{name}`"),
                        )
                        .with_label(format!("a {base_kind}")),
                    );
                    None
                }
                _ => None,
            },
            Lookup::Value(_) => {
                self.diagnostics.push(
                    Diagnostic::error(base.span, format!("`{base_name}` is a value, not a {kind}"))
                        .with_label("a `let` binding"),
                );
                None
            }
            Lookup::Failed => None,
        }
    }
}
