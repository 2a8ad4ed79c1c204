//! Expression evaluation with dimensions: every expression becomes a [`Quantity`]
//! (value in SI, dimension), a tuple of them, a string or a reference to a named item. Adding
//! unlike dimensions is an error that names both; a unit multiplies the term before it.

use super::scope::{Lookup, Workspace};
use super::tree::{Node, NodeKind};
use crate::check::scope::ModuleId;
use crate::diag::Diagnostic;
use crate::parse::ast::{BinaryOp, Expr, ExprKind, Unit};
use crate::source::Span;
use crate::units::{self, Dim, Quantity};
use std::f64::consts::PI;

/// What an expression evaluates to.
#[derive(Debug, Clone, PartialEq)]
pub enum Evaluated {
    Quantity(Quantity),
    Tuple(Vec<(Quantity, Span)>),
    Str(String),
    /// A named item (already resolved and expanded).
    Item(Node),
    /// Already reported.
    Error,
}

impl Evaluated {
    pub fn into_node(self, span: Span) -> Node {
        match self {
            Evaluated::Quantity(q) => Node::new(NodeKind::Quantity(q), span),
            Evaluated::Tuple(items) => Node::new(NodeKind::Tuple(items), span),
            Evaluated::Str(s) => Node::new(NodeKind::Str(s), span),
            Evaluated::Item(node) => Node { span, ..node },
            Evaluated::Error => Node::new(NodeKind::Error, span),
        }
    }
}

/// The scale and dimension of a written unit, or a diagnostic at the unknown atom.
pub fn eval_unit(unit: &Unit) -> Result<(f64, Dim), Diagnostic> {
    units::unit(unit.atoms.iter().map(|a| (a.name.as_str(), a.exponent))).map_err(|err| {
        let span = unit.atoms.get(err.atom).map_or(unit.span, |a| a.span);
        let mut diag = Diagnostic::error(span, format!("unknown unit `{}`", err.name))
            .with_label("not a unit shovel knows");
        if let Some(suggestion) = err.suggestion {
            diag = diag.with_hint(format!("did you mean `{suggestion}`?"));
        } else if !err.name.is_empty() {
            diag = diag.with_hint(
                "a unit ends its term: to multiply or divide quantities, parenthesise them, e.g. `(10 cm) / (2 s)`",
            );
        }
        diag
    })
}

impl Workspace {
    /// Evaluates an expression in a module's scope; problems go to `self.diagnostics`.
    pub fn eval(&mut self, module: ModuleId, expr: &Expr) -> Evaluated {
        match &expr.kind {
            ExprKind::Number(value) => Evaluated::Quantity(Quantity::number(*value)),
            ExprKind::Pi => Evaluated::Quantity(Quantity::number(PI)),
            ExprKind::Str(text) => Evaluated::Str(text.clone()),
            ExprKind::Error => Evaluated::Error,
            ExprKind::Name(path) => match self.lookup(module, path) {
                Lookup::Value(value) => value,
                Lookup::Item(node) => Evaluated::Item(node),
                Lookup::Failed => Evaluated::Error,
            },
            ExprKind::Neg(inner) => match self.eval_quantity(module, inner) {
                Some(q) => Evaluated::Quantity(Quantity::new(-q.value, q.dim)),
                None => Evaluated::Error,
            },
            ExprKind::Quantity(term, unit) => {
                let value = self.eval_quantity(module, term);
                match (value, eval_unit(unit)) {
                    (Some(q), Ok((scale, dim))) => {
                        Evaluated::Quantity(Quantity::new(q.value * scale, q.dim * dim))
                    }
                    (_, Err(diag)) => {
                        self.diagnostics.push(diag);
                        Evaluated::Error
                    }
                    (None, Ok(_)) => Evaluated::Error,
                }
            }
            ExprKind::Binary(op, left, right) => {
                let (Some(l), Some(r)) = (
                    self.eval_quantity(module, left),
                    self.eval_quantity(module, right),
                ) else {
                    return Evaluated::Error;
                };
                self.binary(*op, l, r, expr, left.span, right.span)
            }
            ExprKind::Tuple(items) => {
                let mut out = Vec::with_capacity(items.len());
                for item in items {
                    match self.eval_quantity(module, item) {
                        Some(q) => out.push((q, item.span)),
                        None => return Evaluated::Error,
                    }
                }
                Evaluated::Tuple(out)
            }
        }
    }

    fn binary(
        &mut self,
        op: BinaryOp,
        l: Quantity,
        r: Quantity,
        expr: &Expr,
        left: Span,
        right: Span,
    ) -> Evaluated {
        let result = match op {
            BinaryOp::Add | BinaryOp::Sub => {
                if l.dim != r.dim {
                    let word = if op == BinaryOp::Add { "add" } else { "subtract" };
                    self.diagnostics.push(
                        Diagnostic::error(right, format!("cannot {word} {} and {}", l.dim, r.dim))
                            .with_label(r.dim.describe())
                            .with_extra(left, l.dim.describe())
                            .with_hint("both sides of `+` and `-` need the same dimension; check the units"),
                    );
                    return Evaluated::Error;
                }
                let value = if op == BinaryOp::Add {
                    l.value + r.value
                } else {
                    l.value - r.value
                };
                Quantity::new(value, l.dim)
            }
            BinaryOp::Mul => Quantity::new(l.value * r.value, l.dim * r.dim),
            BinaryOp::Div => {
                if r.value == 0.0 {
                    self.diagnostics
                        .push(Diagnostic::error(right, "division by zero").with_label("this is zero"));
                    return Evaluated::Error;
                }
                Quantity::new(l.value / r.value, l.dim / r.dim)
            }
        };
        if !result.value.is_finite() {
            self.diagnostics.push(
                Diagnostic::error(expr.span, "the result is not a finite number").with_label("overflows"),
            );
            return Evaluated::Error;
        }
        Evaluated::Quantity(result)
    }

    /// Evaluates an expression that must be a single quantity.
    pub fn eval_quantity(&mut self, module: ModuleId, expr: &Expr) -> Option<Quantity> {
        match self.eval(module, expr) {
            Evaluated::Quantity(q) => Some(q),
            Evaluated::Error => None,
            other => {
                let what = match other {
                    Evaluated::Tuple(_) => "a tuple".to_string(),
                    Evaluated::Str(_) => "a string".to_string(),
                    Evaluated::Item(node) => match node.kind {
                        NodeKind::Item { kind, name, .. } => format!("the {kind} `{name}`"),
                        _ => "an item".to_string(),
                    },
                    _ => "a value".to_string(),
                };
                self.diagnostics.push(
                    Diagnostic::error(expr.span, format!("expected a number or quantity, found {what}"))
                        .with_label("not a quantity"),
                );
                None
            }
        }
    }
}
