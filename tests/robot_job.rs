//! A library job on the virtual UR5e, end to end as a user runs it: `shovel emulate` with
//! pebbles in its box, `shovel run scripts/jobs/trench.dig --job trench --scoops 1`. The whole job
//! is preflighted from the emulated arm's joints; then the touch finds the emulated surface by
//! force, the scoop runs on it and is weighed, the load is tipped at the bin, the arm goes home,
//! and the one recording reads back with the official reader. Real time: about two minutes.

use crate::robot_run::{emulate_process, loopback, temp};
use crate::support;

#[test]
fn the_trench_runs_on_the_emulator_touching_off_dumping_and_homing() {
    let ip = loopback(70);
    let mut emulator = emulate_process(ip, &["--terrain", "pebbles"]);
    let record = temp("job.mcap");
    let address = ip.to_string();
    let out = support::shovel(&[
        "run",
        "scripts/jobs/trench.dig",
        "--job",
        "trench",
        "--scoops",
        "1",
        "--robot",
        &address,
        "--terrain",
        "pebbles",
        "--record",
        record.to_str().expect("utf-8"),
    ]);
    let _ = emulator.kill();
    let _ = emulator.wait();
    let stdout = support::text(&out.stdout);
    let stderr = support::text(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    // The touch met the emulated bed below the entry's height (5 N at 5 mm/s into pebbles takes
    // a centimetre or two), within the touch's 12 cm.
    let row = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("1 "))
        .unwrap_or_else(|| panic!("no row for scoop 1:\n{stdout}"));
    let touch: f64 = row
        .split_whitespace()
        .nth(2)
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("a touch in {row:?}"));
    assert!((-12.0..-0.1).contains(&touch), "touch {touch} cm: {row}");
    // Weighed at rest after the lift: a full scoop of pebbles.
    let volume: f64 = row
        .split_whitespace()
        .nth(4)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("a volume in {row:?}"));
    assert!(volume > 100.0, "{row}");
    assert!(
        stdout.contains("dumped at (0.300, -0.550, 0.000) m, tilted 120°"),
        "{stdout}"
    );
    assert!(
        stdout.contains(
            "homed: last known state: joints [0.0000, -1.5708, 1.5708, -1.5708, -1.5708, 0.0000] rad"
        ),
        "{stdout}"
    );
    if let Some(report) = support::python_report(&record, None) {
        let count = |topic: &str| report["channels"][topic]["count"].as_u64();
        assert_eq!(count("/scoop"), Some(1), "{report}");
        // The touch's descent, the approach's and the routine, one segment after another.
        assert!(count("/tool").is_some_and(|n| n > 10_000), "{report}");
    }
}
