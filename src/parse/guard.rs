//! A guard run between the lexer and the token parser: it bounds how deep the syntax tree can
//! get, so that neither the parser (which recurses on `(` and `{`) nor the later stages (which
//! recurse over the tree, and `Drop`, which does too) can overflow the stack on hostile input.
//! Real routines nest a handful of levels; the limits are far above that.

use chumsky::span::SimpleSpan;

use super::lexer::Token;
use crate::diag::Diagnostic;
use crate::source::{FileId, Span};

/// Most `(` and `{` open at once.
pub(super) const MAX_NESTING: usize = 512;

/// Most tokens in one expression (between `,`, `;`, `{` and `}` outside parentheses). A tree is
/// never deeper than its token count, so this bounds the depth of operator chains.
pub(super) const MAX_EXPRESSION_TOKENS: usize = 2000;

/// The first place where a limit is exceeded, as a diagnostic.
pub(super) fn check(file: FileId, tokens: &[(Token<'_>, SimpleSpan)]) -> Option<Diagnostic> {
    let mut depth = 0usize;
    let mut parens = 0usize;
    let mut run = 0usize;
    for (token, span) in tokens {
        let span = Span::new(file, span.into_range());
        match token {
            Token::LParen | Token::LBrace => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(
                        Diagnostic::error(span, "nesting too deep")
                            .with_label(format!("more than {MAX_NESTING} `(` and `{{` are open here"))
                            .with_hint("split the value with `let` bindings"),
                    );
                }
            }
            Token::RParen | Token::RBrace => depth = depth.saturating_sub(1),
            _ => {}
        }
        match token {
            Token::LBrace | Token::RBrace | Token::Semi => {
                run = 0;
                parens = 0;
            }
            Token::Comma if parens == 0 => run = 0,
            Token::LParen => parens += 1,
            Token::RParen => parens = parens.saturating_sub(1),
            _ => {}
        }
        run += 1;
        if run > MAX_EXPRESSION_TOKENS {
            return Some(
                Diagnostic::error(span, "expression too long")
                    .with_label(format!(
                        "more than {MAX_EXPRESSION_TOKENS} tokens in one expression"
                    ))
                    .with_hint("split the value with `let` bindings"),
            );
        }
    }
    None
}
