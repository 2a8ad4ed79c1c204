//! The one place a Rhai engine is built. User primitives run when a routine is compiled, and a
//! script comes from whoever wrote the `.dig` file, so the engine is a sandbox: no module import
//! from disk, no `eval`, no output (print and debug are swallowed), and every bound set
//! explicitly — operations per call, call depth, expression depth, string, array and map sizes
//! — because rhai's defaults are unlimited for some and differ between debug and release builds
//! for others. The engine also makes numbers lenient: `sin(1)` works like `sin(1.0)`.

use rhai::module_resolvers::DummyModuleResolver;
use rhai::packages::{Package, StandardPackage};
use rhai::{Engine, INT};
use std::sync::OnceLock;

/// Bounds every script runs under. One call of a primitive (one sample) may take at most
/// [`Limits::operations`] rhai operations; the others bound what a call may build.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Operations per call (a loop iteration is a few): about 10 ms in a release build.
    pub operations: u64,
    /// Nested function calls (recursion depth).
    pub call_depth: usize,
    /// Nesting of expressions at the top level and inside functions (parser bound).
    pub expression_depth: usize,
    pub function_expression_depth: usize,
    /// Characters in one string.
    pub string_size: usize,
    /// Elements of one array, entries of one map.
    pub array_size: usize,
    pub map_size: usize,
    /// Variables alive at once, and functions a script may define.
    pub variables: usize,
    pub functions: usize,
}

/// The limits of [`engine`].
pub const LIMITS: Limits = Limits {
    operations: 250_000,
    call_depth: 32,
    expression_depth: 64,
    function_expression_depth: 32,
    string_size: 4_096,
    array_size: 4_096,
    map_size: 256,
    variables: 256,
    functions: 256,
};

/// The shared sandboxed engine (built once; `Engine` is `Send + Sync` with rhai's `sync`
/// feature, so routines compile on any thread).
pub fn engine() -> &'static Engine {
    static ENGINE: OnceLock<Engine> = OnceLock::new();
    ENGINE.get_or_init(|| build(&LIMITS))
}

/// A sandboxed engine with the given bounds.
pub fn build(limits: &Limits) -> Engine {
    // `new_raw` has no file module resolver and prints nowhere; the standard package gives the
    // language its math, strings, arrays and maps (nothing in it touches files or the clock
    // with `no_time`).
    let mut engine = Engine::new_raw();
    engine.register_global_module(StandardPackage::new().as_shared_module());
    engine.set_module_resolver(DummyModuleResolver::new());
    engine.disable_symbol("eval");
    engine.disable_symbol("import");
    engine.on_print(|_| {});
    engine.on_debug(|_, _, _| {});
    engine
        .set_max_operations(limits.operations)
        .set_max_call_levels(limits.call_depth)
        .set_max_expr_depths(limits.expression_depth, limits.function_expression_depth)
        .set_max_string_size(limits.string_size)
        .set_max_array_size(limits.array_size)
        .set_max_map_size(limits.map_size)
        .set_max_variables(limits.variables)
        .set_max_functions(limits.functions)
        .set_max_modules(0);
    // Typos fail when the script is loaded (an undefined variable) or run (a missing map key),
    // instead of silently reading `()`.
    engine.set_strict_variables(true);
    engine.set_fail_on_invalid_map_property(true);
    register_lenient_math(&mut engine);
    engine
}

/// Integer overloads of the float math functions, so a researcher can write `sin(1)` or
/// `atan(1, 2)`; rhai would otherwise report "Function not found: sin (i64)".
fn register_lenient_math(engine: &mut Engine) {
    type Unary = fn(f64) -> f64;
    type Binary = fn(f64, f64) -> f64;
    let unary: [(&str, Unary); 17] = [
        ("sin", f64::sin),
        ("cos", f64::cos),
        ("tan", f64::tan),
        ("sinh", f64::sinh),
        ("cosh", f64::cosh),
        ("tanh", f64::tanh),
        ("asin", f64::asin),
        ("acos", f64::acos),
        ("atan", f64::atan),
        ("asinh", f64::asinh),
        ("acosh", f64::acosh),
        ("atanh", f64::atanh),
        ("sqrt", f64::sqrt),
        ("exp", f64::exp),
        ("ln", f64::ln),
        ("to_radians", f64::to_radians),
        ("to_degrees", f64::to_degrees),
    ];
    for (name, f) in unary {
        engine.register_fn(name, move |x: INT| f(x as f64));
    }
    engine.register_fn("log", |x: INT| (x as f64).log10());
    let binary: [(&str, Binary); 3] = [("atan", f64::atan2), ("hypot", f64::hypot), ("log", f64::log)];
    for (name, f) in binary {
        engine.register_fn(name, move |x: INT, y: f64| f(x as f64, y));
        engine.register_fn(name, move |x: f64, y: INT| f(x, y as f64));
        engine.register_fn(name, move |x: INT, y: INT| f(x as f64, y as f64));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(source: &str) -> Result<rhai::Dynamic, String> {
        engine().eval::<rhai::Dynamic>(source).map_err(|e| e.to_string())
    }

    /// Integers stand where floats are expected, in the functions the standard package only
    /// defines for floats.
    #[test]
    fn integers_are_accepted_by_float_math() {
        let value = |s| eval(s).ok().and_then(|d| d.as_float().ok());
        assert_eq!(value("sin(1)"), Some(1f64.sin()));
        assert_eq!(value("atan(1, 2)"), Some(1f64.atan2(2.0)));
        assert_eq!(value("atan(1.0, 2)"), Some(1f64.atan2(2.0)));
        assert_eq!(value("sqrt(4) + 0.5 * 2"), Some(3.0));
        assert_eq!(value("max(1, 2.5)"), Some(2.5));
        assert_eq!(value("PI() * 2"), Some(std::f64::consts::TAU));
    }

    /// `eval` and `import` are not part of the sandbox's language at all.
    #[test]
    fn eval_and_import_are_refused_when_compiling() {
        let eval_err = engine().compile("eval(\"1 + 1\")").map(|_| ()).unwrap_err();
        let import_err = engine().compile("import \"x\" as x;").map(|_| ()).unwrap_err();
        eprintln!("{eval_err}\n{import_err}");
        assert!(eval_err.to_string().contains("eval"), "{eval_err}");
        assert!(import_err.to_string().contains("import"), "{import_err}");
    }

    /// Typos are errors, not silent `()`: an undefined variable when compiling, a missing map
    /// property when running.
    #[test]
    fn misspelt_names_are_errors() {
        let undefined = engine().compile("fn f() { amplitdue }").map(|_| ()).unwrap_err();
        assert!(undefined.to_string().contains("amplitdue"), "{undefined}");
        let property = eval("let p = #{ amplitude: 1.0 }; p.amplitdue").unwrap_err();
        assert!(property.contains("amplitdue"), "{property}");
    }

    #[test]
    fn print_goes_nowhere_and_bounds_hold() {
        assert!(eval("print(\"hi\"); debug(1); 1").is_ok());
        let endless = eval("let x = 0; loop { x += 1; }").unwrap_err();
        assert!(endless.contains("Too many operations"), "{endless}");
        let deep = eval("fn f(n) { f(n + 1) } f(0)").unwrap_err();
        assert!(deep.contains("Stack overflow"), "{deep}");
        let long = eval("let s = \"x\"; loop { s += s; }").unwrap_err();
        assert!(long.contains("too large"), "{long}");
        let wide = eval("let a = []; loop { a.push(1); }").unwrap_err();
        assert!(wide.contains("too large"), "{wide}");
    }
}
