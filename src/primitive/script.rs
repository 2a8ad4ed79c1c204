//! Loading a primitive script (the checker's side): compile it in the sandbox, find its two
//! functions, and read the parameters it declares — each a name and a unit string such as
//! `"rad"`, `"rad/s"` or `"m"`, parsed with the language's own unit table — so that a routine's
//! `chop { amplitude: 2 cm }` is unit-checked like any built-in part.

use super::error::{PrimitiveError, ScriptText};
use super::sandbox::engine;
use crate::source::{FileId, Span};
use crate::units::{self, Dim};
use rhai::{AST, CallFnOptions, Dynamic, Scope};

/// The function that declares the parameters: `fn params() { #{ amplitude: "m" } }`.
pub const PARAMS_FN: &str = "params";
/// The function asked once per sample: `fn offset(t, phase, p) { #{ yaw: ..., z: ... } }`.
pub const OFFSET_FN: &str = "offset";

/// A parameter a script declares.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub name: String,
    /// What a routine must give; the script always receives the value in SI.
    pub dim: Dim,
    /// The unit string as declared (`"rad/s"`).
    pub unit: String,
}

/// A loaded script: its text, its compiled functions (top-level statements are dropped: only
/// the functions ever run) and its parameters.
#[derive(Clone)]
pub struct Script {
    /// The file's name as diagnostics show it (`scripts/x/chop.rhai`, `std/primitives/chop.rhai`).
    pub name: String,
    pub file: FileId,
    pub text: String,
    pub params: Vec<Param>,
    pub(crate) ast: AST,
}

impl std::fmt::Debug for Script {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Script")
            .field("name", &self.name)
            .field("params", &self.params)
            .finish_non_exhaustive()
    }
}

impl PartialEq for Script {
    /// The same file with the same text is the same script.
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name && self.text == other.text
    }
}

impl Script {
    /// Compiles a script and reads its parameters; every problem is an error in the script.
    pub fn load(file: FileId, name: &str, text: &str) -> Result<Script, Box<PrimitiveError>> {
        let source = ScriptText { file, name, text };
        let label = name.rsplit('/').next().unwrap_or(name);
        let ast = engine().compile(text).map_err(|err| {
            let mut bare = err.0.to_string();
            if bare.is_empty() {
                bare = err.to_string();
            }
            let mut e = source.error_at(label, err.position(), bare);
            e.label = "cannot be compiled".into();
            e.hint = Some(
                "the sandbox has no `eval`, `import`, file or clock access; a primitive is \
                 plain arithmetic on its arguments"
                    .into(),
            );
            e
        })?;
        let ast = ast.clone_functions_only();
        for (function, arity, signature) in [
            (PARAMS_FN, 0, "fn params() { #{ amplitude: \"m\" } }"),
            (OFFSET_FN, 3, "fn offset(t, phase, p) { #{ yaw: 0.0 } }"),
        ] {
            let found = ast.iter_functions().find(|f| f.name == function);
            match found {
                Some(f) if f.params.len() == arity => {}
                Some(f) => {
                    let mut e = source.error_in(
                        label,
                        source.function_span(function),
                        format!(
                            "`{function}` takes {arity} parameters, but the script's takes {}",
                            f.params.len()
                        ),
                    );
                    e.hint = Some(format!("write `{signature}`"));
                    return Err(Box::new(e));
                }
                None => {
                    let mut e = source.error_in(
                        label,
                        Span::new(file, 0..0),
                        format!("the script defines no `{function}` function"),
                    );
                    e.label = format!("needs `fn {function}`").replace("fn fn", "fn");
                    e.hint = Some(format!("a primitive defines `{signature}`"));
                    return Err(Box::new(e));
                }
            }
        }
        let declared = engine()
            .call_fn_with_options::<Dynamic>(
                CallFnOptions::new().eval_ast(false),
                &mut Scope::new(),
                &ast,
                PARAMS_FN,
                (),
            )
            .map_err(|err| source.eval_error(label, PARAMS_FN, &err))?;
        let params = read_params(&source, label, declared)?;
        Ok(Script {
            name: name.to_string(),
            file,
            text: text.to_string(),
            params,
            ast,
        })
    }

    /// The declared parameter of that name.
    pub fn param(&self, name: &str) -> Option<&Param> {
        self.params.iter().find(|p| p.name == name)
    }

    pub(crate) fn text(&self) -> ScriptText<'_> {
        ScriptText {
            file: self.file,
            name: &self.name,
            text: &self.text,
        }
    }
}

/// `#{ name: "unit", ... }` → parameters (in the map's order, which is alphabetical).
fn read_params(
    source: &ScriptText<'_>,
    label: &str,
    declared: Dynamic,
) -> Result<Vec<Param>, Box<PrimitiveError>> {
    let at_params = source.function_span(PARAMS_FN);
    let type_name = declared.type_name();
    let Some(map) = declared.try_cast::<rhai::Map>() else {
        let mut e = source.error_in(
            label,
            at_params,
            format!("`params` must return a map of parameter names to unit strings, not {type_name}"),
        );
        e.hint = Some("write `fn params() { #{ amplitude: \"m\", frequency: \"rad/s\" } }`".into());
        return Err(Box::new(e));
    };
    let mut params = Vec::with_capacity(map.len());
    for (name, unit) in map {
        // Point at where the name is written inside `params`, if it can be found.
        let span = find_after(source, at_params, &name).unwrap_or(at_params);
        let is_identifier = name.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_')
            && name.chars().all(|c| c.is_alphanumeric() || c == '_');
        if !is_identifier {
            return Err(Box::new(source.error_in(
                label,
                span,
                format!("parameter `{name}` is not a name a routine can write"),
            )));
        }
        let unit_type = unit.type_name();
        let Some(unit) = unit.into_immutable_string().ok() else {
            let mut e = source.error_in(
                label,
                span,
                format!("parameter `{name}` must be declared with a unit string, not {unit_type}"),
            );
            e.hint = Some(format!(
                "write `{name}: \"m\"` (or `\"rad\"`, `\"rad/s\"`, `\"\"` for a plain number)"
            ));
            return Err(Box::new(e));
        };
        let dim = parse_unit(&unit).map_err(|message| {
            let mut e = source.error_in(label, span, format!("parameter `{name}`: {message}"));
            e.label = "unknown unit".into();
            e
        })?;
        params.push(Param {
            name: name.to_string(),
            dim,
            unit: unit.to_string(),
        });
    }
    Ok(params)
}

/// The first occurrence of `word` after a span.
fn find_after(source: &ScriptText<'_>, after: Span, word: &str) -> Option<Span> {
    let from = after.end as usize;
    let found = source.text.get(from..)?.find(word)? + from;
    Some(Span::new(source.file, found..found + word.len()))
}

/// The dimension of a unit string as the language writes units: atoms from the unit table
/// joined by `*` and `/`, each with an optional `^n` (`"N*m/rad"`, `"m/s^2"`); `""` or `"1"`
/// is a plain number.
pub fn parse_unit(text: &str) -> Result<Dim, String> {
    let text = text.trim();
    if text.is_empty() || text == "1" {
        return Ok(Dim::NONE);
    }
    let mut atoms: Vec<(&str, i32)> = Vec::new();
    let mut sign = 1;
    let mut rest = text;
    loop {
        let end = rest.find(['*', '/']).unwrap_or(rest.len());
        let atom = rest[..end].trim();
        let (name, exponent) = match atom.split_once('^') {
            Some((name, e)) => {
                let e: i32 = e
                    .trim()
                    .parse()
                    .map_err(|_| format!("`{atom}` in `{text}`: an exponent is a whole number"))?;
                (name.trim(), e)
            }
            None => (atom, 1),
        };
        if name.is_empty() {
            return Err(format!("`{text}` is not a unit"));
        }
        if name != "1" {
            atoms.push((name, sign * exponent));
        }
        if end == rest.len() {
            break;
        }
        sign = if rest[end..].starts_with('/') { -1 } else { 1 };
        rest = &rest[end + 1..];
    }
    units::unit(atoms.iter().copied())
        .map(|(_, dim)| dim)
        .map_err(|err| match err.suggestion {
            Some(s) => format!("unknown unit `{}` in `{text}` (did you mean `{s}`?)", err.name),
            None => format!("unknown unit `{}` in `{text}`", err.name),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_strings_have_the_language_dimensions() {
        assert_eq!(parse_unit("m"), Ok(Dim::LENGTH));
        assert_eq!(parse_unit("rad/s"), Ok(Dim::ANGULAR_RATE));
        assert_eq!(parse_unit("Hz"), Ok(Dim::FREQUENCY));
        assert_eq!(parse_unit("m/s^2"), Ok(Dim::ACCELERATION));
        assert_eq!(parse_unit("N*m/rad"), Ok(Dim::ANGULAR_STIFFNESS));
        assert_eq!(parse_unit(""), Ok(Dim::NONE));
        assert_eq!(parse_unit("1/s"), Ok(Dim::FREQUENCY));
        let err = parse_unit("cms").unwrap_err();
        assert!(err.contains("did you mean `cm`"), "{err}");
        assert!(parse_unit("m/").is_err());
    }

    #[test]
    fn a_script_declares_its_parameters_with_units() {
        let text = "fn params() { #{ amplitude: \"m\", frequency: \"rad/s\" } }\n\
                    fn offset(t, phase, p) { #{ z: p.amplitude } }\n";
        let script = Script::load(FileId(0), "chop.rhai", text).unwrap();
        assert_eq!(script.param("amplitude").map(|p| p.dim), Some(Dim::LENGTH));
        assert_eq!(script.param("frequency").map(|p| p.dim), Some(Dim::ANGULAR_RATE));
    }

    #[test]
    fn load_errors_point_into_the_script() {
        let missing = Script::load(FileId(0), "a.rhai", "fn params() { #{} }\n").unwrap_err();
        assert!(
            missing.message.contains("no `offset` function"),
            "{}",
            missing.message
        );
        let bad_unit = Script::load(
            FileId(0),
            "b.rhai",
            "fn params() {\n  #{ depth: \"cms\" }\n}\nfn offset(t, phase, p) { #{} }\n",
        )
        .unwrap_err();
        assert_eq!(bad_unit.location, "b.rhai:2:6");
        assert!(
            bad_unit.message.contains("did you mean `cm`"),
            "{}",
            bad_unit.message
        );
        let syntax = Script::load(FileId(0), "c.rhai", "fn params() {\n  #{ \n}\n").unwrap_err();
        assert!(syntax.location.starts_with("c.rhai:"), "{}", syntax.location);
    }
}
