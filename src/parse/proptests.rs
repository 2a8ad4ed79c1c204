//! Property tests of the parse stage: it never panics, its spans stay inside the text, its
//! quick pass accepts what its rich pass accepts, and printing an expression and parsing it
//! back gives the same tree.

use proptest::prelude::*;

use super::ast::*;
use super::tests::{LANGUAGE_EXAMPLE, shape, sx};
use super::{expr_to_string, parse_expr, parse_file, parse_file_both_passes, parse_value};
use crate::source::FileId;
use crate::source::Span;

const F: FileId = FileId(0);

/// Every span a diagnostic or the tree carries lies inside the text, on character boundaries.
fn check_spans(text: &str) {
    let (file, diagnostics) = parse_file(F, text);
    let check = |span: Span| check_span(text, span);
    for diagnostic in &diagnostics {
        check(diagnostic.span);
        assert!(!diagnostic.message.is_empty());
    }
    for item in &file.items {
        match item {
            Item::Use(u) => check(u.span),
            Item::Let(l) => {
                check(l.span);
                check_expr(text, &l.value);
            }
            Item::Definition(d) => {
                check(d.span);
                if let Some(body) = &d.body {
                    check_block(text, body);
                }
            }
        }
    }
    if let Ok(value) = parse_value(F, text) {
        check_value(text, &value);
    }
}

fn check_span(text: &str, span: Span) {
    let range = span.range();
    assert!(
        range.start <= range.end && range.end <= text.len(),
        "{range:?} in {}",
        text.len()
    );
    assert!(text.is_char_boundary(range.start) && text.is_char_boundary(range.end));
}

fn check_block(text: &str, block: &Block) {
    check_span(text, block.span);
    for field in &block.fields {
        check_span(text, field.span);
        check_span(text, field.key.span);
        check_value(text, &field.value);
    }
}

fn check_value(text: &str, value: &Value) {
    check_span(text, value.span());
    match value {
        Value::Block(block) | Value::Derived { body: block, .. } => check_block(text, block),
        Value::Expr(expr) | Value::Compare { value: expr, .. } => check_expr(text, expr),
        Value::Off(_) | Value::Error(_) => {}
    }
}

fn check_expr(text: &str, expr: &Expr) {
    check_span(text, expr.span);
    match &expr.kind {
        ExprKind::Neg(operand) => check_expr(text, operand),
        ExprKind::Binary(_, lhs, rhs) => {
            check_expr(text, lhs);
            check_expr(text, rhs);
        }
        ExprKind::Quantity(term, unit) => {
            check_expr(text, term);
            check_span(text, unit.span);
            unit.atoms.iter().for_each(|atom| check_span(text, atom.span));
        }
        ExprKind::Tuple(items) => items.iter().for_each(|item| check_expr(text, item)),
        ExprKind::Name(path) => path.segments.iter().for_each(|s| check_span(text, s.span)),
        ExprKind::Number(_) | ExprKind::Pi | ExprKind::Str(_) | ExprKind::Error => {}
    }
}

const TOKENS: &[&str] = &[
    "{",
    "}",
    "(",
    ")",
    ",",
    ":",
    ";",
    "=",
    "::",
    "+",
    "-",
    "*",
    "/",
    "^",
    "%",
    "<",
    "<=",
    ">",
    ">=",
    "use",
    "let",
    "as",
    "off",
    "pi",
    "routine",
    "controller",
    "x",
    "cm",
    "N",
    "s",
    "1",
    "2.5",
    "1e-3",
    "1e999",
    "\"s\"",
    "\"",
    "\n",
    "/*",
    "*/",
    "//",
    "é",
    "\0",
    "[",
];

fn token_soup() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(TOKENS), 0..120).prop_map(|tokens| tokens.join(" "))
}

/// The full example with a few bytes replaced: near-valid input, where recovery does its work.
fn mutated_example() -> impl Strategy<Value = String> {
    prop::collection::vec((0..LANGUAGE_EXAMPLE.len(), prop::sample::select(TOKENS)), 1..6).prop_map(|edits| {
        let mut text = LANGUAGE_EXAMPLE.to_string();
        for (at, token) in edits {
            let mut at = at.min(text.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            let end = text[at..]
                .char_indices()
                .nth(1)
                .map_or(text.len(), |(i, _)| at + i);
            text.replace_range(at..end, token);
        }
        text
    })
}

const NAMES: &[&str] = &["x", "depth", "a_b", "cm", "std::x", "N2"];
const UNITS: &[&str] = &["m", "cm", "s", "N", "rad", "deg", "kg", "Hz", "%"];

fn unit() -> impl Strategy<Value = Unit> {
    prop::collection::vec((prop::sample::select(UNITS), -3i32..=3), 1..4).prop_map(|atoms| Unit {
        atoms: atoms
            .into_iter()
            .map(|(name, exponent)| UnitAtom {
                name: name.to_string(),
                exponent,
                span: Span::default(),
            })
            .collect(),
        span: Span::default(),
    })
}

fn node(kind: ExprKind) -> Expr {
    Expr {
        kind,
        span: Span::default(),
    }
}

fn path(text: &str) -> Path {
    Path {
        segments: text
            .split("::")
            .map(|name| Ident {
                name: name.to_string(),
                span: Span::default(),
            })
            .collect(),
        span: Span::default(),
    }
}

/// Random expression trees of the shapes the parser produces (no negative literals: `-2` is
/// `Neg(2)`).
fn tree() -> impl Strategy<Value = Expr> {
    let leaf = prop_oneof![
        (0u32..1000).prop_map(|n| node(ExprKind::Number(f64::from(n)))),
        (0.0..1e6f64).prop_map(|v| node(ExprKind::Number(v))),
        prop::sample::select(&[1e-9, 2.5e20, 1e300][..]).prop_map(|v| node(ExprKind::Number(v))),
        Just(node(ExprKind::Pi)),
        prop::sample::select(NAMES).prop_map(|name| node(ExprKind::Name(path(name)))),
        "[a-z\"\\\\ ]{0,6}".prop_map(|text| node(ExprKind::Str(text))),
    ];
    leaf.prop_recursive(5, 48, 4, |inner| {
        let op = prop::sample::select(&[BinaryOp::Add, BinaryOp::Sub, BinaryOp::Mul, BinaryOp::Div][..]);
        prop_oneof![
            inner.clone().prop_map(|e| node(ExprKind::Neg(Box::new(e)))),
            (op, inner.clone(), inner.clone()).prop_map(|(op, l, r)| node(ExprKind::Binary(
                op,
                Box::new(l),
                Box::new(r)
            ))),
            (inner.clone(), unit()).prop_map(|(e, u)| node(ExprKind::Quantity(Box::new(e), u))),
            prop::collection::vec(inner, 1..4).prop_map(|items| node(ExprKind::Tuple(items))),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn never_panics_on_arbitrary_text(text in any::<String>()) {
        check_spans(&text);
        let _ = parse_expr(F, &text);
        let _ = parse_value(F, &text);
    }

    #[test]
    fn never_panics_on_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        check_spans(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn never_panics_on_token_soup(text in token_soup()) {
        check_spans(&text);
        let _ = parse_expr(F, &text);
        let _ = parse_value(F, &text);
    }

    #[test]
    fn never_panics_on_a_damaged_example(text in mutated_example()) {
        check_spans(&text);
    }

    /// The quick pass (no error content) decides whether the rich pass runs, so it must accept
    /// exactly the files the rich pass accepts, with the same tree.
    #[test]
    fn the_quick_pass_accepts_what_the_rich_pass_accepts(text in prop_oneof![mutated_example(), token_soup()]) {
        let [(quick_clean, quick), (rich_clean, rich)] = parse_file_both_passes(F, &text);
        prop_assert_eq!(quick_clean, rich_clean, "{}", text);
        if rich_clean {
            prop_assert_eq!(quick, rich);
        }
    }

    #[test]
    fn printing_then_parsing_gives_the_same_tree(expr in tree()) {
        let printed = expr_to_string(&expr);
        let parsed = parse_expr(F, &printed).map_err(|d| TestCaseError::fail(format!("{printed}: {d:?}")))?;
        prop_assert_eq!(sx(&parsed), sx(&expr), "{}", printed);
        prop_assert_eq!(shape(&parsed.kind), shape(&expr.kind), "{}", printed);
        prop_assert_eq!(expr_to_string(&parsed), printed);
    }
}
