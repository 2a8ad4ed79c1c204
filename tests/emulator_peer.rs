//! A third-party RTDE client reads the virtual UR5e: SDU's `ur-rtde` Python package
//! (`RTDEReceiveInterface`, its default 58-variable recipe at 500 Hz), installed by `.ci/run`,
//! connects to `shovel emulate`'s RTDE port and reads what a UR5e at rest at the start joints
//! reports. Skipped without `SHOVEL_PYTHON`, unless `SHOVEL_REQUIRE_PEERS` says peers must run.

use crate::support;

use shovel::emulate::Emulator;
use shovel::robot::preflight::HOME;
use std::net::{IpAddr, Ipv4Addr};
use std::process::Command;

#[test]
fn ur_rtde_receive_interface_reads_joints_pose_and_safety_bits_from_the_emulator() {
    let Some(python) = std::env::var_os("SHOVEL_PYTHON") else {
        assert!(
            std::env::var_os("SHOVEL_REQUIRE_PEERS").is_none(),
            "SHOVEL_REQUIRE_PEERS is set but SHOVEL_PYTHON is not"
        );
        eprintln!("skipped the ur-rtde peer: set SHOVEL_PYTHON to a python with `ur-rtde` (.ci/run does)");
        return;
    };
    let ip = IpAddr::V4(Ipv4Addr::new(127, 0, 0, 48));
    let handle = Emulator::start(support::lab(ip)).expect("emulator");
    let out = Command::new(python)
        .arg(support::repo().join("tests/peer/ur_rtde_receive.py"))
        .arg(ip.to_string())
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "ur-rtde client failed: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let numbers = |key: &str| -> Vec<f64> {
        report[key]
            .as_array()
            .unwrap_or_else(|| panic!("{key}: {report}"))
            .iter()
            .map(|v| v.as_f64().expect("a number"))
            .collect()
    };
    // The emulated arm starts at rest at q = [0, −π/2, π/2, −π/2, −π/2, 0].
    let q = numbers("actual_q");
    for (got, want) in q.iter().zip(HOME) {
        assert!((got - want).abs() < 1e-9, "actual_q {q:?}");
    }
    // With no TCP set the TCP pose is the flange: reference FK (-0.4919, -0.1333, 0.4879) m.
    let pose = numbers("actual_tcp_pose");
    for (got, want) in pose.iter().zip([-0.4919, -0.1333, 0.4879]) {
        assert!((got - want).abs() < 1e-3, "actual_TCP_pose {pose:?}");
    }
    assert_eq!(report["robot_mode"], 7, "RUNNING: {report}");
    assert_eq!(report["safety_mode"], 1, "NORMAL: {report}");
    assert_eq!(
        report["safety_status_bits"].as_u64().map(|b| b & 1),
        Some(1),
        "{report}"
    );
    assert_eq!(report["is_protective_stopped"], false, "{report}");
    assert_eq!(report["is_emergency_stopped"], false, "{report}");
    assert_eq!(report["runtime_state"], 1, "STOPPED, no program: {report}");
    let advance = report["timestamp_advance_s"].as_f64().expect("timestamp");
    assert!(
        (0.4..0.8).contains(&advance),
        "the controller clock ran {advance} s in 0.5 s"
    );
    assert_eq!(report["connected"], true, "{report}");
    handle.shutdown();
}
