//! Expressions back to text, for the checker's messages ("`depth + 2 cm` is a length, but …")
//! and for round-trip tests of the parser. The output re-parses to the same tree: it adds the
//! parentheses the precedence needs and no others.

use crate::parse::ast::{BinaryOp, Expr, ExprKind, Unit};

/// Precedence levels, loosest first, as in [`super::expr`].
#[derive(Clone, Copy, PartialEq, PartialOrd)]
enum Level {
    Sum,
    Quantity,
    Product,
    Unary,
    Atom,
}

/// `3*pi/16 rad`, `depth + 2 cm`, `(0.62 m, 0 m, -0.1 m)`.
pub fn expr_to_string(expr: &Expr) -> String {
    let mut out = String::new();
    write_expr(&mut out, expr, Level::Sum);
    out
}

/// A unit as it can be written back: `N*m*s/rad`, `m/s^2`, `s^-1` (a unit cannot start with
/// `1/`).
pub fn unit_to_string(unit: &Unit) -> String {
    let mut out = String::new();
    for (i, atom) in unit.atoms.iter().enumerate() {
        let exponent = if i == 0 {
            atom.exponent
        } else {
            out.push(if atom.exponent < 0 { '/' } else { '*' });
            atom.exponent.saturating_abs()
        };
        out.push_str(&atom.name);
        if exponent != 1 {
            out.push_str(&format!("^{exponent}"));
        }
    }
    out
}

fn level(expr: &Expr) -> Level {
    match &expr.kind {
        ExprKind::Binary(BinaryOp::Add | BinaryOp::Sub, ..) => Level::Sum,
        ExprKind::Quantity(..) => Level::Quantity,
        ExprKind::Binary(BinaryOp::Mul | BinaryOp::Div, ..) => Level::Product,
        ExprKind::Neg(_) => Level::Unary,
        ExprKind::Number(value) if *value < 0.0 => Level::Unary,
        _ => Level::Atom,
    }
}

/// Writes `expr` where the grammar expects at least `min` (parenthesised if it binds looser).
fn write_expr(out: &mut String, expr: &Expr, min: Level) {
    if level(expr) < min {
        out.push('(');
        write_expr(out, expr, Level::Sum);
        out.push(')');
        return;
    }
    match &expr.kind {
        ExprKind::Number(value) => out.push_str(&number(*value)),
        ExprKind::Pi => out.push_str("pi"),
        ExprKind::Name(path) => out.push_str(&path.text()),
        ExprKind::Str(text) => {
            out.push('"');
            for c in text.chars() {
                if c == '"' || c == '\\' {
                    out.push('\\');
                }
                out.push(c);
            }
            out.push('"');
        }
        ExprKind::Neg(operand) => {
            out.push('-');
            write_expr(out, operand, Level::Unary);
        }
        ExprKind::Binary(op, lhs, rhs) => {
            let (symbol, lhs_min, rhs_min) = match op {
                BinaryOp::Add => (" + ", Level::Sum, Level::Quantity),
                BinaryOp::Sub => (" - ", Level::Sum, Level::Quantity),
                BinaryOp::Mul => ("*", Level::Product, Level::Unary),
                BinaryOp::Div => ("/", Level::Product, Level::Unary),
            };
            write_expr(out, lhs, lhs_min);
            out.push_str(symbol);
            write_expr(out, rhs, rhs_min);
        }
        ExprKind::Quantity(term, unit) => {
            write_expr(out, term, Level::Product);
            out.push(' ');
            out.push_str(&unit_to_string(unit));
        }
        ExprKind::Tuple(items) => {
            out.push('(');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write_expr(out, item, Level::Sum);
            }
            if items.len() == 1 {
                out.push(',');
            }
            out.push(')');
        }
        ExprKind::Error => out.push_str("<error>"),
    }
}

/// The shortest text that reads back as the same `f64`; exponent form only for very large or
/// very small magnitudes.
fn number(value: f64) -> String {
    let magnitude = value.abs();
    if magnitude != 0.0 && !(1e-5..1e16).contains(&magnitude) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}
