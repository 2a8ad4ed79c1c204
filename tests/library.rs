//! The whole script library, the stdlib and the README's examples check cleanly: every routine
//! parses, checks, compiles and passes preflight — what CI promises before a robot moves.

use crate::support;

use shovel::cli::render::render_text;
use shovel::pipeline::collect_scripts;

fn assert_clean(path: &std::path::Path) -> usize {
    let (ws, routines, diagnostics) = support::check(path);
    assert!(
        diagnostics.is_empty(),
        "{}:\n{}",
        path.display(),
        render_text(&ws.sources, &diagnostics, false)
    );
    routines.len()
}

#[test]
fn every_script_in_the_library_checks_and_passes_preflight() {
    let files = collect_scripts(&[support::repo().join("scripts")]).expect("scripts/");
    assert!(files.len() >= 4, "found {} scripts", files.len());
    let routines: usize = files.iter().map(|f| assert_clean(f)).sum();
    // primitives.dig holds the baseline and 11 sweep levels, obstacles.dig 2, the tutorial 3.
    assert!(routines >= 12 + 2 + 3, "only {routines} routines checked");
}

/// CI's dry run: every library routine runs in the simulator on the default terrain (pebbles)
/// and on the softest (soil) to its end or to a P-stop — never to a joint limit, an IK branch
/// switch or a controller guard trip, which would be a script the robot must not run.
#[test]
fn every_library_routine_runs_in_the_simulator_without_an_arm_or_guard_failure() {
    use shovel::run::Ending;
    use shovel::run::simulate::{Pace, simulate_trial};
    let terrains: Vec<_> = ["pebbles", "soil"]
        .iter()
        .map(|name| shovel::check::terrain::stdlib_terrain(name).expect("stdlib terrain"))
        .collect();
    let files = collect_scripts(&[support::repo().join("scripts")]).expect("scripts/");
    let interrupt = std::sync::atomic::AtomicBool::new(false);
    let mut runs = 0;
    for file in &files {
        let (_, routines, _) = support::check(file);
        for routine in &routines {
            let planned = shovel::pipeline::compile_and_preflight(routine, &shovel::robot::preflight::HOME)
                .expect("the library passes preflight");
            for terrain in &terrains {
                let trial = simulate_trial(routine, &planned, terrain, 0, Pace::Fast, None, &interrupt)
                    .expect("the terrain builds");
                assert!(
                    !matches!(trial.outcome.ending, Ending::Failed { .. } | Ending::Guard { .. }),
                    "{} `{}` on {}: {:?}",
                    file.display(),
                    routine.name,
                    terrain.name,
                    trial.outcome.ending
                );
                runs += 1;
            }
        }
    }
    assert!(runs >= 2 * 17, "only {runs} runs");
}

#[test]
fn every_stdlib_file_is_embedded_and_checks() {
    let mut ws = shovel::check::scope::Workspace::new();
    let embedded: Vec<_> = ws.module_ids().filter(|&m| ws.modules[m].is_std).collect();
    for &module in &embedded {
        shovel::check::check_module(&mut ws, module);
    }
    assert!(
        ws.diagnostics.is_empty(),
        "{}",
        render_text(&ws.sources, &ws.diagnostics, false)
    );
    let on_disk = collect_scripts(&[support::repo().join("stdlib")]).expect("stdlib/");
    assert_eq!(
        on_disk.len(),
        embedded.len(),
        "every stdlib/*.dig file must be listed in check/stdlib.rs"
    );
}

#[test]
fn every_dig_example_in_the_readme_checks() {
    let readme = std::fs::read_to_string(support::repo().join("README.md")).expect("README.md");
    let examples = support::dig_examples(&readme);
    assert!(!examples.is_empty(), "the README has no ```dig examples");
    // Examples `use` the tutorial's Rhai primitives by a path beside the script, as a user
    // would: they are checked in a folder holding copies of them.
    let dir = std::env::temp_dir().join(format!("shovel-readme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let tutorial = support::repo().join("scripts/tutorial");
    for entry in std::fs::read_dir(&tutorial).expect("scripts/tutorial") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "rhai") {
            let name = path.file_name().expect("a file name");
            std::fs::copy(&path, dir.join(name)).expect("copy a primitive");
        }
    }
    for (i, example) in examples.iter().enumerate() {
        let path = dir.join(format!("readme{i}.dig"));
        std::fs::write(&path, example).expect("write the example");
        let (ws, _, diagnostics) = support::check(&path);
        assert!(
            diagnostics.is_empty(),
            "README example {i}:\n{example}\n{}",
            render_text(&ws.sources, &diagnostics, false)
        );
    }
}

/// Every routine of the library is exercised by at least one `test` item, so
/// `shovel test scripts/` in CI covers the whole library: a routine is identified by the file
/// that defines it and its name, and a test may run a routine of another file (`use`).
#[test]
fn every_library_routine_has_a_test() {
    let files = collect_scripts(&[support::repo().join("scripts")]).expect("scripts/");
    let mut ws = shovel::check::scope::Workspace::new();
    let mut defined = Vec::new();
    let mut tested = std::collections::BTreeSet::new();
    for file in &files {
        let checked = shovel::pipeline::check_file(&mut ws, file).expect("readable");
        for routine in &checked.routines {
            defined.push((routine.span.file, routine.name.clone()));
        }
        for test in &checked.tests {
            let routines: Vec<&shovel::routine::Routine> = match &test.subject {
                shovel::check::test_spec::Subject::Routine(routine) => vec![routine],
                shovel::check::test_spec::Subject::Job(job) => job.routines.iter().collect(),
            };
            for routine in routines {
                tested.insert((routine.span.file, routine.name.clone()));
            }
        }
    }
    assert!(
        ws.diagnostics.is_empty(),
        "{}",
        render_text(&ws.sources, &ws.diagnostics, false)
    );
    let untested: Vec<String> = defined
        .iter()
        .filter(|key| !tested.contains(key))
        .map(|(file, name)| format!("{} `{name}`", ws.sources.get(*file).name))
        .collect();
    assert!(
        untested.is_empty(),
        "routines without a test: {}",
        untested.join(", ")
    );
    assert!(tested.len() >= 20, "only {} routines tested", tested.len());
}
