//! Reads of shared items, remembered: every routine of a library names the same cell, tool and
//! controller (most through the stdlib defaults), and reading the same tree again gives the same
//! value. A read is keyed on the tree's contents, the spans inside included (two that compare
//! equal came from the same text), but not on where the item was named; only a clean read is
//! remembered, so a diagnostic is always made afresh and points at the routine that named it.

use super::tree::{Node, NodeKind};
use crate::diag::Diagnostic;

/// How many distinct trees of one kind are remembered (the most recent): a library names a
/// handful; a file whose every routine overrides its cell differently only costs the compares.
const CAPACITY: usize = 16;

/// The remembered reads of one kind of item.
#[derive(Debug)]
pub struct Memo<T> {
    entries: Vec<Entry<T>>,
}

#[derive(Debug)]
struct Entry<T> {
    contents: NodeKind,
    value: T,
}

impl<T> Default for Memo<T> {
    fn default() -> Self {
        Memo { entries: Vec::new() }
    }
}

impl<T: Clone> Memo<T> {
    /// `read(node)`, or what it gave for a tree of equal contents before without a diagnostic.
    pub fn read(
        &mut self,
        node: &Node,
        diags: &mut Vec<Diagnostic>,
        read: impl FnOnce(&Node, &mut Vec<Diagnostic>) -> Option<T>,
    ) -> Option<T> {
        if let Some(entry) = self.entries.iter().find(|e| e.contents == node.kind) {
            return Some(entry.value.clone());
        }
        let before = diags.len();
        let value = read(node, diags)?;
        if diags.len() == before {
            if self.entries.len() == CAPACITY {
                self.entries.remove(0);
            }
            self.entries.push(Entry {
                contents: node.kind.clone(),
                value: value.clone(),
            });
        }
        Some(value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::tree::NodeKind;
    use crate::source::{FileId, Span};
    use std::cell::Cell;

    fn text(value: &str, at: usize) -> Node {
        Node::new(
            NodeKind::Str(value.into()),
            Span::new(FileId::default(), at..at + 1),
        )
    }

    /// Equal contents are read once, wherever they were named; other contents are read anew;
    /// a read that reported something is not remembered (its report is made at every use).
    #[test]
    fn equal_contents_read_once_and_a_reported_read_every_time() {
        let reads = Cell::new(0);
        let read = |node: &Node, diags: &mut Vec<Diagnostic>| {
            reads.set(reads.get() + 1);
            match &node.kind {
                NodeKind::Str(s) if s == "odd" => {
                    diags.push(Diagnostic::warning(node.span, "odd"));
                    Some(s.clone())
                }
                NodeKind::Str(s) => Some(s.clone()),
                _ => None,
            }
        };
        let mut memo = Memo::default();
        let mut diags = Vec::new();
        assert_eq!(
            memo.read(&text("lab", 0), &mut diags, read).as_deref(),
            Some("lab")
        );
        assert_eq!(
            memo.read(&text("lab", 7), &mut diags, read).as_deref(),
            Some("lab")
        );
        assert_eq!(reads.get(), 1);
        memo.read(&text("box", 0), &mut diags, read);
        assert_eq!(reads.get(), 2);
        memo.read(&text("odd", 0), &mut diags, read);
        memo.read(&text("odd", 0), &mut diags, read);
        assert_eq!((reads.get(), diags.len()), (4, 2));
    }

    /// Past its capacity the oldest tree is forgotten (and read again when it comes back).
    #[test]
    fn the_oldest_tree_is_forgotten_past_the_capacity() {
        let reads = Cell::new(0);
        let read = |_: &Node, _: &mut Vec<Diagnostic>| {
            reads.set(reads.get() + 1);
            Some(())
        };
        let mut memo = Memo::default();
        let mut diags = Vec::new();
        let names: Vec<String> = (0..=CAPACITY).map(|i| format!("cell{i}")).collect();
        for name in &names {
            memo.read(&text(name, 0), &mut diags, read);
        }
        memo.read(&text(&names[CAPACITY], 0), &mut diags, read);
        assert_eq!(reads.get(), CAPACITY + 1, "the newest is remembered");
        memo.read(&text(&names[0], 0), &mut diags, read);
        assert_eq!(reads.get(), CAPACITY + 2, "the first was forgotten");
    }
}
