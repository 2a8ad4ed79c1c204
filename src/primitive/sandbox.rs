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
/// [`Limits::operations`] rhai operations, and all the calls one routine makes of one primitive
/// together at most [`Limits::routine_operations`] (see [`with_budget`]); the others bound what
/// a call may build.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Operations per call (a loop iteration is a few): about 10 ms in a release build.
    pub operations: u64,
    /// Operations of all the calls one routine makes of one primitive (one per 2 ms sample of
    /// penetrate and drag): a few seconds in a release build, so that a script every call of
    /// which ends, but slowly, cannot stall `check` for minutes.
    pub routine_operations: u64,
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
    routine_operations: 50_000_000,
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
    engine.on_progress(budget::progress);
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

pub use budget::{budget_spent, with_budget};

/// The total budget of [`Limits::routine_operations`]: rhai counts operations per call, so the
/// calls made under [`with_budget`] add theirs up in a counter of the calling thread (routines
/// compile on rayon's threads, each on one), and the engine's progress hook stops the call that
/// goes over. Outside [`with_budget`] no total applies.
mod budget {
    use rhai::Dynamic;
    use std::cell::Cell;

    /// The token a call stopped for the total budget ends with (`ErrorTerminated`).
    const SPENT: &str = "shovel: the routine's operation budget is spent";

    #[derive(Debug, Clone, Copy, Default)]
    struct Counter {
        /// 0: no budget applies.
        limit: u64,
        /// Operations of the calls that have ended.
        ended: u64,
        /// The running call's count as last reported.
        current: u64,
    }

    thread_local! {
        static COUNTER: Cell<Counter> = const { Cell::new(Counter { limit: 0, ended: 0, current: 0 }) };
    }

    /// The engine's progress hook: `operations` is the running call's count so far; a count
    /// lower than the last one means a new call has started.
    pub(super) fn progress(operations: u64) -> Option<Dynamic> {
        COUNTER.with(|cell| {
            let mut counter = cell.get();
            if counter.limit == 0 {
                return None;
            }
            if operations < counter.current {
                counter.ended += counter.current;
            }
            counter.current = operations;
            cell.set(counter);
            (counter.ended + operations > counter.limit).then(|| Dynamic::from(SPENT))
        })
    }

    /// Whether `error` (or the error it wraps) is a call stopped because the budget was spent.
    pub fn budget_spent(error: &rhai::EvalAltResult) -> bool {
        let mut inner = error;
        while let rhai::EvalAltResult::ErrorInFunctionCall(_, _, nested, _) = inner {
            inner = nested;
        }
        matches!(inner, rhai::EvalAltResult::ErrorTerminated(token, _)
            if token.clone().into_immutable_string().is_ok_and(|t| t == SPENT))
    }

    /// Runs `work` (which calls primitives on this thread) with at most `limit` operations in
    /// all; hands back its result and the operations it spent.
    pub fn with_budget<T>(limit: u64, work: impl FnOnce() -> T) -> (T, u64) {
        let saved = COUNTER.with(|cell| {
            cell.replace(Counter {
                limit,
                ended: 0,
                current: 0,
            })
        });
        let result = work();
        let spent = COUNTER.with(|cell| {
            let counter = cell.replace(saved);
            counter.ended + counter.current
        });
        (result, spent)
    }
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

    /// Calls made under a budget add their operations up, and the call that goes over is
    /// stopped with the budget's own error; the same calls without a budget all run.
    #[test]
    fn a_budget_bounds_the_operations_of_all_calls_together() {
        let ast = engine()
            .compile("fn work() { let s = 0; for i in 0..100 { s += i; } s }")
            .expect("compiles");
        let call = || engine().call_fn::<rhai::INT>(&mut rhai::Scope::new(), &ast, "work", ());
        let (one, spent) = with_budget(u64::MAX / 2, call);
        assert_eq!(one.ok(), Some(4950));
        assert!(spent > 100, "a call of 100 iterations counted {spent} operations");
        let per_call = spent;
        // A few operations per iteration: the count is the call's own, not a sum of its partial
        // counts.
        assert!(
            (100..2_000).contains(&per_call),
            "{per_call} operations for 100 iterations"
        );
        // Exactly five calls' worth: all five run, the sixth's first operation goes over.
        let (exact, spent_exact) = with_budget(per_call * 5, || (0..6).map(|_| call()).collect::<Vec<_>>());
        assert!(
            exact[..5].iter().all(Result::is_ok),
            "five calls fit in five calls' worth"
        );
        assert!(
            exact[5].as_ref().is_err_and(|e| budget_spent(e)),
            "the sixth is stopped"
        );
        assert_eq!(spent_exact, per_call * 5 + 1, "stopped at its first operation");
        let (results, _) = with_budget(per_call * 5 + per_call / 2, || {
            (0..10).map(|_| call()).collect::<Vec<_>>()
        });
        let ran = results.iter().take_while(|r| r.is_ok()).count();
        assert_eq!(ran, 5, "five calls fit in 5.5 calls' worth of operations");
        let stopped = results[5].as_ref().expect_err("the sixth goes over");
        assert!(budget_spent(stopped), "{stopped}");
        assert!(
            results
                .iter()
                .all(|r| r.as_ref().err().is_none_or(|e| budget_spent(e)))
        );
        let unbounded: Vec<_> = (0..10).map(|_| call()).collect();
        assert!(
            unbounded.iter().all(Result::is_ok),
            "no budget outside `with_budget`"
        );
        // Other errors are not the budget's: a throw, a call over its own operation limit.
        let thrown = engine().eval::<INT>("throw \"no\"").expect_err("throws");
        assert!(!budget_spent(&thrown), "{thrown}");
        let endless = engine().eval::<INT>("loop {}").expect_err("too many operations");
        assert!(!budget_spent(&endless), "{endless}");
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
