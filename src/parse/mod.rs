//! The parse stage, first in the pipeline: `.dig` text → syntax tree ([`ast`]). It knows the
//! grammar only — no units, no names, no ranges; the checker gives the tree its meaning.
//!
//! Three steps: a hand-written lexer (`lexer.rs`) turns text into tokens with byte spans, a
//! guard (`guard.rs`) bounds nesting and expression length, and a chumsky parser over the tokens
//! (`parser.rs`, `expr.rs`) builds the tree. Parsing never stops at the first mistake: it
//! recovers (`parser.rs` lists where) and returns a partial tree together with every error, so
//! a technician sees all of a file's typos in one run. The grammar is generic over its error
//! type and runs twice only on a file with a mistake: first with an error type that keeps
//! nothing (most files parse, and building a rich error for every alternative tried was most
//! of a parse's cost), then with chumsky's rich errors to word the report (`report.rs`).

pub mod ast;
mod expr;
mod guard;
mod lexer;
mod parser;
mod print;
#[cfg(test)]
mod proptests;
mod recover;
mod report;
#[cfg(test)]
mod tests;

/// Runs `$grammar` with the error type `$error` over `$lexed` tokens: chumsky's
/// `(Option<output>, Vec<error>)`. A macro, not a function: the grammar functions are generic
/// over their token input, and the concrete input (a slice of the lexer's output mapped by a
/// closure) has a type that cannot be written in a signature.
macro_rules! run_grammar {
    ($($grammar:ident)::+, $error:ty, $file:expr, $text:expr, $lexed:expr) => {{
        let eoi = SimpleSpan::from($text.len()..$text.len());
        let input = $lexed.tokens.as_slice().map(eoi, |(token, span)| (token, span));
        $($grammar)::+::<_, $error>(Ctx { file: $file }).parse(input).into_output_errors()
    }};
}

/// Lexes `$text`, guards it, runs `$grammar` over the tokens and gathers the diagnostics of all
/// three in source order: `(Option<output>, Vec<Diagnostic>)`. The grammar runs first with the
/// [`Quick`](report::Quick) error type, which keeps nothing; only if that pass fails does it
/// run again with rich errors to word the report. Both passes are one grammar, so a file the
/// quick pass accepts is one the rich pass accepts, with the same tree (a property test checks
/// it on damaged files).
macro_rules! parse_with {
    ($($grammar:ident)::+, $file:expr, $text:expr) => {{
        let (file, text): (FileId, &str) = ($file, $text);
        let lexed = lexer::lex(file, text);
        let mut diagnostics = lexed.errors;
        match guard::check(file, &lexed.tokens) {
            Some(problem) => {
                diagnostics.push(problem);
                (None, tidy(diagnostics))
            }
            None => match run_grammar!($($grammar)::+, report::Quick, file, text, lexed) {
                (Some(output), errors) if errors.is_empty() => (Some(output), tidy(diagnostics)),
                _ => {
                    let (output, errors) = run_grammar!($($grammar)::+, report::Error, file, text, lexed);
                    diagnostics.extend(
                        errors
                            .into_iter()
                            .filter_map(|error| report::to_diagnostic(file, error, lexed.unterminated)),
                    );
                    (output, tidy(diagnostics))
                }
            },
        }
    }};
}

use chumsky::input::Input as _;
use chumsky::prelude::*;

use crate::diag::Diagnostic;
use crate::source::FileId;
use parser::Ctx;
pub use print::{expr_to_string, unit_to_string};

/// Parses a whole file. Always returns a (possibly partial) tree plus every syntax error found;
/// recovery means several independent errors are reported in one run.
pub fn parse_file(file: FileId, text: &str) -> (ast::File, Vec<Diagnostic>) {
    let (items, diagnostics) = parse_with!(parser::file, file, text);
    let file = ast::File {
        items: items.unwrap_or_default(),
    };
    (file, diagnostics)
}

/// Parses one expression (the CLI calls this on strings like `pi/8 rad`, `600 N/m`, `0.5`).
/// Errors if anything but whitespace follows.
pub fn parse_expr(file: FileId, text: &str) -> Result<ast::Expr, Vec<Diagnostic>> {
    match parse_with!(parser::lone_expr, file, text) {
        (Some(expr), diagnostics) if diagnostics.is_empty() => Ok(expr),
        (_, diagnostics) => Err(diagnostics),
    }
}

/// Parses one field value (what may stand after `key:`), for CLI overrides like
/// `--set swivel=off`.
pub fn parse_value(file: FileId, text: &str) -> Result<ast::Value, Vec<Diagnostic>> {
    match parse_with!(parser::lone_value, file, text) {
        (Some(value), diagnostics) if diagnostics.is_empty() => Ok(value),
        (_, diagnostics) => Err(diagnostics),
    }
}

/// Both passes of a file on their own, for the test that they agree: whether each found no
/// error, and each one's tree.
#[cfg(test)]
fn parse_file_both_passes(file: FileId, text: &str) -> [(bool, Option<Vec<ast::Item>>); 2] {
    let lexed = lexer::lex(file, text);
    if guard::check(file, &lexed.tokens).is_some() {
        return [(false, None), (false, None)];
    }
    let (quick, quick_errors) = run_grammar!(parser::file, report::Quick, file, text, lexed);
    let (rich, rich_errors) = run_grammar!(parser::file, report::Error, file, text, lexed);
    [(quick_errors.is_empty(), quick), (rich_errors.is_empty(), rich)]
}

/// Sorts diagnostics into source order and keeps one per position: when two recovery points
/// trip over the same token, the first (innermost) report names the cause and the second is an
/// echo ("expected a name" then "expected `;`" for `controller c =` at the end of a line).
fn tidy(mut diagnostics: Vec<Diagnostic>) -> Vec<Diagnostic> {
    diagnostics.sort_by_key(|d| d.span.start);
    diagnostics.dedup_by(|later, first| later.span.start == first.span.start);
    diagnostics
}
