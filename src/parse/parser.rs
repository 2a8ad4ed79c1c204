//! The token parser: lexer tokens → [`File`](crate::parse::ast::File), items, blocks and values (expressions are in
//! [`super::expr`]). Built with chumsky over the token slice, so errors name whole tokens and
//! every recovery point works on tokens, not characters.
//!
//! Recovery points, innermost first (the helpers are in [`super::recover`]):
//! - an operator without its operand → an [`ExprKind::Error`] operand, reported where it is
//!   missing; a broken `( ... )` → one error node;
//! - a field whose value cannot be parsed → [`Value::Error`], skipping to the next `,` or `}`;
//!   junk after a complete value is reported and skipped; a missing `,` between fields, a `;`
//!   for `,` and `=` for `:` are reported and parsed as meant;
//! - a block that is never closed ends at the next item start or the end of the file;
//! - a broken `use`, `let` or definition costs that item only: skipping stops at the next
//!   `use`, `let` or `KIND NAME =`/`KIND NAME {`.
//!
//! [`ExprKind::Error`]: crate::parse::ast::ExprKind::Error

use chumsky::prelude::*;

use super::expr::{error_node, expr, ident, path};
use super::lexer::Token;
use super::recover::{
    Extra, IN_BLOCK, TO_SEMI, TokenInput, field_end, input_end, is_item_start, junk_field, junk_item,
    next_span, no_match, peek3, semicolon, skip_until, starts_value,
};
use super::report::{Custom, GrammarError, expected_found};
use crate::parse::ast::{Block, CompareOp, Definition, Expr, Field, Ident, Item, Let, Use, UseTarget, Value};
use crate::source::{FileId, Span};

/// What every parser closure needs: the file the spans belong to.
#[derive(Debug, Clone, Copy)]
pub(super) struct Ctx {
    pub file: FileId,
}

impl Ctx {
    /// The AST span of a chumsky span. chumsky gives a parser that consumed nothing the range
    /// from the next token's start to the previous token's end, which is inverted; such a span
    /// becomes the empty span just after the previous token.
    pub(super) fn span(self, span: SimpleSpan) -> Span {
        let (start, end) = (span.start, span.end);
        Span::new(self.file, if start > end { end..end } else { start..end })
    }
}

/// A whole file: items until the end; anything that starts no item is reported and skipped.
pub(super) fn file<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    ctx: Ctx,
) -> impl Parser<'t, I, Vec<Item>, Extra<E>> {
    let block = block(ctx, value(ctx)).boxed();
    choice((
        use_item(ctx),
        let_item(ctx),
        definition(ctx, block),
        custom(junk_item).to(None),
    ))
    .repeated()
    .collect::<Vec<Option<Item>>>()
    .then_ignore(end())
    .map(|items| items.into_iter().flatten().collect())
}

/// A value followed by the end of the input (the CLI's `--set key=VALUE`).
pub(super) fn lone_value<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    ctx: Ctx,
) -> impl Parser<'t, I, Value, Extra<E>> {
    value(ctx)
        .then_ignore(custom(|inp| {
            input_end(inp);
            Ok(())
        }))
        .then_ignore(end())
}

/// An expression followed by the end of the input (the CLI's `600 N/m`).
pub(super) fn lone_expr<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    ctx: Ctx,
) -> impl Parser<'t, I, Expr, Extra<E>> {
    expr(ctx)
        .then_ignore(custom(|inp| {
            input_end(inp);
            Ok(())
        }))
        .then_ignore(end())
}

/// What may stand after `key:`: `off`, a block, `base { overrides }`, `<= expr`, or an expression.
fn value<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    ctx: Ctx,
) -> impl Parser<'t, I, Value, Extra<E>> + Clone {
    let expr = expr(ctx).boxed();
    recursive(move |value| {
        let block = block(ctx, value).boxed();
        let compare_op = select! {
            Token::Lt => CompareOp::Less,
            Token::Le => CompareOp::LessEqual,
            Token::Gt => CompareOp::Greater,
            Token::Ge => CompareOp::GreaterEqual,
        };
        let compared = expr.clone().recover_with(via_parser(
            empty().map_with(move |_, e| error_node(ctx, e.span())),
        ));
        choice((
            just(Token::Off).map_with(move |_, e| Value::Off(ctx.span(e.span()))),
            block.clone().map(Value::Block),
            path(ctx)
                .then(block)
                .map_with(move |(base, body), e| Value::Derived {
                    base,
                    body,
                    span: ctx.span(e.span()),
                }),
            compare_op
                .then(compared)
                .map_with(move |(op, value), e| Value::Compare {
                    op,
                    value,
                    span: ctx.span(e.span()),
                }),
            expr.map(Value::Expr),
        ))
        .labelled("a value")
        .boxed()
    })
}

/// How a block ended.
#[derive(Clone, Copy, PartialEq)]
enum Close {
    Brace,
    /// At the end of the file or the next item: reported at the opening `{`.
    Unclosed {
        at_eof: bool,
    },
}

/// `{ field, field, }`. Never fails once the `{` is seen.
fn block<'t, 's: 't, I, E, V>(ctx: Ctx, value: V) -> impl Parser<'t, I, Block, Extra<E>> + Clone
where
    I: TokenInput<'t, 's>,
    E: GrammarError<'t, 's, I>,
    V: Parser<'t, I, Value, Extra<E>> + Clone + 't,
{
    // A field never starts where an item does (`routine b {` after a missing `}`): the block
    // ends there and reports itself unclosed.
    let not_item = custom(|inp| {
        if is_item_start(&peek3(inp)) {
            Err(no_match(inp))
        } else {
            Ok(())
        }
    });
    let entry = choice((
        not_item.ignore_then(field(ctx, value)).map(Some),
        custom(junk_field).to(None),
    ));
    let close = custom(|inp| {
        let tokens = peek3(inp);
        Ok(match tokens[0] {
            Some(Token::RBrace) => {
                inp.skip();
                Close::Brace
            }
            _ => Close::Unclosed {
                at_eof: tokens[0].is_none(),
            },
        })
    });
    just(Token::LBrace)
        .map_with(|_, e| e.span())
        .then(entry.repeated().collect::<Vec<_>>())
        .then(close)
        .validate(move |((open, fields), close), e, emitter| {
            if let Close::Unclosed { at_eof } = close {
                let found = if at_eof {
                    "the end of the file"
                } else {
                    "the next item"
                };
                let error = Custom::new("unclosed `{`")
                    .label(format!("this `{{` is never closed before {found}"))
                    .hint("add the missing `}`")
                    .at_eof(at_eof);
                emitter.emit(error.at(open));
            }
            Block {
                fields: fields.into_iter().flatten().collect(),
                span: ctx.span(e.span()),
            }
        })
}

/// `key: value` or `key { ... }`, plus the `,` after it (see [`field_end`]).
fn field<'t, 's: 't, I, E, V>(ctx: Ctx, value: V) -> impl Parser<'t, I, Field, Extra<E>> + Clone
where
    I: TokenInput<'t, 's>,
    E: GrammarError<'t, 's, I>,
    V: Parser<'t, I, Value, Extra<E>> + Clone + 't,
{
    let value = value
        .recover_with(via_parser(custom(move |inp| {
            let span = skip_until(inp, IN_BLOCK);
            Ok(Value::Error(ctx.span(span)))
        })))
        .boxed();
    let equals = just(Token::Eq)
        .map_with(|_, e| e.span())
        .validate(|span, _, emitter| {
            let error = Custom::new("expected `:`, found `=`")
                .label("`=` instead of `:`")
                .hint("fields are written `key: value`");
            emitter.emit(error.at(span));
        });
    // `depth 7 cm`: a value right after the key, the `:` forgotten.
    let next_key = select! { Token::Ident(_) => () }.then(one_of([Token::Colon, Token::LBrace, Token::Eq]));
    let missing_colon = any()
        .filter(|token: &Token<'s>| starts_value(Some(token)))
        .map_with(|token, e| (token, e.span()))
        .rewind()
        .then_ignore(next_key.not())
        .validate(|(token, span), _, emitter| {
            let error = Custom::new(expected_found(&["`:`", "`{`"], Some(&token)))
                .label("expected `:` before this")
                .hint("fields are written `key: value`");
            emitter.emit(error.at(span));
        });
    // `{ depth, }`: no value at all.
    let missing_value = custom(move |inp| {
        let tokens = peek3(inp);
        let span = next_span(inp);
        let error = Custom::new(expected_found(&["`:`", "`{`"], tokens[0].as_ref()))
            .hint("fields are written `key: value`")
            .at_eof(tokens[0].is_none());
        inp.emit(error.at(span));
        Ok(Value::Error(ctx.span(SimpleSpan::from(span.start..span.start))))
    });
    ident(ctx)
        .then(choice((
            just(Token::Colon).ignore_then(value.clone()),
            equals.ignore_then(value.clone()),
            just(Token::LBrace).rewind().ignore_then(value.clone()),
            missing_colon.ignore_then(value),
            missing_value,
        )))
        .map(|(key, value): (Ident, Value)| Field {
            span: key.span.join(value.span()),
            key,
            value,
        })
        .then_ignore(custom(|inp| {
            field_end(inp);
            Ok(())
        }))
}

/// `item` followed by its `;` (see [`semicolon`]); a missing one is reported just after the
/// item.
fn terminated<'t, 's: 't, I, E, O, P>(item: P, what: &'static str) -> impl Parser<'t, I, O, Extra<E>> + Clone
where
    I: TokenInput<'t, 's>,
    E: GrammarError<'t, 's, I>,
    P: Parser<'t, I, O, Extra<E>> + Clone,
{
    item.then(custom(move |inp| Ok(semicolon(inp, what))))
        .validate(|(item, missing), e, emitter| {
            if let Some(error) = missing {
                emitter.emit(error.at(after(e.span())));
            }
            item
        })
}

/// The empty span just after `span`: where a missing terminator is reported.
fn after(span: SimpleSpan) -> SimpleSpan {
    SimpleSpan::from(span.end..span.end)
}

/// Skips the rest of a broken `use` or `let` (after its keyword): up to and including the next
/// `;`, or up to the next item.
fn skip_rest<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>, O>()
-> impl Parser<'t, I, Option<O>, Extra<E>> + Clone {
    custom(|inp| {
        skip_until(inp, TO_SEMI);
        if inp.peek() == Some(Token::Semi) {
            inp.skip();
        }
        Ok(None)
    })
}

/// `use std::a::b [as c];` or `use "file.rhai" as name;`.
fn use_item<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    ctx: Ctx,
) -> impl Parser<'t, I, Option<Item>, Extra<E>> + Clone {
    // After `as` the name is required (reported where it is missing).
    let alias = just(Token::As).ignore_then(ident(ctx).map(Some).recover_with(via_parser(empty().to(None))));
    let file = select! { Token::Str(text) => text }
        .map_with(move |path, e| UseTarget::File {
            path,
            span: ctx.span(e.span()),
        })
        .then(alias.clone().or_not())
        .validate(|(target, alias), e, emitter| {
            if alias.is_none() {
                let error = Custom::new("a file `use` needs a name")
                    .label("expected `as NAME` after this")
                    .hint("write `use \"primitives/wiggle.rhai\" as wiggle;`");
                emitter.emit(error.at(e.span()));
            }
            (target, alias.flatten())
        });
    let item_path = path(ctx)
        .map(UseTarget::Path)
        .then(alias.or_not())
        .map(|(target, alias)| (target, alias.flatten()));
    let rest = terminated(
        choice((file, item_path)).labelled("a path or a file name"),
        "`use`",
    )
    .map(Some)
    .recover_with(via_parser(skip_rest()));
    just(Token::Use).ignore_then(rest).map_with(move |rest, e| {
        rest.map(|(target, alias)| {
            Item::Use(Use {
                target,
                alias,
                span: ctx.span(e.span()),
            })
        })
    })
}

/// `let name = expr;`.
fn let_item<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    ctx: Ctx,
) -> impl Parser<'t, I, Option<Item>, Extra<E>> + Clone {
    let value = expr(ctx).recover_with(via_parser(custom(move |inp| {
        let span = skip_until(inp, TO_SEMI);
        Ok(error_node(ctx, span))
    })));
    let rest = terminated(ident(ctx).then_ignore(just(Token::Eq)).then(value), "`let`")
        .map(Some)
        .recover_with(via_parser(skip_rest()));
    just(Token::Let).ignore_then(rest).map_with(move |rest, e| {
        rest.map(|(name, value)| {
            Item::Let(Let {
                name,
                value,
                span: ctx.span(e.span()),
            })
        })
    })
}

/// `KIND NAME [= BASE] [{ ... }] [;]`: needs a base or a block; `;` is required after a bare
/// alias and optional after `}`.
fn definition<'t, 's: 't, I, E, B>(ctx: Ctx, block: B) -> impl Parser<'t, I, Option<Item>, Extra<E>> + Clone
where
    I: TokenInput<'t, 's>,
    E: GrammarError<'t, 's, I>,
    B: Parser<'t, I, Block, Extra<E>> + Clone + 't,
{
    let optional_semi = just(Token::Semi).or_not().ignored();
    let alias_end = custom(|inp| Ok(semicolon(inp, "an alias like `routine b = a`")));
    // `controller c =` followed by the next item on the next line: the base is missing, and the
    // next item must not be eaten as it.
    let missing_base = custom(|inp| {
        let tokens = peek3(inp);
        if matches!(tokens[0], Some(Token::Ident(_))) && !is_item_start(&tokens) {
            return Err(no_match(inp));
        }
        let span = next_span(inp);
        let error = Custom::new(expected_found(&["the base's name"], tokens[0].as_ref()))
            .label("expected a name before this")
            .hint("a derived item is written `KIND NAME = BASE { ... }`")
            .at_eof(tokens[0].is_none());
        inp.emit(error.at(span));
        Ok(None)
    });
    let base = choice((missing_base, path(ctx).map(Some)));
    // What follows `KIND NAME`: `(base, body, missing `;`)`; base and body are both `None`
    // when neither could be read.
    let rest = choice((
        just(Token::Eq)
            .ignore_then(base)
            .then(choice((
                block
                    .clone()
                    .then_ignore(optional_semi.clone())
                    .map(|body| (Some(body), None)),
                alias_end.map(|missing| (None, missing)),
            )))
            .map(|(base, (body, missing))| (base, body, missing)),
        block
            .clone()
            .then_ignore(optional_semi)
            .map(|body| (None, Some(body), None)),
    ));
    let rest = rest.or(custom(|inp| {
        let tokens = peek3(inp);
        let span = next_span(inp);
        let error = Custom::new(expected_found(&["`=`", "`{`"], tokens[0].as_ref()))
            .hint("a definition needs a base or a block: `KIND NAME = BASE;` or `KIND NAME { ... }`")
            .at_eof(tokens[0].is_none());
        inp.emit(error.at(span));
        skip_until(inp, TO_SEMI);
        if inp.peek() == Some(Token::Semi) {
            inp.skip();
        }
        Ok((None, None, None))
    }));
    // `routine { ... }`: the name is missing; parse the rest to report its errors, keep nothing.
    let nameless = ident(ctx)
        .then_ignore(one_of([Token::LBrace, Token::Eq]).rewind())
        .validate(|kind, e, emitter| {
            let error = Custom::new(format!("expected a name after `{}`", kind.name))
                .hint(format!("write `{} NAME {{ ... }}`", kind.name));
            emitter.emit(error.at(e.span()));
        })
        .then(rest.clone())
        .to(None);
    let named =
        ident(ctx)
            .then(ident(ctx))
            .then(rest)
            .map_with(move |((kind, name), (base, body, missing)), e| {
                // After a missing base the missing `;` is an echo of the same mistake.
                if let (Some(error), Some(_)) = (missing, &base) {
                    let at = after(e.span());
                    e.emit(error.at(at));
                }
                if base.is_none() && body.is_none() {
                    return None;
                }
                Some(Item::Definition(Definition {
                    kind,
                    name,
                    base,
                    body,
                    span: ctx.span(e.span()),
                }))
            });
    choice((named, nameless))
}
