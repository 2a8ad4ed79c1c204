//! The library's jobs (scripts/jobs/) end to end through the command line: they check (each
//! planned whole), plot, simulate, record and report — and what the simulated jobs show: a
//! trench loses volume pass by pass as it deepens, a patch job stops at its volume target, and on
//! gravel a protective stop is followed by the primitives' retry at the same entry.

use crate::support;
use serde_json::Value;

const TRENCH: &str = "scripts/jobs/trench.dig";
const PATCH: &str = "scripts/jobs/clear_patch.dig";

/// `sim --job` as JSON: one line per trial.
fn sim_json(file: &str, job: &str, extra: &[&str]) -> Vec<Value> {
    let mut args = vec!["sim", file, "--job", job, "--format", "json"];
    args.extend_from_slice(extra);
    let out = support::shovel(&args);
    assert!(out.status.success(), "{}", support::text(&out.stderr));
    support::text(&out.stdout)
        .lines()
        .map(|line| serde_json::from_str(line).expect("a JSON line"))
        .collect()
}

fn volumes(trial: &Value) -> Vec<f64> {
    trial["scoops"]
        .as_array()
        .expect("scoops")
        .iter()
        .map(|s| s["metrics"]["volume_cm3"].as_f64().expect("a volume"))
        .collect()
}

#[test]
fn the_library_jobs_check_and_are_planned_whole() {
    let out = support::shovel(&["check", "scripts/jobs"]);
    let stderr = support::text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("2 jobs"), "{stderr}");
}

/// The trench: three entries 6 cm apart along the drag, three passes, a touch before each
/// scoop. The first pass cuts fresh ground and fills every scoop; each later entry falls in the
/// kerfs already cut, the touch finds the surface lower, and each pass brings up less than the
/// one before — on every seed tried. Fresh beds (no memory) would fill all nine.
#[test]
fn each_pass_of_the_trench_brings_up_less_as_it_deepens() {
    for trial in sim_json(TRENCH, "trench", &["--trials", "3"]) {
        let v = volumes(&trial);
        assert_eq!(v.len(), 9, "{trial}");
        let pass: Vec<f64> = v.chunks(3).map(|c| c.iter().sum()).collect();
        assert!(v[..3].iter().all(|x| *x > 120.0), "the first pass fills: {v:?}");
        assert!(pass[1] < 0.8 * pass[0], "pass 2 < pass 1: {pass:?} ({v:?})");
        assert!(pass[2] < 0.8 * pass[1], "pass 3 < pass 2: {pass:?} ({v:?})");
        // The touch finds the surface lower where the earlier kerfs are.
        let depths: Vec<f64> = trial["scoops"]
            .as_array()
            .expect("scoops")
            .iter()
            .map(|s| s["touch_depth_m"].as_f64().expect("a touch"))
            .collect();
        // 5 N of the bed's resistance builds a centimetre or two into fresh pebbles.
        assert!(
            (0.01..0.03).contains(&depths[0]),
            "the first touch meets the flat bed: {depths:?}"
        );
        assert!(
            depths[8] > 0.03,
            "the last scoop's touch is deep in the trench: {depths:?}"
        );
        assert!(trial["total_volume_cm3"].as_f64().expect("total") > 0.0);
        assert_eq!(trial["pstops"], 0, "{trial}");
    }
}

/// On pebbles every scoop of the patch fills, and the job ends at its 800 cm³ target, before
/// its ninth scoop.
#[test]
fn the_patch_job_stops_at_its_volume_target() {
    let trials = sim_json(PATCH, "clear_patch", &["--terrain", "pebbles"]);
    let trial = &trials[0];
    let total = trial["total_volume_cm3"].as_f64().expect("total");
    assert!(total >= 800.0, "{trial}");
    let scoops = trial["scoops"].as_array().expect("scoops").len();
    assert!(scoops < 9, "{trial}");
    assert!(
        trial["ended_early"]
            .as_str()
            .is_some_and(|e| e.contains("the target 800 cm³ reached")),
        "{trial}"
    );
}

/// On gravel the plain cut (RAIC + PDS) jams in some scoops; each such P-stop is followed at the
/// same entry by the retry with the primitives (seeds 0–3 hold several), which brings up more
/// than the jammed cut did.
#[test]
fn on_gravel_a_protective_stop_is_followed_by_the_primitives_retry() {
    let mut retries = 0;
    for trial in sim_json(PATCH, "clear_patch", &["--terrain", "gravel", "--trials", "4"]) {
        let scoops = trial["scoops"].as_array().expect("scoops");
        for (k, scoop) in scoops.iter().enumerate() {
            if scoop["metrics"]["pstop"] == true && scoop["retry"] == false {
                let next = &scoops[k + 1];
                assert_eq!(next["scoop"], scoop["scoop"], "the same entry: {trial}");
                assert_eq!(next["retry"], true);
                assert_eq!(next["metrics"]["routine"], "raic_primitives");
                assert_eq!(next["entry"][0], scoop["entry"][0]);
                assert_eq!(next["entry"][1], scoop["entry"][1]);
                let volume = |s: &Value| s["metrics"]["volume_cm3"].as_f64().expect("a volume");
                assert!(volume(next) > volume(scoop), "{trial}");
                retries += 1;
            }
        }
    }
    assert!(retries >= 1, "no plain cut stopped on gravel in seeds 0–3");
}

/// The plot of a job draws the box, the entries and the paths; with `--simulate`, the sections of
/// the dug surface, the trench below the surface.
#[test]
fn a_job_plots_with_its_dug_surface() {
    let out_path = support::temp("job_library", "trench.svg");
    let out = support::shovel(&[
        "plot",
        TRENCH,
        "--job",
        "trench",
        "--simulate",
        "-o",
        out_path.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", support::text(&out.stderr));
    let svg = std::fs::read_to_string(&out_path).expect("the SVG");
    let texts = support::svg_texts(&svg);
    for expected in [
        "top view: entry points in digging order",
        "surface after the job, along the first scoop's drag",
        "surface after the job, across the first scoop's drag",
    ] {
        assert!(texts.iter().any(|t| t == expected), "{expected} not in {texts:?}");
    }
}

/// One recording per job: every scoop's ticks numbered on from scoop to scoop (the official
/// reader checks them 2 ms apart from 0), a `/scoop` message per scoop and the terrain after each
/// (and at the start); the CSV has a row per scoop.
#[test]
fn a_job_recording_holds_every_scoop_and_the_terrain_after_each() {
    let record = support::temp("job_library", "trench.mcap");
    let csv = support::temp("job_library", "trench.csv");
    let out = support::shovel(&[
        "sim",
        TRENCH,
        "--job",
        "trench",
        "--record",
        record.to_str().expect("utf-8"),
        "--csv",
        csv.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", support::text(&out.stderr));
    let rows = std::fs::read_to_string(&csv).expect("the CSV");
    assert_eq!(rows.lines().count(), 1 + 9, "{rows}");
    assert!(
        rows.starts_with("job,terrain,seed,scoop,retry,routine,"),
        "{rows}"
    );
    if let Some(report) = support::python_report(&record, None) {
        let count = |topic: &str| report["channels"][topic]["count"].as_u64();
        assert_eq!(count("/scoop"), Some(9), "{report}");
        assert_eq!(count("/terrain"), Some(10), "{report}");
        assert_eq!(report["channels"]["/scoop"]["schema"], "shovel.Scoop");
    }
}
