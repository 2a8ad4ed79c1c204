//! Nothing lost: every signal that can be caught ends a recording run with a complete file, a
//! `kill -9` leaves whole chunks that the official Python reader streams and that
//! `shovel record repair` copies into a complete file, and `shovel record export` turns a
//! recording into CSV tables. The recordings are read back by the official `mcap` reader.

use crate::support;
use std::path::PathBuf;
use std::time::Duration;

const ABLATION: &str = "scripts/paper/ablation.dig";

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("shovel-record-cli-{}-{name}", std::process::id()))
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `sim` of a long routine, paced at the robot's rate so that a signal lands mid-run.
fn recording_run(path: &std::path::Path) -> Vec<std::ffi::OsString> {
    [
        "sim",
        ABLATION,
        "--routine",
        "raic_pds",
        "--terrain",
        "gravel",
        "--realtime",
        "--record",
    ]
    .iter()
    .map(Into::into)
    .chain([path.as_os_str().to_owned()])
    .collect()
}

/// The tutorial's first routine simulated once and recorded to a scratch file of that name.
fn first_scoop_recorded(name: &str) -> PathBuf {
    let path = temp(name);
    let out = support::shovel(&[
        "sim",
        "scripts/tutorial/01_first_scoop.dig",
        "--record",
        path.to_str().expect("utf-8"),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    path
}

fn messages(path: &std::path::Path, topic: &str) -> usize {
    let bytes = std::fs::read(path).expect("read recording");
    mcap::MessageStream::new(&bytes)
        .expect("mcap")
        .map(|m| m.expect("message"))
        .filter(|m| m.channel.topic == topic)
        .count()
}

/// SIGINT (Ctrl-C), SIGTERM, SIGHUP (a dropped SSH session) and SIGQUIT each stop the trial,
/// finish the recording with its summary and an `interrupted` event, print the table saying the
/// trial was cut short, and exit 130; the official reader opens the file through its summary and
/// finds every tick.
#[cfg(unix)]
#[test]
fn every_signal_that_can_be_caught_leaves_a_complete_recording() {
    for signal in ["-INT", "-TERM", "-HUP", "-QUIT"] {
        let path = temp(&format!("signal{signal}.mcap"));
        let out = support::signalled(&recording_run(&path), signal, Duration::from_millis(1200));
        assert_eq!(out.status.code(), Some(130), "{signal}: {}", text(&out.stderr));
        let ticks = messages(&path, "/tool");
        assert!(
            (100..5000).contains(&ticks),
            "{signal}: {ticks} ticks before the signal"
        );
        let bytes = std::fs::read(&path).expect("read");
        let summary = mcap::Summary::read(&bytes)
            .expect("summary")
            .expect("a summary section");
        assert!(summary.stats.is_some(), "{signal}: statistics written");
        let table = text(&out.stdout);
        assert!(
            table.contains("interrupted"),
            "{signal}: the table says the trial was cut short:\n{table}"
        );
        assert!(
            !table.contains("completion           100.0 %"),
            "{signal}: {table}"
        );
        let interrupted_event = mcap::MessageStream::new(&bytes)
            .expect("mcap")
            .filter_map(Result::ok)
            .any(|m| m.channel.topic == "/events" && text(&m.data).contains("interrupted"));
        assert!(interrupted_event, "{signal}: an `interrupted` event");
        support::python_reads_recording(&path, ticks);
    }
}

/// `kill -9` cannot be caught: the file has no summary and ends inside its last chunk. The
/// official reader streams it up to that chunk; `record repair` salvages exactly the messages the
/// reader found — whole ticks, every per-tick channel the same count — into a file the
/// official reader opens through its summary.
#[cfg(unix)]
#[test]
fn a_killed_run_is_salvaged_by_record_repair_up_to_its_last_whole_chunk() {
    let path = temp("killed.mcap");
    let out = support::signalled(&recording_run(&path), "-9", Duration::from_millis(2000));
    assert_eq!(out.status.code(), None, "killed by the signal");
    let bytes = std::fs::read(&path).expect("read");
    assert!(
        mcap::Summary::read(&bytes).is_err() || matches!(mcap::Summary::read(&bytes), Ok(None)),
        "a killed run has no summary"
    );

    let repaired = temp("killed-repaired.mcap");
    let out = support::shovel(&[
        "record".as_ref(),
        "repair".as_ref(),
        path.as_os_str(),
        "-o".as_ref(),
        repaired.as_os_str(),
    ]);
    let report = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}{report}", text(&out.stderr));
    let salvaged: usize = report
        .strip_prefix("salvaged ")
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("the report says how many: {report}"));
    let ticks = messages(&repaired, "/tool");
    assert!(ticks >= 250, "{ticks} ticks salvaged from 2 s of a 500 Hz run");
    for topic in [
        "/plan",
        "/attractor",
        "/measured",
        "/tf",
        "/wrench",
        "/gains",
        "/joints",
        "/phase",
    ] {
        assert_eq!(messages(&repaired, topic), ticks, "{topic}: whole ticks only");
    }
    if let Some(stream) = support::python_streams_recording(&path) {
        assert_eq!(stream["messages"].as_u64(), Some(salvaged as u64), "{stream}");
        assert!(
            stream["stopped"].is_string(),
            "the reader meets the cut: {stream}"
        );
    }
    support::python_reads_recording(&repaired, ticks);
}

/// A recording's topics as CSV: one to standard output with `--topic`, every one into a folder
/// with `-o DIR`; a row per message, a `log_time_ns` column 2 ms apart.
#[test]
fn record_export_writes_a_csv_table_per_topic() {
    let path = first_scoop_recorded("export.mcap");
    let ticks = messages(&path, "/wrench");

    let out = support::shovel(&[
        "record",
        "export",
        path.to_str().expect("utf-8"),
        "--format",
        "csv",
        "--topic",
        "/wrench",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let mut table = csv::Reader::from_reader(&out.stdout[..]);
    let header: Vec<String> = table
        .headers()
        .expect("header")
        .iter()
        .map(str::to_owned)
        .collect();
    assert_eq!(header[0], "log_time_ns");
    assert!(header.iter().any(|c| c == "force.x"), "{header:?}");
    assert!(!header.iter().any(|c| c.starts_with("timestamp")), "{header:?}");
    let rows: Vec<csv::StringRecord> = table.records().map(|r| r.expect("row")).collect();
    assert_eq!(rows.len(), ticks);
    assert_eq!(&rows[1][0], "2000000");

    let dir = temp("export-tables");
    let _ = std::fs::remove_dir_all(&dir);
    let out = support::shovel(&[
        "record",
        "export",
        path.to_str().expect("utf-8"),
        "-o",
        dir.to_str().expect("utf-8"),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    for name in ["plan.csv", "wrench.csv", "joints.csv", "phase.csv", "events.csv"] {
        assert!(dir.join(name).is_file(), "{name}: {}", text(&out.stdout));
    }
    let wrench = std::fs::read(dir.join("wrench.csv")).expect("read");
    assert_eq!(csv::Reader::from_reader(&wrench[..]).records().count(), ticks);
}

/// Careless uses say what to do instead: no topic and no folder, a topic the file lacks, a
/// repaired file written over the damaged one, a file that is not a recording, a cut file given
/// to `export`.
#[test]
fn record_commands_refuse_careless_input_with_a_reason() {
    let path = first_scoop_recorded("careless.mcap");
    let p = path.to_str().expect("utf-8");
    let cases: [(&[&str], i32, &str); 4] = [
        (&["record", "export", p], 2, "needs `--topic TOPIC`"),
        (&["record", "export", p, "--topic", "/wrnch"], 2, "/wrench"),
        (&["record", "repair", p, "-o", p], 2, "would overwrite"),
        (
            &[
                "record",
                "repair",
                "scripts/tutorial/01_first_scoop.dig",
                "-o",
                "/dev/null",
            ],
            1,
            "is not an MCAP recording",
        ),
    ];
    for (args, code, says) in cases {
        let out = support::shovel(args);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
    }
    let bytes = std::fs::read(&path).expect("read");
    let cut = temp("careless-cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
    let out = support::shovel(&[
        "record",
        "export",
        cut.to_str().expect("utf-8"),
        "--topic",
        "/wrench",
    ]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("cut short") && stderr.contains("record repair"),
        "{stderr}"
    );
}
