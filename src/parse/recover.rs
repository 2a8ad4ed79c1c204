//! Error recovery for the token parser: lookahead tests and the skipping that lets one run
//! report several independent mistakes. The grammar in [`super::parser`] calls these at its
//! recovery points — the end of a field, of a `let`/`use`/alias, of a block, and the top level —
//! so that one bad field costs one field, and one bad item costs one item.
//!
//! They work on chumsky's [`InputRef`] (via [`chumsky::primitive::custom`]) rather than through
//! `skip_then_retry_until`, because each point needs a different stop set and its own message,
//! and because skipping must never run past the start of the next item even when braces are
//! unbalanced.

use chumsky::DefaultExpected;
use chumsky::input::{InputRef, ValueInput};
use chumsky::label::LabelError;
use chumsky::span::SimpleSpan;
use chumsky::util::MaybeRef;

use super::lexer::Token;
use super::report::{Custom, GrammarError, describe, expected_found};

/// The grammar's extra: its error type `E` (a [`GrammarError`]), nothing else.
pub(super) type Extra<E> = chumsky::extra::Err<E>;

/// The input the token parser runs on: lexer tokens with byte spans.
pub(super) trait TokenInput<'t, 's: 't>: ValueInput<'t, Token = Token<'s>, Span = SimpleSpan> {}
impl<'t, 's: 't, T: ValueInput<'t, Token = Token<'s>, Span = SimpleSpan>> TokenInput<'t, 's> for T {}

pub(super) type Input<'t, 'p, I, E> = InputRef<'t, 'p, I, Extra<E>>;

/// The next three tokens (`None` past the end), without consuming them.
pub(super) fn peek3<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    inp: &mut Input<'t, '_, I, E>,
) -> [Option<Token<'s>>; 3] {
    let start = inp.save();
    let out = [inp.next(), inp.next(), inp.next()];
    inp.rewind(start);
    out
}

/// The span of the next token (an empty span at the end of the input).
pub(super) fn next_span<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    inp: &mut Input<'t, '_, I, E>,
) -> SimpleSpan {
    let start = inp.save();
    let before = inp.cursor();
    let _ = inp.next();
    let span = inp.span_since(&before);
    inp.rewind(start);
    span
}

/// The error a lookahead returns when it does not match: an empty "expected" set naming the
/// token found, which merges harmlessly into the grammar's own errors at the same place (a
/// custom message would win the merge and hide them).
pub(super) fn no_match<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    inp: &mut Input<'t, '_, I, E>,
) -> E {
    let span = next_span(inp);
    let found = inp.peek().map(MaybeRef::Val);
    <E as LabelError<'t, I, DefaultExpected<'t, Token<'s>>>>::expected_found([], found, span)
}

/// `use`, `let`, or `KIND NAME =` / `KIND NAME {`: where an item surely starts. Recovery never
/// skips past one, so an unclosed brace costs at most the item it is in.
pub(super) fn is_item_start(tokens: &[Option<Token<'_>>; 3]) -> bool {
    matches!(
        tokens,
        [Some(Token::Use | Token::Let), _, _]
            | [
                Some(Token::Ident(_)),
                Some(Token::Ident(_)),
                Some(Token::Eq | Token::LBrace)
            ]
    )
}

/// `key:`, `key {` or `key =` (the last a mistake reported by the field parser).
pub(super) fn is_field_start(tokens: &[Option<Token<'_>>; 3]) -> bool {
    matches!(
        tokens,
        [
            Some(Token::Ident(_)),
            Some(Token::Colon | Token::LBrace | Token::Eq),
            _
        ]
    )
}

/// Tokens a value can start with.
pub(super) fn starts_value(token: Option<&Token<'_>>) -> bool {
    matches!(
        token,
        Some(
            Token::Number(_)
                | Token::BadNumber(_)
                | Token::Str(_)
                | Token::Ident(_)
                | Token::Minus
                | Token::LParen
                | Token::LBrace
                | Token::Pi
                | Token::Off
                | Token::Lt
                | Token::Le
                | Token::Gt
                | Token::Ge
        )
    )
}

/// Which closers end a skip (at nesting depth 0). The next item start and the end of input
/// always do.
#[derive(Clone, Copy)]
pub(super) struct Stops {
    pub comma: bool,
    pub semi: bool,
    pub rbrace: bool,
}

pub(super) const IN_BLOCK: Stops = Stops {
    comma: true,
    semi: true,
    rbrace: true,
};
pub(super) const TO_SEMI: Stops = Stops {
    comma: false,
    semi: true,
    rbrace: false,
};

/// Skips tokens, keeping track of `{}` and `()` nesting, up to (not including) a stop.
/// Returns the skipped span (empty when nothing was skipped).
pub(super) fn skip_until<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    inp: &mut Input<'t, '_, I, E>,
    stops: Stops,
) -> SimpleSpan {
    let before = inp.cursor();
    let (mut braces, mut parens) = (0usize, 0usize);
    loop {
        let tokens = peek3(inp);
        let Some(token) = &tokens[0] else { break };
        if is_item_start(&tokens) {
            break;
        }
        match token {
            Token::LBrace => {
                braces += 1;
                parens = 0;
            }
            Token::RBrace if braces == 0 && stops.rbrace => break,
            Token::RBrace => {
                braces = braces.saturating_sub(1);
                parens = 0;
            }
            Token::LParen => parens += 1,
            Token::RParen => parens = parens.saturating_sub(1),
            Token::Comma if braces == 0 && parens == 0 && stops.comma => break,
            Token::Semi if braces == 0 && stops.semi => break,
            _ => {}
        }
        inp.skip();
    }
    inp.span_since(&before)
}

/// Hints for a token that cannot follow a complete value.
fn junk_hint(tokens: &[Option<Token<'_>>; 3], in_block: bool) -> Option<String> {
    let closes = |token: &Option<Token<'_>>| {
        matches!(
            token,
            None | Some(Token::Comma | Token::RBrace | Token::Semi | Token::RParen)
        )
    };
    Some(String::from(match &tokens[0] {
        Some(Token::Star | Token::Slash) if closes(&tokens[1]) => "a unit name must follow, as in `cm/s`",
        Some(Token::Star | Token::Slash) => {
            "a unit ends its term: to multiply or divide a quantity, parenthesise it, as in `(10 cm) / (2 s)`"
        }
        Some(Token::Lt | Token::Le | Token::Gt | Token::Ge) => {
            "a comparison can only start a value, as in `peak_force: < 60 N`"
        }
        Some(Token::RParen) => "this `)` has no matching `(`",
        Some(Token::Caret) => "exponents belong to units, as in `m/s^2`",
        Some(Token::Eq) if in_block => "fields are written `key: value`",
        Some(Token::Ident(_)) if closes(&tokens[1]) => "join unit names with `*` or `/`, as in `N*m`",
        Some(Token::Colon) if in_block => "separate fields with `,`",
        _ => return None,
    }))
}

/// After a field's value: consumes the `,` (or a `;` used instead, with an error), reports a
/// missing `,` before the next field, or reports and skips whatever junk follows the value.
/// Never fails.
pub(super) fn field_end<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    inp: &mut Input<'t, '_, I, E>,
) {
    let tokens = peek3(inp);
    match &tokens[0] {
        Some(Token::Comma) => inp.skip(),
        Some(Token::RBrace) | None => {}
        Some(Token::Semi) => {
            let span = next_span(inp);
            let error = Custom::new(expected_found(&["`,`", "`}`"], tokens[0].as_ref()))
                .label("fields end with `,`")
                .hint("separate fields with `,`");
            inp.emit(error.at(span));
            inp.skip();
        }
        _ if is_item_start(&tokens) => {}
        _ if is_field_start(&tokens) => {
            let span = next_span(inp);
            let error = Custom::new(expected_found(&["`,`", "`}`"], tokens[0].as_ref()))
                .label("expected `,` before this field")
                .hint("separate fields with `,`");
            inp.emit(error.at(span));
        }
        found => {
            let span = next_span(inp);
            let mut error = Custom::new(expected_found(&["`,`", "`}`"], found.as_ref()));
            if let Some(hint) = junk_hint(&tokens, true) {
                error = error.hint(hint);
            }
            inp.emit(error.at(span));
            skip_until(inp, IN_BLOCK);
            if let Some(Token::Comma | Token::Semi) = inp.peek() {
                inp.skip();
            }
        }
    }
}

/// The `;` that ends a `let`, a `use` or an alias (`routine b = a;`). Junk before it is reported
/// and skipped to it. A missing `;` (the next item or the end of the file follows) is returned,
/// not emitted: the caller reports it just after the item's last token, where it belongs, as
/// rustc does.
pub(super) fn semicolon<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    inp: &mut Input<'t, '_, I, E>,
    what: &str,
) -> Option<Custom> {
    let tokens = peek3(inp);
    if tokens[0] == Some(Token::Semi) {
        inp.skip();
        return None;
    }
    let mut error = Custom::new(expected_found(&["`;`"], tokens[0].as_ref())).at_eof(tokens[0].is_none());
    if tokens[0].is_none() || is_item_start(&tokens) {
        return Some(
            error
                .label("expected `;` here")
                .hint(format!("end {what} with `;`")),
        );
    }
    let span = next_span(inp);
    match junk_hint(&tokens, false) {
        Some(hint) => error = error.hint(hint),
        None if matches!(tokens[0], Some(Token::Ident(_))) => {
            error = error.hint(format!("end {what} with `;`"))
        }
        None => {}
    }
    inp.emit(error.at(span));
    skip_until(inp, TO_SEMI);
    if inp.peek() == Some(Token::Semi) {
        inp.skip();
    }
    None
}

/// After a lone expression or value (the CLI's `parse_expr` / `parse_value`): anything but the
/// end of the input is reported and skipped.
pub(super) fn input_end<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    inp: &mut Input<'t, '_, I, E>,
) {
    let tokens = peek3(inp);
    if tokens[0].is_none() {
        return;
    }
    let span = next_span(inp);
    let mut error = Custom::new(expected_found(&["end of input"], tokens[0].as_ref()));
    if let Some(hint) = junk_hint(&tokens, false) {
        error = error.hint(hint);
    }
    inp.emit(error.at(span));
    while inp.next().is_some() {}
}

/// A token in a block where a field should start (`{ , a: 1 }`, `{ 7 cm }`): reported and
/// skipped to the next `,` (consumed), `}` or item. Fails, consuming nothing, at `}`, at the end
/// and at an item start, which is where the field loop stops.
pub(super) fn junk_field<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    inp: &mut Input<'t, '_, I, E>,
) -> Result<(), E> {
    let tokens = peek3(inp);
    let span = next_span(inp);
    if matches!(tokens[0], None | Some(Token::RBrace)) || is_item_start(&tokens) {
        return Err(no_match(inp));
    }
    let mut error = Custom::new(expected_found(&["a field", "`}`"], tokens[0].as_ref()));
    error = match &tokens[0] {
        Some(Token::Str(_)) => error.hint("field names are written without quotes: `depth: 7 cm`"),
        Some(Token::Off | Token::Pi | Token::Use | Token::Let | Token::As) => error.hint(format!(
            "{} is a keyword and cannot name a field",
            describe(tokens[0].as_ref())
        )),
        Some(Token::Comma) => error.hint("remove the extra `,`"),
        _ => error.hint("fields are written `key: value`"),
    };
    inp.emit(error.at(span));
    // Always make progress: the first token is junk whatever it is.
    if tokens[0] != Some(Token::Comma) {
        inp.skip();
        skip_until(inp, IN_BLOCK);
    }
    if let Some(Token::Comma | Token::Semi) = inp.peek() {
        inp.skip();
    }
    Ok(())
}

/// A token at the top level that starts no item: reported and skipped to the next item.
pub(super) fn junk_item<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    inp: &mut Input<'t, '_, I, E>,
) -> Result<(), E> {
    let tokens = peek3(inp);
    let span = next_span(inp);
    let Some(first) = &tokens[0] else {
        return Err(no_match(inp));
    };
    let error = Custom::new(format!("expected an item, found {}", describe(Some(first))));
    let error = match (first, &tokens[1]) {
        (Token::RBrace, _) => error.hint("this `}` has no matching `{`"),
        (Token::Ident(_), Some(Token::Colon)) => {
            error.hint("fields belong inside a block: `routine NAME { key: value }`")
        }
        _ => error.hint("items are `use PATH;`, `let NAME = VALUE;` or `KIND NAME [= BASE] { ... }`"),
    };
    inp.emit(error.at(span));
    // The junk is usually one misplaced line (`depth: 7 cm,` outside a block): skip to its end.
    inp.skip();
    skip_until(inp, IN_BLOCK);
    if let Some(Token::Comma | Token::Semi) = inp.peek() {
        inp.skip();
    }
    Ok(())
}

/// Recovery for a broken `( ... )`: skips to its matching `)`, counting parentheses, and fails
/// (consuming nothing) at a `{`, `}`, `;`, item start or the end of input, which mean the `)` is
/// missing. Iterative and allocation-free, unlike `nested_delimiters`, so deeply nested broken
/// parentheses cost linear time per level rather than a recursive re-parse.
pub(super) fn skip_parens<'t, 's: 't, I: TokenInput<'t, 's>, E: GrammarError<'t, 's, I>>(
    inp: &mut Input<'t, '_, I, E>,
) -> Result<SimpleSpan, E> {
    let start = inp.save();
    let before = inp.cursor();
    let mut depth = 0usize;
    loop {
        let tokens = peek3(inp);
        match &tokens[0] {
            Some(Token::LParen) => depth += 1,
            Some(Token::RParen) if depth > 0 => {
                depth -= 1;
                if depth == 0 {
                    inp.skip();
                    return Ok(inp.span_since(&before));
                }
            }
            _ if depth == 0 || is_item_start(&tokens) => {
                let error = no_match(inp);
                inp.rewind(start);
                return Err(error);
            }
            None | Some(Token::LBrace | Token::RBrace | Token::Semi) => {
                let error = no_match(inp);
                inp.rewind(start);
                return Err(error);
            }
            _ => {}
        }
        inp.skip();
    }
}
