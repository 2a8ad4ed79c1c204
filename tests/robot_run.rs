//! `shovel run` against the virtual UR5e, over real loopback sockets: the emulator
//! runs in-process (so the tests can read its arm) or as its own `shovel emulate` process (so a
//! test can kill it), each test on its own 127.0.0.x since the ports are fixed as on a robot.
//! What is checked is the robot path's contract: the same routine gives the simulator's metrics
//! through RTDE; every failure path — a P-stop, the client killed, the emulator killed, a hang-up,
//! a routine preflight refuses, bad settings — ends with the right exit code, a stopped arm and
//! a complete recording (or, when refused, no motion and no recording).

use crate::support;

use support::text;

use shovel::emulate::{Emulator, EmulatorHandle, StopReason};
use shovel::robot::preflight::HOME;
use shovel::run::metrics::TrialMetrics;
use shovel::run::simulate::{Pace, SimArm, TrialSetup, simulate_trial_on};
use std::collections::BTreeMap;
use std::net::{IpAddr, Ipv4Addr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

pub(crate) const ABLATION: &str = "scripts/paper/ablation.dig";
const FAST: &str = "tests/fixtures/robot/fast.toml";
const SLOW_DESCENT: &str = "tests/fixtures/robot/slow_descent.toml";
/// The program's watchdog at the default 50 Hz, plus the one 2 ms cycle in which the controller
/// sees the deadline pass (and a rounding margin: controller times are sums of 2 ms steps).
const WATCHDOG_PERIOD_S: f64 = 1.0 / 50.0 + 0.002 + 1e-9;

pub(crate) fn loopback(last: u8) -> IpAddr {
    IpAddr::V4(Ipv4Addr::new(127, 0, 0, last))
}

pub(crate) fn temp(name: &str) -> PathBuf {
    support::temp("robot", name)
}

fn emulator(ip: IpAddr, terrain: &str, seed: u64) -> EmulatorHandle {
    let mut options = support::lab(ip);
    options.terrain = Some(shovel::check::terrain::stdlib_terrain(terrain).expect("a stdlib terrain"));
    options.seed = seed;
    Emulator::start(options).unwrap_or_else(|e| panic!("starting the emulator on {ip}: {e}"))
}

/// `shovel run FILE --robot IP --routine R --config fast.toml --json [--record PATH]`.
fn run_command(ip: IpAddr, file: &str, routine: &str, record: Option<&Path>) -> Command {
    run_with_config(ip, file, routine, FAST, record)
}

/// `run_command` with another settings file.
pub(crate) fn run_with_config(
    ip: IpAddr,
    file: &str,
    routine: &str,
    config: &str,
    record: Option<&Path>,
) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_shovel"));
    command
        .args(["run", file, "--robot", &ip.to_string(), "--routine", routine])
        .args(["--config", config, "--json"])
        .current_dir(support::repo())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if let Some(path) = record {
        command.arg("--record").arg(path);
    }
    command
}

/// `shovel robot SUBCOMMAND IP ARGS...`.
fn robot_command(subcommand: &str, ip: IpAddr, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shovel"))
        .args(["robot", subcommand, &ip.to_string()])
        .args(args)
        .current_dir(support::repo())
        .output()
        .expect("run shovel robot")
}

/// How far the emulated arm's scoop (the stdlib's, on the stdlib's cell) is below the cell's
/// clearance height: 0 when its edge and flange are at or above it.
fn below_clearance(joints: &[f64; 6]) -> f64 {
    let (cell, tool) = shovel::check::equipment::lab_equipment().expect("the stdlib's lab cell and scoop");
    shovel::robot::retract::rise_needed(joints, &tool, &cell)
}

/// After a refusal: the emulated arm never moved and no command package reached it (a
/// moment's wait, so a late one would be seen). Returns the status for further checks.
fn never_moved(handle: &EmulatorHandle) -> shovel::emulate::Status {
    std::thread::sleep(Duration::from_millis(100));
    let status = handle.status();
    assert!(!status.moved, "{status:?}");
    assert!(
        status.last_input_write_s.is_none(),
        "no command was sent: {status:?}"
    );
    status
}

pub(crate) fn metrics(out: &Output) -> serde_json::Value {
    let stdout = text(&out.stdout);
    let line = stdout
        .lines()
        .last()
        .unwrap_or_else(|| panic!("no metrics line; stderr:\n{}", text(&out.stderr)));
    serde_json::from_str(line).unwrap_or_else(|e| panic!("not JSON ({e}): {line}"))
}

/// The same routine in the in-process simulator, from the emulated arm's start joints, seed 0.
fn simulated(routine: &str, terrain: &str) -> TrialMetrics {
    simulated_on(routine, terrain, SimArm::ideal())
}

/// [`simulated`] on the arm `arm` (seed 0: the terrain's, and the realistic sensor's).
pub(crate) fn simulated_on(routine: &str, terrain: &str, arm: SimArm) -> TrialMetrics {
    let routine = support::routine(&support::repo().join(ABLATION), routine);
    let planned = shovel::pipeline::compile_and_preflight(&routine, &HOME).expect("preflight");
    let terrain = shovel::check::terrain::stdlib_terrain(terrain).expect("a stdlib terrain");
    let setup = TrialSetup {
        seed: 0,
        pace: Pace::Fast,
        arm,
    };
    simulate_trial_on(
        &routine,
        &planned,
        &terrain,
        &setup,
        None,
        &AtomicBool::new(false),
    )
    .expect("simulates")
    .metrics
}

/// A robot run's metrics line against the simulator's on the same routine and terrain: both
/// complete without a P-stop; peak force within 15 %, duration within 0.25 s, and the volume the
/// emulator holds within 15 % of the simulator's.
pub(crate) fn completes_as_simulated(robot: &serde_json::Value, sim: &TrialMetrics, held_cm3: f64) {
    assert_eq!(robot["pstop"], false, "{robot}");
    assert_eq!(robot["completion"].as_f64(), Some(100.0), "{robot}");
    assert!(!sim.pstop && sim.completion == 100.0, "{sim:?}");
    let peak = robot["peak_force_n"].as_f64().expect("peak force");
    assert!(
        (peak - sim.peak_force_n).abs() <= 0.15 * sim.peak_force_n,
        "peak force {peak:.1} N through RTDE vs {:.1} N in the simulator",
        sim.peak_force_n
    );
    let duration = robot["duration_s"].as_f64().expect("duration");
    assert!(
        (duration - sim.duration_s).abs() <= 0.25,
        "{duration} s vs {} s",
        sim.duration_s
    );
    let sim_volume = sim.volume_cm3.expect("the simulator measures volume");
    assert!(
        (held_cm3 - sim_volume).abs() <= 0.15 * sim_volume,
        "{held_cm3:.0} cm³ emulated vs {sim_volume:.0} cm³ simulated"
    );
}

/// `shovel emulate --bind IP ARGS...` as its own process, once it serves its dashboard.
pub(crate) fn emulate_process(ip: IpAddr, args: &[&str]) -> Child {
    let child = Command::new(env!("CARGO_BIN_EXE_shovel"))
        .args(["emulate", "--bind", &ip.to_string()])
        .args(args)
        .current_dir(support::repo())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start shovel emulate");
    assert!(
        wait_for(Duration::from_secs(10), || TcpStream::connect((ip, 29999))
            .is_ok()),
        "the emulator serves its dashboard"
    );
    child
}

/// Polls `done` every 10 ms until it holds or `limit` passes.
pub(crate) fn wait_for(limit: Duration, mut done: impl FnMut() -> bool) -> bool {
    let until = Instant::now() + limit;
    while Instant::now() < until {
        if done() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    done()
}

fn signal(child: &Child, name: &str) {
    let sent = Command::new("kill")
        .args([name, &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(sent.success());
}

/// Message counts per topic and the `/phase` values in order, read with the mcap crate; the
/// official Python reader checks the same file when `.ci/run` provides it.
pub(crate) fn read_back(path: &Path) -> (BTreeMap<String, usize>, Vec<String>, Vec<String>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    mcap::Summary::read(&bytes)
        .expect("a summary section")
        .expect("the recording was finalised");
    let mut counts = BTreeMap::new();
    let mut phases = Vec::new();
    let mut events = Vec::new();
    for message in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let message = message.expect("a readable message");
        *counts.entry(message.channel.topic.clone()).or_insert(0) += 1;
        let body: serde_json::Value = serde_json::from_slice(&message.data).expect("JSON");
        match message.channel.topic.as_str() {
            "/phase" => phases.push(body["phase"].as_str().unwrap_or("").to_owned()),
            "/events" => events.push(body["message"].as_str().unwrap_or("").to_owned()),
            _ => {}
        }
    }
    support::python_reads_recording(path, counts.get("/tool").copied().unwrap_or(0));
    (counts, phases, events)
}

#[test]
fn a_routine_through_rtde_gives_the_simulators_metrics_and_a_recording_from_the_descent() {
    let ip = loopback(41);
    let handle = emulator(ip, "pebbles", 0);
    let path = temp("emulated.mcap");
    let out = run_command(ip, ABLATION, "raic_pds", Some(&path))
        .args(["--terrain", "pebbles"])
        .output()
        .expect("run shovel");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let robot = metrics(&out);
    // Before anything moved, the run said what real-time scheduling its loop got (granted or
    // refused, depending on the machine), and the recording says the same.
    let stderr = text(&out.stderr);
    let first = stderr.lines().next().unwrap_or("");
    assert!(
        first.starts_with("real-time: SCHED_FIFO priority 80")
            || first.starts_with("warning: real-time: SCHED_FIFO refused"),
        "{stderr}"
    );
    let (_, _, events) = read_back(&path);
    assert!(
        events
            .iter()
            .any(|e| first.ends_with(e.as_str()) && e.starts_with("real-time:")),
        "{first} / {events:?}"
    );

    let sim = simulated("raic_pds", "pebbles");

    // The same routine on the same terrain: both complete; the emulated arm's servo lag (τ =
    // 0.1 s with velocity feed-forward) and the approach's settling change the cut a little.
    let held_cm3 = handle.status().held_volume_m3 * 1e6;
    completes_as_simulated(&robot, &sim, held_cm3);
    // The robot cannot see into the scoop: it weighs the load at rest after the lift, and with
    // the terrain's bulk density that is the volume the emulator knows it holds (its sensor is
    // noise-free, so within 1 %).
    let weighed_cm3 = robot["volume_cm3"].as_f64().expect("a weighed volume");
    assert!(
        (weighed_cm3 - held_cm3).abs() <= 0.01 * held_cm3,
        "weighed {weighed_cm3:.1} cm³, the emulator holds {held_cm3:.1} cm³"
    );
    assert!(stderr.contains("weighing: weighed at rest"), "{stderr}");

    let (counts, phases, events) = read_back(&path);
    assert_eq!(phases.first().map(String::as_str), Some("approach"));
    let routine_start = phases
        .iter()
        .position(|p| p != "approach")
        .expect("the routine follows");
    assert_eq!(phases[routine_start], "penetrate");
    assert!(phases[routine_start..].iter().all(|p| p != "approach"));
    assert!(
        !counts.contains_key("/terrain") || counts["/terrain"] == 0,
        "{counts:?}"
    );
    for wanted in [
        "robot at",
        "bias at the hover pose",
        "weighed at rest",
        "latency",
        "metrics",
    ] {
        assert!(
            events.iter().any(|e| e.contains(wanted)),
            "no `{wanted}` event: {events:?}"
        );
    }
    handle.shutdown();
}

#[test]
fn a_protective_stop_mid_routine_exits_3_with_a_complete_recording() {
    let ip = loopback(42);
    let handle = emulator(ip, "rock_in_soil", 0);
    let path = temp("pstop.mcap");
    // Standard impedance jams against the buried stone and P-stops in every simulated trial, at
    // the same place (the stone is rigid; in gravel, where the chains' stick–slip decides, an
    // emulated run's latency can tip a trial either way).
    let out = run_command(ip, ABLATION, "impedance_pds", Some(&path))
        .output()
        .expect("run shovel");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("protective stop"), "{stderr}");
    assert!(stderr.contains("last known state"), "{stderr}");
    let robot = metrics(&out);
    assert_eq!(robot["pstop"], true, "{robot}");
    // The simulator stops the same routine at the same share of its path, within the few points
    // the robot path's latency and approach shift it.
    let sim = simulated("impedance_pds", "rock_in_soil");
    assert!(sim.pstop, "{sim:?}");
    let completion = robot["completion"].as_f64().expect("completion");
    assert!(
        (completion - sim.completion).abs() <= 5.0,
        "stopped at {completion:.1} % through RTDE, {:.1} % in the simulator",
        sim.completion
    );
    let status = handle.status();
    assert!(
        format!("{:?}", status.safety).contains("Protective"),
        "{status:?}"
    );
    // No retract into a protective stop: the robot does not allow motion, and the run says how
    // to recover.
    assert!(stderr.contains("shovel robot unlock HOST"), "{stderr}");
    assert!(stderr.contains("the scoop was not retracted"), "{stderr}");
    let (_, phases, events) = read_back(&path);
    assert!(
        phases.iter().any(|p| p == "penetrate"),
        "the routine was recorded"
    );
    assert!(events.iter().any(|e| e.contains("metrics")), "{events:?}");
    assert!(events.iter().any(|e| e.contains("not retracted")), "{events:?}");

    // `robot home` refuses a protective stop without sending anything, and names the way out.
    let stopped_at = handle.status().joints;
    let home = robot_command("home", ip, &["--config", FAST]);
    let home_err = text(&home.stderr);
    assert_eq!(home.status.code(), Some(3), "{home_err}");
    assert!(home_err.contains("PROTECTIVE_STOP"), "{home_err}");
    assert!(home_err.contains("shovel robot unlock HOST"), "{home_err}");
    assert!(home_err.contains("the arm did not move"), "{home_err}");
    assert_eq!(handle.status().joints, stopped_at);
    // The controller refuses an unlock within 5 s of the stop, and `unlock` says so in its words.
    let early = robot_command("unlock", ip, &[]);
    assert_eq!(early.status.code(), Some(3), "{}", text(&early.stderr));
    assert!(
        text(&early.stderr).contains("Cannot unlock protective stop until 5s after occurrence"),
        "{}",
        text(&early.stderr)
    );
    assert!(format!("{:?}", handle.status().safety).contains("Protective"));
    handle.shutdown();
}

#[test]
fn an_emergency_stop_mid_routine_exits_3_with_a_complete_recording() {
    let ip = loopback(49);
    let handle = emulator(ip, "pebbles", 0);
    let path = temp("estop.mcap");
    let child = run_command(ip, ABLATION, "raic_pds", Some(&path))
        .spawn()
        .expect("start shovel");
    assert!(wait_for(Duration::from_secs(30), || handle.status().moved));
    std::thread::sleep(Duration::from_secs(7));
    handle.press_emergency_stop();
    let out = child.wait_with_output().expect("wait");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("emergency stop"), "{stderr}");
    assert!(
        stderr.contains("ROBOT_EMERGENCY_STOP"),
        "names the safety mode: {stderr}"
    );
    let robot = metrics(&out);
    assert_eq!(robot["ending"], "estop", "{robot}");
    assert_eq!(robot["pstop"], true, "an E-stop counts as a stop: {robot}");
    let (_, phases, events) = read_back(&path);
    assert!(phases.iter().any(|p| p == "penetrate"), "{phases:?}");
    assert!(events.iter().any(|e| e.contains("metrics")), "{events:?}");
    handle.shutdown();
}

/// Mid-cut, something changes on the controller that the loop's 2 ms timing cannot live with:
/// the routine ends (exit 3) with the reason in the message and on `/events`, the arm stopped.
fn a_mid_run_event_ends_the_routine(last: u8, name: &str, event: impl FnOnce(&EmulatorHandle), said: &str) {
    let ip = loopback(last);
    let handle = emulator(ip, "pebbles", 0);
    let path = temp(&format!("{name}.mcap"));
    let child = run_command(ip, ABLATION, "raic_pds", Some(&path))
        .spawn()
        .expect("start shovel");
    assert!(wait_for(Duration::from_secs(30), || handle.status().moved));
    std::thread::sleep(Duration::from_secs(7));
    event(&handle);
    let out = child.wait_with_output().expect("wait");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{name}: {stderr}");
    assert!(stderr.contains(said), "{name}: {stderr}");
    let robot = metrics(&out);
    assert_eq!(robot["ending"], "failed", "{name}: {robot}");
    assert!(
        robot["completion"].as_f64().expect("completion") < 100.0,
        "{name}: {robot}"
    );
    let (_, phases, events) = read_back(&path);
    assert!(
        phases.iter().any(|p| p == "penetrate"),
        "{name}: the cut was under way"
    );
    assert!(events.iter().any(|e| e.contains(said)), "{name}: {events:?}");
    assert!(
        wait_for(Duration::from_secs(3), || handle.status().rested_at_s.is_some()),
        "{name}: the arm came to rest: {:?}",
        handle.status()
    );
    handle.shutdown();
}

#[test]
fn a_speed_scaling_drop_mid_run_ends_the_routine() {
    a_mid_run_event_ends_the_routine(
        54,
        "speed-drop",
        |handle| handle.set_speed_scaling(0.5),
        "scaled the arm's speed to 50 %",
    );
}

#[test]
fn a_switch_to_reduced_mode_mid_run_ends_the_routine() {
    a_mid_run_event_ends_the_routine(
        55,
        "reduced-mode",
        |handle| handle.set_reduced_mode(true),
        "switched to reduced mode",
    );
}

#[test]
fn a_program_stopped_by_another_client_mid_run_ends_the_routine() {
    a_mid_run_event_ends_the_routine(
        56,
        "stopped-by-another",
        |handle| {
            use std::io::{BufRead, BufReader, Write};
            let mut dashboard = TcpStream::connect(handle.dashboard_address()).expect("the dashboard");
            dashboard.write_all(b"stop\n").expect("send stop");
            let mut lines = BufReader::new(dashboard).lines();
            let _banner = lines.next();
            assert_eq!(lines.next().and_then(Result::ok).as_deref(), Some("Stopped"));
        },
        "the robot program is no longer running",
    );
}

#[test]
fn a_client_killed_mid_routine_leaves_the_arm_stopped_by_the_watchdog() {
    let ip = loopback(43);
    let handle = emulator(ip, "pebbles", 0);
    let mut child = run_command(ip, ABLATION, "raic_pds", None)
        .spawn()
        .expect("start shovel");
    // Mid-routine: the approach takes about 5 s with the fast settings; kill in the drag.
    assert!(wait_for(Duration::from_secs(30), || handle.status().moved));
    std::thread::sleep(Duration::from_secs(7));
    assert!(
        child.try_wait().expect("poll").is_none(),
        "shovel ended before it could be killed"
    );
    child.kill().expect("kill -9");
    child.wait().expect("reap");
    assert!(
        wait_for(Duration::from_secs(3), || handle.status().rested_at_s.is_some()),
        "the emulated arm came to rest: {:?}",
        handle.status()
    );
    let status = handle.status();
    let last_input = status.last_input_write_s.expect("inputs were received");
    assert_eq!(status.last_stop, Some(StopReason::Watchdog), "{status:?}");
    let fired = status.stopped_at_s.expect("the watchdog fired");
    assert!(
        fired - last_input <= WATCHDOG_PERIOD_S,
        "the watchdog fired {:.1} ms after the last command (period {:.0} ms)",
        (fired - last_input) * 1e3,
        WATCHDOG_PERIOD_S * 1e3
    );
    assert!(status.joint_velocity.iter().all(|v| v.abs() < 1e-9), "{status:?}");

    // The arm is stranded mid-cut, the scoop in the terrain: `robot status` says so, and
    // `robot home` rises straight out of the box, then parks the arm at the cell's home joints.
    let stranded = below_clearance(&status.joints);
    assert!(
        stranded > 0.05,
        "the scoop is {stranded} m below the clearance height"
    );
    let report = robot_command("status", ip, &["--format", "json"]);
    assert_eq!(report.status.code(), Some(0), "{}", text(&report.stderr));
    let report: serde_json::Value = serde_json::from_slice(&report.stdout).expect("JSON");
    let reported = report["below_clearance_m"].as_f64().expect("below_clearance_m");
    assert!((reported - stranded).abs() < 1e-6, "{report}");
    let home = robot_command(
        "home",
        ip,
        &["--config", FAST, "--script", ABLATION, "--routine", "raic_pds"],
    );
    let said = text(&home.stdout);
    assert_eq!(home.status.code(), Some(0), "{}", text(&home.stderr));
    assert!(
        said.starts_with(&format!("home: rose {:.1} cm straight up", stranded * 100.0)),
        "{said}"
    );
    assert!(
        wait_for(Duration::from_secs(3), || handle.status().rested_at_s.is_some()),
        "{:?}",
        handle.status()
    );
    let parked = handle.status();
    assert!(
        shovel::robot::ur5e::joint_distance(&parked.joints, &HOME) < 1e-3,
        "{parked:?}"
    );
    assert_eq!(parked.last_stop, Some(StopReason::Command), "{parked:?}");
    handle.shutdown();
}

#[cfg(unix)]
#[test]
fn the_emulator_killed_mid_routine_makes_run_exit_3_with_a_complete_recording() {
    let ip = loopback(44);
    let mut emulate = emulate_process(ip, &["--terrain", "pebbles"]);
    let path = temp("lost-link.mcap");
    let run = run_command(ip, ABLATION, "raic_pds", Some(&path))
        .spawn()
        .expect("start shovel run");
    std::thread::sleep(Duration::from_secs(8));
    emulate.kill().expect("kill -9 the emulator");
    emulate.wait().expect("reap");
    let started = Instant::now();
    let out = run.wait_with_output().expect("wait");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "run noticed the lost link"
    );
    assert!(stderr.contains("last known state"), "{stderr}");
    assert!(stderr.contains("watchdog"), "{stderr}");
    let (_, phases, events) = read_back(&path);
    assert!(phases.iter().any(|p| p == "penetrate"), "{phases:?}");
    assert!(events.iter().any(|e| e.contains("metrics")), "{events:?}");
}

#[cfg(unix)]
#[test]
/// A hang-up (the SSH session running `shovel run` dropped) is handled as Ctrl-C is: the arm is
/// stopped first, then the recording finished.
fn a_hangup_mid_routine_stops_the_arm_and_finalises_the_recording() {
    let ip = loopback(45);
    let handle = emulator(ip, "pebbles", 0);
    let path = temp("interrupted.mcap");
    let child = run_command(ip, ABLATION, "raic_pds", Some(&path))
        .spawn()
        .expect("start shovel");
    assert!(wait_for(Duration::from_secs(30), || handle.status().moved));
    std::thread::sleep(Duration::from_secs(7));
    signal(&child, "-HUP");
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    let status = handle.status();
    assert_eq!(
        status.last_stop,
        Some(StopReason::Command),
        "shovel stopped the program itself, before the watchdog: {status:?}"
    );
    assert!(
        wait_for(Duration::from_secs(3), || handle.status().rested_at_s.is_some()),
        "{:?}",
        handle.status()
    );
    // Then the scoop rose straight out of the terrain, so the next routine can start.
    let stderr = text(&out.stderr);
    assert!(stderr.contains("the scoop rose"), "{stderr}");
    let joints = handle.status().joints;
    assert!(below_clearance(&joints) < 1e-3, "{joints:?}");
    let (_, _, events) = read_back(&path);
    assert!(events.iter().any(|e| e.contains("interrupted")), "{events:?}");
    assert!(events.iter().any(|e| e.contains("the scoop rose")), "{events:?}");
    handle.shutdown();
}

#[test]
/// The arm is never stranded between routines: two runs against one emulator, no restart, each
/// ending with the scoop clear of the box (risen if it had to). The second sets the scoop's
/// payload, and the emulator received it; the first set none, leaving the installation's.
fn two_routines_run_back_to_back_against_one_emulator() {
    let ip = loopback(52);
    let handle = emulator(ip, "pebbles", 0);
    let tutorial = "scripts/tutorial/01_first_scoop.dig";
    for (run, config) in [(1, FAST), (2, "tests/fixtures/robot/payload.toml")] {
        let out = run_with_config(ip, tutorial, "first_scoop", config, None)
            .output()
            .expect("run shovel");
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "run {run}: {stderr}");
        assert_eq!(metrics(&out)["completion"].as_f64(), Some(100.0), "run {run}");
        assert!(stderr.contains("retract: the scoop"), "run {run}: {stderr}");
        // Weighed, but without `--terrain` there is no density to make it a volume.
        assert!(metrics(&out)["volume_cm3"].is_null(), "run {run}");
        assert!(
            stderr.contains("kg held; no volume without `--terrain`"),
            "run {run}: {stderr}"
        );
        let status = handle.status();
        assert!(below_clearance(&status.joints) < 1e-3, "run {run}: {status:?}");
        let expected = (run == 2).then_some(shovel::emulate::program::PayloadSet {
            mass_kg: 0.85,
            cog_m: [0.0, 0.01, 0.06],
            inertia_kg_m2: [0.002, 0.002, 0.001, 0.0, 0.0, 0.0],
        });
        assert_eq!(status.payload, expected, "run {run}");
    }
    handle.shutdown();
}

#[test]
/// A home the cell's own joint limit forbids is refused before anything is sent.
fn a_move_home_preflight_refuses_exits_1_and_the_arm_never_moves() {
    let ip = loopback(53);
    let handle = emulator(ip, "pebbles", 0);
    let out = robot_command(
        "home",
        ip,
        &["--script", "tests/fixtures/robot/home_beyond_limit.dig"],
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("preflight refuses the move home"), "{stderr}");
    assert!(stderr.contains("joint 1 would reach"), "{stderr}");
    assert!(
        stderr.contains("during the move home, beyond ±3.316 rad"),
        "{stderr}"
    );
    assert!(stderr.contains("the arm did not move"), "{stderr}");
    never_moved(&handle);
    handle.shutdown();
}

#[cfg(unix)]
#[test]
/// Ctrl-C during the descent to the entry point: the descent's ticks up to the signal are in
/// the recording (they are recorded as they stream; recorded after the descent, they were lost
/// when it did not finish — and thousands of them pushed at once left the robot unanswered).
fn an_interrupted_descent_is_recorded_up_to_the_signal() {
    let ip = loopback(51);
    let handle = emulator(ip, "pebbles", 0);
    let path = temp("interrupted-descent.mcap");
    let child = run_with_config(ip, ABLATION, "raic_pds", SLOW_DESCENT, Some(&path))
        .spawn()
        .expect("start shovel");
    assert!(wait_for(Duration::from_secs(30), || handle.status().moved));
    // The joint move took 2.9 s on a quiet machine, the hold takes 0.3 s, the descent 20 s:
    // 6 s lands in the descent even with the emulator's clock stretched to half speed.
    std::thread::sleep(Duration::from_secs(6));
    signal(&child, "-INT");
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("descent"), "{}", text(&out.stderr));
    let (counts, phases, events) = read_back(&path);
    let ticks = counts.get("/tool").copied().unwrap_or(0);
    // Some of the descent (500 ticks a second), and not the whole 20 s.
    assert!(
        (100..10_000).contains(&ticks),
        "{ticks} descent ticks: {counts:?}"
    );
    assert!(phases.iter().all(|p| p == "approach"), "{phases:?}");
    assert_eq!(phases.len(), ticks);
    assert!(events.iter().any(|e| e.contains("interrupted")), "{events:?}");
    handle.shutdown();
}

#[test]
fn a_routine_preflight_refuses_exits_1_and_the_arm_never_moves() {
    let ip = loopback(46);
    let handle = emulator(ip, "pebbles", 0);
    let path = temp("refused.mcap");
    let out = run_command(
        ip,
        "tests/fixtures/robot/unreachable.dig",
        "out_of_reach",
        Some(&path),
    )
    .output()
    .expect("run shovel");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("preflight refuses routine `out_of_reach`"),
        "{stderr}"
    );
    assert!(
        stderr.contains("unreachable.dig:12:9"),
        "names the routine: {stderr}"
    );
    assert!(stderr.contains("did not move"), "{stderr}");
    let status = never_moved(&handle);
    assert!(
        format!("{:?}", status.runtime_state).contains("Stopped"),
        "no program was started: {status:?}"
    );
    assert!(!path.exists(), "a refused routine writes no recording");
    handle.shutdown();
}

#[test]
fn bad_robot_settings_are_refused_with_file_line_and_column_before_connecting() {
    let config = temp("bad.toml");
    std::fs::write(&config, "[servo]\ngain = 5000.0\n").expect("write");
    let out = Command::new(env!("CARGO_BIN_EXE_shovel"))
        .args([
            "run",
            ABLATION,
            "--routine",
            "raic_pds",
            "--robot",
            "127.0.0.47",
            "--config",
        ])
        .arg(&config)
        .current_dir(support::repo())
        .output()
        .expect("run shovel");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("bad.toml:2:"), "{stderr}");
    assert!(stderr.contains("gain"), "{stderr}");
}
