//! Reading typed values out of a value tree: each read names the field, the dimension it
//! expects and its valid range, and reports a missing field, a wrong dimension, a value out of
//! range or an unknown field (with a "did you mean") as a diagnostic at the right span. Because
//! every read states its field, these reads are also the language's schema: [`record_schema`]
//! collects them, and the field reference in `docs/` is generated from what it collects
//! ([`super::reference`]), so the reference says what the checker does.

use super::tree::{Map, Node, NodeKind};
use crate::diag::{Diagnostic, suggest};
use crate::source::Span;
use crate::units::{Dim, Quantity};
use nalgebra::{Vector2, Vector3};
use std::cell::RefCell;

/// One field as a read asked for it: the block (`owner`, as messages name it), the key, and what
/// it takes (`a length, above 0 m`).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct FieldSchema {
    pub owner: String,
    pub key: String,
    pub takes: String,
    /// May be left out (or `off`) without an error.
    pub optional: bool,
}

thread_local! {
    static SCHEMA: RefCell<Option<Vec<FieldSchema>>> = const { RefCell::new(None) };
}

/// Runs `read` and returns, beside its result, every field the reads in it asked for (on this
/// thread), in the order asked.
pub fn record_schema<T>(read: impl FnOnce() -> T) -> (T, Vec<FieldSchema>) {
    let outer = SCHEMA.with(|s| s.borrow_mut().replace(Vec::new()));
    let value = read();
    let fields = SCHEMA
        .with(|s| std::mem::replace(&mut *s.borrow_mut(), outer))
        .unwrap_or_default();
    (value, fields)
}

/// `120 %`, `15.25 %`: a ratio in percent, to six significant figures at most.
fn percent(ratio: f64) -> String {
    let text = format!("{:.4}", ratio * 100.0);
    let text = text.trim_end_matches('0').trim_end_matches('.');
    format!("{text} %")
}

fn share_text(bounds: &[Bound]) -> String {
    let mut text = String::from("a share in %");
    for bound in bounds {
        text.push_str(", ");
        text.push_str(&bound.describe_share());
    }
    text
}

fn bounds_text(dim: Dim, bounds: &[Bound]) -> String {
    let mut text = dim.describe();
    for bound in bounds {
        text.push_str(", ");
        text.push_str(&bound.describe(dim));
    }
    text
}

/// A bound of a valid range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    Above(f64),
    AtLeast(f64),
    Below(f64),
    AtMost(f64),
}

impl Bound {
    fn holds(self, value: f64) -> bool {
        match self {
            Bound::Above(b) => value > b,
            Bound::AtLeast(b) => value >= b,
            Bound::Below(b) => value < b,
            Bound::AtMost(b) => value <= b,
        }
    }

    fn describe_share(self) -> String {
        let (word, b) = self.parts();
        format!("{word} {}", percent(b))
    }

    fn parts(self) -> (&'static str, f64) {
        match self {
            Bound::Above(b) => ("above", b),
            Bound::AtLeast(b) => ("at least", b),
            Bound::Below(b) => ("below", b),
            Bound::AtMost(b) => ("at most", b),
        }
    }

    fn describe(self, dim: Dim) -> String {
        let (word, b) = match self {
            Bound::Above(b) => ("above", b),
            Bound::AtLeast(b) => ("at least", b),
            Bound::Below(b) => ("below", b),
            Bound::AtMost(b) => ("at most", b),
        };
        format!("{word} {}", Quantity::new(b, dim))
    }
}

/// The fields of one block being read, and which of them were used.
pub struct Fields<'a> {
    /// How messages name the block: "`penetrate`", "controller `stiff`".
    pub owner: String,
    pub map: &'a Map,
    /// Where a missing field is reported.
    pub span: Span,
    used: Vec<&'a str>,
}

impl<'a> Fields<'a> {
    pub fn new(owner: impl Into<String>, map: &'a Map, span: Span) -> Self {
        Fields {
            owner: owner.into(),
            map,
            span,
            used: Vec::new(),
        }
    }

    /// The node of a field, marking it used.
    pub fn node(&mut self, key: &'a str) -> Option<&'a Node> {
        self.used.push(key);
        self.map.get(key)
    }

    /// Notes the field for [`record_schema`] (the first description of a key wins).
    fn note(&self, key: &str, takes: impl FnOnce() -> String, optional: bool) {
        SCHEMA.with(|s| {
            if let Some(fields) = s.borrow_mut().as_mut()
                && !fields.iter().any(|f| f.owner == self.owner && f.key == key)
            {
                fields.push(FieldSchema {
                    owner: self.owner.clone(),
                    key: key.to_owned(),
                    takes: takes(),
                    optional,
                });
            }
        });
    }

    pub fn key_span(&self, key: &str) -> Option<Span> {
        self.map.entry(key).map(|e| e.key_span)
    }

    fn missing(&self, key: &str, what: &str, diags: &mut Vec<Diagnostic>) {
        diags.push(
            Diagnostic::error(self.span, format!("{} is missing `{key}` ({what})", self.owner))
                .with_label(format!("needs `{key}`")),
        );
    }

    /// A required quantity of dimension `dim` within `bounds`.
    pub fn quantity(
        &mut self,
        key: &'a str,
        dim: Dim,
        bounds: &[Bound],
        diags: &mut Vec<Diagnostic>,
    ) -> Option<f64> {
        self.note(key, || bounds_text(dim, bounds), false);
        let Some(node) = self.node(key) else {
            self.missing(key, &dim.describe(), diags);
            return None;
        };
        let q = expect_quantity(node, key, &[dim], diags)?;
        check_bounds(q, node.span, key, bounds, diags)
    }

    /// An optional quantity of dimension `dim` within `bounds`, `default` when left out.
    pub fn quantity_or(
        &mut self,
        key: &'a str,
        dim: Dim,
        bounds: &[Bound],
        default: f64,
        diags: &mut Vec<Diagnostic>,
    ) -> Option<f64> {
        self.note(
            key,
            || {
                format!(
                    "{} (default {})",
                    bounds_text(dim, bounds),
                    Quantity::new(default, dim)
                )
            },
            true,
        );
        if self.map.get(key).is_none() {
            self.used.push(key);
            return Some(default);
        }
        let node = self.node(key)?;
        let q = expect_quantity(node, key, &[dim], diags)?;
        check_bounds(q, node.span, key, bounds, diags)
    }

    /// A share, written in `%` or as a plain ratio (`25 %` = `0.25`), within `bounds` (ratios).
    /// Messages and the reference show it in %, as people write it.
    pub fn share(&mut self, key: &'a str, bounds: &[Bound], diags: &mut Vec<Diagnostic>) -> Option<f64> {
        self.note(key, || share_text(bounds), false);
        let Some(node) = self.node(key) else {
            self.missing(key, "a share in %", diags);
            return None;
        };
        let q = expect_quantity(node, key, &[Dim::NONE], diags)?;
        if bounds.iter().all(|b| b.holds(q.value)) {
            return Some(q.value);
        }
        let range: Vec<String> = bounds.iter().map(|b| b.describe_share()).collect();
        diags.push(
            Diagnostic::error(
                node.span,
                format!(
                    "`{key}` is {}, but it must be {}",
                    percent(q.value),
                    range.join(" and ")
                ),
            )
            .with_label("out of range"),
        );
        None
    }

    /// A frequency field: `rad/s` is ω, `Hz` is cycles per second (ω = 2π f).
    pub fn angular_rate(
        &mut self,
        key: &'a str,
        bounds: &[Bound],
        diags: &mut Vec<Diagnostic>,
    ) -> Option<f64> {
        self.note(
            key,
            || {
                let text = bounds_text(Dim::ANGULAR_RATE, bounds);
                text.replacen(
                    "an angular rate",
                    "a frequency (rad/s is ω, Hz is cycles per second)",
                    1,
                )
            },
            false,
        );
        let Some(node) = self.node(key) else {
            self.missing(key, "a frequency in rad/s or Hz", diags);
            return None;
        };
        let q = expect_quantity(node, key, &[Dim::ANGULAR_RATE, Dim::FREQUENCY], diags)?;
        let omega = q.as_angular_rate()?;
        check_bounds(
            Quantity::new(omega, Dim::ANGULAR_RATE),
            node.span,
            key,
            bounds,
            diags,
        )
    }

    /// A point `(x, y, z)` of dimension `dim`.
    pub fn vector3(&mut self, key: &'a str, dim: Dim, diags: &mut Vec<Diagnostic>) -> Option<Vector3<f64>> {
        let values = self.tuple(key, dim, (3, "(x, y, z)", "(0.62 m, 0 m, -0.10 m)"), diags)?;
        Some(Vector3::new(values[0], values[1], values[2]))
    }

    /// The six joint angles of a UR5e `(q1, …, q6)` (rad).
    pub fn joints(&mut self, key: &'a str, diags: &mut Vec<Diagnostic>) -> Option<[f64; 6]> {
        let example = "(0 deg, -90 deg, 90 deg, -90 deg, -90 deg, 0 deg)";
        let values = self.tuple(key, Dim::ANGLE, (6, "(q1, q2, q3, q4, q5, q6)", example), diags)?;
        Some(std::array::from_fn(|j| values[j]))
    }

    /// A point `(x, z)` in a vertical plane, of dimension `dim`.
    pub fn point_xz(&mut self, key: &'a str, dim: Dim, diags: &mut Vec<Diagnostic>) -> Option<Vector2<f64>> {
        let values = self.tuple(key, dim, (2, "(x, z)", "(0.55 m, -0.18 m)"), diags)?;
        Some(Vector2::new(values[0], values[1]))
    }

    /// A point `(x, y)` in the horizontal plane, of dimension `dim`.
    pub fn point_xy(&mut self, key: &'a str, dim: Dim, diags: &mut Vec<Diagnostic>) -> Option<Vector2<f64>> {
        let values = self.tuple(key, dim, (2, "(x, y)", "(0.55 m, -0.10 m)"), diags)?;
        Some(Vector2::new(values[0], values[1]))
    }

    /// A field that is `off`, missing (also off) or a block: `None` when off.
    pub fn optional_block(
        &mut self,
        key: &'a str,
        diags: &mut Vec<Diagnostic>,
    ) -> Option<Option<(&'a Map, Span)>> {
        self.note(key, || "a block `{ ... }`, or `off`".into(), true);
        if self.map.get(key).is_none() || is_off(self.map.get(key)) {
            self.used.push(key);
            return Some(None);
        }
        self.block(key, diags).map(Some)
    }

    /// A quantity that may be `off` or left out (both give `Ok(None)`).
    pub fn optional_quantity(
        &mut self,
        key: &'a str,
        dim: Dim,
        bounds: &[Bound],
        diags: &mut Vec<Diagnostic>,
    ) -> Option<Option<f64>> {
        self.note(key, || format!("{}, or `off`", bounds_text(dim, bounds)), true);
        if self.map.get(key).is_none() || is_off(self.map.get(key)) {
            self.used.push(key);
            return Some(None);
        }
        self.quantity(key, dim, bounds, diags).map(Some)
    }

    /// A string naming one of `options` (`about: "flange"`); the first option when left out.
    pub fn choice(
        &mut self,
        key: &'a str,
        options: &[&'static str],
        diags: &mut Vec<Diagnostic>,
    ) -> Option<&'static str> {
        let listed = || {
            options
                .iter()
                .map(|o| format!("\"{o}\""))
                .collect::<Vec<_>>()
                .join(", ")
        };
        self.note(key, || format!("one of {} (default the first)", listed()), true);
        let Some(node) = self.node(key) else {
            return options.first().copied();
        };
        match &node.kind {
            NodeKind::Str(text) => match options.iter().find(|o| **o == text.as_str()) {
                Some(found) => Some(*found),
                None => {
                    let mut diag = Diagnostic::error(
                        node.span,
                        format!("`{key}` is \"{text}\", but it must be one of {}", listed()),
                    )
                    .with_label("not a choice");
                    if let Some(s) = suggest(text, options.iter().copied()) {
                        diag = diag.with_hint(format!("did you mean \"{s}\"?"));
                    }
                    diags.push(diag);
                    None
                }
            },
            NodeKind::Error => None,
            _ => {
                diags.push(
                    Diagnostic::error(node.span, format!("`{key}` needs one of {}", listed()))
                        .with_label("not a string")
                        .with_hint(format!(
                            "write e.g. `{key}: \"{}\"`",
                            options.first().unwrap_or(&"")
                        )),
                );
                None
            }
        }
    }

    /// A pair `(min, max)` with min < max.
    pub fn interval(&mut self, key: &'a str, dim: Dim, diags: &mut Vec<Diagnostic>) -> Option<(f64, f64)> {
        let values = self.tuple(key, dim, (2, "(min, max)", "(0.15 m, 0.75 m)"), diags)?;
        if values[0] >= values[1] {
            let span = self.map.get(key).map_or(self.span, |n| n.span);
            diags.push(
                Diagnostic::error(
                    span,
                    format!("`{key}` must be written `(min, max)` with min below max"),
                )
                .with_label("min is not below max"),
            );
            return None;
        }
        Some((values[0], values[1]))
    }

    /// A tuple of `len` quantities; `shape` and `example` say how to write it.
    fn tuple(
        &mut self,
        key: &'a str,
        dim: Dim,
        (len, shape, example): (usize, &str, &str),
        diags: &mut Vec<Diagnostic>,
    ) -> Option<Vec<f64>> {
        self.note(key, || format!("{shape}, each {}", dim.describe()), false);
        let Some(node) = self.node(key) else {
            self.missing(key, &format!("{shape} in {}", dim.si_unit()), diags);
            return None;
        };
        match &node.kind {
            NodeKind::Tuple(items) if items.len() == len => {
                let mut out = Vec::with_capacity(len);
                for (q, span) in items {
                    if q.dim != dim {
                        diags.push(wrong_dimension(*span, key, &[dim], q.dim));
                        return None;
                    }
                    out.push(q.value);
                }
                Some(out)
            }
            NodeKind::Error => None,
            NodeKind::Tuple(items) => {
                diags.push(
                    Diagnostic::error(
                        node.span,
                        format!("`{key}` needs {len} values {shape}, found {}", items.len()),
                    )
                    .with_label(format!("{} values", items.len())),
                );
                None
            }
            _ => {
                diags.push(
                    Diagnostic::error(node.span, format!("`{key}` needs a tuple {shape}"))
                        .with_label("not a tuple")
                        .with_hint(format!("write e.g. `{key}: {example}`")),
                );
                None
            }
        }
    }

    /// A required nested block (or named item) and its span.
    pub fn block(&mut self, key: &'a str, diags: &mut Vec<Diagnostic>) -> Option<(&'a Map, Span)> {
        self.note(key, || "a block `{ ... }`".into(), false);
        let Some(node) = self.node(key) else {
            self.missing(key, "a block `{ ... }`", diags);
            return None;
        };
        match node.fields() {
            Some(map) => Some((map, node.span)),
            None if node.kind == NodeKind::Error => None,
            None => {
                diags.push(
                    Diagnostic::error(node.span, format!("`{key}` needs a block `{{ ... }}`"))
                        .with_label("not a block"),
                );
                None
            }
        }
    }

    /// Every field that no read asked for is an error (with a suggestion among `known`).
    pub fn finish(self, diags: &mut Vec<Diagnostic>) {
        // Fields read directly through `node` (names of items, custom shapes): schema without a type.
        for key in &self.used {
            self.note(key, || "see below".into(), true);
        }
        for entry in &self.map.entries {
            if self.used.contains(&&*entry.key) {
                continue;
            }
            let mut diag = Diagnostic::error(
                entry.key_span,
                format!("{} has no field `{}`", self.owner, entry.key),
            )
            .with_label("unknown field");
            match suggest(&entry.key, self.used.iter().copied()) {
                Some(s) => diag = diag.with_hint(format!("did you mean `{s}`?")),
                None => {
                    let mut known = self.used.clone();
                    known.dedup();
                    diag = diag.with_hint(format!(
                        "fields: {}",
                        known
                            .iter()
                            .map(|k| format!("`{k}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
            }
            diags.push(diag);
        }
    }
}

/// The quantity of a node if it has one of `dims`; otherwise a diagnostic naming both.
pub fn expect_quantity(
    node: &Node,
    key: &str,
    dims: &[Dim],
    diags: &mut Vec<Diagnostic>,
) -> Option<Quantity> {
    match &node.kind {
        NodeKind::Quantity(q) if dims.contains(&q.dim) => Some(*q),
        NodeKind::Quantity(q) => {
            diags.push(wrong_dimension(node.span, key, dims, q.dim));
            None
        }
        NodeKind::Error => None,
        NodeKind::Off => {
            diags.push(
                Diagnostic::error(node.span, format!("`{key}` cannot be `off`")).with_label("needs a value"),
            );
            None
        }
        _ => {
            diags.push(
                Diagnostic::error(node.span, format!("`{key}` needs {}", describe_dims(dims)))
                    .with_label("not a quantity"),
            );
            None
        }
    }
}

fn describe_dims(dims: &[Dim]) -> String {
    dims.iter().map(|d| d.describe()).collect::<Vec<_>>().join(" or ")
}

fn wrong_dimension(span: Span, key: &str, expected: &[Dim], found: Dim) -> Diagnostic {
    let example = match expected.first() {
        Some(&Dim::LENGTH) => "e.g. `7 cm`",
        Some(&Dim::ANGLE) => "e.g. `150 deg`",
        Some(&Dim::SPEED) => "e.g. `2 cm/s`",
        Some(&Dim::ANGULAR_RATE) => "e.g. `pi rad/s` or `0.5 Hz`",
        Some(&Dim::NONE) => "a plain number or a percentage, e.g. `0.5` or `50 %`",
        _ => "",
    };
    let mut diag = Diagnostic::error(
        span,
        format!(
            "`{key}` expects {}, found {}",
            describe_dims(expected),
            found.describe()
        ),
    )
    .with_label(found.describe());
    if !example.is_empty() {
        diag = diag.with_hint(format!(
            "give {} with its unit, {example}",
            describe_dims(expected)
        ));
    }
    diag
}

fn check_bounds(
    q: Quantity,
    span: Span,
    key: &str,
    bounds: &[Bound],
    diags: &mut Vec<Diagnostic>,
) -> Option<f64> {
    if bounds.iter().all(|b| b.holds(q.value)) {
        return Some(q.value);
    }
    let range = bounds
        .iter()
        .map(|b| b.describe(q.dim))
        .collect::<Vec<_>>()
        .join(" and ");
    diags.push(
        Diagnostic::error(span, format!("`{key}` is {q}, but it must be {range}")).with_label("out of range"),
    );
    None
}

/// Whether a part is switched off (`swivel: off`).
pub fn is_off(node: Option<&Node>) -> bool {
    matches!(
        node,
        Some(Node {
            kind: NodeKind::Off,
            ..
        })
    )
}
