//! Tests of the parse stage: the full example, unit attachment, the item and block forms, and
//! error recovery as a technician would meet it. Property tests are in `proptests.rs`.

use super::ast::*;
use super::*;

const F: FileId = FileId(0);

/// A compact, span-free picture of an expression: `(q (/ (* 3 pi) 16) [rad])`.
pub(super) fn sx(expr: &Expr) -> String {
    match &expr.kind {
        ExprKind::Number(value) => format!("{value}"),
        ExprKind::Pi => "pi".into(),
        ExprKind::Name(path) => path.text(),
        ExprKind::Str(text) => format!("{text:?}"),
        ExprKind::Neg(operand) => format!("(neg {})", sx(operand)),
        ExprKind::Binary(op, lhs, rhs) => {
            let op = match op {
                BinaryOp::Add => "+",
                BinaryOp::Sub => "-",
                BinaryOp::Mul => "*",
                BinaryOp::Div => "/",
            };
            format!("({op} {} {})", sx(lhs), sx(rhs))
        }
        ExprKind::Quantity(term, unit) => {
            let atoms: Vec<String> = unit
                .atoms
                .iter()
                .map(|a| {
                    if a.exponent == 1 {
                        a.name.clone()
                    } else {
                        format!("{}^{}", a.name, a.exponent)
                    }
                })
                .collect();
            format!("(q {} [{}])", sx(term), atoms.join(" "))
        }
        ExprKind::Tuple(items) => {
            let items: Vec<String> = items.iter().map(sx).collect();
            format!("(tuple {})", items.join(" "))
        }
        ExprKind::Error => "error".into(),
    }
}

/// The expression's picture; panics (it is a test) if it does not parse cleanly.
fn ex(text: &str) -> String {
    match parse_expr(F, text) {
        Ok(expr) => sx(&expr),
        Err(diagnostics) => panic!("{text:?}: {diagnostics:#?}"),
    }
}

/// `Debug` of a tree with every span's offsets blanked, for comparing trees from different text.
pub(super) fn shape(tree: &impl std::fmt::Debug) -> String {
    let text = format!("{tree:?}");
    let mut out = String::with_capacity(text.len());
    let mut rest = text.as_str();
    while let Some(at) = rest.find(|c: char| c.is_ascii_digit()) {
        let (head, tail) = rest.split_at(at);
        out.push_str(head);
        let digits = tail.find(|c: char| !c.is_ascii_digit()).unwrap_or(tail.len());
        if head.ends_with("start: ") || head.ends_with("end: ") {
            out.push('_');
        } else {
            out.push_str(&tail[..digits]);
        }
        rest = &tail[digits..];
    }
    out.push_str(rest);
    out
}

fn clean(text: &str) -> File {
    let (file, diagnostics) = parse_file(F, text);
    assert!(diagnostics.is_empty(), "{text}\n{diagnostics:#?}");
    file
}

fn errors(text: &str) -> Vec<Diagnostic> {
    parse_file(F, text).1
}

fn definition<'a>(file: &'a File, name: &str) -> &'a Definition {
    file.items
        .iter()
        .find_map(|item| match item {
            Item::Definition(d) if d.name.name == name => Some(d),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no definition `{name}` in {file:#?}"))
}

fn field<'a>(block: &'a Block, key: &str) -> &'a Value {
    block
        .fields
        .iter()
        .find(|f| f.key.name == key)
        .map(|f| &f.value)
        .unwrap_or_else(|| panic!("no field `{key}` in {block:#?}"))
}

fn block_of(value: &Value) -> &Block {
    match value {
        Value::Block(block) | Value::Derived { body: block, .. } => block,
        other => panic!("not a block: {other:?}"),
    }
}

fn expr_of(value: &Value) -> String {
    match value {
        Value::Expr(expr) => sx(expr),
        other => panic!("not an expression: {other:?}"),
    }
}

pub(super) const LANGUAGE_EXAMPLE: &str = r#"
use std::controllers::raic_paper;      // `std::` = the stdlib embedded in the binary
use "primitives/wiggle.rhai" as wiggle; // a path: relative to this file; a Rhai primitive, §4.6

let depth = 7 cm;

controller stiff = raic {               // a named parameter block; `impedance { ... }` likewise
    stiffness: { linear: 750 N/m, angular: 80 N*m/rad },
    damping:   { linear: 320 N*s/m, angular: 12 N*m*s/rad },
    limits:    { force: 60 N, torque: 10 N*m },
    feedforward: { cutoff: 25 %, band: 50 % },   // c_i and 1/s_i as fractions of the limit
    feedback:    { cutoff: 0 %,  band: 25 % },
}

controller softer = stiff { stiffness: { linear: 600 N/m } };   // derive with overrides

routine slate_best {
    start     { at: (0.62 m, 0.0 m, -0.10 m), heading: 180 deg },
    penetrate { attack: 150 deg, depth: depth, speed: 2 cm/s },
    drag      { length: 25 cm, speed: 4 cm/s },
    scoop     { close: 30 deg, lift: 10 cm, rate: 30 deg/s, speed: 4 cm/s },
    swivel    { amplitude: 3*pi/16 rad, frequency: pi rad/s },
    dive      { curve: 1.0 },
    controller: stiff,
}

routine slate_pds = slate_best { swivel: off, dive: off };      // derive a routine

test slate_best_holds {
    routine: slate_best,
    terrain: slate,
    controller: raic_paper,          // optional: the routine's own by default
    trials: 6, seed: 1,
    expect: {
        pstop_rate: <= 10 %,         // share of trials that P-stopped
        completion: >= 95 %,         // mean over trials
        volume: >= 40 cm^3,          // mean over trials
        peak_force: < 60 N,          // largest over trials (norm of the force)
    },
}
"#;

#[test]
fn spec_example_parses_into_the_expected_shape() {
    let file = clean(LANGUAGE_EXAMPLE);
    assert_eq!(file.items.len(), 8);
    let Item::Use(raic) = &file.items[0] else {
        panic!("{:?}", file.items[0])
    };
    assert!(matches!(&raic.target, UseTarget::Path(p) if p.text() == "std::controllers::raic_paper"));
    assert_eq!(raic.alias, None);
    let Item::Use(wiggle) = &file.items[1] else {
        panic!()
    };
    assert!(matches!(&wiggle.target, UseTarget::File { path, .. } if path == "primitives/wiggle.rhai"));
    assert_eq!(wiggle.alias.as_ref().map(|a| a.name.as_str()), Some("wiggle"));
    let Item::Let(depth) = &file.items[2] else {
        panic!()
    };
    assert_eq!(
        (depth.name.name.as_str(), sx(&depth.value).as_str()),
        ("depth", "(q 7 [cm])")
    );

    let stiff = definition(&file, "stiff");
    assert_eq!(stiff.kind.name, "controller");
    assert_eq!(stiff.base.as_ref().map(Path::text).as_deref(), Some("raic"));
    let body = stiff.body.as_ref().unwrap();
    let keys: Vec<&str> = body.fields.iter().map(|f| f.key.name.as_str()).collect();
    assert_eq!(
        keys,
        ["stiffness", "damping", "limits", "feedforward", "feedback"]
    );
    let damping = block_of(field(body, "damping"));
    assert_eq!(expr_of(field(damping, "angular")), "(q 12 [N m s rad^-1])");
    assert_eq!(
        expr_of(field(block_of(field(body, "feedforward")), "cutoff")),
        "(q 25 [%])"
    );

    let softer = definition(&file, "softer");
    let stiffness = block_of(field(softer.body.as_ref().unwrap(), "stiffness"));
    assert_eq!(expr_of(field(stiffness, "linear")), "(q 600 [N m^-1])");

    let best = definition(&file, "slate_best");
    assert_eq!(best.base, None);
    let body = best.body.as_ref().unwrap();
    assert_eq!(body.fields.len(), 7);
    let start = block_of(field(body, "start"));
    assert_eq!(
        expr_of(field(start, "at")),
        "(tuple (q 0.62 [m]) (q 0 [m]) (q (neg 0.1) [m]))"
    );
    assert_eq!(
        expr_of(field(block_of(field(body, "penetrate")), "depth")),
        "depth"
    );
    let swivel = block_of(field(body, "swivel"));
    assert_eq!(expr_of(field(swivel, "amplitude")), "(q (/ (* 3 pi) 16) [rad])");
    assert_eq!(expr_of(field(swivel, "frequency")), "(q pi [rad s^-1])");
    assert_eq!(expr_of(field(body, "controller")), "stiff");

    let pds = definition(&file, "slate_pds");
    let body = pds.body.as_ref().unwrap();
    assert!(matches!(field(body, "swivel"), Value::Off(_)));
    assert!(matches!(field(body, "dive"), Value::Off(_)));

    let test = definition(&file, "slate_best_holds");
    assert_eq!(test.kind.name, "test");
    let expect = block_of(field(test.body.as_ref().unwrap(), "expect"));
    let Value::Compare { op, value, .. } = field(expect, "pstop_rate") else {
        panic!()
    };
    assert_eq!((*op, sx(value).as_str()), (CompareOp::LessEqual, "(q 10 [%])"));
    let Value::Compare { op, value, .. } = field(expect, "volume") else {
        panic!()
    };
    assert_eq!(
        (*op, sx(value).as_str()),
        (CompareOp::GreaterEqual, "(q 40 [cm^3])")
    );
    let Value::Compare { op, .. } = field(expect, "peak_force") else {
        panic!()
    };
    assert_eq!(*op, CompareOp::Less);
}

#[test]
fn spans_are_byte_offsets_into_the_text() {
    let text = "let é_not_allowed = 1;\nlet depth = 7 cm;";
    let (file, diagnostics) = parse_file(FileId(3), text);
    assert_eq!(diagnostics.len(), 1);
    let Some(Item::Let(depth)) = file.items.last() else {
        panic!("{file:?}")
    };
    assert_eq!(depth.span.file, FileId(3));
    assert_eq!(&text[depth.span.range()], "let depth = 7 cm;");
    assert_eq!(&text[depth.value.span.range()], "7 cm");
    let ExprKind::Quantity(_, unit) = &depth.value.kind else {
        panic!()
    };
    assert_eq!(&text[unit.span.range()], "cm");
}

#[test]
fn units_attach_to_the_whole_product() {
    assert_eq!(ex("3*pi/16 rad"), "(q (/ (* 3 pi) 16) [rad])");
    assert_eq!(ex("depth + 2 cm"), "(+ depth (q 2 [cm]))");
    assert_eq!(ex("-3 cm"), "(q (neg 3) [cm])");
    assert_eq!(ex("(10 cm) / (2 s)"), "(/ (q 10 [cm]) (q 2 [s]))");
    assert_eq!(ex("7 cms"), "(q 7 [cms])");
    assert_eq!(ex("12 N*m*s/rad"), "(q 12 [N m s rad^-1])");
    assert_eq!(ex("9.81 m/s^2"), "(q 9.81 [m s^-2])");
    assert_eq!(ex("1000 kg/m^3"), "(q 1000 [kg m^-3])");
    assert_eq!(ex("2 m^-1"), "(q 2 [m^-1])");
    assert_eq!(ex("25 %"), "(q 25 [%])");
    assert_eq!(ex("2cm"), "(q 2 [cm])");
    assert_eq!(ex("1 - 2 - 3"), "(- (- 1 2) 3)");
    assert_eq!(ex("8 / 4 / 2"), "(/ (/ 8 4) 2)");
    assert_eq!(ex("1 + 2*3"), "(+ 1 (* 2 3))");
    assert_eq!(ex("- -x"), "(neg (neg x))");
    assert_eq!(ex("std::cell::lab"), "std::cell::lab");
    assert_eq!(ex("\"a\\\"b\""), "\"a\\\"b\"");
    assert_eq!(ex("2.5E+3 + 1e-3"), "(+ 2500 0.001)");
    assert_eq!(ex("(1, 2,)"), "(tuple 1 2)");
    assert_eq!(ex("(1,)"), "(tuple 1)");
    assert_eq!(ex(" ((0.5)) "), "0.5");
}

#[test]
fn cli_strings_parse_as_expressions_and_values() {
    assert_eq!(ex("pi/8 rad"), "(q (/ pi 8) [rad])");
    assert_eq!(ex("600 N/m"), "(q 600 [N m^-1])");
    assert_eq!(ex("0.5"), "0.5");
    assert!(matches!(parse_value(F, "off"), Ok(Value::Off(_))));
    assert!(matches!(
        parse_value(F, "<= 10 %"),
        Ok(Value::Compare {
            op: CompareOp::LessEqual,
            ..
        })
    ));
    let Ok(Value::Derived { base, body, .. }) = parse_value(F, "stiff { stiffness: { linear: 600 N/m } }")
    else {
        panic!()
    };
    assert_eq!((base.text(), body.fields.len()), ("stiff".to_string(), 1));
    assert!(matches!(parse_value(F, "{ curve: 0.5 }"), Ok(Value::Block(_))));
    assert!(matches!(parse_value(F, "raic_paper"), Ok(Value::Expr(_))));

    let errors = parse_expr(F, "2 cm x").unwrap_err();
    assert_eq!(errors.len(), 1);
    assert_eq!(errors[0].message, "expected end of input, found `x`");
    assert_eq!(errors[0].span.range(), 5..6);
    assert_eq!(
        parse_expr(F, "").unwrap_err()[0].message,
        "expected an expression, found end of file"
    );
    assert_eq!(
        parse_value(F, "").unwrap_err()[0].message,
        "expected a value, found end of file"
    );
    assert!(parse_expr(F, "off").is_err());
    assert!(parse_value(F, "off off").is_err());
}

#[test]
fn pi_after_a_number_says_to_multiply() {
    let errors = parse_expr(F, "3 pi/16 rad").unwrap_err();
    assert_eq!(errors.len(), 1);
    assert_eq!(errors[0].message, "expected an operator before `pi`");
    assert_eq!(errors[0].hints, ["write `3*pi`"]);
    assert_eq!(errors[0].span.range(), 2..4);
}

#[test]
fn a_unit_ends_its_term() {
    let errors = errors("routine r { x: 2 cm * 3, y: 1 }");
    assert_eq!(errors.len(), 1);
    assert_eq!(errors[0].message, "expected `,` or `}`, found `*`");
    assert!(
        errors[0].hints[0].contains("parenthesise"),
        "{:?}",
        errors[0].hints
    );
}

#[test]
fn part_with_and_without_colon_is_the_same_tree() {
    let with = clean("routine r { start { at: 1 m }, dive: { curve: 0.5 } }");
    let without = clean("routine r { start: { at: 1 m }, dive { curve: 0.5 } }");
    assert_eq!(shape(&with), shape(&without));
}

#[test]
fn trailing_commas_and_empty_blocks() {
    let file = clean("routine r { a: 1, b: { c: 2, }, d {}, }\ncell c {}");
    let body = definition(&file, "r").body.as_ref().unwrap();
    assert_eq!(body.fields.len(), 3);
    assert!(block_of(field(body, "d")).fields.is_empty());
    assert!(definition(&file, "c").body.as_ref().unwrap().fields.is_empty());
}

#[test]
fn derivations_with_and_without_block() {
    let file = clean("routine b = a;\nroutine c = std::x::a { dive: off }\nroutine d = a {};\nterrain t { }");
    let b = definition(&file, "b");
    assert_eq!(
        (b.base.as_ref().map(Path::text), b.body.is_none()),
        (Some("a".into()), true)
    );
    let c = definition(&file, "c");
    assert_eq!(c.base.as_ref().map(Path::text).as_deref(), Some("std::x::a"));
    assert_eq!(c.body.as_ref().unwrap().fields.len(), 1);
    assert!(definition(&file, "d").body.is_some());
    assert_eq!(definition(&file, "t").kind.name, "terrain");

    let errors = errors("routine b = a\nroutine c { x: 1 }");
    assert_eq!(errors.len(), 1, "{errors:#?}");
    assert_eq!(errors[0].message, "expected `;`, found `routine`");
    // Reported where the `;` belongs, just after `a`, not on the next line.
    assert_eq!(errors[0].span.range(), 13..13);
    let errors = self::errors("routine e;");
    assert_eq!(errors[0].message, "expected `=` or `{`, found `;`");
}

#[test]
fn use_both_forms() {
    let file = clean("use std::controllers::raic_paper;\nuse a::b as c;\nuse \"p/w.rhai\" as w;");
    let targets: Vec<(String, Option<&str>)> = file
        .items
        .iter()
        .map(|item| match item {
            Item::Use(u) => {
                let target = match &u.target {
                    UseTarget::Path(p) => p.text(),
                    UseTarget::File { path, .. } => format!("file {path}"),
                };
                (target, u.alias.as_ref().map(|a| a.name.as_str()))
            }
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(
        targets,
        [
            ("std::controllers::raic_paper".to_string(), None),
            ("a::b".to_string(), Some("c")),
            ("file p/w.rhai".to_string(), Some("w")),
        ]
    );
    let errors = errors("use \"w.rhai\";");
    assert_eq!(errors[0].message, "a file `use` needs a name");
    assert_eq!(
        self::errors("use a::b")[0].message,
        "expected `;`, found end of file"
    );
}

#[test]
fn comments_everywhere() {
    let text = "// head\n/* block\n comment */ routine /* a */ r // b\n{ // c\n x /* d */ : /* e */ 2 /* f */ cm // g\n , /**/ y: 1 // h\n } // tail";
    let file = clean(text);
    let body = definition(&file, "r").body.as_ref().unwrap();
    assert_eq!(expr_of(field(body, "x")), "(q 2 [cm])");
    assert_eq!(body.fields.len(), 2);
}

/// Three independent mistakes in three items: three diagnostics, everything else intact.
#[test]
fn recovery_reports_each_mistake_and_keeps_the_rest() {
    let text = r#"
use std::controllers::raic_paper;
let depth = 7 cm;

controller stiff = raic {
    stiffness: { linear: 750 N/m  angular: 80 N*m/rad },
    limits: { force: 60 N },
}

routine good {
    start { at: (0.62 m, 0 m, -0.1 m), heading: 180 deg },
    controller: stiff,
}

routine bad = good { dive = { curve: 0.5 }, swivel: off }

let speed = 2 cm/s
routine alias = good;
"#;
    let (file, diagnostics) = parse_file(F, text);
    let messages: Vec<&str> = diagnostics.iter().map(|d| d.message.as_str()).collect();
    assert_eq!(
        messages,
        [
            "expected `,` or `}`, found `angular`",
            "expected `:`, found `=`",
            "expected `;`, found `routine`",
        ]
    );
    assert_eq!(diagnostics[0].hints, ["separate fields with `,`"]);
    assert_eq!(diagnostics[1].hints, ["fields are written `key: value`"]);
    assert_eq!(file.items.len(), 7);
    let stiff = definition(&file, "stiff").body.as_ref().unwrap();
    let stiffness = block_of(field(stiff, "stiffness"));
    assert_eq!(expr_of(field(stiffness, "angular")), "(q 80 [N m rad^-1])");
    assert!(matches!(field(stiff, "limits"), Value::Block(_)));
    assert_eq!(definition(&file, "good").body.as_ref().unwrap().fields.len(), 2);
    let bad = definition(&file, "bad").body.as_ref().unwrap();
    assert_eq!(block_of(field(bad, "dive")).fields.len(), 1);
    assert!(matches!(field(bad, "swivel"), Value::Off(_)));
    assert!(
        file.items
            .iter()
            .any(|i| matches!(i, Item::Let(l) if l.name.name == "speed"))
    );
    assert_eq!(
        definition(&file, "alias")
            .base
            .as_ref()
            .map(Path::text)
            .as_deref(),
        Some("good")
    );
}

#[test]
fn recovery_marks_broken_values() {
    let text = "routine r { a: , b: (1, 2 3), c: 1 +, d: 2 }";
    let (file, diagnostics) = parse_file(F, text);
    assert_eq!(diagnostics.len(), 3, "{diagnostics:#?}");
    let body = definition(&file, "r").body.as_ref().unwrap();
    assert!(matches!(field(body, "a"), Value::Error(_)));
    assert_eq!(expr_of(field(body, "b")), "error");
    assert_eq!(expr_of(field(body, "c")), "(+ 1 error)");
    assert_eq!(expr_of(field(body, "d")), "2");
    assert_eq!(diagnostics[1].message, "expected `,` or `)`, found `3`");
}

#[test]
fn unbalanced_braces() {
    // A missing `}` costs one error; the next item still parses.
    let text = "routine a {\n drag { length: 25 cm,\n}\nroutine b { x: 1 }\n";
    let (file, diagnostics) = parse_file(F, text);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:#?}");
    assert_eq!(diagnostics[0].message, "unclosed `{`");
    assert_eq!(diagnostics[0].span.range(), 10..11);
    assert_eq!(definition(&file, "b").body.as_ref().unwrap().fields.len(), 1);

    let diagnostics = errors("routine a { x: 1 } }\nroutine b {}");
    assert_eq!(diagnostics.len(), 1);
    assert_eq!(diagnostics[0].hints, ["this `}` has no matching `{`"]);

    let diagnostics = errors("routine a { x: { y: 1 }");
    assert_eq!(diagnostics.len(), 1);
    assert_eq!(
        diagnostics[0].label,
        "this `{` is never closed before the end of the file"
    );
}

#[test]
fn common_field_mistakes() {
    let first = |text: &str| errors(text).into_iter().next().map(|d| (d.message, d.hints));
    let hint = |h: &str| vec![h.to_string()];
    assert_eq!(
        first("routine r { depth 7 cm }"),
        Some((
            "expected `:` or `{`, found `7`".into(),
            hint("fields are written `key: value`")
        ))
    );
    assert_eq!(
        first("routine r { a: 1; b: 2 }"),
        Some((
            "expected `,` or `}`, found `;`".into(),
            hint("separate fields with `,`")
        ))
    );
    assert_eq!(
        first("routine r { a: 1 b: 2 }"),
        Some((
            "expected `,` or `}`, found `b`".into(),
            hint("separate fields with `,`")
        ))
    );
    assert_eq!(
        first("routine r { at: [1, 2] }").map(|(m, _)| m),
        Some("unexpected character `[`".to_string())
    );
    assert_eq!(
        first("depth: 7 cm,").map(|(m, _)| m),
        Some("expected an item, found `depth`".to_string())
    );
}

/// What the technician reads for a range of small mistakes: the first diagnostic's message and
/// its first hint.
#[test]
fn messages_name_what_was_expected_and_found() {
    let cases: &[(&str, &str, Option<&str>)] = &[
        (
            "routine r { a: 7 N m }",
            "expected `,` or `}`, found `m`",
            Some("join unit names with `*` or `/`, as in `N*m`"),
        ),
        (
            "routine r { a: 2 cm/ }",
            "expected `,` or `}`, found `/`",
            Some("a unit name must follow, as in `cm/s`"),
        ),
        (
            "routine r { a: 2 m^ }",
            "expected a whole number, found `}`",
            None,
        ),
        (
            "routine r { a: 2 m^1.5 }",
            "unit exponents are whole numbers",
            Some("write `m^2`, `s^-1`"),
        ),
        (
            "routine r { a: (1, 2 }",
            "expected `,` or `)`, found `}`",
            Some("is a `)` missing?"),
        ),
        (
            "routine r { a: 1 + * 2 }",
            "expected an expression, found `*`",
            None,
        ),
        ("routine r { a: , }", "expected a value, found `,`", None),
        (
            "routine r { a: x < 3 }",
            "expected `,` or `}`, found `<`",
            Some("a comparison can only start a value, as in `peak_force: < 60 N`"),
        ),
        (
            "routine r { a: 1 ) }",
            "expected `,` or `}`, found `)`",
            Some("this `)` has no matching `(`"),
        ),
        (
            "routine r { off: 1 }",
            "expected a field or `}`, found `off`",
            Some("`off` is a keyword and cannot name a field"),
        ),
        (
            "routine r { a: 1,, b: 2 }",
            "expected a field or `}`, found `,`",
            Some("remove the extra `,`"),
        ),
        ("let x = off;", "expected an expression, found `off`", None),
        (
            "let x = 1",
            "expected `;`, found end of file",
            Some("end `let` with `;`"),
        ),
        ("use std::a as;", "expected a name, found `;`", None),
        (
            "routine r = ;",
            "expected the base's name, found `;`",
            Some("a derived item is written `KIND NAME = BASE { ... }`"),
        ),
        (
            "routine { a: 1 }",
            "expected a name after `routine`",
            Some("write `routine NAME { ... }`"),
        ),
        (
            "}",
            "expected an item, found `}`",
            Some("this `}` has no matching `{`"),
        ),
        (
            "routine r { a: 1e400 }",
            "number out of range",
            Some("numbers must be below about 1.8e308"),
        ),
        ("routine r { a: @ }", "unexpected character `@`", None),
    ];
    for (text, message, hint) in cases {
        let diagnostics = errors(text);
        let first = diagnostics
            .first()
            .unwrap_or_else(|| panic!("no error for {text:?}"));
        assert_eq!((text, first.message.as_str()), (text, *message));
        assert_eq!((text, first.hints.first().map(String::as_str)), (text, *hint));
    }
}

#[test]
fn lexical_errors_surface_once() {
    let diagnostics = errors("routine r { a: 1e999, b: \"open }");
    let messages: Vec<&str> = diagnostics.iter().map(|d| d.message.as_str()).collect();
    assert_eq!(messages, ["number out of range", "unterminated string"]);
    let diagnostics = errors("routine r { a: 1 } /* open");
    assert_eq!(diagnostics.len(), 1);
    assert_eq!(diagnostics[0].message, "unterminated block comment");
}

#[test]
fn nesting_is_guarded() {
    let deep = |n: usize| format!("routine r {{ x: {}1{} }}", "(".repeat(n), ")".repeat(n));
    let (file, diagnostics) = parse_file(F, &deep(guard::MAX_NESTING - 1));
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    assert_eq!(file.items.len(), 1);
    let diagnostics = errors(&deep(100_000));
    assert_eq!(diagnostics.len(), 1);
    assert_eq!(diagnostics[0].message, "nesting too deep");
    let diagnostics = errors(&format!("let x = {}1;", "1 + ".repeat(5000)));
    assert_eq!(diagnostics[0].message, "expression too long");
    assert!(parse_expr(F, &format!("{}1", "-".repeat(1000))).is_ok());
}

/// A 5,000-line file (the full example, renamed and repeated) parses cleanly. Its speed is
/// `cargo bench --bench pipeline`'s; here only correctness, since debug timings mean little.
#[test]
fn a_long_file_parses_cleanly() {
    let mut text = String::new();
    let mut copy = 0;
    while text.lines().count() < 5000 {
        text.push_str(&LANGUAGE_EXAMPLE.replace("slate_", &format!("slate{copy}_")));
        copy += 1;
    }
    let (file, diagnostics) = parse_file(F, &text);
    assert!(diagnostics.is_empty());
    assert_eq!(file.items.len(), 8 * copy);
}

/// The two passes on the language example: both clean, the same tree; with one comma removed,
/// both fail, and the file's report comes from the rich pass (it names what was expected).
#[test]
fn the_quick_and_rich_passes_agree_on_the_example() {
    let [(quick_clean, quick), (rich_clean, rich)] = parse_file_both_passes(F, LANGUAGE_EXAMPLE);
    assert!(quick_clean && rich_clean);
    assert!(quick.as_ref().is_some_and(|items| items.len() == 8));
    assert_eq!(quick, rich);

    let broken = LANGUAGE_EXAMPLE.replacen("},", "}", 1);
    let [(quick_clean, _), (rich_clean, _)] = parse_file_both_passes(F, &broken);
    assert!(!quick_clean && !rich_clean);
    let (_, diagnostics) = parse_file(F, &broken);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:?}");
    assert!(
        diagnostics[0].message.contains("expected `,`"),
        "{}",
        diagnostics[0].message
    );
}
