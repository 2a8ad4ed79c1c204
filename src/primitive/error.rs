//! What can go wrong with a user primitive, at load time (the checker: a parse error, a missing
//! function, a bad parameter declaration) or when the routine compiles (the script throws,
//! breaks a sandbox bound, returns the wrong shape or a non-finite number). Every error points
//! into the script — file, line and column — so the diagnostic shows the offending line.

use crate::diag::Diagnostic;
use crate::source::{FileId, Span};
use rhai::{EvalAltResult, Position};

/// A problem in a primitive's script, located in it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("primitive `{primitive}` ({location}): {message}")]
pub struct PrimitiveError {
    /// The part name the routine uses (`chop`), or the script's file name at load time.
    pub primitive: String,
    /// `file:line:col`, for messages printed without the source (e.g. in a sweep's CSV).
    pub location: String,
    /// Where in the script (the script's text is in the run's source map).
    pub span: Span,
    /// Lowercase where it is ours; rhai's own text otherwise ("Too many operations").
    pub message: String,
    /// What the label at the span says.
    pub label: String,
    pub hint: Option<String>,
}

impl PrimitiveError {
    /// The diagnostic at the script's line.
    pub fn to_diagnostic(&self) -> Diagnostic {
        let mut diag = Diagnostic::error(
            self.span,
            format!("primitive `{}`: {}", self.primitive, self.message),
        )
        .with_label(self.label.clone());
        if let Some(hint) = &self.hint {
            diag = diag.with_hint(hint.clone());
        }
        diag
    }
}

/// A script's text and where it lives, to turn rhai positions into spans.
#[derive(Debug, Clone, Copy)]
pub struct ScriptText<'a> {
    pub file: FileId,
    /// The file's name as diagnostics show it.
    pub name: &'a str,
    pub text: &'a str,
}

impl ScriptText<'_> {
    /// An error at a rhai position (line and column, 1-based; `NONE` is the file's start).
    pub fn error_at(
        &self,
        primitive: &str,
        position: Position,
        message: impl Into<String>,
    ) -> PrimitiveError {
        let span = self.span_at(position);
        self.error_in(primitive, span, message)
    }

    /// An error at a span of the script.
    pub fn error_in(&self, primitive: &str, span: Span, message: impl Into<String>) -> PrimitiveError {
        let (line, col) = line_col(self.text, span.start as usize);
        PrimitiveError {
            primitive: primitive.to_string(),
            location: format!("{}:{line}:{col}", self.name),
            span,
            message: message.into(),
            label: "here".into(),
            hint: None,
        }
    }

    /// A rhai error from running `function`: the innermost error (rhai wraps an error raised
    /// in a nested call in one `ErrorInFunctionCall` per level) at the deepest known position.
    /// A broken sandbox bound carries no position of its own (rhai moves it to the outermost
    /// call site), so it is reported at the function that was asked.
    pub fn eval_error(&self, primitive: &str, function: &str, error: &EvalAltResult) -> PrimitiveError {
        let mut inner = error;
        let mut position = error.position();
        while let EvalAltResult::ErrorInFunctionCall(_, _, nested, _) = inner {
            inner = nested;
            if !inner.position().is_none() {
                position = inner.position();
            }
        }
        // rhai's text ends in " (line 3, position 5)" when it knows the position: the span
        // shows that.
        let text = inner.to_string();
        let suffix = format!(" ({})", inner.position());
        let bare = text.strip_suffix(suffix.as_str()).unwrap_or(&text);
        let span = if position.is_none() {
            self.function_span(function)
        } else {
            self.span_at(position)
        };
        let mut err = self.error_in(primitive, span, bare);
        err.label = if position.is_none() {
            format!("a call of `{function}` fails")
        } else {
            "fails here".into()
        };
        err.hint = sandbox_hint(inner);
        err
    }

    /// The span of the word (or the one character) at a rhai position.
    pub fn span_at(&self, position: Position) -> Span {
        let (Some(line), Some(col)) = (position.line(), position.position()) else {
            return Span::new(self.file, 0..0);
        };
        let start = offset_of(self.text, line, col);
        let rest = &self.text[start..];
        let word: usize = rest
            .char_indices()
            .take_while(|(_, c)| c.is_alphanumeric() || *c == '_')
            .map(|(_, c)| c.len_utf8())
            .sum();
        let len = if word > 0 {
            word
        } else {
            rest.chars().next().map_or(0, char::len_utf8)
        };
        Span::new(self.file, start..start + len)
    }

    /// The span of `fn name` in the script, or its start if it has none.
    pub fn function_span(&self, name: &str) -> Span {
        let mut search = 0;
        while let Some(found) = self.text[search..].find("fn ") {
            let at = search + found;
            let after = self.text[at + 3..].trim_start();
            let name_start = self.text.len() - after.len();
            if after.starts_with(name)
                && !after[name.len()..].starts_with(|c: char| c.is_alphanumeric() || c == '_')
            {
                return Span::new(self.file, name_start..name_start + name.len());
            }
            search = at + 3;
        }
        Span::new(self.file, 0..0)
    }
}

fn sandbox_hint(error: &EvalAltResult) -> Option<String> {
    let limits = super::sandbox::LIMITS;
    match error {
        EvalAltResult::ErrorTooManyOperations(_) => Some(format!(
            "a primitive is asked once per 2 ms sample, and one call may take at most {} \
             operations: look for a loop that does not end, or one that ends but is too long to \
             run every sample",
            limits.operations
        )),
        EvalAltResult::ErrorStackOverflow(_) => Some(format!(
            "calls may nest at most {} deep; look for recursion without a base case",
            limits.call_depth
        )),
        EvalAltResult::ErrorDataTooLarge(..) => Some(format!(
            "strings may hold at most {} characters, arrays {} elements, maps {} entries",
            limits.string_size, limits.array_size, limits.map_size
        )),
        _ => None,
    }
}

/// 1-based line and character column of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// The byte offset of 1-based (line, character column), clamped to the text.
fn offset_of(text: &str, line: usize, col: usize) -> usize {
    let line_start = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum::<usize>();
    let rest = &text[line_start.min(text.len())..];
    let within = rest
        .char_indices()
        .nth(col.saturating_sub(1))
        .map_or(rest.len(), |(i, _)| i);
    line_start + within
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rhai_positions_become_spans_of_the_word() {
        let text = "fn params() { #{} }\nfn offset(t, phase, p) {\n  boom(1)\n}\n";
        let script = ScriptText {
            file: FileId(3),
            name: "x.rhai",
            text,
        };
        let span = script.span_at(Position::new(3, 3));
        assert_eq!(&text[span.range()], "boom");
        assert_eq!(&text[script.function_span("offset").range()], "offset");
        assert_eq!(&text[script.function_span("params").range()], "params");
        let err = script.error_at("x", Position::new(3, 3), "bad");
        assert_eq!(err.location, "x.rhai:3:3");
    }
}
