//! `shovel sim` as users and CI run it: the JSON lines and the table, seeds and
//! trials, `--terrain` / `--controller`, recordings read back with the mcap crate and the
//! official Python reader, determinism message for message, and a complete recording after
//! Ctrl-C.

use crate::support;

use support::{shovel, text};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

fn temp(name: &str) -> PathBuf {
    support::temp("sim", name)
}

fn json_lines(output: &Output) -> Vec<serde_json::Value> {
    text(&output.stdout)
        .lines()
        .map(|line| serde_json::from_str(line).unwrap_or_else(|e| panic!("not JSON ({e}): {line}")))
        .collect()
}

const ABLATION: &str = "scripts/paper/ablation.dig";

#[test]
fn json_gives_one_line_per_trial_with_the_contract_fields_and_seed_s_plus_k() {
    let out = shovel(&[
        "sim",
        ABLATION,
        "--routine",
        "raic_pds",
        "--terrain",
        "soil",
        "--trials",
        "3",
        "--seed",
        "5",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let lines = json_lines(&out);
    assert_eq!(lines.len(), 3);
    for (k, line) in lines.iter().enumerate() {
        assert_eq!(line["routine"], "raic_pds");
        assert_eq!(line["terrain"], "soil");
        assert_eq!(line["controller"], "raic_paper");
        assert_eq!(line["seed"], 5 + k as u64);
        assert!(line["pstop"].is_boolean());
        let completion = line["completion"].as_f64().expect("completion");
        assert!((0.0..=100.0).contains(&completion));
        if line["pstop"] == false {
            assert_eq!(completion, 100.0, "a run without a P-stop completes");
        }
        let volume = line["volume_cm3"].as_f64().expect("volume");
        assert!(
            (0.0..=900.0 * 1.0001).contains(&volume),
            "held {volume} cm³ in a 900 cm³ scoop"
        );
        assert!(line["peak_force_n"].as_f64().expect("force") >= 0.0);
        assert!(line["peak_torque_nm"].as_f64().expect("torque") >= 0.0);
        assert!(line["duration_s"].as_f64().expect("duration") > 10.0);
    }
}

#[test]
fn a_seed_repeats_exactly_and_different_seeds_give_different_trials() {
    let args = [
        "sim",
        ABLATION,
        "--routine",
        "raic_primitives",
        "--terrain",
        "gravel",
        "--trials",
        "3",
        "--json",
    ];
    let first = shovel(&args);
    let again = shovel(&args);
    assert_eq!(first.status.code(), Some(0), "{}", text(&first.stderr));
    assert_eq!(first.stdout, again.stdout, "same seeds, same metrics");
    let lines = json_lines(&first);
    let forces: Vec<f64> = lines
        .iter()
        .map(|l| l["peak_force_n"].as_f64().unwrap_or(0.0))
        .collect();
    let volumes: Vec<f64> = lines
        .iter()
        .map(|l| l["volume_cm3"].as_f64().unwrap_or(0.0))
        .collect();
    assert!(
        forces.windows(2).any(|w| w[0] != w[1]) || volumes.windows(2).any(|w| w[0] != w[1]),
        "three seeds gave identical trials: {forces:?} {volumes:?}"
    );
}

/// Trials run on all cores, yet the lines come in trial order and each is the line that trial
/// gives alone (`--trials 1 --seed S + k`): which core ran it changes nothing.
#[test]
fn trials_run_in_parallel_are_reported_in_order_and_equal_to_each_alone() {
    let batch = shovel(&[
        "sim",
        ABLATION,
        "--routine",
        "raic_pds",
        "--terrain",
        "gravel",
        "--trials",
        "5",
        "--seed",
        "10",
        "--json",
    ]);
    assert_eq!(batch.status.code(), Some(0), "{}", text(&batch.stderr));
    let lines: Vec<&str> = std::str::from_utf8(&batch.stdout)
        .expect("utf-8")
        .lines()
        .collect();
    assert_eq!(lines.len(), 5);
    for (k, line) in lines.iter().enumerate() {
        let seed = (10 + k).to_string();
        let alone = shovel(&[
            "sim",
            ABLATION,
            "--routine",
            "raic_pds",
            "--terrain",
            "gravel",
            "--seed",
            &seed,
            "--json",
        ]);
        assert_eq!(text(&alone.stdout).trim_end(), *line, "trial {k} (seed {seed})");
    }
}

/// A full scoop's weight sags the compliant tool past the 2 mm settle check (m·g/K ≈ 2.6 mm for
/// the tutorial's 126 cm³ of pebbles on 750 N/m): the trial ends `settle_timeout`, and that alone
/// is no cause for a warning.
#[test]
fn a_full_scoop_that_sags_by_its_weight_is_not_warned_about() {
    let out = shovel(&[
        "sim",
        "scripts/tutorial/01_first_scoop.dig",
        "--trials",
        "2",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    for line in json_lines(&out) {
        assert_eq!(line["ending"], "settle_timeout", "{line}");
        assert!(line["volume_cm3"].as_f64().is_some_and(|v| v > 100.0), "{line}");
    }
    assert!(
        !text(&out.stderr).contains("did not settle"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn the_table_reports_mean_and_sd_over_trials() {
    let out = shovel(&[
        "sim",
        ABLATION,
        "--routine",
        "impedance_pds",
        "--terrain",
        "pebbles",
        "--trials",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let table = text(&out.stdout);
    for row in [
        "P-stop rate",
        "completion",
        "volume",
        "peak force",
        "peak torque",
        "duration",
    ] {
        assert!(table.contains(row), "no `{row}` row:\n{table}");
    }
    assert!(table.contains('±'), "{table}");
    assert!(table.contains("2 trials from seed 0"), "{table}");
}

#[test]
fn controller_and_terrain_name_stdlib_items_or_overrides() {
    let out = shovel(&[
        "sim",
        ABLATION,
        "--routine",
        "raic_pds",
        "--controller",
        "impedance_paper",
        "--terrain",
        "gravel { density: 1900 kg/m^3 }",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let line = &json_lines(&out)[0];
    assert_eq!(line["controller"], "impedance_paper");
    // An override is reported as written, so that it cannot pass for the item it derives from.
    assert_eq!(line["terrain"], "gravel { density: 1900 kg/m^3 }");

    let out = shovel(&[
        "sim",
        ABLATION,
        "--routine",
        "raic_pds",
        "--controller",
        "impedance_paper {\n  limits: { force: 80 N, torque: 10 N*m } }",
        "--terrain",
        "gravel",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let table = text(&out.stdout);
    assert!(
        table.contains(
            "terrain `gravel` · controller `impedance_paper { limits: { force: 80 N, torque: 10 N*m } }`"
        ),
        "the table's heading names the override, blanks collapsed:\n{table}"
    );

    // A flag that does not resolve is a mistake on the command line: exit 2.
    let out = shovel(&["sim", ABLATION, "--routine", "raic_pds", "--terrain", "gravle"]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains("--terrain"), "{err}");
    assert!(err.contains("gravel"), "a suggestion: {err}");

    let out = shovel(&["sim", ABLATION, "--routine", "raic_pds", "--controller", "gravel"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("not a controller"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_routine_preflight_refuses_is_not_simulated_and_writes_no_recording() {
    let path = temp("refused.mcap");
    let out = shovel(&[
        "sim",
        "tests/fixtures/plan/unreachable.dig",
        "--record",
        path.to_str().unwrap_or_default(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("preflight refuses"),
        "{}",
        text(&out.stderr)
    );
    assert!(!path.exists(), "a refused routine left a recording");
}

/// Per-channel message counts and the log times of `/tool`, read with the mcap crate.
fn read_back(path: &Path) -> (BTreeMap<String, usize>, Vec<u64>, mcap::Summary) {
    let bytes = std::fs::read(path).expect("read recording");
    let mut counts = BTreeMap::new();
    let mut tool_times = Vec::new();
    for message in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let message = message.expect("a readable message");
        assert_eq!(message.log_time, message.publish_time);
        *counts.entry(message.channel.topic.clone()).or_insert(0) += 1;
        if message.channel.topic == "/tool" {
            tool_times.push(message.log_time);
        }
    }
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("the file has a summary");
    (counts, tool_times, summary)
}

#[test]
fn a_recording_has_every_channel_once_per_tick_and_reads_back() {
    let path = temp("rock.mcap");
    let out = shovel(&[
        "sim",
        "scripts/paper/obstacles.dig",
        "--routine",
        "rock_run",
        "--terrain",
        "rock_in_soil",
        "--record",
        path.to_str().unwrap_or_default(),
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let metrics = &json_lines(&out)[0];
    let (counts, tool_times, summary) = read_back(&path);
    let ticks = counts["/tool"];
    for channel in [
        "/plan",
        "/attractor",
        "/tool",
        "/measured",
        "/tf",
        "/wrench",
        "/gains",
        "/joints",
        "/phase",
    ] {
        assert_eq!(counts.get(channel), Some(&ticks), "{channel}: {counts:?}");
    }
    assert_eq!(
        counts.get("/terrain"),
        Some(&2),
        "the height map at the start and the end"
    );
    assert!(
        counts.get("/events").copied().unwrap_or(0) >= 2,
        "the end and the metrics"
    );
    for (k, t) in tool_times.iter().enumerate() {
        assert_eq!(*t, k as u64 * 2_000_000, "message {k} is stamped with its tick");
    }
    // The run's simulated duration is the ticks it executed (a P-stop records its halted tick).
    let duration = metrics["duration_s"].as_f64().unwrap_or(0.0);
    let executed = if metrics["pstop"] == true {
        ticks - 1
    } else {
        ticks
    };
    assert!(
        (duration - executed as f64 * 0.002).abs() < 1e-9,
        "{duration} s vs {executed} ticks"
    );
    assert!(!summary.chunk_indexes.is_empty(), "chunked and indexed");
    assert!(summary.metadata_indexes.iter().any(|m| m.name == "shovel"));
    support::python_reads_recording(&path, ticks);
}

#[test]
fn the_same_simulation_twice_gives_identical_recordings() {
    let (a, b) = (temp("same-a.mcap"), temp("same-b.mcap"));
    for path in [&a, &b] {
        let out = shovel(&[
            "sim",
            ABLATION,
            "--routine",
            "raic_primitives",
            "--terrain",
            "slate",
            "--seed",
            "3",
            "--record",
            path.to_str().unwrap_or_default(),
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    }
    let (bytes_a, bytes_b) = (std::fs::read(&a).expect("a"), std::fs::read(&b).expect("b"));
    let messages = |bytes: &[u8]| -> Vec<(String, u64, Vec<u8>)> {
        mcap::MessageStream::new(bytes)
            .expect("mcap")
            .map(|m| m.expect("message"))
            .map(|m| (m.channel.topic.clone(), m.log_time, m.data.into_owned()))
            .collect()
    };
    let (ma, mb) = (messages(&bytes_a), messages(&bytes_b));
    assert_eq!(ma.len(), mb.len());
    for (k, (x, y)) in ma.iter().zip(&mb).enumerate() {
        assert_eq!(x, y, "message {k} differs");
    }
    assert_eq!(bytes_a, bytes_b, "and so do the files, byte for byte");
}

/// One channel's JSON messages, in order.
fn channel(path: &Path, topic: &str) -> Vec<serde_json::Value> {
    let bytes = std::fs::read(path).expect("read recording");
    mcap::MessageStream::new(&bytes)
        .expect("an MCAP file")
        .map(|message| message.expect("a readable message"))
        .filter(|message| message.channel.topic == topic)
        .map(|message| serde_json::from_slice(&message.data).expect("a JSON message"))
        .collect()
}

/// The position and orientation of a `/tool` or `/measured` message, as 7 numbers.
fn pose_numbers(message: &serde_json::Value) -> [f64; 7] {
    let pose = &message["pose"];
    let number = |v: &serde_json::Value| v.as_f64().expect("a number");
    [
        number(&pose["position"]["x"]),
        number(&pose["position"]["y"]),
        number(&pose["position"]["z"]),
        number(&pose["orientation"]["x"]),
        number(&pose["orientation"]["y"]),
        number(&pose["orientation"]["z"]),
        number(&pose["orientation"]["w"]),
    ]
}

/// Simulates `routine` on gravel with `seed`, recording; returns the metrics line and the path.
fn record_on_gravel(routine: &str, seed: &str) -> (serde_json::Value, PathBuf) {
    let path = temp(&format!("{routine}-{seed}.mcap"));
    let out = shovel(&[
        "sim",
        ABLATION,
        "--routine",
        routine,
        "--terrain",
        "gravel",
        "--seed",
        seed,
        "--record",
        path.to_str().unwrap_or_default(),
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    (json_lines(&out).remove(0), path)
}

/// The simulated arm follows each command exactly, so `/measured` (the arm's pose) equals
/// `/tool` (the commanded T(t)) tick for tick, until the safety system refuses a command: on
/// a joint-speed stop the refused pose is on `/tool` and the arm's, one tick older, on
/// `/measured`. The halted tick's `/gains` are those the controller computed from that tick's
/// wrench — RAIC's, each in [0, 1] and lowered by the load — never zeros.
#[test]
fn a_joint_stop_shows_the_refused_command_on_tool_and_the_arm_on_measured() {
    let (metrics, path) = record_on_gravel("raic_pds", "1");
    assert_eq!(metrics["pstop"], true, "{metrics}");
    let (tool, measured) = (channel(&path, "/tool"), channel(&path, "/measured"));
    assert_eq!(tool.len(), measured.len());
    let last = tool.len() - 1;
    for k in 0..last {
        assert_eq!(pose_numbers(&tool[k]), pose_numbers(&measured[k]), "tick {k}");
    }
    let (refused, held) = (pose_numbers(&tool[last]), pose_numbers(&measured[last]));
    assert_ne!(refused, held, "the arm did not take the last command");
    assert_eq!(
        held,
        pose_numbers(&tool[last - 1]),
        "the arm holds the pose before it"
    );
    let gains = channel(&path, "/gains");
    let halted = &gains[last];
    let values: Vec<f64> = ["feedforward", "feedback"]
        .iter()
        .flat_map(|key| halted[key].as_array().expect("six gains").clone())
        .map(|v| v.as_f64().expect("a gain"))
        .collect();
    assert_eq!(values.len(), 12);
    assert!(values.iter().all(|g| (0.0..=1.0).contains(g)), "{values:?}");
    assert!(
        values.iter().any(|g| *g > 0.0),
        "gains recorded as zeros: {values:?}"
    );
    assert!(
        values.iter().any(|g| *g < 1.0),
        "not lowered by the load: {values:?}"
    );
    let _ = std::fs::remove_file(&path);
}

/// Standard impedance's gains are 1 on every axis, on the force P-stop's halted tick too; a
/// force stop comes after the arm took the command, so `/measured` equals `/tool` to the end.
#[test]
fn a_force_stop_records_the_impedance_gains_and_the_arm_at_the_command() {
    let (metrics, path) = record_on_gravel("impedance_pds", "1");
    assert_eq!(metrics["pstop"], true, "{metrics}");
    let (tool, measured) = (channel(&path, "/tool"), channel(&path, "/measured"));
    for (k, (t, m)) in tool.iter().zip(&measured).enumerate() {
        assert_eq!(pose_numbers(t), pose_numbers(m), "tick {k}");
    }
    let gains = channel(&path, "/gains");
    let halted = gains.last().expect("a gains message per tick");
    for key in ["feedforward", "feedback"] {
        assert_eq!(
            halted[key],
            serde_json::json!([1.0, 1.0, 1.0, 1.0, 1.0, 1.0]),
            "{key}"
        );
    }
    let _ = std::fs::remove_file(&path);
}
