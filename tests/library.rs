//! The whole script library, the stdlib and the README's examples check cleanly: every routine
//! parses, checks, compiles and passes preflight — what CI promises before a robot moves.

mod support;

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

#[test]
fn every_stdlib_file_is_embedded_and_checks() {
    let mut ws = shovel::check::scope::Workspace::new();
    let embedded: Vec<usize> = (0..ws.modules.len()).filter(|&m| ws.modules[m].is_std).collect();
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
    let mut examples = Vec::new();
    let mut current: Option<String> = None;
    for line in readme.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```dig") => current = Some(String::new()),
            (Some(block), l) if l.starts_with("```") => {
                examples.push(std::mem::take(block));
                current = None;
            }
            (Some(block), _) => {
                block.push_str(line);
                block.push('\n');
            }
            _ => {}
        }
    }
    assert!(!examples.is_empty(), "the README has no ```dig examples");
    for (i, example) in examples.iter().enumerate() {
        let (ws, _, diagnostics) = support::check_text(&format!("readme{i}"), example);
        assert!(
            diagnostics.is_empty(),
            "README example {i}:\n{example}\n{}",
            render_text(&ws.sources, &diagnostics, false)
        );
    }
}
