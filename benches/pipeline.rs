//! Front-end benchmarks (`cargo bench --bench pipeline`): parse + check of a generated
//! 5,000-line script, and compile + preflight of the paper's routine. Goals: under 15 ms and
//! under 10 ms.

use shovel::check::scope::Workspace;
use shovel::pipeline;
use shovel::robot::preflight::HOME;
use std::path::PathBuf;

fn main() {
    divan::main();
}

/// A script of `routines` routines with their lets and a derived variant each: about 12 lines
/// per routine.
fn generated_script(routines: usize) -> String {
    let mut text = String::from(
        "use std::controllers::raic_paper;\n\ncontroller soft = raic_paper { stiffness: { linear: 600 N/m } };\n\n",
    );
    for i in 0..routines {
        let x = 55 + (i % 16);
        let heading = 150 + (i % 61);
        text.push_str(&format!(
            "let depth_{i} = 5 cm + {d} mm;\n\
             routine r{i} {{\n    start     {{ at: ({x} cm, 0 cm, -0.10 m), heading: {heading} deg }},\n    \
             penetrate {{ attack: 150 deg, depth: depth_{i}, speed: 2 cm/s }},\n    \
             drag      {{ length: 25 cm, speed: 4 cm/s }},\n    \
             scoop     {{ close: 30 deg, lift: 10 cm, rate: 30 deg/s }},\n    \
             swivel    {{ amplitude: 3*pi/16 rad, frequency: pi rad/s }},\n    \
             dive      {{ curve: 0.5 }},\n    controller: soft,\n}}\n\
             routine r{i}_plain = r{i} {{ swivel: off, dive: off }};\n\n",
            d = i % 20
        ));
    }
    text
}

fn write_temp(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("shovel-bench-{}-{name}.dig", std::process::id()));
    std::fs::write(&path, text).expect("write bench script");
    path
}

#[divan::bench(sample_count = 20)]
fn parse_and_check_5000_lines(bencher: divan::Bencher) {
    let text = generated_script(420);
    assert!(text.lines().count() >= 5000, "{} lines", text.lines().count());
    let path = write_temp("5000", &text);
    bencher.bench(|| {
        let mut ws = Workspace::new();
        let checked = pipeline::check_file(&mut ws, &path).expect("readable");
        assert!(ws.diagnostics.is_empty());
        checked.routines.len()
    });
}

#[divan::bench(sample_count = 50)]
fn compile_and_preflight_paper_routine(bencher: divan::Bencher) {
    let routine = paper_routine();
    bencher.bench(|| {
        let planned = pipeline::compile_and_preflight(&routine, &HOME).expect("passes");
        (planned.trajectory().len(), planned.joints().len())
    });
}

/// The parser's share of `parse_and_check_5000_lines`.
#[divan::bench(sample_count = 20)]
fn parse_5000_lines(bencher: divan::Bencher) {
    let text = generated_script(420);
    bencher.bench(|| {
        let (file, diagnostics) = shovel::parse::parse_file(shovel::source::FileId(0), &text);
        assert!(diagnostics.is_empty());
        file.items.len()
    });
}

fn paper_routine() -> shovel::routine::Routine {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scripts/paper/obstacles.dig");
    pipeline::load_routine(&path, Some("rock_run"))
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

/// The compiler's share of `compile_and_preflight_paper_routine`.
#[divan::bench(sample_count = 50)]
fn compile_paper_routine(bencher: divan::Bencher) {
    let routine = paper_routine();
    bencher.bench(|| shovel::compile::compile(&routine).expect("compiles").len());
}
