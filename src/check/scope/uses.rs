//! `use` items: another script's items brought in under an alias (`use "other.dig" as lib;`),
//! stdlib items (`use std::controllers::raic_paper;`), and Rhai primitives (`use "wiggle.rhai"
//! as wiggle;`, `use std::primitives::chop;`), loaded and bound in the using module.

use super::{Binding, ModuleId, Workspace};
use crate::check::stdlib;
use crate::diag::{Diagnostic, suggest};
use crate::parse::ast;
use crate::primitive::Script;
use crate::source::{FileId, Span};
use std::path::{Path, PathBuf};
use std::sync::Arc;

impl Workspace {
    /// Checks a primitive script given on its own (`shovel check rake.rhai`) exactly as a `use`
    /// loads it: compiled in the sandbox, `params` and `offset` found with their arities, and
    /// `params` run and its units read. `offset` is not called: its answers depend on the values
    /// a routine gives the parameters, so they are checked when a routine using it compiles.
    /// A script also `use`d in the same run is loaded, and any problem reported, once. Returns
    /// whether it loaded.
    pub fn check_primitive_path(&mut self, path: &Path) -> std::io::Result<bool> {
        let file = self.sources.load(path)?;
        if let Some((_, loaded)) = self.primitives.iter().find(|(f, _)| *f == file) {
            return Ok(loaded.is_some());
        }
        let source = self.sources.get(file);
        let loaded = match Script::load(file, &source.name, &source.text) {
            Ok(script) => Some(Arc::new(script)),
            Err(err) => {
                self.diagnostics.push(err.to_diagnostic());
                None
            }
        };
        let ok = loaded.is_some();
        self.primitives.push((file, loaded));
        Ok(ok)
    }

    pub(super) fn add_use(&mut self, module: ModuleId, item: &ast::Use) {
        match &item.target {
            ast::UseTarget::Path(path)
                if path.segments.len() >= 2
                    && path.segments[0].name == "std"
                    && path.segments[1].name == "primitives" =>
            {
                self.use_std_primitive(module, item, path);
            }
            ast::UseTarget::Path(path) => {
                let alias = item.alias.as_ref().unwrap_or(path.last()).name.clone();
                let binding = match self.resolve_path_target(module, path) {
                    Some(binding) => binding,
                    None => return,
                };
                self.modules[module].uses.insert(alias, binding);
            }
            ast::UseTarget::File { path, span } => self.add_use_file(module, item, path, *span),
        }
    }

    pub(super) fn add_use_file(&mut self, module: ModuleId, item: &ast::Use, path: &str, span: Span) {
        if path.ends_with(".rhai") {
            self.add_use_script(module, item, path, span);
            return;
        }
        let Some(alias) = &item.alias else {
            self.diagnostics.push(
                Diagnostic::error(item.span, "a file `use` needs a name").with_hint(format!(
                    "write `use \"{path}\" as name;` and refer to its items as `name::item`"
                )),
            );
            return;
        };
        let dir = self.sources.get(self.modules[module].file).dir.clone();
        let full = match dir {
            Some(dir) => dir.join(path),
            None => PathBuf::from(path),
        };
        match self.load_path(&full) {
            Ok(target) => {
                self.modules[module]
                    .uses
                    .insert(alias.name.clone(), Binding::Module(target));
            }
            Err(err) => self.diagnostics.push(
                Diagnostic::error(span, format!("cannot read `{}`: {err}", full.display()))
                    .with_label("this file")
                    .with_hint("paths in `use` are relative to the file that uses them"),
            ),
        }
    }

    /// `use "chop.rhai" as chop;`: loads the script (relative to the file) as a primitive.
    pub(super) fn add_use_script(&mut self, module: ModuleId, item: &ast::Use, path: &str, span: Span) {
        let Some(alias) = &item.alias else {
            let stem = std::path::Path::new(path)
                .file_stem()
                .map_or("name".into(), |s| s.to_string_lossy().into_owned());
            self.diagnostics.push(
                Diagnostic::error(item.span, "a primitive `use` needs a name").with_hint(format!(
                    "write `use \"{path}\" as {stem};` and give the routine a part `{stem} {{ ... }}`"
                )),
            );
            return;
        };
        let dir = self.sources.get(self.modules[module].file).dir.clone();
        let full = match dir {
            Some(dir) => dir.join(path),
            None => PathBuf::from(path),
        };
        let file = match self.sources.load(&full) {
            Ok(file) => file,
            Err(err) => {
                self.diagnostics.push(
                    Diagnostic::error(span, format!("cannot read `{}`: {err}", full.display()))
                        .with_label("this file")
                        .with_hint("paths in `use` are relative to the file that uses them"),
                );
                return;
            }
        };
        self.bind_primitive(module, alias, file, span);
    }

    /// Binds `alias` in `module` to the primitive script in `file` (loaded once per file).
    pub(super) fn bind_primitive(
        &mut self,
        module: ModuleId,
        alias: &ast::Ident,
        file: FileId,
        used_at: Span,
    ) {
        if let Some((part, _)) = crate::check::routine::PARTS
            .iter()
            .find(|(p, _)| *p == alias.name)
        {
            self.diagnostics.push(
                Diagnostic::error(
                    alias.span,
                    format!("`{part}` is a built-in part of a routine; a primitive needs another name"),
                )
                .with_label("a built-in part")
                .with_hint(format!("bring it in under another name, e.g. `as rhai_{part}`")),
            );
            return;
        }
        let index = match self.primitives.iter().position(|(f, _)| *f == file) {
            Some(index) => index,
            None => {
                let source = self.sources.get(file);
                let loaded = match Script::load(file, &source.name, &source.text) {
                    Ok(script) => Some(Arc::new(script)),
                    Err(err) => {
                        self.diagnostics.push(
                            err.to_diagnostic()
                                .with_extra(used_at, "the primitive is used here"),
                        );
                        None
                    }
                };
                self.primitives.push((file, loaded));
                self.primitives.len() - 1
            }
        };
        // Bound even when it failed to load, so its parts are not reported again as unknown.
        self.modules[module]
            .uses
            .insert(alias.name.clone(), Binding::Primitive(index));
    }

    /// The primitive a routine's part `key` names: bound in the routine's own file, else in
    /// any loaded file (so a routine derived from another file's keeps that file's primitives).
    /// `Some(None)`: it names a primitive whose script failed to load (already reported).
    pub fn primitive_for_part(&self, file: FileId, key: &str) -> Option<Option<Arc<Script>>> {
        let own = self.modules.iter().position(|m| m.file == file);
        let others = (0..self.modules.len()).filter(|m| Some(*m) != own);
        own.into_iter()
            .chain(others)
            .find_map(|m| match self.modules[m].uses.get(key) {
                Some(Binding::Primitive(index)) => Some(self.primitives[*index].1.clone()),
                _ => None,
            })
    }

    /// `use std::primitives::chop [as name];`.
    pub(super) fn use_std_primitive(&mut self, module: ModuleId, item: &ast::Use, path: &ast::Path) {
        let segments = &path.segments;
        let Some(name) = segments.get(2).filter(|_| segments.len() == 3) else {
            let names: Vec<&str> = stdlib::PRIMITIVES.iter().map(|(n, _)| *n).collect();
            self.diagnostics.push(
                Diagnostic::error(path.span, "name one primitive of `std::primitives`").with_hint(format!(
                    "write e.g. `use std::primitives::chop;` (there are {})",
                    names.join(", ")
                )),
            );
            return;
        };
        let Some((_, text)) = stdlib::PRIMITIVES.iter().find(|(n, _)| *n == name.name) else {
            let mut diag =
                Diagnostic::error(name.span, format!("the stdlib has no primitive `{}`", name.name))
                    .with_label("not a stdlib primitive");
            let names = stdlib::PRIMITIVES.iter().map(|(n, _)| *n);
            if let Some(s) = suggest(&name.name, names) {
                diag = diag.with_hint(format!("did you mean `std::primitives::{s}`?"));
            } else {
                let names: Vec<&str> = stdlib::PRIMITIVES.iter().map(|(n, _)| *n).collect();
                diag = diag.with_hint(format!("stdlib primitives: {}", names.join(", ")));
            }
            self.diagnostics.push(diag);
            return;
        };
        let file = self
            .sources
            .add(format!("std/primitives/{}.rhai", name.name), None, *text);
        let alias = item.alias.as_ref().unwrap_or(name).clone();
        self.bind_primitive(module, &alias, file, item.span);
    }

    pub(super) fn std_module(&self, name: &str) -> Option<ModuleId> {
        self.std_modules
            .iter()
            .copied()
            .find(|&m| self.modules[m].name == name)
    }
}
