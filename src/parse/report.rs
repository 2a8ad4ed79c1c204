//! Parse errors → [`Diagnostic`]s. The grammar reports two kinds of error: chumsky's own
//! "expected … found …" ([`RichReason::ExpectedFound`]), worded here, and the parser's hand-made
//! ones ([`Custom`]: missing commas, unclosed braces, `=` for `:`), which already carry their
//! message and hints. Either way the technician reads one lowercase sentence naming what was
//! expected and what was found, in backticks, plus a hint where a common mistake is likely.

use std::fmt;

use chumsky::DefaultExpected;
use chumsky::error::{EmptyErr, Rich, RichPattern, RichReason};
use chumsky::label::LabelError;
use chumsky::span::SimpleSpan;

use super::lexer::Token;
use super::recover::TokenInput;
use crate::diag::Diagnostic;
use crate::source::{FileId, Span};

/// The parser's error type for reports: chumsky's [`Rich`] over tokens, with [`Custom`] messages.
pub(super) type Error<'t, 's> = Rich<'t, Token<'s>, SimpleSpan, Custom>;

/// The error type of the first pass: no content, only that the parse failed. Building and
/// merging rich errors for every alternative tried is most of a parse's cost, and a file is
/// almost always right; the rich pass runs only on a file whose quick pass failed.
pub(super) type Quick = EmptyErr;

/// What the grammar needs of its error type; implemented by [`Error`] and [`Quick`], so one
/// grammar serves both passes and they cannot disagree on what parses.
pub(super) trait GrammarError<'t, 's: 't, I: TokenInput<'t, 's>>:
    chumsky::error::Error<'t, I>
    + LabelError<'t, I, DefaultExpected<'t, Token<'s>>>
    + LabelError<'t, I, &'static str>
    + FromCustom
    + 't
{
}

impl<'t, 's: 't, I: TokenInput<'t, 's>, E> GrammarError<'t, 's, I> for E where
    E: chumsky::error::Error<'t, I>
        + LabelError<'t, I, DefaultExpected<'t, Token<'s>>>
        + LabelError<'t, I, &'static str>
        + FromCustom
        + 't
{
}

/// An error type a [`Custom`] message can become.
pub(super) trait FromCustom {
    fn from_custom(span: SimpleSpan, custom: Custom) -> Self;
}

impl FromCustom for Error<'_, '_> {
    fn from_custom(span: SimpleSpan, custom: Custom) -> Self {
        Rich::custom(span, custom)
    }
}

impl FromCustom for Quick {
    fn from_custom(_: SimpleSpan, _: Custom) -> Self {
        EmptyErr::default()
    }
}

/// A parser-made error: message, primary label and hints, as the [`Diagnostic`] will carry them.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Custom {
    pub message: String,
    pub label: String,
    pub hints: Vec<String>,
    /// The error was triggered by the end of the file (dropped when the lexer already reported
    /// an unterminated string or comment, which is the real cause).
    pub at_eof: bool,
}

impl Custom {
    pub(super) fn new(message: impl Into<String>) -> Self {
        Custom {
            message: message.into(),
            ..Custom::default()
        }
    }

    pub(super) fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hints.push(hint.into());
        self
    }

    pub(super) fn label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }

    pub(super) fn at_eof(mut self, at_eof: bool) -> Self {
        self.at_eof = at_eof;
        self
    }

    /// As a chumsky error at `span`.
    pub(super) fn at<E: FromCustom>(self, span: SimpleSpan) -> E {
        E::from_custom(span, self)
    }
}

impl fmt::Display for Custom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<String> for Custom {
    fn from(message: String) -> Self {
        Custom::new(message)
    }
}

impl From<&str> for Custom {
    fn from(message: &str) -> Self {
        Custom::new(message)
    }
}

/// What a token is called in a message: `` `cm` ``, or "end of file".
pub(super) fn describe(found: Option<&Token<'_>>) -> String {
    match found {
        Some(token) => format!("`{token}`"),
        None => "end of file".to_string(),
    }
}

/// "expected `,` or `}`, found `depth`".
pub(super) fn expected_found(expected: &[&str], found: Option<&Token<'_>>) -> String {
    format!("expected {}, found {}", join_or(expected), describe(found))
}

fn join_or<S: AsRef<str>>(items: &[S]) -> String {
    match items {
        [] => "something else".to_string(),
        [one] => one.as_ref().to_string(),
        [init @ .., last] => {
            let init: Vec<&str> = init.iter().map(AsRef::as_ref).collect();
            format!("{} or {}", init.join(", "), last.as_ref())
        }
    }
}

/// Labels the grammar gives to things that may continue an expression. They are noise when a
/// closing token is also expected: after `7 cm` in a block the user wants to hear "expected `,`
/// or `}`", not every operator that could have come next.
const CONTINUATIONS: [&str; 2] = ["an operator", "a unit"];

/// Tokens that can start a value; "a value" or "an expression" already says them.
fn starts_value(token: &Token<'_>) -> bool {
    matches!(
        token,
        Token::Minus
            | Token::LParen
            | Token::LBrace
            | Token::Off
            | Token::Pi
            | Token::Lt
            | Token::Le
            | Token::Gt
            | Token::Ge
            | Token::Ident(_)
            | Token::Number(_)
            | Token::Str(_)
    )
}

fn is_closer(token: &Token<'_>) -> bool {
    matches!(token, Token::Comma | Token::RBrace | Token::RParen | Token::Semi)
}

/// Converts one parse error. `lexer_cut_eof` is true when the lexer reported an unterminated
/// string or comment: errors about the end of the file are then consequences and are dropped.
pub(super) fn to_diagnostic(file: FileId, error: Error<'_, '_>, lexer_cut_eof: bool) -> Option<Diagnostic> {
    let span = Span::new(file, error.span().into_range());
    match error.into_reason() {
        RichReason::Custom(custom) => {
            if custom.at_eof && lexer_cut_eof {
                return None;
            }
            let mut diagnostic = Diagnostic::error(span, custom.message).with_label(custom.label);
            diagnostic.hints = custom.hints;
            Some(diagnostic)
        }
        RichReason::ExpectedFound { expected, found } => {
            if found.is_none() && lexer_cut_eof {
                return None;
            }
            let found = found.as_deref();
            Some(worded(span, &expected, found))
        }
    }
}

/// Words chumsky's expected set: closing tokens first, then the rest, continuations dropped
/// when a closer is expected, value-starting tokens folded into "a value" / "an expression".
fn worded(span: Span, expected: &[RichPattern<'_, Token<'_>>], found: Option<&Token<'_>>) -> Diagnostic {
    let has_closer = expected.iter().any(|p| match p {
        RichPattern::Token(t) => is_closer(t),
        RichPattern::EndOfInput => true,
        _ => false,
    });
    let has_value = expected
        .iter()
        .any(|p| matches!(p, RichPattern::Label(l) if l == "a value" || l == "an expression"));
    let mut tokens: Vec<(u8, String)> = Vec::new();
    for pattern in expected {
        let entry = match pattern {
            RichPattern::Token(token) if has_value && starts_value(token) => continue,
            // `::` may continue any name; noise next to a closer, like an operator.
            RichPattern::Token(token) if has_closer && **token == Token::PathSep => continue,
            RichPattern::Token(token) => (if is_closer(token) { 1 } else { 0 }, format!("`{}`", &**token)),
            RichPattern::Label(label) if has_closer && CONTINUATIONS.contains(&label.as_ref()) => continue,
            RichPattern::Label(label) => (0, label.to_string()),
            RichPattern::Identifier(name) => (0, format!("`{name}`")),
            RichPattern::EndOfInput => (2, "end of input".to_string()),
            RichPattern::Any => (0, "something".to_string()),
            _ => continue,
        };
        if !tokens.contains(&entry) {
            tokens.push(entry);
        }
    }
    // Stable: the grammar's own order within each rank.
    tokens.sort_by_key(|(rank, _)| *rank);
    let words: Vec<&str> = tokens.iter().map(|(_, w)| w.as_str()).collect();
    let message = format!("expected {}, found {}", join_or(&words), describe(found));
    let mut diagnostic = Diagnostic::error(span, message);
    let expects = |w: &str| words.contains(&w);
    if found == Some(&Token::Eq) && expects("`:`") {
        diagnostic = diagnostic.with_hint("fields are written `key: value`");
    } else if found.is_none() && expects("`}`") {
        diagnostic = diagnostic.with_hint("a `{` is never closed");
    } else if found.is_none() && expects("`)`") {
        diagnostic = diagnostic.with_hint("a `(` is never closed");
    } else if matches!(found, Some(Token::Ident(_) | Token::Number(_))) && expects("`,`") && expects("`)`") {
        diagnostic = diagnostic.with_hint("separate tuple elements with `,`");
    } else if expects("`)`") && !matches!(found, Some(Token::Comma | Token::RParen)) {
        diagnostic = diagnostic.with_hint("is a `)` missing?");
    }
    diagnostic
}
