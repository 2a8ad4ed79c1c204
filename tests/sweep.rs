//! `shovel sweep` and `shovel sweep merge` as users and CI run them: a CSV row per
//! trial with the swept values and the resolved parameters, a figure that parses as SVG,
//! settings refused by preflight recorded while the sweep goes on, values checked like the
//! language, shards that merge back into exactly the unsharded run, merges that refuse
//! shards that do not belong together, and Ctrl-C writing what finished. The routine is short
//! and the trials few, so the whole file runs in seconds in a debug build.

use crate::support;

use support::{shovel, text};

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::Duration;

const SHORT: &str = "tests/fixtures/sweep/short.dig";

fn temp(name: &str) -> PathBuf {
    support::temp("sweep", name)
}

fn read_csv(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_path(dir.join("results.csv")).expect("results.csv");
    let header = reader
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    let rows = reader
        .records()
        .map(|r| r.expect("row").iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn column<'a>(header: &[String], rows: &'a [Vec<String>], name: &str) -> Vec<&'a str> {
    let at = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column `{name}`"));
    rows.iter().map(|r| r[at].as_str()).collect()
}

/// The amplitude sweep of the short routine: baseline + 2 levels (+ extra flags).
fn amplitude_sweep(out: &Path, extra: &[&str]) -> Output {
    let mut args: Vec<String> = [
        "sweep",
        SHORT,
        "--routine",
        "short_swivel",
        "--baseline",
        "short",
        "--set",
        "swivel.amplitude=pi/16 rad, pi/8 rad",
        "--terrain",
        "pebbles,gravel",
        "--trials",
        "2",
        "--seed",
        "7",
        "--out",
    ]
    .map(String::from)
    .to_vec();
    args.push(out.display().to_string());
    args.extend(extra.iter().map(|s| (*s).to_owned()));
    shovel(&args)
}

#[test]
fn a_sweep_writes_a_row_per_trial_with_values_metrics_and_parameters_and_a_figure() {
    let dir = temp("rows");
    let out = amplitude_sweep(&dir, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let (header, rows) = read_csv(&dir);
    // (baseline + 2 levels) × 2 terrains × 2 trials.
    assert_eq!(rows.len(), 12);
    assert_eq!(
        column(&header, &rows, "job"),
        (0..12).map(|j| j.to_string()).collect::<Vec<_>>()
    );
    let settings = column(&header, &rows, "setting");
    assert_eq!(&settings[..4], ["baseline"; 4]);
    assert_eq!(&settings[4..8], ["pi/16 rad"; 4]);
    // Trial k has seed S + k for every setting and terrain.
    let seeds = column(&header, &rows, "seed");
    let trials = column(&header, &rows, "trial");
    for (seed, trial) in seeds.iter().zip(&trials) {
        assert_eq!(seed.parse::<u64>().ok(), trial.parse::<u64>().ok().map(|k| 7 + k));
    }
    // The swept value as written and in SI, and the resolved routine's own parameter agree.
    let si = column(&header, &rows, "swivel.amplitude_si");
    let resolved = column(&header, &rows, "swivel_amplitude_rad");
    assert_eq!(si[8].parse::<f64>().ok(), Some(std::f64::consts::PI / 8.0));
    assert_eq!(si[8], resolved[8]);
    assert_eq!(si[0], "", "the baseline has no swept value");
    assert_eq!(resolved[0], "", "and its swivel is off");
    assert_eq!(column(&header, &rows, "penetrate_depth_m")[0], "0.03");
    for name in [
        "volume_cm3",
        "pstop",
        "completion",
        "peak_force_n",
        "peak_torque_nm",
        "duration_s",
    ] {
        assert!(
            column(&header, &rows, name).iter().all(|v| !v.is_empty()),
            "`{name}` is filled for every trial that ran"
        );
    }
    let svg = std::fs::read_to_string(dir.join("volume.svg")).expect("volume.svg");
    let texts = support::svg_texts(&svg);
    for wanted in ["pebbles", "gravel", "baseline", "pi/16 rad", "pi/8 rad"] {
        assert!(
            texts.iter().any(|t| t == wanted),
            "the figure shows `{wanted}`: {texts:?}"
        );
    }
    // The terminal summary: a row per setting.
    let summary = text(&out.stdout);
    assert!(
        summary.lines().any(|l| l.trim_start().starts_with("pi/8 rad")),
        "{summary}"
    );
}

#[test]
fn a_setting_refused_by_preflight_is_reported_and_recorded_and_the_sweep_goes_on() {
    let dir = temp("refused");
    let out = shovel(&[
        "sweep",
        SHORT,
        "--routine",
        "short_swivel",
        "--set",
        "swivel.amplitude=pi/16 rad, 1.5 rad",
        "--trials",
        "1",
        "--out",
        &dir.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("setting `1.5 rad` is refused by preflight"),
        "{stderr}"
    );
    assert!(
        stderr.contains("preflight refuses routine `short_swivel`"),
        "{stderr}"
    );
    // The routine's excerpt shows its own value; the report points at the refused one too.
    assert!(
        stderr.contains("--set swivel.amplitude (value 2)")
            && stderr.contains("this setting's `swivel.amplitude`"),
        "{stderr}"
    );
    let (header, rows) = read_csv(&dir);
    assert_eq!(rows.len(), 3);
    let endings = column(&header, &rows, "ending");
    // The baseline and the first level ran (a held load may leave them `settle_timeout`).
    assert!(
        endings[..2]
            .iter()
            .all(|e| ["completed", "settle_timeout"].contains(e)),
        "{endings:?}"
    );
    assert_eq!(endings[2], "refused");
    assert_eq!(column(&header, &rows, "volume_cm3")[2], "");
    let svg = std::fs::read_to_string(dir.join("volume.svg")).expect("volume.svg");
    assert!(
        svg.contains(">\nrefused\n<") || svg.contains(">refused<"),
        "the figure marks it"
    );
}

#[test]
fn a_value_the_language_refuses_is_a_diagnostic_in_the_set_text() {
    let dir = temp("bad-value");
    let out = shovel(&[
        "sweep",
        SHORT,
        "--routine",
        "short_swivel",
        "--set",
        "swivel.amplitude=pi/16 rad, 2 cm",
        "--out",
        &dir.display().to_string(),
    ]);
    // The mistake is in a flag's value: a command-line error (exit 2), like every flag's.
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("--set swivel.amplitude (value 2)"), "{stderr}");
    assert!(stderr.contains("2 cm"), "the excerpt shows the value: {stderr}");
    assert!(!dir.exists(), "nothing ran, nothing was written");
}

#[test]
fn malformed_flags_are_usage_errors() {
    for args in [
        ["--set", "swivel.amplitude"],
        ["--shard", "0/2"],
        ["--baseline", "shrot"],
    ] {
        let mut all = vec!["sweep", SHORT, "--routine", "short"];
        if args[0] != "--set" {
            all.extend(["--set", "dive.curve=0.5"]);
        }
        all.extend(args);
        let out = shovel(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out.stderr));
    }
    let out = shovel(&[
        "sweep",
        SHORT,
        "--routine",
        "short",
        "--set",
        "dive.curve=0.5",
        "--baseline",
        "shrot",
    ]);
    assert!(
        text(&out.stderr).contains("did you mean `short`?"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn merged_shards_equal_the_unsharded_run_row_for_row() {
    let whole = temp("whole");
    let out = amplitude_sweep(&whole, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let shards: Vec<PathBuf> = (1..=3).map(|k| temp(&format!("shard-{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        let shard = format!("{}/3", k + 1);
        let out = amplitude_sweep(dir, &["--shard", &shard]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let (_, rows) = read_csv(dir);
        assert_eq!(rows.len(), 4, "shard {shard} holds every third job");
    }
    let merged = temp("merged");
    let mut args: Vec<String> = vec!["sweep".into(), "merge".into()];
    args.extend(shards.iter().rev().map(|d| d.display().to_string()));
    args.extend(["--out".into(), merged.display().to_string()]);
    let out = shovel(&args);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let read = |dir: &Path, file: &str| std::fs::read_to_string(dir.join(file)).expect(file);
    assert_eq!(read(&merged, "results.csv"), read(&whole, "results.csv"));
    assert_eq!(read(&merged, "volume.svg"), read(&whole, "volume.svg"));
}

#[test]
fn merge_refuses_missing_duplicated_and_foreign_shards() {
    let a = temp("m1");
    let b = temp("m2");
    let other = temp("m2-other-seed");
    for (dir, shard, seed) in [(&a, "1/2", "7"), (&b, "2/2", "7"), (&other, "2/2", "8")] {
        let out = shovel(&[
            "sweep",
            SHORT,
            "--routine",
            "short",
            "--set",
            "dive.curve=0.5",
            "--trials",
            "1",
            "--seed",
            seed,
            "--shard",
            shard,
            "--out",
            &dir.display().to_string(),
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    }
    let merge = |dirs: &[&PathBuf]| {
        let mut args: Vec<String> = vec!["sweep".into(), "merge".into()];
        args.extend(dirs.iter().map(|d| d.display().to_string()));
        args.extend(["--out".into(), temp("m-out").display().to_string()]);
        let out = shovel(&args);
        assert_eq!(out.status.code(), Some(1), "{dirs:?}");
        text(&out.stderr)
    };
    assert!(merge(&[&a]).contains("shard 2 is missing"));
    assert!(merge(&[&a, &b, &b]).contains("shard 2/2 is given twice"));
    assert!(merge(&[&a, &other]).contains("the seed differs"));
    let not_a_sweep = temp("m-none");
    std::fs::create_dir_all(&not_a_sweep).expect("dir");
    assert!(merge(&[&not_a_sweep]).contains("sweep.json"));
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_sweep_and_writes_what_finished() {
    let dir = temp("interrupted");
    let out = support::interrupted(
        &[
            "sweep".as_ref(),
            SHORT.as_ref(),
            "--routine".as_ref(),
            "short".as_ref(),
            "--set".as_ref(),
            "dive.curve=0.5,1".as_ref(),
            "--trials".as_ref(),
            "2000".as_ref(),
            "--out".as_ref(),
            dir.as_os_str(),
        ],
        Duration::from_millis(1500),
    );
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    let (header, rows) = read_csv(&dir);
    assert!(rows.len() < 6000, "{} of 6000 trials", rows.len());
    assert!(
        column(&header, &rows, "ending")
            .iter()
            .all(|e| *e != "interrupted"),
        "a trial cut short is not a result"
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).expect("sweep.json"))
            .expect("json");
    assert_eq!(manifest["complete"], false);
    assert!(
        text(&out.stderr).contains("interrupted:"),
        "{}",
        text(&out.stderr)
    );
}

/// A user primitive's parameters are CSV columns in SI like the built-in ones: the swept one
/// as written and in SI, every declared one as `part.param_si`, empty for the baseline that
/// does not use the part.
#[test]
fn a_user_primitives_parameters_are_columns_in_si() {
    let dir = temp("rake");
    let out = shovel(&[
        "sweep".as_ref(),
        "scripts/tutorial/04_rake.dig".as_ref(),
        "--routine".as_ref(),
        "rake_slate".as_ref(),
        "--baseline".as_ref(),
        "plain".as_ref(),
        "--set".as_ref(),
        "rake.amplitude=2 deg,8 deg".as_ref(),
        "--trials".as_ref(),
        "1".as_ref(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let (header, rows) = read_csv(&dir);
    assert_eq!(rows.len(), 3);
    let mut unique = header.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), header.len(), "every column once: {header:?}");
    let number = |cell: &str| cell.parse::<f64>().unwrap_or(f64::NAN);
    let amplitude = column(&header, &rows, "rake.amplitude_si");
    assert_eq!(amplitude[0], "", "the baseline has no rake");
    assert!((number(amplitude[1]) - 2f64.to_radians()).abs() < 1e-15);
    assert!((number(amplitude[2]) - 8f64.to_radians()).abs() < 1e-15);
    // The unswept parameter keeps the routine's own value: 2π rad/s.
    let frequency = column(&header, &rows, "rake.frequency_si");
    assert_eq!(frequency[0], "");
    assert!((number(frequency[1]) - std::f64::consts::TAU).abs() < 1e-15);
}
