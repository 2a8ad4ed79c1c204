//! Name resolution: modules (the file being checked, files it `use`s, the stdlib embedded in the
//! binary), `let` bindings, user primitives (`use "wiggle.rhai" as wiggle;`, `use
//! std::primitives::chop;`), and named items resolved on demand — derivation from a base, the
//! override merged on top, cycles reported. Names resolve in the file's scope, then in the stdlib.
//!
//! This file holds the workspace (modules, the source map, the diagnostics) and what a module
//! declares (`let`s, items); by concern: `uses.rs` (`use` items), `resolve.rs` (looking names up),
//! `derive.rs` (items resolved on demand from their bases), `evaluate.rs` (values, and text from the
//! command line).

use super::eval::Evaluated;
use super::routine::SharedReads;
use super::stdlib;
pub use super::tree::ItemKind;
use super::tree::{Map, Node};
use crate::diag::{Diagnostic, suggest};
use crate::parse::{self, ast};
use crate::primitive::Script;
use crate::source::{FileId, SourceMap, Span};
use crate::units;
use std::collections::{HashMap, HashSet};
use std::rc::Rc;
use std::sync::Arc;

mod derive;
mod evaluate;
mod resolve;
mod uses;

/// Built-in roots a controller derives from.
pub const CONTROLLER_TYPES: &[&str] = &["raic", "impedance"];

/// A module of a [`Workspace`]: the index of one loaded file, handed out by
/// [`Workspace::load_module`] (a typed index, so a module can't be mixed up with a definition or
/// primitive index).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ModuleId(usize);

impl std::ops::Index<ModuleId> for Vec<Module> {
    type Output = Module;
    fn index(&self, id: ModuleId) -> &Module {
        &self[id.0]
    }
}

impl std::ops::IndexMut<ModuleId> for Vec<Module> {
    fn index_mut(&mut self, id: ModuleId) -> &mut Module {
        &mut self[id.0]
    }
}

/// One parsed file and its names.
#[derive(Debug)]
pub struct Module {
    pub file: FileId,
    /// `controllers` for `std::controllers`; the file name otherwise.
    pub name: String,
    pub is_std: bool,
    pub definitions: Vec<Definition>,
    /// Index of each definition by name.
    by_name: HashMap<String, usize>,
    lets: HashMap<String, (Evaluated, Span)>,
    uses: HashMap<String, Binding>,
}

/// A definition with its kind resolved once, when its file was loaded. The syntax is shared:
/// resolving an item holds it while the workspace changes, without copying the tree.
#[derive(Debug, Clone)]
pub struct Definition {
    pub kind: ItemKind,
    pub syntax: Rc<ast::Definition>,
}

#[derive(Debug, Clone)]
enum Binding {
    Item(ModuleId, String),
    Module(ModuleId),
    /// A user primitive: an index into [`Workspace::primitives`].
    Primitive(usize),
}

impl Module {
    /// No item at all (whitespace and comments only, or nothing): not an error, but never what
    /// was meant, so `shovel check` warns.
    pub fn is_empty(&self) -> bool {
        self.definitions.is_empty() && self.lets.is_empty() && self.uses.is_empty()
    }

    pub fn definition(&self, name: &str) -> Option<&Definition> {
        self.by_name.get(name).map(|&i| &self.definitions[i])
    }

    /// The names of the module's items of `kind`, in the order written.
    pub fn names_of(&self, kind: ItemKind) -> impl Iterator<Item = &str> {
        self.definitions
            .iter()
            .filter(move |d| d.kind == kind)
            .map(|d| d.syntax.name.name.as_str())
    }
}

/// What a name stands for.
pub enum Lookup {
    Value(Evaluated),
    Item(Node),
    /// Already reported.
    Failed,
}

/// Everything a check run has loaded, and the diagnostics found so far.
pub struct Workspace {
    pub sources: SourceMap,
    pub modules: Vec<Module>,
    pub diagnostics: Vec<Diagnostic>,
    resolved: HashMap<(ModuleId, String), Option<Rc<Node>>>,
    resolving: HashSet<(ModuleId, String)>,
    std_modules: Vec<ModuleId>,
    /// `std::defaults::routine`, resolved once.
    routine_defaults: Option<Map>,
    /// Every primitive script loaded, once per file (`None`: it failed to load, reported).
    primitives: Vec<(FileId, Option<Arc<Script>>)>,
    /// The items routines name, read once each.
    pub(crate) shared_reads: SharedReads,
}

impl Default for Workspace {
    fn default() -> Self {
        Self::new()
    }
}

impl Workspace {
    /// A workspace with the stdlib loaded.
    pub fn new() -> Self {
        let mut ws = Workspace {
            sources: SourceMap::new(),
            modules: Vec::new(),
            diagnostics: Vec::new(),
            resolved: HashMap::new(),
            resolving: HashSet::new(),
            std_modules: Vec::new(),
            routine_defaults: None,
            primitives: Vec::new(),
            shared_reads: SharedReads::default(),
        };
        for (name, text) in stdlib::FILES {
            let file = ws.sources.add(format!("std/{name}.dig"), None, *text);
            let module = ws.load_module(file, name, true);
            ws.std_modules.push(module);
        }
        ws
    }

    /// The module loaded from `file`, if any.
    pub fn module_of_file(&self, file: FileId) -> Option<ModuleId> {
        self.modules.iter().position(|m| m.file == file).map(ModuleId)
    }

    /// Every loaded module, in load order (the stdlib's first).
    pub fn module_ids(&self) -> impl Iterator<Item = ModuleId> + use<> {
        (0..self.modules.len()).map(ModuleId)
    }

    /// Parses a file already in the source map and registers its names; returns its module.
    pub fn load_module(&mut self, file: FileId, name: &str, is_std: bool) -> ModuleId {
        if let Some(existing) = self.modules.iter().position(|m| m.file == file) {
            return ModuleId(existing);
        }
        let (ast, mut diagnostics) = parse::parse_file(file, &self.sources.get(file).text);
        self.diagnostics.append(&mut diagnostics);
        let index = ModuleId(self.modules.len());
        self.modules.push(Module {
            file,
            name: name.to_string(),
            is_std,
            definitions: Vec::new(),
            by_name: HashMap::new(),
            lets: HashMap::new(),
            uses: HashMap::new(),
        });
        for item in ast.items {
            match item {
                ast::Item::Use(item) => self.add_use(index, &item),
                ast::Item::Let(item) => self.add_let(index, &item),
                ast::Item::Definition(def) => self.add_definition(index, def),
            }
        }
        index
    }

    /// Loads a script from disk (a `use "path";` or a command-line file).
    pub fn load_path(&mut self, path: &std::path::Path) -> std::io::Result<ModuleId> {
        let file = self.sources.load(path)?;
        let name = path
            .file_stem()
            .map_or("script".into(), |s| s.to_string_lossy().into_owned());
        Ok(self.load_module(file, &name, stdlib::is_stdlib_source(path)))
    }

    fn add_definition(&mut self, module: ModuleId, def: ast::Definition) {
        let Some(kind) = self.item_kind(module, &def.kind) else {
            return;
        };
        let m = &self.modules[module];
        let previous = m.definition(&def.name.name).map(|d| d.syntax.name.span);
        let clashes_let = m.lets.get(&def.name.name).map(|(_, span)| *span);
        if let Some(first) = previous.or(clashes_let) {
            self.diagnostics.push(
                Diagnostic::error(def.name.span, format!("`{}` is defined twice", def.name.name))
                    .with_label("second definition")
                    .with_extra(first, "first defined here"),
            );
            return;
        }
        let m = &mut self.modules[module];
        m.by_name.insert(def.name.name.clone(), m.definitions.len());
        m.definitions.push(Definition {
            kind,
            syntax: Rc::new(def),
        });
    }

    /// The kind a definition's keyword names, or `None` with the unknown keyword reported
    /// (`defaults` is known only in the stdlib's own files).
    fn item_kind(&mut self, module: ModuleId, keyword: &ast::Ident) -> Option<ItemKind> {
        let kind = ItemKind::of(&keyword.name);
        if kind == Some(ItemKind::Defaults) && !self.modules[module].is_std {
            self.diagnostics.push(
                Diagnostic::error(keyword.span, "`defaults` items belong to the stdlib")
                    .with_label("a script's defaults would change nothing")
                    .with_hint("share fields by derivation instead: `routine mine = base { … }`"),
            );
            return None;
        }
        if kind.is_none() {
            let mut diag = Diagnostic::error(keyword.span, format!("unknown item kind `{}`", keyword.name))
                .with_label("not an item kind");
            if let Some(s) = suggest(&keyword.name, ItemKind::in_scripts()) {
                diag = diag.with_hint(format!("did you mean `{s}`?"));
            } else {
                let kinds: Vec<String> = ItemKind::in_scripts().map(|k| format!("`{k}`")).collect();
                diag = diag.with_hint(format!("items are {}", kinds.join(", ")));
            }
            self.diagnostics.push(diag);
        }
        kind
    }

    fn add_let(&mut self, module: ModuleId, item: &ast::Let) {
        let name = &item.name.name;
        if let Some(long) = units::unit_long_name(name) {
            self.diagnostics.push(
                Diagnostic::error(
                    item.name.span,
                    format!("`{name}` is the unit {long}; it cannot name a binding"),
                )
                .with_label("a unit name")
                .with_hint("unit names are reserved; choose another name"),
            );
            return;
        }
        if let Some((_, first)) = self.modules[module].lets.get(name) {
            let first = *first;
            self.diagnostics.push(
                Diagnostic::error(item.name.span, format!("`{name}` is defined twice"))
                    .with_label("second definition")
                    .with_extra(first, "first defined here"),
            );
            return;
        }
        let value = self.eval(module, &item.value);
        self.modules[module]
            .lets
            .insert(name.clone(), (value, item.name.span));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::tree::NodeKind;
    use crate::units::{Dim, Quantity};

    #[test]
    fn command_line_values_evaluate_with_units_and_stdlib_names() {
        let mut ws = Workspace::new();
        let node = ws.eval_text("--set swivel.amplitude", "pi/8 rad");
        let expected = Quantity::new(std::f64::consts::PI / 8.0, Dim::ANGLE);
        assert_eq!(node.map(|n| n.kind), Some(NodeKind::Quantity(expected)));
        let node = ws.eval_text(
            "--set controller",
            "raic_paper { stiffness: { linear: 600 N/m } }",
        );
        assert!(matches!(node.map(|n| n.kind), Some(NodeKind::Item { name, .. }) if &*name == "raic_paper"));
        assert!(ws.diagnostics.is_empty());
        assert_eq!(ws.eval_text("--set dive.curve", "0.5 cms"), None);
        assert!(ws.diagnostics[0].message.contains("unknown unit `cms`"));
    }
}
