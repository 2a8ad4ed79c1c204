//! Recordings end to end: a synthetic run written by [`Recorder`] and read back with
//! the mcap crate's readers and, when `SHOVEL_PYTHON` names an interpreter with the `mcap`
//! package, with the official Python reader (`tests/peer/read_recording.py`).

use nalgebra::{UnitQuaternion, Vector3, Vector6};
use serde_json::Value;
use shovel::geometry::{self, Pose};
use shovel::record::{
    Channel, GridSnapshot, LIBRARY, Level, RecordError, Recorder, RecordingSummary, RunInfo, Stage,
    TickRecord,
};
use shovel::trajectory::Phase;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const TICKS: u64 = 1000;

use crate::support::counting;
use counting::allocations;

/// A file in the temp dir, unique per test and process; removed when dropped.
struct TempFile(PathBuf);

impl TempFile {
    fn new(name: &str) -> TempFile {
        let path = std::env::temp_dir().join(format!("shovel-recording-{}-{name}.mcap", std::process::id()));
        TempFile(path)
    }

    fn bytes(&self) -> Vec<u8> {
        std::fs::read(&self.0).unwrap_or_else(|e| panic!("reading {}: {e}", self.0.display()))
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn info() -> RunInfo {
    RunInfo {
        routine: "synthetic".into(),
        source: "routine synthetic { }\n".into(),
        controller: r#"{"kind":"raic"}"#.into(),
        terrain: "pebbles".into(),
        seed: 42,
        pstop_limits: None,
    }
}

/// Tick k of a made-up run: a pose moving along x and pitching, with a quaternion stored with
/// w < 0 on odd ticks (the recording must flip it), phases in order, then `settle`.
fn tick(k: u64) -> TickRecord {
    let t = k as f64 * 0.002;
    let mut tool = geometry::pose(
        Vector3::new(0.4 + 0.1 * t, -0.1, 0.2 - 0.05 * t),
        0.1,
        0.5 * t,
        0.0,
    );
    if k % 2 == 1 {
        tool.rotation = UnitQuaternion::new_unchecked(-tool.rotation.into_inner());
    }
    let plan: Pose = geometry::pose(
        Vector3::new(0.4 + 0.1 * t, -0.1, 0.2 - 0.05 * t),
        0.1,
        0.5 * t,
        0.0,
    );
    let phase = match k * 5 / TICKS {
        0 => Stage::Plan(Phase::Penetrate),
        1 => Stage::Plan(Phase::Drag),
        2 => Stage::Plan(Phase::Scoop),
        3 => Stage::Plan(Phase::Lift),
        _ => Stage::Settle,
    };
    let f = (k as f64 * 0.01).sin() * 20.0;
    TickRecord {
        tick: k,
        plan,
        attractor: plan,
        tool,
        measured: tool,
        wrench: Vector6::new(f, 0.5 * f, -f, 0.1 * f, 0.0, 0.01),
        feedforward: [1.0, 1.0, 0.5, 1.0, 1.0, 1.0],
        feedback: [1.0, 0.75, 1.0, 1.0, 1.0, 0.0],
        joints: [0.0, -1.57, 1.57 + 0.001 * t, -1.57, -1.57, 0.0],
        joint_velocity: [0.0, 0.0, 0.001, 0.0, 0.0, 0.0],
        phase,
    }
}

fn grid(bump: f32) -> GridSnapshot {
    let (columns, rows) = (40, 30);
    let heights = (0..columns * rows)
        .map(|i| bump * ((i % columns) as f32 * 0.01).sin())
        .collect();
    GridSnapshot {
        origin_x: 0.3,
        origin_y: -0.3,
        z: 0.0,
        cell_size: 0.01,
        columns,
        rows,
        heights,
    }
}

/// A job's scoop as `/scoop` carries it.
fn scoop(number: u32) -> shovel::record::ScoopRecord {
    shovel::record::ScoopRecord {
        scoop: number,
        retry: false,
        routine: "raic_pds".into(),
        entry: [0.62, 0.0, -0.1],
        touch_depth_m: Some(0.004),
        volume_cm3: Some(120.0),
        pstop: false,
        completion: 100.0,
        ending: "completed".into(),
        job_time_s: 1.0,
        refused: None,
    }
}

/// 1000 ticks, an event and a grid at the start and at the end, and two scoops of a job.
fn write_run(path: &Path) -> RecordingSummary {
    let mut recorder = Recorder::create(path, &info()).unwrap_or_else(|e| panic!("{e}"));
    recorder.terrain(0, grid(0.0));
    recorder.event(0, Level::Info, "run started".into());
    for k in 0..TICKS {
        recorder.tick(&tick(k));
        if k == TICKS / 2 {
            recorder.scoop(scoop(1));
        }
    }
    recorder.scoop(scoop(2));
    recorder.event(
        TICKS - 1,
        Level::Warning,
        "settle timeout: 3 s after the plan ended".into(),
    );
    recorder.terrain(TICKS - 1, grid(0.02));
    recorder.finish().unwrap_or_else(|e| panic!("{e}"))
}

fn per_channel(bytes: &[u8]) -> BTreeMap<String, Vec<(u64, u64, Value)>> {
    let mut out: BTreeMap<String, Vec<(u64, u64, Value)>> = BTreeMap::new();
    for message in mcap::MessageStream::new(bytes).unwrap_or_else(|e| panic!("{e}")) {
        let message = message.unwrap_or_else(|e| panic!("{e}"));
        let value: Value = serde_json::from_slice(&message.data).unwrap_or_else(|e| panic!("{e}"));
        out.entry(message.channel.topic.clone()).or_default().push((
            message.log_time,
            message.publish_time,
            value,
        ));
    }
    out
}

/// Equal to within one ulp: serde_json's default float parser (no `float_roundtrip` feature) may
/// be one ulp off; the text itself is exact (see the `record::message` unit tests).
fn assert_close(value: &Value, expected: f64) {
    let got = value
        .as_f64()
        .unwrap_or_else(|| panic!("{value} is not a number"));
    assert!(
        got.to_bits().abs_diff(expected.to_bits()) <= 1,
        "{got} != {expected}"
    );
}

fn stamp_ns(value: &Value) -> u64 {
    let stamp = &value["timestamp"];
    stamp["sec"].as_u64().expect("sec") * 1_000_000_000 + stamp["nsec"].as_u64().expect("nsec")
}

#[test]
fn a_run_reads_back_with_counts_times_schemas_and_indexes() {
    let file = TempFile::new("readback");
    let summary = write_run(&file.0);
    assert_eq!(summary.path, file.0);
    assert_eq!(summary.ticks, TICKS);
    for channel in Channel::PER_TICK {
        assert_eq!(summary.messages[channel.topic()], TICKS, "{}", channel.topic());
    }
    assert_eq!(
        (summary.messages["/events"], summary.messages["/terrain"]),
        (2, 2)
    );
    let bytes = file.bytes();
    assert_eq!(summary.bytes, bytes.len() as u64);

    let messages = per_channel(&bytes);
    for channel in Channel::PER_TICK {
        let list = &messages[channel.topic()];
        assert_eq!(list.len() as u64, TICKS, "{}", channel.topic());
        for (k, (log_time, publish_time, value)) in list.iter().enumerate() {
            assert_eq!(*log_time, k as u64 * 2_000_000, "{} message {k}", channel.topic());
            assert_eq!(publish_time, log_time);
            assert_eq!(stamp_ns(value), *log_time);
        }
    }
    for topic in ["/events", "/terrain"] {
        let times: Vec<u64> = messages[topic].iter().map(|m| m.0).collect();
        assert_eq!(times, [0, (TICKS - 1) * 2_000_000], "{topic}");
    }
    // Content spot checks: the qw ≥ 0 flip, the frames, the phases, the wrench split.
    let tool = &messages["/tool"][1].2;
    assert_eq!(tool["frame_id"], "base");
    let expected = tick(1).tool.rotation;
    assert!(expected.w < 0.0);
    assert_close(&tool["pose"]["orientation"]["w"], -expected.w);
    assert_close(&tool["pose"]["orientation"]["x"], -expected.i);
    let tf = &messages["/tf"][1].2;
    assert_eq!(
        (tf["parent_frame_id"].as_str(), tf["child_frame_id"].as_str()),
        (Some("base"), Some("tool"))
    );
    assert_eq!(tf["rotation"], tool["pose"]["orientation"]);
    let phases: Vec<&str> = messages["/phase"]
        .iter()
        .map(|m| m.2["phase"].as_str().expect("phase"))
        .collect();
    assert_eq!(
        (phases[0], phases[250], phases[999]),
        ("penetrate", "drag", "settle")
    );
    let wrench = &messages["/wrench"][500].2;
    let f = tick(500).wrench;
    assert_close(&wrench["force"]["y"], f[1]);
    assert_close(&wrench["torque"]["z"], f[5]);
    assert_eq!(messages["/gains"][3].2["feedback"][1].as_f64(), Some(0.75));
    assert_eq!(messages["/events"][1].2["level"], 3);
    assert_eq!(messages["/terrain"][0].2["column_count"], 40);

    let summary = mcap::Summary::read(&bytes)
        .unwrap_or_else(|e| panic!("{e}"))
        .expect("a summary section");
    let stats = summary.stats.as_ref().expect("statistics");
    // Two terrains, two events, two scoops.
    assert_eq!(stats.message_count, Channel::PER_TICK.len() as u64 * TICKS + 6);
    assert_eq!(
        (stats.message_start_time, stats.message_end_time),
        (0, (TICKS - 1) * 2_000_000)
    );
    assert!(!summary.chunk_indexes.is_empty());
    assert!(summary.chunk_indexes.iter().all(|c| c.compression == "zstd"));
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|c| !c.message_index_offsets.is_empty())
    );
    for channel in summary.channels.values() {
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        let expected = Channel::ALL
            .iter()
            .find(|c| c.topic() == channel.topic)
            .expect("a known topic");
        assert_eq!(schema.name, expected.schema());
        assert_eq!(
            (schema.encoding.as_str(), channel.message_encoding.as_str()),
            ("jsonschema", "json")
        );
        let schema_json: Value = serde_json::from_slice(&schema.data).expect("schema is JSON");
        assert_eq!(schema_json["title"], schema.name);
    }
    assert_eq!(summary.channels.len(), Channel::COUNT);

    let index = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == "shovel")
        .expect("`shovel` metadata");
    let metadata = mcap::read::metadata(&bytes, index).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(metadata.metadata["routine"], "synthetic");
    assert_eq!(metadata.metadata["seed"], "42");
    assert_eq!(metadata.metadata["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(metadata.metadata["source"], info().source);

    let header = mcap::read::LinearReader::new(&bytes)
        .expect("magic")
        .next()
        .expect("a record");
    match header.unwrap_or_else(|e| panic!("{e}")) {
        mcap::records::Record::Header(h) => {
            assert_eq!((h.library.as_str(), h.profile.as_str()), (LIBRARY, ""))
        }
        other => panic!("first record is {other:?}"),
    }
}

#[test]
fn a_recorder_dropped_without_finish_still_leaves_a_complete_file() {
    let file = TempFile::new("dropped");
    {
        let mut recorder = Recorder::create(&file.0, &info()).unwrap_or_else(|e| panic!("{e}"));
        for k in 0..300 {
            recorder.tick(&tick(k));
        }
        recorder.event(299, Level::Error, "error: the loop returned early".into());
    }
    let bytes = file.bytes();
    let summary = mcap::Summary::read(&bytes)
        .unwrap_or_else(|e| panic!("{e}"))
        .expect("a summary section");
    assert_eq!(
        summary.stats.expect("statistics").message_count,
        Channel::PER_TICK.len() as u64 * 300 + 1
    );
    assert_eq!(per_channel(&bytes)["/joints"].len(), 300);
}

#[test]
fn a_panicking_loop_still_leaves_a_complete_file() {
    let file = TempFile::new("panicked");
    let path = file.0.clone();
    let outcome = std::thread::spawn(move || {
        let mut recorder = Recorder::create(&path, &info()).unwrap_or_else(|e| panic!("{e}"));
        for k in 0..100 {
            recorder.tick(&tick(k));
        }
        panic!("the loop panicked (on purpose, in a test)");
    })
    .join();
    assert!(outcome.is_err());
    let bytes = file.bytes();
    let summary = mcap::Summary::read(&bytes)
        .unwrap_or_else(|e| panic!("{e}"))
        .expect("a summary section");
    assert_eq!(
        summary.stats.expect("statistics").message_count,
        Channel::PER_TICK.len() as u64 * 100
    );
}

#[test]
fn the_tick_path_never_allocates_even_when_the_ring_is_full() {
    let file = TempFile::new("no-alloc");
    let mut recorder = Recorder::create(&file.0, &info()).unwrap_or_else(|e| panic!("{e}"));
    let records: Vec<TickRecord> = (0..TICKS).map(tick).collect();
    let message = String::from("p-stop: |f_trans| = 61 N > 60 N");
    let before = allocations();
    // Three times the ring's capacity: the loop outruns the writer and waits for room.
    for k in 0..3 * shovel::record::RING_CAPACITY as u64 {
        let record = TickRecord {
            tick: k,
            ..records[(k % TICKS) as usize]
        };
        recorder.tick(&record);
    }
    recorder.event(3 * shovel::record::RING_CAPACITY as u64, Level::Error, message);
    assert_eq!(allocations() - before, 0, "the tick path allocated");
    let summary = recorder.finish().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.ticks, 3 * shovel::record::RING_CAPACITY as u64);
}

#[test]
fn identical_runs_give_identical_bytes() {
    let (a, b) = (TempFile::new("same-a"), TempFile::new("same-b"));
    write_run(&a.0);
    write_run(&b.0);
    assert!(a.bytes() == b.bytes(), "two identical runs wrote different files");
}

#[test]
fn create_names_the_file_when_it_cannot_be_created() {
    let path = std::env::temp_dir().join("shovel-no-such-dir").join("run.mcap");
    let error = Recorder::create(&path, &info()).expect_err("the directory does not exist");
    assert!(matches!(error, RecordError::Create { .. }), "{error:?}");
    assert_eq!(error.path(), path);
    assert!(error.to_string().contains("shovel-no-such-dir"), "{error}");
}

#[cfg(target_os = "linux")]
#[test]
fn a_write_error_is_reported_by_finish_and_never_blocks_the_loop() {
    // /dev/full accepts the open and fails every write (ENOSPC) once the buffer flushes.
    let path = Path::new("/dev/full");
    if !path.exists() {
        eprintln!("skipped: no /dev/full");
        return;
    }
    let mut recorder = match Recorder::create(path, &info()) {
        Ok(recorder) => recorder,
        Err(error) => {
            assert_eq!(error.path(), path);
            return;
        }
    };
    // Far more than the ring holds: the writer must keep draining after its first error.
    for k in 0..3 * shovel::record::RING_CAPACITY as u64 {
        recorder.tick(&tick(k % TICKS));
    }
    let error = recorder.finish().expect_err("/dev/full cannot hold a recording");
    assert!(
        matches!(
            error,
            RecordError::Write { .. } | RecordError::Finish { .. } | RecordError::Flush { .. }
        ),
        "{error:?}"
    );
    assert_eq!(error.path(), path);
    assert!(error.to_string().contains("/dev/full"), "{error}");
}

#[test]
fn python_reader_reads_it() {
    let Some(python) = std::env::var_os("SHOVEL_PYTHON") else {
        if std::env::var("SHOVEL_REQUIRE_PEERS").as_deref() == Ok("1") {
            panic!("SHOVEL_REQUIRE_PEERS=1 but SHOVEL_PYTHON is not set (an interpreter with `mcap`)");
        }
        eprintln!(
            "skipped: set SHOVEL_PYTHON to a Python with the `mcap` package to run the official reader"
        );
        return;
    };
    let file = TempFile::new("python");
    write_run(&file.0);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/peer/read_recording.py");
    let output = std::process::Command::new(&python)
        .arg(&script)
        .arg(&file.0)
        .args(["--ticks", &TICKS.to_string()])
        .output()
        .unwrap_or_else(|e| panic!("running {}: {e}", Path::new(&python).display()));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "the Python reader failed ({}):\n{stdout}\n{}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    let report: Value = serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"));
    for channel in Channel::ALL {
        let entry = &report["channels"][channel.topic()];
        let expected = if Channel::PER_TICK.contains(&channel) {
            TICKS
        } else {
            2
        };
        assert_eq!(
            entry["count"].as_u64(),
            Some(expected),
            "{}: {entry}",
            channel.topic()
        );
        assert_eq!(entry["schema"], channel.schema());
        assert_eq!(
            (
                entry["schema_encoding"].as_str(),
                entry["message_encoding"].as_str()
            ),
            (Some("jsonschema"), Some("json"))
        );
    }
    assert_eq!(
        report["channels"]["/plan"]["last_log_time"].as_u64(),
        Some((TICKS - 1) * 2_000_000)
    );
    assert_eq!(report["library"], LIBRARY);
    assert_eq!(report["compression"], serde_json::json!(["zstd"]));
    let keys = report["metadata"]["shovel"]
        .as_array()
        .expect("`shovel` metadata keys");
    for key in ["routine", "source", "controller", "terrain", "seed", "version"] {
        assert!(keys.contains(&Value::from(key)), "{key}");
    }
}
