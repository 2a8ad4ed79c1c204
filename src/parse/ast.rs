//! The syntax tree of a `.dig` file, as the parser produces it: spans on every node, no meaning
//! attached yet. One item grammar serves every kind (`KIND NAME [= BASE] { fields }`), so
//! `controller`, `routine`, `terrain`, `tool`, `cell` and `test` share one shape and one merge.

use crate::source::Span;

#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// `name` or `std::controllers::raic_paper`.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    pub segments: Vec<Ident>,
    pub span: Span,
}

impl Path {
    /// `a::b::c`.
    pub fn text(&self) -> String {
        self.segments
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join("::")
    }

    /// The last segment (the item's own name).
    pub fn last(&self) -> &Ident {
        // A parsed path always has at least one segment.
        &self.segments[self.segments.len() - 1]
    }
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    pub items: Vec<Item>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Use(Use),
    Let(Let),
    Definition(Definition),
}

/// `use std::controllers::raic_paper;` or `use "primitives/wiggle.rhai" as wiggle;`
#[derive(Debug, Clone, PartialEq)]
pub struct Use {
    pub target: UseTarget,
    pub alias: Option<Ident>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum UseTarget {
    /// `std::…` or another item path.
    Path(Path),
    /// A file path relative to the using file.
    File { path: String, span: Span },
}

/// `let depth = 7 cm;`
#[derive(Debug, Clone, PartialEq)]
pub struct Let {
    pub name: Ident,
    pub value: Expr,
    pub span: Span,
}

/// `KIND NAME [= BASE] [{ fields }]`, e.g. `routine slate_pds = slate_best { swivel: off }`.
#[derive(Debug, Clone, PartialEq)]
pub struct Definition {
    pub kind: Ident,
    pub name: Ident,
    pub base: Option<Path>,
    /// `None` only for `KIND NAME = BASE;` (a pure alias).
    pub body: Option<Block>,
    pub span: Span,
}

/// `{ key: value, part { ... }, ... }`
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    pub fields: Vec<Field>,
    pub span: Span,
}

/// `key: value`, or `key { ... }` (the same as `key: { ... }`).
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub key: Ident,
    pub value: Value,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `off`: an optional part switched off.
    Off(Span),
    /// A nested block of fields.
    Block(Block),
    /// `stiff { stiffness: { linear: 600 N/m } }`: a named item with overrides, inline.
    Derived { base: Path, body: Block, span: Span },
    /// Any expression, including a plain name (`controller: stiff`).
    Expr(Expr),
    /// `<= 10 %`: only meaningful inside `expect`, the checker enforces that.
    Compare { op: CompareOp, value: Expr, span: Span },
    /// What error recovery leaves where a value could not be parsed.
    Error(Span),
}

impl Value {
    pub fn span(&self) -> Span {
        match self {
            Value::Off(span) | Value::Error(span) => *span,
            Value::Block(block) => block.span,
            Value::Derived { span, .. } | Value::Compare { span, .. } => *span,
            Value::Expr(expr) => expr.span,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompareOp {
    Less,
    LessEqual,
    Greater,
    GreaterEqual,
}

impl CompareOp {
    pub fn symbol(self) -> &'static str {
        match self {
            CompareOp::Less => "<",
            CompareOp::LessEqual => "<=",
            CompareOp::Greater => ">",
            CompareOp::GreaterEqual => ">=",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    Number(f64),
    /// The constant `pi`.
    Pi,
    /// A `let` binding or an item reference.
    Name(Path),
    Str(String),
    Neg(Box<Expr>),
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// A multiplicative term followed by a unit: `3*pi/16 rad` is `Quantity(3*pi/16, rad)`.
    Quantity(Box<Expr>, Unit),
    /// `(a, b, c)`; a parenthesised single expression is just that expression.
    Tuple(Vec<Expr>),
    /// What error recovery leaves where an expression could not be parsed.
    Error,
}

/// A unit as written: atoms joined by `*` and `/`, each with an optional `^n`.
/// `N*m*s/rad` is `[(N, 1), (m, 1), (s, 1), (rad, -1)]`; `m/s^2` is `[(m, 1), (s, -2)]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    pub atoms: Vec<UnitAtom>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct UnitAtom {
    /// `cm`, `deg`, `N`, `%`, … (checked against the unit table by the checker, not the parser,
    /// so an unknown unit gets a "did you mean").
    pub name: String,
    pub exponent: i32,
    pub span: Span,
}

impl Unit {
    /// The unit as written, normalised: `N*m*s/rad`, `m/s^2`.
    pub fn text(&self) -> String {
        let mut out = String::new();
        for (i, atom) in self.atoms.iter().enumerate() {
            if i > 0 {
                out.push(if atom.exponent < 0 { '/' } else { '*' });
            } else if atom.exponent < 0 {
                out.push_str("1/");
            }
            out.push_str(&atom.name);
            if atom.exponent.abs() != 1 {
                out.push_str(&format!("^{}", atom.exponent.abs()));
            }
        }
        out
    }
}
