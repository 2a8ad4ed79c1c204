//! Values: blocks and expressions of a module evaluated into value trees, items looked up by
//! kind, the stdlib's routine defaults, and text written outside any script (command-line flags).

use super::ItemKind;
use super::{Lookup, ModuleId, Workspace};
use crate::check::tree::{Map, Node, NodeKind, merge};
use crate::diag::Diagnostic;
use crate::parse::{self, ast};
use std::rc::Rc;

impl Workspace {
    /// A block of fields, evaluated; a key written twice is an error.
    pub fn eval_block(&mut self, module: ModuleId, block: &ast::Block) -> Node {
        let mut map = Map::default();
        for field in &block.fields {
            if let Some(first) = map.entry(&field.key.name) {
                let first = first.key_span;
                self.diagnostics.push(
                    Diagnostic::error(field.key.span, format!("`{}` is given twice", field.key.name))
                        .with_label("second time")
                        .with_extra(first, "first given here")
                        .with_hint("each part and field may appear once; merge the two"),
                );
                continue;
            }
            let value = self.eval_value(module, &field.value);
            map.insert(&field.key.name, field.key.span, value);
        }
        Node::new(NodeKind::Map(map), block.span)
    }

    /// A field value: `off`, a block, `base { overrides }`, a comparison or an expression.
    pub fn eval_value(&mut self, module: ModuleId, value: &ast::Value) -> Node {
        match value {
            ast::Value::Off(span) => Node::new(NodeKind::Off, *span),
            ast::Value::Error(span) => Node::new(NodeKind::Error, *span),
            ast::Value::Block(block) => self.eval_block(module, block),
            ast::Value::Derived { base, body, span } => match self.lookup(module, base) {
                Lookup::Item(node) => {
                    let body = self.eval_block(module, body);
                    Node {
                        span: *span,
                        ..merge(&node, &body)
                    }
                }
                Lookup::Value(_) => {
                    self.diagnostics.push(
                        Diagnostic::error(
                            base.span,
                            format!("`{}` is a value; only a named item takes overrides", base.text()),
                        )
                        .with_label("not an item"),
                    );
                    Node::new(NodeKind::Error, *span)
                }
                Lookup::Failed => Node::new(NodeKind::Error, *span),
            },
            ast::Value::Compare { op, value, span } => match self.eval_quantity(module, value) {
                Some(q) => Node::new(NodeKind::Compare(*op, q), *span),
                None => Node::new(NodeKind::Error, *span),
            },
            ast::Value::Expr(expr) => self.eval(module, expr).into_node(expr.span),
        }
    }

    /// A name (as written on the command line or in a file) resolved to an item of `kind`.
    pub fn item_by_name(&mut self, module: ModuleId, path: &ast::Path, kind: ItemKind) -> Option<Node> {
        match self.lookup(module, path) {
            Lookup::Item(node) => match &node.kind {
                NodeKind::Item { kind: k, .. } if *k == kind => Some(node),
                NodeKind::Item { kind: k, name, .. } => {
                    self.diagnostics.push(
                        Diagnostic::error(path.span, format!("`{name}` is a {k}, not a {kind}"))
                            .with_label(format!("a {k}")),
                    );
                    None
                }
                _ => None,
            },
            Lookup::Value(_) => {
                self.diagnostics.push(Diagnostic::error(
                    path.span,
                    format!("`{}` is a value, not a {kind}", path.text()),
                ));
                None
            }
            Lookup::Failed => None,
        }
    }

    /// The fields of `std::defaults::routine` (empty if the stdlib were broken).
    pub fn routine_defaults(&mut self) -> &Map {
        if self.routine_defaults.is_none() {
            let fields = self
                .std_item("defaults", "routine")
                .and_then(|d| d.fields().cloned());
            self.routine_defaults = Some(fields.unwrap_or_default());
        }
        self.routine_defaults.get_or_insert_with(Map::default)
    }

    /// The stdlib item `std::<module>::<name>`.
    pub fn std_item(&mut self, module_name: &str, name: &str) -> Option<Node> {
        let m = self.std_module(module_name)?;
        self.resolve_item(m, name).map(Rc::unwrap_or_clone)
    }

    /// A value written outside any script — `--set swivel.amplitude=pi/8 rad`, `--controller`
    /// overrides — parsed and evaluated with the stdlib in scope. `origin` names it in
    /// diagnostics (e.g. `--set swivel.amplitude`); problems go to `self.diagnostics`.
    pub fn eval_text(&mut self, origin: &str, text: &str) -> Option<Node> {
        // Names resolve as in an empty script: the stdlib only.
        let scope = self.sources.add("<command line>", None, "");
        let module = self.load_module(scope, "command line", false);
        self.eval_text_in(module, origin, text)
    }

    /// Like [`Workspace::eval_text`], with names resolving in `module`'s scope first (then the
    /// stdlib): `--controller stiff` finds the script's own controller.
    pub fn eval_text_in(&mut self, module: ModuleId, origin: &str, text: &str) -> Option<Node> {
        let file = self.sources.add(origin, None, text);
        match parse::parse_value(file, text) {
            Ok(value) => {
                let before = self.diagnostics.len();
                let node = self.eval_value(module, &value);
                (self.diagnostics.len() == before).then_some(node)
            }
            Err(mut diagnostics) => {
                self.diagnostics.append(&mut diagnostics);
                None
            }
        }
    }
}
