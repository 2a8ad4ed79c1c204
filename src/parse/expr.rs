//! Expressions and units, the innermost layer of the parse stage (tokens → [`Expr`]).
//!
//! Precedence is layered by hand, loosest first: `sum` (`+ -`) › `quantity` (a product followed
//! by a unit) › `product` (`* /`) › `unary` (`-`) › `atom`. The unit is a layer of its own
//! between the sum and the product because it applies to the whole multiplicative term before it
//! (`3*pi/16 rad`) while `+`/`-` bind looser (`depth + 2 cm`); written out as layers, that rule
//! is visible in the code rather than hidden in a pratt binding power. Chains are folded
//! iteratively, so only parentheses nest on the stack (and the guard in `guard.rs` bounds them).

use chumsky::prelude::*;

use super::lexer::Token;
use super::parser::Ctx;
use super::print::expr_to_string;
use super::recover::{Extra, TokenInput, skip_parens};
use super::report::{Custom, GrammarError};
use crate::parse::ast::{BinaryOp, Expr, ExprKind, Ident, Path, Unit, UnitAtom};

/// A plain identifier with its span.
pub(super) fn ident<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    ctx: Ctx,
) -> impl Parser<'t, I, Ident, Extra<E>> + Clone {
    select! { Token::Ident(name) => name }
        .map_with(move |name: &str, e| Ident {
            name: name.to_string(),
            span: ctx.span(e.span()),
        })
        .labelled("a name")
}

/// `a` or `a::b::c`. After a `::` a name is required; a missing one is reported and the path
/// keeps the segments it has.
pub(super) fn path<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    ctx: Ctx,
) -> impl Parser<'t, I, Path, Extra<E>> + Clone {
    let segment =
        just(Token::PathSep).ignore_then(ident(ctx).map(Some).recover_with(via_parser(empty().to(None))));
    ident(ctx)
        .then(segment.repeated().collect::<Vec<_>>())
        .map_with(move |(first, rest), e| Path {
            segments: std::iter::once(first).chain(rest.into_iter().flatten()).collect(),
            span: ctx.span(e.span()),
        })
}

/// An expression (a `sum`). Labelled "an expression", so a missing one reads "expected an
/// expression" (a field value that could also be a block or `off` says "a value" instead).
pub(super) fn expr<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    ctx: Ctx,
) -> impl Parser<'t, I, Expr, Extra<E>> + Clone {
    recursive(move |expr| {
        let literal = select! {
            Token::Number(text) => ExprKind::Number(text.parse().unwrap_or(f64::NAN)),
            Token::BadNumber(_) => ExprKind::Error,
            Token::Pi => ExprKind::Pi,
            Token::Str(text) => ExprKind::Str(text),
        }
        .map_with(move |kind, e| Expr {
            kind,
            span: ctx.span(e.span()),
        });
        let name = path(ctx).map(|path| Expr {
            span: path.span,
            kind: ExprKind::Name(path),
        });
        // `(x)` is `x` (its span widened to the parentheses); `(a, b)` and `(a,)` are tuples.
        let parens = expr
            .clone()
            .then(
                just(Token::Comma)
                    .ignore_then(expr.clone())
                    .repeated()
                    .collect::<Vec<_>>(),
            )
            .then(just(Token::Comma).or_not())
            .delimited_by(just(Token::LParen), just(Token::RParen))
            .map_with(move |((first, rest), trailing), e| {
                let span = ctx.span(e.span());
                if rest.is_empty() && trailing.is_none() {
                    Expr { span, ..first }
                } else {
                    let items = std::iter::once(first).chain(rest).collect();
                    Expr {
                        kind: ExprKind::Tuple(items),
                        span,
                    }
                }
            })
            .recover_with(via_parser(
                custom(skip_parens).map(move |span| error_node(ctx, span)),
            ));
        let atom = choice((literal, name, parens)).labelled("an expression").boxed();

        // `-x`, `- - x`: collected, then folded, so a long run costs no stack.
        let negated = just(Token::Minus)
            .map_with(|_, e| e.span())
            .repeated()
            .at_least(1)
            .collect::<Vec<SimpleSpan>>()
            .then(required(ctx, atom.clone()))
            .map(move |(minuses, operand)| {
                minuses.into_iter().rev().fold(operand, |operand, minus| Expr {
                    span: ctx.span(minus).join(operand.span),
                    kind: ExprKind::Neg(Box::new(operand)),
                })
            });
        let unary = choice((negated, atom)).boxed();

        // `pi` straight after a term (`2 pi`) is read as `2*pi` and reported: `pi` is a keyword,
        // never a unit.
        let mul_op =
            select! { Token::Star => BinaryOp::Mul, Token::Slash => BinaryOp::Div }.labelled("an operator");
        let step = choice((
            mul_op
                .then(required(ctx, unary.clone()))
                .map(|(op, rhs)| (op, rhs, false)),
            just(Token::Pi).labelled("an operator").map_with(move |_, e| {
                let pi = Expr {
                    kind: ExprKind::Pi,
                    span: ctx.span(e.span()),
                };
                (BinaryOp::Mul, pi, true)
            }),
        ));
        let product = unary
            .foldl_with(step.repeated(), move |lhs, (op, rhs, implicit), e| {
                if implicit {
                    let written = expr_to_string(&lhs);
                    let hint = if written.len() <= 24 {
                        format!("write `{written}*pi`")
                    } else {
                        "write `*` before `pi`".to_string()
                    };
                    let error = Custom::new("expected an operator before `pi`")
                        .label("`pi` is a number, not a unit")
                        .hint(hint);
                    e.emit(error.at(SimpleSpan::from(rhs.span.range())));
                }
                binary(op, lhs, rhs)
            })
            .boxed();

        let quantity = product.then(unit(ctx).or_not()).map(|(term, unit)| match unit {
            Some(unit) => Expr {
                span: term.span.join(unit.span),
                kind: ExprKind::Quantity(Box::new(term), unit),
            },
            None => term,
        });

        let add_op =
            select! { Token::Plus => BinaryOp::Add, Token::Minus => BinaryOp::Sub }.labelled("an operator");
        let quantity = quantity.boxed();
        quantity
            .clone()
            .foldl(
                add_op.then(required(ctx, quantity)).repeated(),
                |lhs, (op, rhs)| binary(op, lhs, rhs),
            )
            .labelled("an expression")
    })
}

/// `cm`, `N*m*s/rad`, `m/s^2`, `%`. A name followed by `:`, `{`, `=` or `::` is never a unit (it
/// is the next field's key, or a path), so `{ a: 7 b: 2 }` reports the missing comma instead of
/// reading `7 b`. A `*` or `/` continues the unit only before a unit name.
fn unit<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    ctx: Ctx,
) -> impl Parser<'t, I, Unit, Extra<E>> + Clone {
    let name = select! { Token::Ident(name) => name.to_string(), Token::Percent => "%".to_string() }
        .then_ignore(one_of([Token::Colon, Token::LBrace, Token::PathSep, Token::Eq]).not())
        .labelled("a unit");
    // After `^` a whole number is required; a missing or fractional one is reported and the
    // exponent taken as 1.
    let whole = select! { Token::Number(text) => text }
        .map_with(|text, e| (text, e.span()))
        .labelled("a whole number")
        .validate(|(text, span), _, emitter| match text.parse::<i32>() {
            Ok(value) => value,
            Err(_) => {
                let message = if text.bytes().all(|b| b.is_ascii_digit()) {
                    "unit exponent out of range"
                } else {
                    "unit exponents are whole numbers"
                };
                emitter.emit(Custom::new(message).hint("write `m^2`, `s^-1`").at(span));
                1
            }
        });
    let signed = just(Token::Minus)
        .or_not()
        .then(whole)
        .map(|(minus, value)| if minus.is_some() { -value } else { value })
        .labelled("a whole number");
    let exponent = just(Token::Caret).ignore_then(signed.recover_with(via_parser(empty().to(1))));
    let atom = name
        .then(exponent.or_not())
        .map_with(move |(name, exponent), e| UnitAtom {
            name,
            exponent: exponent.unwrap_or(1),
            span: ctx.span(e.span()),
        });
    let op = select! { Token::Star => 1, Token::Slash => -1 };
    atom.clone()
        .then(op.then(atom).repeated().collect::<Vec<_>>())
        .map_with(move |(first, rest), e| {
            let atoms = std::iter::once(first)
                .chain(rest.into_iter().map(|(sign, atom)| UnitAtom {
                    exponent: atom.exponent.saturating_mul(sign),
                    ..atom
                }))
                .collect();
            Unit {
                atoms,
                span: ctx.span(e.span()),
            }
        })
}

/// After an operator the operand is required: a missing one becomes an error node, reported
/// where it is missing, instead of backtracking to before the operator (which would blame the
/// operator).
fn required<'t, 's: 't, I, E, P>(ctx: Ctx, operand: P) -> impl Parser<'t, I, Expr, Extra<E>> + Clone
where
    I: TokenInput<'t, 's>,
    E: GrammarError<'t, 's, I>,
    P: Parser<'t, I, Expr, Extra<E>> + Clone,
{
    operand.recover_with(via_parser(
        empty().map_with(move |_, e| error_node(ctx, e.span())),
    ))
}

fn binary(op: BinaryOp, lhs: Expr, rhs: Expr) -> Expr {
    Expr {
        span: lhs.span.join(rhs.span),
        kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)),
    }
}

pub(super) fn error_node(ctx: Ctx, span: SimpleSpan) -> Expr {
    Expr {
        kind: ExprKind::Error,
        span: ctx.span(span),
    }
}
