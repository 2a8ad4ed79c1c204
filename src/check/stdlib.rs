//! The standard library, embedded in the binary so `std::…` names resolve on any machine.
//! The files themselves live in `stdlib/` at the top of the repository.

/// `(module name, source)`; `std::<name>::<item>` addresses an item of a file.
pub const FILES: &[(&str, &str)] = &[
    ("controllers", include_str!("../../stdlib/controllers.dig")),
    ("tools", include_str!("../../stdlib/tools.dig")),
    ("cell", include_str!("../../stdlib/cell.dig")),
    ("defaults", include_str!("../../stdlib/defaults.dig")),
    ("terrains", include_str!("../../stdlib/terrains.dig")),
    // After `terrains`: an unqualified `pebbles` is the fitted terrain, `std::literature::pebbles`
    // the literature's.
    ("literature", include_str!("../../stdlib/literature.dig")),
];

/// The stdlib's primitives (`stdlib/primitives/*.rhai`), `(name, source)`: `use
/// std::primitives::<name>;` brings one into a file's scope.
pub const PRIMITIVES: &[(&str, &str)] = &[
    ("swivel", include_str!("../../stdlib/primitives/swivel.rhai")),
    ("twist", include_str!("../../stdlib/primitives/twist.rhai")),
    ("chop", include_str!("../../stdlib/primitives/chop.rhai")),
];

/// Whether `path` is one of the stdlib's own files on disk (`stdlib/defaults.dig`): a file of a
/// folder named `stdlib` with a stdlib module's name. `shovel check stdlib/` checks such a file as
/// the stdlib's (a `defaults` item is allowed there); `std::…` names still mean the embedded copy.
pub fn is_stdlib_source(path: &std::path::Path) -> bool {
    let in_stdlib_folder = path
        .parent()
        .and_then(|dir| dir.file_name())
        .is_some_and(|dir| dir == "stdlib");
    let named_like_a_module = path.extension().is_some_and(|ext| ext == "dig")
        && path
            .file_stem()
            .is_some_and(|stem| FILES.iter().any(|(name, _)| stem == *name));
    in_stdlib_folder && named_like_a_module
}

#[cfg(test)]
mod tests {
    use super::is_stdlib_source;
    use std::path::Path;

    #[test]
    fn only_a_stdlib_folders_module_files_are_the_stdlibs_own() {
        assert!(is_stdlib_source(Path::new("stdlib/defaults.dig")));
        assert!(is_stdlib_source(Path::new("/home/u/shovel/stdlib/terrains.dig")));
        assert!(
            !is_stdlib_source(Path::new("scripts/defaults.dig")),
            "not in a stdlib folder"
        );
        assert!(
            !is_stdlib_source(Path::new("stdlib/mine.dig")),
            "not a stdlib module's name"
        );
        assert!(
            !is_stdlib_source(Path::new("stdlib/defaults.rhai")),
            "not a script"
        );
        assert!(
            !is_stdlib_source(Path::new("stdlib/primitives/defaults.dig")),
            "a subfolder"
        );
    }
}
