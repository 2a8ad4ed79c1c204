//! The first half of the parse stage: `.dig` text → tokens with byte spans. The token parser in
//! [`super::parser`] works on what this produces, so that grammar errors can name whole tokens
//! ("expected `,` or `}`, found `cm`") instead of single characters.
//!
//! The lexer is written by hand rather than with chumsky: the lexical grammar is regular and tiny,
//! and every error it can meet (a stray character, an unterminated string or block comment, an
//! out-of-range number, an unknown escape) wants its own message and span, which is simpler to
//! say directly than to coax out of a generic error type. It never fails: it reports a problem,
//! skips the offending bytes and keeps going, so the parser always gets a token stream.

use std::fmt;

use chumsky::span::SimpleSpan;

use crate::diag::Diagnostic;
use crate::source::{FileId, Span};

/// One token. Identifiers and numbers borrow their text from the source.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Token<'src> {
    Ident(&'src str),
    /// A number as written (`12`, `0.25`, `1e-3`); the lexer checked that it is a finite `f64`.
    Number(&'src str),
    /// A number the lexer already reported (out of range). The parser turns it into an error
    /// node without a second message.
    BadNumber(&'src str),
    /// A string literal with its escapes resolved.
    Str(String),
    Use,
    Let,
    As,
    Off,
    Pi,
    LBrace,
    RBrace,
    LParen,
    RParen,
    Comma,
    Colon,
    Semi,
    Eq,
    PathSep,
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Percent,
    Lt,
    Le,
    Gt,
    Ge,
}

impl Token<'_> {
    /// Punctuation and keywords as written.
    fn symbol(&self) -> Option<&'static str> {
        Some(match self {
            Token::Use => "use",
            Token::Let => "let",
            Token::As => "as",
            Token::Off => "off",
            Token::Pi => "pi",
            Token::LBrace => "{",
            Token::RBrace => "}",
            Token::LParen => "(",
            Token::RParen => ")",
            Token::Comma => ",",
            Token::Colon => ":",
            Token::Semi => ";",
            Token::Eq => "=",
            Token::PathSep => "::",
            Token::Plus => "+",
            Token::Minus => "-",
            Token::Star => "*",
            Token::Slash => "/",
            Token::Caret => "^",
            Token::Percent => "%",
            Token::Lt => "<",
            Token::Le => "<=",
            Token::Gt => ">",
            Token::Ge => ">=",
            Token::Ident(_) | Token::Number(_) | Token::BadNumber(_) | Token::Str(_) => return None,
        })
    }
}

/// The token as the user wrote it (long strings are shortened), for messages.
impl fmt::Display for Token<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Token::Ident(text) | Token::Number(text) | Token::BadNumber(text) => f.write_str(text),
            Token::Str(text) if text.chars().count() > 24 => {
                let head: String = text.chars().take(20).collect();
                write!(f, "\"{head}...\"")
            }
            Token::Str(text) => write!(f, "\"{text}\""),
            other => f.write_str(other.symbol().unwrap_or("?")),
        }
    }
}

/// What the lexer hands the parser.
pub(super) struct Lexed<'src> {
    pub tokens: Vec<(Token<'src>, SimpleSpan)>,
    pub errors: Vec<Diagnostic>,
    /// Set when a string or block comment ran to the end of the file: the parser's complaints
    /// about the missing end of file are then noise and are dropped.
    pub unterminated: bool,
}

/// Splits `text` into tokens. Never fails; problems are collected in [`Lexed::errors`].
pub(super) fn lex(file: FileId, text: &str) -> Lexed<'_> {
    let mut lexer = Lexer {
        file,
        text,
        bytes: text.as_bytes(),
        pos: 0,
        out: Lexed {
            tokens: Vec::with_capacity(text.len() / 4),
            errors: Vec::new(),
            unterminated: false,
        },
    };
    // A byte-order mark some editors write is not a stray character.
    if text.starts_with('\u{feff}') {
        lexer.pos = '\u{feff}'.len_utf8();
    }
    lexer.run();
    lexer.out
}

struct Lexer<'src> {
    file: FileId,
    text: &'src str,
    bytes: &'src [u8],
    pos: usize,
    out: Lexed<'src>,
}

impl<'src> Lexer<'src> {
    fn peek(&self, ahead: usize) -> u8 {
        self.bytes.get(self.pos + ahead).copied().unwrap_or(0)
    }

    fn span(&self, start: usize, end: usize) -> Span {
        Span::new(self.file, start..end)
    }

    fn push(&mut self, token: Token<'src>, start: usize) {
        self.out.tokens.push((token, SimpleSpan::from(start..self.pos)));
    }

    fn error(&self, start: usize, end: usize, message: impl Into<String>) -> Diagnostic {
        Diagnostic::error(self.span(start, end), message)
    }

    fn report(&mut self, diagnostic: Diagnostic) {
        self.out.errors.push(diagnostic);
    }

    fn run(&mut self) {
        while self.pos < self.bytes.len() {
            let start = self.pos;
            let byte = self.bytes[start];
            match byte {
                b' ' | b'\t' | b'\r' | b'\n' => self.pos += 1,
                b'/' if self.peek(1) == b'/' => self.line_comment(),
                b'/' if self.peek(1) == b'*' => self.block_comment(),
                b'a'..=b'z' | b'A'..=b'Z' | b'_' => self.ident(),
                b'0'..=b'9' => self.number(),
                b'"' => self.string(),
                _ => self.punctuation(),
            }
        }
    }

    fn line_comment(&mut self) {
        while self.pos < self.bytes.len() && self.bytes[self.pos] != b'\n' {
            self.pos += 1;
        }
    }

    /// `/* ... */`, not nested (a `/*` inside a comment is just text).
    fn block_comment(&mut self) {
        let start = self.pos;
        self.pos += 2;
        while self.pos < self.bytes.len() {
            if self.bytes[self.pos] == b'*' && self.peek(1) == b'/' {
                self.pos += 2;
                return;
            }
            self.pos += 1;
        }
        self.out.unterminated = true;
        let diagnostic = self
            .error(start, start + 2, "unterminated block comment")
            .with_label("this comment is never closed")
            .with_hint("close it with `*/`");
        self.report(diagnostic);
    }

    fn ident(&mut self) {
        let start = self.pos;
        while matches!(self.peek(0), b'a'..=b'z' | b'A'..=b'Z' | b'0'..=b'9' | b'_') {
            self.pos += 1;
        }
        let text = &self.text[start..self.pos];
        let token = match text {
            "use" => Token::Use,
            "let" => Token::Let,
            "as" => Token::As,
            "off" => Token::Off,
            "pi" => Token::Pi,
            _ => Token::Ident(text),
        };
        self.push(token, start);
    }

    /// `12`, `0.25`, `1e-3`, `2.5E+3`. A `.` or an exponent is taken only when digits follow, so
    /// `2e` lexes as `2` then the identifier `e` and the parser reports it as a unit.
    fn number(&mut self) {
        let start = self.pos;
        self.digits();
        if self.peek(0) == b'.' && self.peek(1).is_ascii_digit() {
            self.pos += 1;
            self.digits();
        }
        if matches!(self.peek(0), b'e' | b'E') {
            let sign = usize::from(matches!(self.peek(1), b'+' | b'-'));
            if self.peek(1 + sign).is_ascii_digit() {
                self.pos += 1 + sign;
                self.digits();
            }
        }
        let text = &self.text[start..self.pos];
        match text.parse::<f64>() {
            Ok(value) if value.is_finite() => self.push(Token::Number(text), start),
            _ => {
                let diagnostic = self
                    .error(start, self.pos, "number out of range")
                    .with_label("this does not fit a 64-bit float")
                    .with_hint("numbers must be below about 1.8e308");
                self.report(diagnostic);
                self.push(Token::BadNumber(text), start);
            }
        }
    }

    fn digits(&mut self) {
        while self.peek(0).is_ascii_digit() {
            self.pos += 1;
        }
    }

    /// `"..."` with `\"` and `\\` escapes. A string ends at the next unescaped `"`; it may span
    /// lines.
    fn string(&mut self) {
        let start = self.pos;
        self.pos += 1;
        let mut value = String::new();
        let mut chunk = self.pos;
        loop {
            match self.bytes.get(self.pos) {
                None => {
                    self.out.unterminated = true;
                    let diagnostic = self
                        .error(start, start + 1, "unterminated string")
                        .with_label("this string is never closed")
                        .with_hint("close it with `\"`");
                    self.report(diagnostic);
                    value.push_str(&self.text[chunk..]);
                    self.push(Token::Str(value), start);
                    return;
                }
                Some(b'"') => {
                    value.push_str(&self.text[chunk..self.pos]);
                    self.pos += 1;
                    self.push(Token::Str(value), start);
                    return;
                }
                Some(b'\\') => {
                    value.push_str(&self.text[chunk..self.pos]);
                    match self.bytes.get(self.pos + 1) {
                        Some(&escaped @ (b'"' | b'\\')) => {
                            value.push(char::from(escaped));
                            self.pos += 2;
                        }
                        _ => {
                            // Keep the backslash as written and say what is allowed.
                            let end = self.char_end(self.pos + 1);
                            let diagnostic = self
                                .error(self.pos, end, "unknown escape in string")
                                .with_hint("only `\\\"` and `\\\\` are escapes; write paths with `/`");
                            self.report(diagnostic);
                            value.push('\\');
                            self.pos += 1;
                        }
                    }
                    chunk = self.pos;
                }
                Some(_) => self.pos += 1,
            }
        }
    }

    /// The byte offset just after the character starting at `at` (or `at` at the end).
    fn char_end(&self, at: usize) -> usize {
        let mut end = (at + 1).min(self.bytes.len());
        while end < self.bytes.len() && !self.text.is_char_boundary(end) {
            end += 1;
        }
        end
    }

    fn punctuation(&mut self) {
        let start = self.pos;
        let two = (self.peek(0), self.peek(1));
        let (token, len) = match two {
            (b':', b':') => (Token::PathSep, 2),
            (b'<', b'=') => (Token::Le, 2),
            (b'>', b'=') => (Token::Ge, 2),
            (b'{', _) => (Token::LBrace, 1),
            (b'}', _) => (Token::RBrace, 1),
            (b'(', _) => (Token::LParen, 1),
            (b')', _) => (Token::RParen, 1),
            (b',', _) => (Token::Comma, 1),
            (b':', _) => (Token::Colon, 1),
            (b';', _) => (Token::Semi, 1),
            (b'=', _) => (Token::Eq, 1),
            (b'+', _) => (Token::Plus, 1),
            (b'-', _) => (Token::Minus, 1),
            (b'*', _) => (Token::Star, 1),
            (b'/', _) => (Token::Slash, 1),
            (b'^', _) => (Token::Caret, 1),
            (b'%', _) => (Token::Percent, 1),
            (b'<', _) => (Token::Lt, 1),
            (b'>', _) => (Token::Gt, 1),
            _ => return self.stray(),
        };
        self.pos += len;
        self.push(token, start);
    }

    /// Characters that start no token: one report for a run of them (`@@`, a pasted NUL run).
    fn stray(&mut self) {
        let start = self.pos;
        let mut end = self.char_end(start);
        while end < self.bytes.len() && is_stray(self.bytes[end]) {
            end = self.char_end(end);
        }
        let shown = self.text.get(start..end).unwrap_or("?");
        let what = if shown.chars().count() == 1 {
            "character"
        } else {
            "characters"
        };
        let message = if shown.chars().any(char::is_control) {
            format!("unexpected {what} {shown:?}")
        } else {
            format!("unexpected {what} `{shown}`")
        };
        let hint = match shown.chars().next() {
            Some('[' | ']') => Some("tuples are written `(a, b, c)`"),
            Some('\'') => Some("strings are written with double quotes: `\"...\"`"),
            Some('.') => Some("write numbers with digits on both sides of the point: `0.5`"),
            Some('#') => Some("comments start with `//`"),
            Some(c) if c.is_alphabetic() => Some("names use ASCII letters, digits and `_` only"),
            _ => None,
        };
        let mut diagnostic = self.error(start, end, message);
        if let Some(hint) = hint {
            diagnostic = diagnostic.with_hint(hint);
        }
        self.report(diagnostic);
        self.pos = end;
    }
}

/// True for a byte that cannot start a token or whitespace (non-ASCII lead and continuation
/// bytes included, so a run of accented letters is one report).
fn is_stray(byte: u8) -> bool {
    !(byte.is_ascii_alphanumeric() || b"_ \t\r\n\"{}(),:;=+-*/^%<>".contains(&byte))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(text: &str) -> Vec<Token<'_>> {
        let lexed = lex(FileId(0), text);
        assert!(lexed.errors.is_empty(), "{:?}", lexed.errors);
        lexed.tokens.into_iter().map(|(t, _)| t).collect()
    }

    /// The tokens as written, space-separated, with identifiers marked.
    fn shown(text: &str) -> String {
        let shown: Vec<String> = kinds(text)
            .iter()
            .map(|t| match t {
                Token::Ident(name) => format!("id:{name}"),
                Token::Number(n) => format!("num:{n}"),
                other => other.to_string(),
            })
            .collect();
        shown.join(" ")
    }

    #[test]
    fn numbers_idents_and_units() {
        assert_eq!(
            shown("2.5E+3 1e-3 0.25 12cm 2e"),
            "num:2.5E+3 num:1e-3 num:0.25 num:12 id:cm num:2 id:e"
        );
    }

    #[test]
    fn punctuation_and_keywords() {
        assert_eq!(
            shown("use a::b as c; <= >= < > = : ^ % off pi let {}()+-*/,"),
            "use id:a :: id:b as id:c ; <= >= < > = : ^ % off pi let { } ( ) + - * / ,"
        );
    }

    #[test]
    fn comments_are_skipped() {
        assert_eq!(shown("a // x { \n /* } \n */ b"), "id:a id:b");
    }

    #[test]
    fn strings_resolve_escapes() {
        assert_eq!(kinds(r#""a\"b\\c""#), vec![Token::Str("a\"b\\c".into())]);
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        assert_eq!(shown("\u{feff}a"), "id:a");
    }

    #[test]
    fn spans_are_byte_offsets() {
        let lexed = lex(FileId(0), "é x");
        assert_eq!(lexed.tokens[0].1, SimpleSpan::from(3..4));
        assert_eq!(lexed.errors[0].span.range(), 0..2);
    }

    #[test]
    fn lexical_errors() {
        let lexed = lex(FileId(0), "1e999 \"open");
        let messages: Vec<_> = lexed.errors.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(messages, ["number out of range", "unterminated string"]);
        assert!(lexed.unterminated);
        let lexed = lex(FileId(0), "a /* never closed");
        assert_eq!(lexed.errors[0].message, "unterminated block comment");
        let lexed = lex(FileId(0), "a \0 [");
        assert_eq!(lexed.errors.len(), 2);
        assert_eq!(lexed.tokens.len(), 1);
    }
}
