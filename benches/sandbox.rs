//! Sandbox benchmarks (`cargo bench --bench sandbox`): how long shovel takes to refuse each
//! hostile primitive in `tests/fixtures/primitives/` — check the routine that uses it, then
//! compile it (where the script first runs) until the sandbox stops it. Goal: each under 100 ms,
//! so a bad script costs a researcher no more than a typo. For scale, `chop` in a paper-sized
//! routine (every sample of penetrate and drag asked once) is measured too.

use shovel::check::scope::Workspace;
use shovel::pipeline;
use std::path::PathBuf;

fn main() {
    divan::main();
}

const HOSTILE: &[&str] = &[
    "endless_loop",
    "deep_recursion",
    "huge_string",
    "import_file",
    "eval",
];

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A paper-sized routine (7 cm deep, 25 cm drag) using the script `use_line` brings in as `p`.
fn script_using(name: &str, use_line: &str, part: &str) -> PathBuf {
    let text = format!(
        "{use_line}\n\
         routine r {{\n\
             start     {{ at: (0.62 m, 0 m, -0.10 m), heading: 180 deg }},\n\
             penetrate {{ attack: 150 deg, depth: 7 cm, speed: 2 cm/s }},\n\
             drag      {{ length: 25 cm, speed: 4 cm/s }},\n\
             scoop     {{ close: 30 deg, lift: 10 cm }},\n\
             {part}\n\
         }}\n"
    );
    let path = std::env::temp_dir().join(format!("shovel-bench-{}-{name}.dig", std::process::id()));
    std::fs::write(&path, text).expect("write bench script");
    path
}

/// Check + compile; true when shovel refused the script (at either step).
fn refused(path: &std::path::Path) -> bool {
    let mut ws = Workspace::new();
    let checked = pipeline::check_file(&mut ws, path).expect("readable");
    if shovel::diag::has_errors(&ws.diagnostics) {
        return true;
    }
    checked
        .routines
        .iter()
        .any(|routine| pipeline::compile_routine(routine).is_err())
}

/// Time from reading the `.dig` file to the diagnostic, for each hostile script.
#[divan::bench(args = HOSTILE, sample_count = 20)]
fn refuse_hostile_script(bencher: divan::Bencher, script: &str) {
    let rhai = repo().join(format!("tests/fixtures/primitives/{script}.rhai"));
    let path = script_using(script, &format!("use \"{}\" as p;", rhai.display()), "p {},");
    assert!(refused(&path), "{script} was accepted");
    bencher.bench(|| refused(&path));
}

/// Compiling the paper routine with `chop`: the script asked at every sample to t2.
#[divan::bench(sample_count = 20)]
fn compile_with_chop(bencher: divan::Bencher) {
    let path = script_using(
        "chop",
        "use std::primitives::chop;",
        "chop { amplitude: 1 cm, frequency: 1 Hz },",
    );
    let mut ws = Workspace::new();
    let routine = pipeline::check_file(&mut ws, &path)
        .expect("readable")
        .routines
        .pop()
        .expect("routine r");
    assert_eq!(routine.primitives.len(), 1);
    bencher.bench(|| shovel::compile::compile(&routine).expect("compiles").len());
}
