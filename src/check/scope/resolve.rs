//! Looking names up: a path in a module's scope (its `let`s, items and `use`s), then the
//! stdlib's; an unknown name is a diagnostic with the nearest known one as a suggestion.

use super::{Binding, Lookup, ModuleId, Workspace};
use crate::diag::{Diagnostic, suggest};
use crate::parse::ast;
use crate::units;
use std::rc::Rc;

impl Workspace {
    pub(super) fn has_definition(&self, module: ModuleId, name: &str) -> bool {
        self.modules[module].by_name.contains_key(name)
    }

    /// The module whose item a bare `name` written in `module` stands for, as [`Self::lookup`]
    /// resolves it (own items, then `use` bindings, then the stdlib), and the item's name there.
    pub fn item_home(&self, module: ModuleId, name: &str) -> Option<(ModuleId, String)> {
        if self.has_definition(module, name) {
            return Some((module, name.to_owned()));
        }
        if let Some(Binding::Item(m, item)) = self.modules[module].uses.get(name) {
            return Some((*m, item.clone()));
        }
        self.std_modules
            .iter()
            .copied()
            .find(|&m| self.has_definition(m, name))
            .map(|m| (m, name.to_owned()))
    }

    /// `std::controllers::raic_paper`, `std::controllers`, `alias::item`.
    pub(super) fn resolve_path_target(&mut self, module: ModuleId, path: &ast::Path) -> Option<Binding> {
        let segments: Vec<&str> = path.segments.iter().map(|s| s.name.as_str()).collect();
        let (target_module, rest) = match segments.as_slice() {
            ["std", module_name, rest @ ..] => match self.std_module(module_name) {
                Some(m) => (m, rest),
                None => {
                    let names: Vec<String> = self
                        .std_modules
                        .iter()
                        .map(|&m| self.modules[m].name.clone())
                        .collect();
                    let mut diag = Diagnostic::error(
                        path.segments[1].span,
                        format!("the stdlib has no module `{module_name}`"),
                    )
                    .with_label("not a stdlib module");
                    if let Some(s) = suggest(module_name, names.iter().map(String::as_str)) {
                        diag = diag.with_hint(format!("did you mean `std::{s}`?"));
                    } else {
                        diag = diag.with_hint(format!("stdlib modules: {}", names.join(", ")));
                    }
                    self.diagnostics.push(diag);
                    return None;
                }
            },
            [alias, rest @ ..] if rest.len() == 1 => {
                match self.modules[module].uses.get(*alias) {
                    Some(Binding::Module(m)) => (*m, rest),
                    _ => {
                        self.diagnostics.push(
                        Diagnostic::error(path.segments[0].span, format!("`{alias}` is not a module"))
                            .with_label("no module of this name")
                            .with_hint("modules are `std::…` or a file brought in with `use \"file.dig\" as name;`"),
                    );
                        return None;
                    }
                }
            }
            _ => {
                self.diagnostics.push(
                    Diagnostic::error(path.span, format!("cannot resolve `{}`", path.text()))
                        .with_hint("write `std::module::item` or `alias::item`"),
                );
                return None;
            }
        };
        match rest {
            [] => Some(Binding::Module(target_module)),
            [item] if self.has_definition(target_module, item) => {
                Some(Binding::Item(target_module, item.to_string()))
            }
            [item] => {
                let names: Vec<String> = self.modules[target_module]
                    .definitions
                    .iter()
                    .map(|d| d.syntax.name.name.clone())
                    .collect();
                let module_name = self.modules[target_module].name.clone();
                let mut diag =
                    Diagnostic::error(path.last().span, format!("`{module_name}` has no item `{item}`"))
                        .with_label("not found");
                if let Some(s) = suggest(item, names.iter().map(String::as_str)) {
                    diag = diag.with_hint(format!("did you mean `{s}`?"));
                }
                self.diagnostics.push(diag);
                None
            }
            _ => {
                self.diagnostics.push(Diagnostic::error(
                    path.span,
                    format!("cannot resolve `{}`", path.text()),
                ));
                None
            }
        }
    }

    /// What a name in an expression or a base position stands for.
    pub fn lookup(&mut self, module: ModuleId, path: &ast::Path) -> Lookup {
        if path.segments.len() > 1 {
            return match self.resolve_path_target(module, path) {
                Some(Binding::Item(m, name)) => self.item_or_failed(m, &name),
                Some(Binding::Module(_) | Binding::Primitive(_)) => {
                    self.diagnostics.push(
                        Diagnostic::error(path.span, format!("`{}` is a module, not a value", path.text()))
                            .with_hint("name an item in it: `module::item`"),
                    );
                    Lookup::Failed
                }
                None => Lookup::Failed,
            };
        }
        let name = path.last().name.as_str();
        if let Some((value, _)) = self.modules[module].lets.get(name) {
            return Lookup::Value(value.clone());
        }
        if self.has_definition(module, name) {
            return self.item_or_failed(module, name);
        }
        if let Some(binding) = self.modules[module].uses.get(name).cloned() {
            return match binding {
                Binding::Item(m, item) => self.item_or_failed(m, &item),
                Binding::Primitive(_) => {
                    self.diagnostics.push(
                        Diagnostic::error(path.span, format!("`{name}` is a primitive, not a value"))
                            .with_label("a Rhai primitive")
                            .with_hint(format!("use it as a part of a routine: `{name} {{ ... }}`")),
                    );
                    Lookup::Failed
                }
                Binding::Module(_) => {
                    self.diagnostics.push(Diagnostic::error(
                        path.span,
                        format!("`{name}` is a module, not a value"),
                    ));
                    Lookup::Failed
                }
            };
        }
        if let Some(m) = self
            .std_modules
            .iter()
            .copied()
            .find(|&m| self.has_definition(m, name))
        {
            return self.item_or_failed(m, name);
        }
        let std_let = self
            .std_modules
            .iter()
            .find_map(|&m| self.modules[m].lets.get(name));
        if let Some((value, _)) = std_let {
            return Lookup::Value(value.clone());
        }
        self.report_unknown_name(module, path);
        Lookup::Failed
    }

    pub(super) fn report_unknown_name(&mut self, module: ModuleId, path: &ast::Path) {
        let name = path.last().name.as_str();
        let mut candidates: Vec<String> = Vec::new();
        for &m in std::iter::once(&module).chain(self.std_modules.iter()) {
            let md = &self.modules[m];
            candidates.extend(md.definitions.iter().map(|d| d.syntax.name.name.clone()));
            if m == module {
                candidates.extend(md.lets.keys().cloned());
                candidates.extend(md.uses.keys().cloned());
            }
        }
        let mut diag = if let Some(long) = units::unit_long_name(name) {
            Diagnostic::error(path.span, format!("`{name}` is the unit {long}, not a value"))
                .with_label("a unit")
                .with_hint(format!("a unit follows a number: write e.g. `2 {name}`"))
        } else {
            Diagnostic::error(path.span, format!("unknown name `{name}`")).with_label("not defined")
        };
        if units::unit_long_name(name).is_none()
            && let Some(s) = suggest(name, candidates.iter().map(String::as_str))
        {
            diag = diag.with_hint(format!("did you mean `{s}`?"));
        }
        self.diagnostics.push(diag);
    }

    pub(super) fn item_or_failed(&mut self, module: ModuleId, name: &str) -> Lookup {
        match self.resolve_item(module, name) {
            Some(node) => Lookup::Item(Rc::unwrap_or_clone(node)),
            None => Lookup::Failed,
        }
    }
}
