//! `shovel run` against the realistic virtual UR5e (`emulate --arm realistic`: servoj's lag,
//! F/T noise, drift and saturation), over real loopback sockets, checked against the simulator
//! on the same arm and sensor model (`sim --arm realistic`): the contract that sim and emulator
//! agree under the same assumptions, that the sensor's noise at the experiment's force levels
//! stops nothing, and that the load weighed through a noisy sensor is within its stated
//! uncertainty of what the emulator holds. Then the speed slider's schedule, from the command
//! line.

use crate::robot_run::{
    ABLATION, completes_as_simulated, emulate_process, loopback, metrics, read_back, run_with_config,
    simulated_on, temp,
};
use crate::support::{self, text};
use shovel::backend::realistic::ArmModel;
use shovel::emulate::{Emulator, EmulatorHandle};
use shovel::robot::config::RobotConfig;
use shovel::run::simulate::SimArm;
use std::net::IpAddr;
use std::process::Command;

const REALISTIC: &str = "tests/fixtures/robot/realistic.toml";

fn realistic_config() -> RobotConfig {
    RobotConfig::load(&support::repo().join(REALISTIC)).expect("the realistic settings")
}

fn realistic_emulator(ip: IpAddr, seed: u64) -> EmulatorHandle {
    let mut options = support::lab(ip);
    options.terrain = Some(shovel::check::terrain::stdlib_terrain("pebbles").expect("pebbles"));
    options.seed = seed;
    options.arm = ArmModel::realistic();
    if let ArmModel::Realistic(sensor) = &mut options.arm {
        sensor.seed = seed;
    }
    Emulator::start(options).unwrap_or_else(|e| panic!("starting the emulator on {ip}: {e}"))
}

/// The weighing's line on stderr: the volume and its stated uncertainty (cm³).
fn weighed_volume(stderr: &str) -> (f64, f64) {
    let line = stderr
        .lines()
        .find(|l| l.contains("weighed at rest"))
        .unwrap_or_else(|| panic!("no weighing: {stderr}"));
    let volume = line
        .rsplit("kg held; ")
        .next()
        .and_then(|v| v.split(" cm³").next())
        .unwrap_or_else(|| panic!("no volume in `{line}`"));
    let (value, uncertainty) = volume.split_once(" ± ").unwrap_or_else(|| panic!("`{volume}`"));
    let number = |t: &str| t.trim().parse::<f64>().unwrap_or_else(|e| panic!("`{t}`: {e}"));
    (number(value), number(uncertainty))
}

#[test]
fn raic_pds_through_the_realistic_emulator_matches_the_realistic_simulator() {
    let ip = loopback(61);
    let handle = realistic_emulator(ip, 0);
    let path = temp("realistic.mcap");
    let out = run_with_config(ip, ABLATION, "raic_pds", REALISTIC, Some(&path))
        .args(["--terrain", "pebbles"])
        .output()
        .expect("run shovel");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let robot = metrics(&out);
    let sim = simulated_on(
        "raic_pds",
        "pebbles",
        SimArm::of(ArmModel::realistic(), &realistic_config()),
    );

    // The sensor's noise (σ 1.75 N a reading) at the experiment's forces stops nothing, through
    // RTDE as in the simulator: both complete without a P-stop, the peak force within 15 % and the
    // duration within 0.25 s as on the ideal arm. The peak torque too: noise is most of it, and
    // the noise streams differ (the cycles before the routine depend on socket timing).
    let held_cm3 = handle.status().held_volume_m3 * 1e6;
    completes_as_simulated(&robot, &sim, held_cm3);
    let torque = robot["peak_torque_nm"].as_f64().expect("peak torque");
    assert!(
        (torque - sim.peak_torque_nm).abs() <= 0.15 * sim.peak_torque_nm,
        "peak torque {torque:.2} N·m through RTDE vs {:.2} N·m in the simulator",
        sim.peak_torque_nm
    );

    // Weighed through the noisy, drifting sensor: within three of its stated uncertainties of
    // what the emulator holds, and that uncertainty within 10 % of the load.
    let (weighed_cm3, uncertainty_cm3) = weighed_volume(&stderr);
    assert_eq!(
        robot["volume_cm3"].as_f64().map(|v| (v * 10.0).round() / 10.0),
        Some(weighed_cm3)
    );
    assert!(
        uncertainty_cm3 <= 0.10 * held_cm3,
        "± {uncertainty_cm3} cm³ on {held_cm3:.1} cm³"
    );
    assert!(
        (weighed_cm3 - held_cm3).abs() <= 3.0 * uncertainty_cm3,
        "weighed {weighed_cm3} ± {uncertainty_cm3} cm³, the emulator holds {held_cm3:.1} cm³"
    );
    let (_, phases, events) = read_back(&path);
    assert!(phases.iter().any(|p| p == "scoop"), "{phases:?}");
    assert!(events.iter().any(|e| e.contains("weighed at rest")), "{events:?}");
    handle.shutdown();
}

/// `shovel emulate --speed-scaling 8:0.5` halves the speed 8 s after it started — mid-cut — and
/// the run ends there as on any speed-scaling drop; a schedule it cannot read is refused.
#[test]
fn a_scheduled_speed_drop_from_the_command_line_ends_the_routine() {
    let refused = Command::new(env!("CARGO_BIN_EXE_shovel"))
        .args(["emulate", "--speed-scaling", "8:1.5"])
        .output()
        .expect("run shovel emulate");
    assert_eq!(refused.status.code(), Some(2));
    assert!(text(&refused.stderr).contains("the fraction in `8:1.5` is not in 0–1"));

    let ip = loopback(62);
    let mut emulate = emulate_process(ip, &["--arm", "realistic", "--speed-scaling", "8:0.5"]);
    let path = temp("scheduled-speed-drop.mcap");
    let out = run_with_config(
        ip,
        ABLATION,
        "raic_pds",
        "tests/fixtures/robot/fast.toml",
        Some(&path),
    )
    .output()
    .expect("run shovel");
    let _ = emulate.kill();
    let _ = emulate.wait();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("scaled the arm's speed to 50 %"), "{stderr}");
    let robot = metrics(&out);
    assert_eq!(robot["ending"], "failed", "{robot}");
    let (_, phases, _) = read_back(&path);
    assert!(
        phases.iter().any(|p| p == "penetrate"),
        "the cut was under way: {phases:?}"
    );
}
