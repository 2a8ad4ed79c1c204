//! The value tree: an item's fields after evaluation — quantities with dimensions, tuples,
//! references expanded — with the span each value came from. Derivation, the stdlib defaults,
//! `--set` and `--controller` are all one operation on it: the path-addressed deep [`merge`].

use crate::parse::ast::CompareOp;
use crate::source::Span;
use crate::units::Quantity;
use std::rc::Rc;

/// The kinds of item the language knows; `defaults` is the stdlib's own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ItemKind {
    Controller,
    Routine,
    Terrain,
    Tool,
    Cell,
    Test,
    Job,
    Model,
    Calibration,
    Defaults,
}

impl ItemKind {
    pub const ALL: [ItemKind; 10] = [
        ItemKind::Controller,
        ItemKind::Routine,
        ItemKind::Terrain,
        ItemKind::Tool,
        ItemKind::Cell,
        ItemKind::Test,
        ItemKind::Job,
        ItemKind::Model,
        ItemKind::Calibration,
        ItemKind::Defaults,
    ];

    /// The keyword that starts the item (`routine`).
    pub fn name(self) -> &'static str {
        match self {
            ItemKind::Controller => "controller",
            ItemKind::Routine => "routine",
            ItemKind::Terrain => "terrain",
            ItemKind::Tool => "tool",
            ItemKind::Cell => "cell",
            ItemKind::Test => "test",
            ItemKind::Job => "job",
            ItemKind::Model => "model",
            ItemKind::Calibration => "calibration",
            ItemKind::Defaults => "defaults",
        }
    }

    pub fn of(keyword: &str) -> Option<ItemKind> {
        ItemKind::ALL.into_iter().find(|k| k.name() == keyword)
    }

    /// The kinds a script may define (`defaults` is the stdlib's).
    pub(crate) fn in_scripts() -> impl Iterator<Item = &'static str> {
        ItemKind::ALL
            .into_iter()
            .filter(|k| *k != ItemKind::Defaults)
            .map(ItemKind::name)
    }
}

impl std::fmt::Display for ItemKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub kind: NodeKind,
    /// Where the value was written (for an override, the override's span).
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum NodeKind {
    Quantity(Quantity),
    Tuple(Vec<(Quantity, Span)>),
    Str(String),
    /// An optional part switched off.
    Off,
    Map(Map),
    /// A named item, expanded: its kind (`controller`), name and fields. The fields are
    /// shared: every routine of a library takes the same cell, tool and controller.
    Item {
        kind: ItemKind,
        name: Rc<str>,
        fields: SharedMap,
    },
    Compare(CompareOp, Quantity),
    /// A value whose error was already reported; reading it reports nothing more.
    Error,
}

/// Fields in the order they were written.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Map {
    pub entries: Vec<Entry>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Shared, so copying a tree (every derivation does) copies no text.
    pub key: Rc<str>,
    pub key_span: Span,
    pub value: Node,
}

impl Map {
    pub fn get(&self, key: &str) -> Option<&Node> {
        self.entries.iter().find(|e| &*e.key == key).map(|e| &e.value)
    }

    pub fn entry(&self, key: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| &*e.key == key)
    }

    fn get_mut(&mut self, key: &str) -> Option<&mut Entry> {
        self.entries.iter_mut().find(|e| &*e.key == key)
    }

    /// Sets a key, keeping its position if it exists.
    pub fn insert(&mut self, key: &str, key_span: Span, value: Node) {
        match self.get_mut(key) {
            Some(entry) => entry.value = value,
            None => self.entries.push(Entry {
                key: Rc::from(key),
                key_span,
                value,
            }),
        }
    }
}

/// A [`Map`] shared by every tree that names the same item: copying it copies a pointer, and
/// two copies compare equal without walking them. Changed copy-on-write.
#[derive(Debug, Clone, Default)]
pub struct SharedMap(Rc<Map>);

impl SharedMap {
    pub fn new(map: Map) -> Self {
        SharedMap(Rc::new(map))
    }

    /// The map to change: this copy's own (cloned first if another tree shares it).
    pub fn make_mut(&mut self) -> &mut Map {
        Rc::make_mut(&mut self.0)
    }

    /// The map itself, cloned only if another tree shares it.
    pub fn into_map(self) -> Map {
        Rc::unwrap_or_clone(self.0)
    }
}

impl std::ops::Deref for SharedMap {
    type Target = Map;

    fn deref(&self) -> &Map {
        &self.0
    }
}

impl PartialEq for SharedMap {
    fn eq(&self, other: &Self) -> bool {
        Rc::ptr_eq(&self.0, &other.0) || *self.0 == *other.0
    }
}

impl Node {
    pub fn new(kind: NodeKind, span: Span) -> Self {
        Node { kind, span }
    }

    /// The fields of a map or an item.
    pub fn fields(&self) -> Option<&Map> {
        match &self.kind {
            NodeKind::Map(map) => Some(map),
            NodeKind::Item { fields, .. } => Some(fields),
            _ => None,
        }
    }

    fn fields_mut(&mut self) -> Option<&mut Map> {
        match &mut self.kind {
            NodeKind::Map(map) => Some(map),
            NodeKind::Item { fields, .. } => Some(fields.make_mut()),
            _ => None,
        }
    }
}

/// Deep merge: `over` replaces `base` field by field. A block over a block (or over a named
/// item) merges recursively, keeping every field the override does not name; anything else
/// replaces the base value whole (`swivel: off`, a new quantity, another item).
pub fn merge(base: &Node, over: &Node) -> Node {
    // Only a block over a block keeps anything of the base: skip copying it otherwise.
    if !keeps_base(base, over) {
        return over.clone();
    }
    merge_onto(base.clone(), over)
}

/// [`merge`] into a base the caller owns (a derivation's own copy of its base): no second copy.
pub fn merge_onto(mut base: Node, over: &Node) -> Node {
    if !keeps_base(&base, over) {
        return over.clone();
    }
    merge_into(&mut base, over);
    base
}

fn keeps_base(base: &Node, over: &Node) -> bool {
    base.fields().is_some() && matches!(over.kind, NodeKind::Map(_))
}

fn merge_into(base: &mut Node, over: &Node) {
    match (base.fields_mut(), &over.kind) {
        (Some(base_fields), NodeKind::Map(over_fields)) => {
            for entry in &over_fields.entries {
                match base_fields.get_mut(&entry.key) {
                    Some(existing) => merge_into(&mut existing.value, &entry.value),
                    None => base_fields.entries.push(entry.clone()),
                }
            }
        }
        _ => *base = over.clone(),
    }
}

/// Sets the value at a dotted path (`swivel.amplitude`), creating blocks on the way; a value
/// that is not a block (e.g. `off`) on the way is replaced by one.
pub fn set_path(root: &mut Node, path: &[&str], value: Node) {
    let Some((first, rest)) = path.split_first() else {
        *root = value;
        return;
    };
    if root.fields_mut().is_none() {
        root.kind = NodeKind::Map(Map::default());
    }
    let span = value.span;
    if let Some(fields) = root.fields_mut() {
        if fields.get(first).is_none() {
            fields.insert(first, span, Node::new(NodeKind::Map(Map::default()), span));
        }
        if let Some(entry) = fields.get_mut(first) {
            set_path(&mut entry.value, rest, value);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::Dim;

    fn q(value: f64) -> Node {
        Node::new(
            NodeKind::Quantity(Quantity::new(value, Dim::LENGTH)),
            Span::default(),
        )
    }

    fn map(entries: Vec<(&str, Node)>) -> Node {
        let mut m = Map::default();
        for (k, v) in entries {
            m.insert(k, Span::default(), v);
        }
        Node::new(NodeKind::Map(m), Span::default())
    }

    #[test]
    fn override_replaces_only_the_fields_it_names() {
        let base = map(vec![
            ("dive", map(vec![("curve", q(1.0))])),
            ("drag", map(vec![("length", q(0.25)), ("speed", q(0.04))])),
        ]);
        let over = map(vec![("drag", map(vec![("length", q(0.3))]))]);
        let merged = merge(&base, &over);
        let drag = merged.fields().and_then(|f| f.get("drag")).and_then(Node::fields);
        assert_eq!(drag.and_then(|d| d.get("length")), Some(&q(0.3)));
        assert_eq!(drag.and_then(|d| d.get("speed")), Some(&q(0.04)));
        assert!(merged.fields().is_some_and(|f| f.get("dive").is_some()));
    }

    #[test]
    fn off_replaces_a_whole_part_and_a_block_revives_it() {
        let base = map(vec![("swivel", map(vec![("amplitude", q(0.1))]))]);
        let off = map(vec![("swivel", Node::new(NodeKind::Off, Span::default()))]);
        let merged = merge(&base, &off);
        assert_eq!(
            merged.fields().and_then(|f| f.get("swivel")).map(|n| &n.kind),
            Some(&NodeKind::Off)
        );
        let revived = merge(&merged, &map(vec![("swivel", map(vec![("amplitude", q(0.2))]))]));
        let swivel = revived
            .fields()
            .and_then(|f| f.get("swivel"))
            .and_then(Node::fields);
        assert_eq!(swivel.and_then(|s| s.get("amplitude")), Some(&q(0.2)));
    }

    #[test]
    fn set_path_creates_and_replaces() {
        let mut root = map(vec![("swivel", Node::new(NodeKind::Off, Span::default()))]);
        set_path(&mut root, &["swivel", "amplitude"], q(0.5));
        set_path(&mut root, &["controller", "stiffness", "linear"], q(600.0));
        let swivel = root.fields().and_then(|f| f.get("swivel")).and_then(Node::fields);
        assert_eq!(swivel.and_then(|s| s.get("amplitude")), Some(&q(0.5)));
        let linear = root
            .fields()
            .and_then(|f| f.get("controller"))
            .and_then(Node::fields)
            .and_then(|c| c.get("stiffness"))
            .and_then(Node::fields)
            .and_then(|s| s.get("linear"));
        assert_eq!(linear, Some(&q(600.0)));
    }
}
