//! `shovel calibrate` as a lab runs it: the fit moves toward parameters that made the "measured"
//! values and lowers the objective, `fitted.dig` checks and reads back the fitted values, two
//! runs of the same file are byte-identical, a run cut short (by its budget or by Ctrl-C) and
//! resumed ends byte for byte as one that ran straight through, the figure is SVG, and bad
//! items, unknown names, refused routines and foreign journals are errors with the right exit
//! codes. The calibrations are tiny (short routines, two trials, a few generations of four), so
//! the file runs in seconds in a debug build.

use crate::support;

use serde_json::Value;
use shovel::check::scope::Workspace;
use shovel::check::terrain::read_terrain;
use std::path::{Path, PathBuf};
use std::time::Duration;
use support::{shovel, text};

const TINY: &str = "tests/fixtures/calibrate/tiny.dig";
const OUTPUTS: [&str; 6] = [
    "fitted.dig",
    "table.txt",
    "table.csv",
    "fit.svg",
    "journal.jsonl",
    "calibration.json",
];

fn temp(name: &str) -> PathBuf {
    support::temp("calibrate", name)
}

fn calibrate(file: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args: Vec<String> = ["calibrate", file, "--out"].map(String::from).to_vec();
    args.push(out.display().to_string());
    args.extend(extra.iter().map(|s| (*s).to_owned()));
    shovel(&args)
}

/// `shovel calibrate` of the fixture's calibration `tiny`.
fn tiny(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["--calibration", "tiny"];
    args.extend_from_slice(extra);
    calibrate(TINY, out, &args)
}

fn manifest(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("calibration.json")).expect("calibration.json");
    serde_json::from_str(&text).expect("JSON")
}

/// The fitted SI value of `key` in a manifest.
fn fitted(manifest: &Value, key: &str) -> f64 {
    manifest["fit"]["values"]
        .as_array()
        .and_then(|values| values.iter().find(|v| v["key"] == key))
        .and_then(|v| v["si"].as_f64())
        .unwrap_or_else(|| panic!("no fitted `{key}` in {manifest}"))
}

fn assert_same_outputs(a: &Path, b: &Path) {
    for name in OUTPUTS {
        let (x, y) = (
            std::fs::read(a.join(name)).expect("output"),
            std::fs::read(b.join(name)).expect("output"),
        );
        assert!(
            x == y,
            "`{name}` differs between `{}` and `{}`:\n{}\n---\n{}",
            a.display(),
            b.display(),
            text(&x),
            text(&y)
        );
    }
}

/// Means over `trials` trials from seed 0 of a routine of the fixture on a terrain, as a lab
/// would report them: `(pstop_rate %, completion %, volume cm³ with P-stops as 0)`.
fn measure(routine: &str, terrain: &str, trials: u32) -> (f64, f64, f64) {
    let out = shovel(&[
        "sim",
        "tests/fixtures/calibrate/routines.dig",
        "--routine",
        routine,
        "--terrain",
        terrain,
        "--trials",
        &trials.to_string(),
        "--json",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let rows: Vec<Value> = text(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    let n = rows.len() as f64;
    let pstop = |r: &Value| r["pstop"].as_bool() == Some(true);
    let rate = 100.0 * rows.iter().filter(|r| pstop(r)).count() as f64 / n;
    let completion = rows.iter().filter_map(|r| r["completion"].as_f64()).sum::<f64>() / n;
    let volume = rows
        .iter()
        .map(|r| {
            if pstop(r) {
                0.0
            } else {
                r["volume_cm3"].as_f64().unwrap_or(0.0)
            }
        })
        .sum::<f64>()
        / n;
    (rate, completion, volume)
}

#[test]
fn a_calibration_moves_toward_the_parameters_that_made_the_measurements() {
    // The "lab": pebbles with an angle of repose of 25° and soil with 29° (the stdlib has 31°
    // and 35°), measured on the same seeds the calibration simulates. The deeper scoop's held
    // volume grows with the repose in both (less spills: 116–138 cm³ of pebbles and 127–151 cm³
    // of soil from 20° to 45°). Soil is a literature terrain, untouched by the paper's fit.
    let (truth_pebbles, truth_soil) = (25.0f64, 29.0f64);
    let (p_rate, p_completion, p_volume) =
        measure("deeper", &format!("pebbles {{ repose: {truth_pebbles} deg }}"), 2);
    let (_, _, s_volume) = measure("deeper", &format!("soil {{ repose: {truth_soil} deg }}"), 2);
    let routines = support::repo().join("tests/fixtures/calibrate/routines.dig");
    let dir = temp("recover");
    std::fs::create_dir_all(&dir).expect("dir");
    let script = dir.join("lab.dig");
    std::fs::write(
        &script,
        format!(
            r#"use "{}" as r;

calibration lab {{
    trials: 2, seed: 0,
    cells: {{
        pebbles_deeper: {{ routine: r::deeper, terrain: pebbles,
                          measured: {{ pstop_rate: {p_rate} %, completion: {p_completion} %, volume: {p_volume} cm^3 }} }},
        soil_deeper:    {{ routine: r::deeper, terrain: soil, measured: {{ volume: {s_volume} cm^3 }} }},
    }},
    free: {{ pebbles: {{ repose: (18 deg, 42 deg) }}, soil: {{ repose: (20 deg, 45 deg) }} }},
    search: {{ generations: 5, population: 6, seed: 2 }},
}}
"#,
            routines.display()
        ),
    )
    .expect("write the lab's script");
    let out_dir = dir.join("out");
    let out = calibrate(&script.display().to_string(), &out_dir, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let m = manifest(&out_dir);
    assert_eq!(m["complete"], true);
    let start = m["start_objective"].as_f64().expect("start objective");
    let fit = m["fit"]["objective"].as_f64().expect("fit objective");
    assert!(
        fit < start,
        "the fit ({fit}) is no better than the start ({start})"
    );
    for (key, truth, start) in [
        ("pebbles.repose", truth_pebbles, 31.0f64),
        ("soil.repose", truth_soil, 35.0f64),
    ] {
        let value = fitted(&m, key).to_degrees();
        assert!(
            (value - truth).abs() < (start - truth).abs(),
            "`{key}` fitted to {value} deg: no nearer the truth {truth} deg than the start {start} deg"
        );
    }
    // The table is printed and written; the fitted file checks and reads back the fitted values.
    let table = std::fs::read_to_string(out_dir.join("table.txt")).expect("table.txt");
    assert_eq!(text(&out.stdout), table);
    assert!(
        table.contains("pebbles_deeper") && table.contains("pebbles.repose"),
        "{table}"
    );
    let check = shovel(&[
        "check".to_owned(),
        out_dir.join("fitted.dig").display().to_string(),
    ]);
    assert!(check.status.success(), "{}", text(&check.stderr));
    let mut ws = Workspace::new();
    let module = ws.load_path(&out_dir.join("fitted.dig")).expect("fitted.dig");
    for (item, key) in [
        ("pebbles_fitted", "pebbles.repose"),
        ("soil_fitted", "soil.repose"),
    ] {
        let node = ws
            .resolve_item(module, item)
            .unwrap_or_else(|| panic!("no `{item}`"));
        let terrain = read_terrain(&node, &mut Vec::new()).expect("a terrain");
        let want = fitted(&m, key);
        assert!(
            (terrain.material.repose - want).abs() < 1e-12,
            "`{item}` reads back {} rad, the fit is {want} rad",
            terrain.material.repose
        );
    }
    assert!(ws.diagnostics.is_empty(), "{:?}", ws.diagnostics);
}

#[test]
fn the_same_file_gives_the_same_outputs_and_a_resumed_run_ends_as_a_straight_one() {
    let (a, b, c) = (temp("straight-a"), temp("straight-b"), temp("resumed"));
    let out = tiny(&a, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("wrote"), "{}", text(&out.stderr));
    let out = tiny(&b, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_same_outputs(&a, &b);
    // Cut short after one generation, then resumed to the item's three: the first generation
    // (and the start) come from the journal, not the simulator.
    let out = tiny(&c, &["--generations", "1"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(journal(&c).len(), 1 + 4);
    let out = tiny(&c, &["--resume"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("resumed: 5 of 13 candidates came from the journal"),
        "{}",
        text(&out.stderr)
    );
    assert_same_outputs(&a, &c);
    let m = manifest(&a);
    assert_eq!(m["finish"]["generations"], 3);
    assert_eq!(m["candidates"], 13);
}

fn journal(dir: &Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join("journal.jsonl"))
        .expect("journal.jsonl")
        .lines()
        .map(|l| serde_json::from_str(l).expect("a journal line is JSON"))
        .collect()
}

#[test]
fn ctrl_c_writes_the_best_so_far_and_a_resumed_run_ends_as_a_straight_one() {
    let dir = temp("interrupted");
    let args = [
        "calibrate".to_owned(),
        TINY.to_owned(),
        "--calibration".to_owned(),
        "tiny".to_owned(),
        "--out".to_owned(),
        dir.display().to_string(),
        "--generations".to_owned(),
        "200".to_owned(),
    ];
    let out = support::interrupted(&args, Duration::from_millis(2500));
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("--resume"), "{}", text(&out.stderr));
    for name in OUTPUTS {
        assert!(dir.join(name).exists(), "no `{name}` after Ctrl-C");
    }
    let m = manifest(&dir);
    assert_eq!(m["complete"], false);
    let table = std::fs::read_to_string(dir.join("table.txt")).expect("table.txt");
    assert!(table.starts_with("interrupted:"), "{table}");
    assert!(
        std::fs::read_to_string(dir.join("fitted.dig"))
            .expect("fitted.dig")
            .contains("// Interrupted:")
    );
    // Resumed one generation past what the interrupted run reached, it ends as a straight run
    // of that many generations.
    let entries = journal(&dir);
    let reached = entries
        .iter()
        .filter_map(|e| e["generation"].as_u64())
        .max()
        .unwrap_or(0);
    let generations = (reached + 1).to_string();
    let out = tiny(&dir, &["--resume", "--generations", &generations]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let straight = temp("interrupted-straight");
    let out = tiny(&straight, &["--generations", &generations]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_same_outputs(&straight, &dir);
}

#[test]
fn the_figure_is_svg_with_a_panel_per_metric_and_a_pair_of_bars_per_cell() {
    let dir = temp("figure");
    let out = tiny(&dir, &["--generations", "1", "--population", "2"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let svg = std::fs::read_to_string(dir.join("fit.svg")).expect("fit.svg");
    let texts = support::svg_texts(&svg);
    let doc = roxmltree::Document::parse(&svg).expect("valid XML");
    for wanted in [
        "P-stop rate (%)",
        "completion (%)",
        "volume (cm³, P-stop = 0)",
        "deeper_pebbles",
        "deeper_gravel",
        "short_pebbles",
    ] {
        assert!(
            texts.iter().any(|t| t == wanted),
            "no text `{wanted}` in {texts:?}"
        );
    }
    let bars = |color: &str| {
        doc.descendants()
            .filter(|n| n.has_tag_name("rect"))
            .filter(|n| n.attribute("fill").is_some_and(|f| f.eq_ignore_ascii_case(color)))
            .count()
    };
    // Measured (grey): deeper_pebbles' three metrics and deeper_gravel's volume. Simulated: every
    // metric of both fitted cells (blue) and of the predicted one (orange).
    assert_eq!(bars("#969696"), 4);
    assert_eq!(bars("#316EAA"), 6);
    assert_eq!(bars("#DD8428"), 3);
    // The CSV has a row per cell with both sides of every metric.
    let mut reader = csv::Reader::from_path(dir.join("table.csv")).expect("table.csv");
    let header: Vec<String> = reader
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    assert!(header.contains(&"volume_simulated_cm3".to_owned()), "{header:?}");
    assert_eq!(reader.records().count(), 3);
}

#[test]
fn bad_items_unknown_names_refusals_and_foreign_journals_are_errors() {
    let dir = temp("errors");
    // A bad item: the checker's diagnostics, file:line:col and excerpt, exit 1.
    let out = calibrate(
        "tests/fixtures/check/calibration.dig",
        &dir,
        &["--calibration", "bad_free"],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("terrain `pebbles` has no field `frction`"), "{err}");
    assert!(
        err.contains("tests/fixtures/check/calibration.dig:48:13"),
        "{err}"
    );
    // A calibration that is not there: usage, with a suggestion.
    let out = calibrate(TINY, &dir, &["--calibration", "tiyn"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("did you mean `tiny`?"),
        "{}",
        text(&out.stderr)
    );
    let out = calibrate(TINY, &dir, &[]);
    assert_eq!(out.status.code(), Some(2), "two calibrations: name one");
    // A routine preflight refuses: nothing runs.
    let out = calibrate(TINY, &dir, &["--calibration", "refused"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("preflight refuses routine `unreachable`"),
        "{}",
        text(&out.stderr)
    );
    // Nothing to resume, and a journal of another calibration.
    let out = tiny(&temp("nothing"), &["--resume"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("no calibration was started there"),
        "{}",
        text(&out.stderr)
    );
    let out = tiny(&dir, &["--generations", "1", "--population", "2"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = tiny(&dir, &["--resume", "--seed", "5"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("seed changed"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn every_dig_example_in_the_calibration_docs_checks() {
    let doc =
        std::fs::read_to_string(support::repo().join("docs/calibration.md")).expect("docs/calibration.md");
    let examples = support::dig_examples(&doc);
    assert!(!examples.is_empty(), "the docs have no ```dig examples");
    // The examples are a lab's script at the repository's root: `use "scripts/..."`.
    let root = format!("\"{}/scripts/", support::repo().display());
    for (i, example) in examples.iter().enumerate() {
        let path = temp(&format!("doc{i}.dig"));
        std::fs::write(&path, example.replace("\"scripts/", &root)).expect("write the example");
        let (ws, _, diagnostics) = support::check(&path);
        assert!(
            diagnostics.is_empty(),
            "docs example {i}:\n{example}\n{}",
            shovel::cli::render::render_text(&ws.sources, &diagnostics, false)
        );
    }
}

/// The terrains every command uses are the paper's calibration: `stdlib/terrains.dig` holds the
/// same values as `scripts/paper/fitted.dig` (what `shovel calibrate
/// scripts/paper/calibration.dig` writes, byte for byte), so a re-fit that is not copied into
/// the stdlib, or an edit to one of them alone, fails here.
#[test]
fn the_stdlib_terrains_are_the_committed_fit() {
    let mut ws = Workspace::new();
    let fitted = ws
        .load_path(Path::new("scripts/paper/fitted.dig"))
        .expect("scripts/paper/fitted.dig");
    for name in ["pebbles", "gravel", "mulch", "slate"] {
        let node = ws
            .resolve_item(fitted, &format!("{name}_fitted"))
            .unwrap_or_else(|| panic!("no `{name}_fitted` in fitted.dig"));
        let mut from_fit = read_terrain(&node, &mut Vec::new()).expect("a terrain");
        // Everything but the item's name.
        from_fit.name = name.to_owned();
        let node = ws
            .std_item("terrains", name)
            .unwrap_or_else(|| panic!("no std::terrains::{name}"));
        let from_std = read_terrain(&node, &mut Vec::new()).expect("a terrain");
        assert_eq!(from_std, from_fit, "std::terrains::{name} differs from the fit");
    }
    assert!(ws.diagnostics.is_empty(), "{:?}", ws.diagnostics);
}
