//! The controller's contract, stepped cycle by cycle without sockets.

use super::*;
use crate::check::equipment::lab_equipment;
use crate::emulate::program::{ProgramSettings, Watchdog, parse_program};
use nalgebra::Vector6;

fn controller_with(medium: Box<dyn Medium + Send>) -> Controller {
    let (cell, tool) = lab_equipment().expect("stdlib equipment");
    Controller::new(&tool, &cell, medium)
}

use super::in_air as controller;

fn no_watchdog() -> ProgramSettings {
    ProgramSettings {
        watchdog: None,
        ..ProgramSettings::default()
    }
}

/// One input package as shovel sends it: command, sequence, joint target.
fn send(bank: &mut InputBank, command: i32, sequence: i32, target: &Joints) {
    bank.write_int(24, command);
    bank.write_int(25, sequence);
    for (i, q) in target.iter().enumerate() {
        bank.write_double(24 + i, *q);
    }
    bank.packages += 1;
}

#[test]
fn the_clock_advances_one_cycle_per_step_and_the_arm_starts_at_home_at_rest() {
    let mut c = controller();
    let bank = InputBank::default();
    for k in 1..=5 {
        c.cycle(&bank);
        assert!((c.outputs().timestamp - k as f64 * CYCLE_S).abs() < 1e-12);
    }
    assert_eq!(c.status().joints, HOME);
    assert_eq!(c.status().runtime_state, RuntimeState::Stopped);
    assert_eq!(c.outputs().robot_mode, 7);
    assert_eq!(c.outputs().safety_status_bits, 1);
    assert_eq!(c.outputs().robot_status_bits, 1, "powered, no program");
    assert!(!c.status().moved);
}

#[test]
fn the_servo_follows_a_ramp_with_no_steady_lag() {
    let mut c = controller();
    let mut bank = InputBank::default();
    c.start_program(no_watchdog()).expect("starts");
    assert_eq!(c.outputs().runtime_state, 1, "published at the next cycle");
    let speed = 0.5;
    let mut target = HOME;
    for k in 1..=1000 {
        target[0] = HOME[0] + speed * k as f64 * CYCLE_S;
        send(&mut bank, 1, k, &target);
        c.cycle(&bank);
    }
    let status = c.status();
    assert!(
        (status.joints[0] - target[0]).abs() < 1e-9,
        "lag {}",
        target[0] - status.joints[0]
    );
    assert!((status.joint_velocity[0] - speed).abs() < 1e-9);
    assert_eq!(status.program_state, ProgramState::Servoing);
    assert_eq!(c.outputs().int_registers[24], 2);
    assert_eq!(c.outputs().int_registers[25], 1000, "the sequence is echoed");
    assert_eq!(c.outputs().runtime_state, 2);
    assert_eq!(c.outputs().robot_status_bits, 0b11);
    assert!(status.moved);
}

#[test]
fn joint_speed_is_clamped_at_pi_rad_per_s() {
    let mut c = controller();
    let mut bank = InputBank::default();
    c.start_program(no_watchdog()).expect("starts");
    let mut target = HOME;
    target[2] += 1.0;
    send(&mut bank, 1, 1, &target);
    c.cycle(&bank);
    assert_eq!(c.status().joint_velocity[2], JOINT_SPEED);
    assert!((c.status().joints[2] - HOME[2] - JOINT_SPEED * CYCLE_S).abs() < 1e-12);
    for k in 2..600 {
        send(&mut bank, 1, k, &target);
        c.cycle(&bank);
        assert!(c.status().joint_velocity[2] <= JOINT_SPEED);
    }
    assert!(
        (c.status().joints[2] - target[2]).abs() < 1e-3,
        "the step is reached"
    );
}

#[test]
fn the_watchdog_stops_the_arm_when_inputs_stop() {
    let mut c = controller();
    let mut bank = InputBank::default();
    let frequency_hz = 50.0;
    c.start_program(ProgramSettings {
        watchdog: Some(Watchdog {
            register: 25,
            frequency_hz,
        }),
        ..ProgramSettings::default()
    })
    .expect("starts");
    let mut target = HOME;
    for k in 1..=500 {
        target[0] = HOME[0] + 1.0 * k as f64 * CYCLE_S;
        send(&mut bank, 1, k, &target);
        c.cycle(&bank);
    }
    let last_write = c.status().last_input_write_s.expect("inputs were seen");
    assert_eq!(c.status().runtime_state, RuntimeState::Playing);
    for _ in 0..400 {
        c.cycle(&bank);
    }
    let status = c.status();
    assert_eq!(status.last_stop, Some(StopReason::Watchdog));
    assert_eq!(status.program_state, ProgramState::Stopped);
    assert_eq!(status.runtime_state, RuntimeState::Stopped);
    assert_eq!(status.joint_velocity, [0.0; 6]);
    let rested = status.rested_at_s.expect("the arm came to rest");
    // 1 rad/s at 4 rad/s² takes 0.25 s to stop, after at most one watchdog period and a cycle.
    let bound = last_write + 1.0 / frequency_hz + CYCLE_S + 1.0 / DEFAULT_STOP_DECELERATION + CYCLE_S;
    assert!(rested <= bound + 1e-9, "rested at {rested} s, bound {bound} s");
    assert!(
        rested > last_write + 1.0 / frequency_hz,
        "not before the watchdog fired"
    );
    assert_eq!(c.outputs().int_registers[24], 3);
}

/// The emulator's log says why a program ended, once: for the watchdog, how long its register
/// went unwritten against its period (the first cycle past the period: 20 ms + one cycle).
#[test]
fn a_program_stopped_by_the_watchdog_is_reported_once_with_its_silence() {
    let mut c = controller();
    let mut bank = InputBank::default();
    c.start_program(ProgramSettings {
        watchdog: Some(Watchdog {
            register: 25,
            frequency_hz: 50.0,
        }),
        ..ProgramSettings::default()
    })
    .expect("starts");
    for k in 1..=100 {
        send(&mut bank, 1, k, &HOME);
        c.cycle(&bank);
        assert_eq!(c.take_stop_report(), None, "running at cycle {k}");
    }
    let mut report = None;
    for _ in 0..50 {
        c.cycle(&bank);
        if let Some(r) = c.take_stop_report() {
            assert!(report.is_none(), "reported twice");
            report = Some(r);
        }
    }
    let report = report.expect("the watchdog's stop is reported");
    assert_eq!(report.reason, StopReason::Watchdog);
    let (silence, period) = report.silence_s.expect("the watchdog says how long it waited");
    assert!((period - 0.020).abs() < 1e-12);
    assert!((silence - (0.020 + CYCLE_S)).abs() < 1e-9, "silence {silence}");
    assert_eq!(
        report.to_string(),
        format!(
            "the program stopped at t = {:.3} s: the RTDE watchdog (its input register was not written in time) — no write for 22 ms, the watchdog's period is 20 ms",
            report.at_s
        )
    );
}

/// A STOP command's end is reported as such, with no silence.
#[test]
fn a_program_ended_by_its_stop_command_is_reported_as_that() {
    let mut c = controller();
    let mut bank = InputBank::default();
    c.start_program(no_watchdog()).expect("starts");
    send(&mut bank, 1, 1, &HOME);
    c.cycle(&bank);
    send(&mut bank, 2, 2, &HOME);
    c.cycle(&bank);
    let report = c.take_stop_report().expect("the stop is reported");
    assert_eq!((report.reason, report.silence_s), (StopReason::Command, None));
    assert_eq!(c.take_stop_report(), None);
}

#[test]
fn the_watchdog_counts_writes_not_changes() {
    let mut c = controller();
    let mut bank = InputBank::default();
    c.start_program(ProgramSettings::default()).expect("starts");
    for _ in 0..100 {
        send(&mut bank, 0, 5, &HOME);
        c.cycle(&bank);
    }
    assert_eq!(
        c.status().runtime_state,
        RuntimeState::Playing,
        "the same value rewritten keeps it alive"
    );
    assert_eq!(c.status().program_state, ProgramState::Ready);
}

#[test]
fn stop_decelerates_and_ends_the_program() {
    let mut c = controller();
    let mut bank = InputBank::default();
    c.start_program(no_watchdog()).expect("starts");
    let mut target = HOME;
    for k in 1..=300 {
        target[1] = HOME[1] + 0.8 * k as f64 * CYCLE_S;
        send(&mut bank, 1, k, &target);
        c.cycle(&bank);
    }
    send(&mut bank, 2, 301, &target);
    c.cycle(&bank);
    assert_eq!(c.status().runtime_state, RuntimeState::Stopping);
    assert_eq!(c.outputs().int_registers[25], 301);
    for _ in 0..150 {
        c.cycle(&bank);
    }
    assert_eq!(c.status().runtime_state, RuntimeState::Stopped);
    assert_eq!(c.status().last_stop, Some(StopReason::Command));
    assert_eq!(c.outputs().robot_status_bits, 1, "program no longer running");
}

/// Pushes up with a fixed force once `after` steps have passed.
struct Push {
    steps: u32,
    after: u32,
    force: f64,
}

impl Medium for Push {
    fn step(&mut self, _: &Pose, _: &Pose, _: f64) -> Vector6<f64> {
        self.steps += 1;
        let on = self.steps > self.after;
        Vector6::new(0.0, 0.0, if on { self.force } else { 0.0 }, 0.0, 0.0, 0.0)
    }
    fn held_volume(&self) -> f64 {
        0.0
    }
}

#[test]
fn a_protective_stop_sets_bit_2_ends_the_program_and_unlocks_only_after_5_s() {
    let mut c = controller_with(Box::new(Push {
        steps: 0,
        after: 10,
        force: 61.0,
    }));
    let mut bank = InputBank::default();
    c.start_program(no_watchdog()).expect("starts");
    // 61 N from cycle 10: the cell's 10 Hz filter lets it past the limits within 100 cycles.
    for k in 1..=100 {
        send(&mut bank, 0, k, &HOME);
        c.cycle(&bank);
    }
    let out = *c.outputs();
    assert_ne!(out.safety_status_bits & (1 << 2), 0);
    assert_eq!(out.safety_mode, 3);
    assert_eq!(c.status().program_state, ProgramState::Stopped);
    assert_eq!(c.status().runtime_state, RuntimeState::Stopped);
    assert_eq!(c.status().last_stop, Some(StopReason::ProtectiveStop));
    assert_eq!(c.start_program(no_watchdog()), Err(StartRefused::ProtectiveStop));
    for _ in 0..2000 {
        c.cycle(&bank);
    }
    assert!(
        c.unlock_protective_stop().is_err(),
        "4 s after the stop is too early"
    );
    for _ in 0..500 {
        c.cycle(&bank);
    }
    assert_eq!(c.unlock_protective_stop(), Ok(()));
    assert_eq!(c.status().safety, SafetyMode::Normal);
}

#[test]
fn an_emergency_stop_sets_bits_6_and_7_and_only_a_safety_restart_clears_it() {
    let mut c = controller();
    let mut bank = InputBank::default();
    c.start_program(no_watchdog()).expect("starts");
    send(&mut bank, 0, 1, &HOME);
    c.cycle(&bank);
    c.emergency_stop();
    c.cycle(&bank);
    let out = *c.outputs();
    assert_eq!(
        out.safety_status_bits & ((1 << 6) | (1 << 7)),
        (1 << 6) | (1 << 7)
    );
    assert_eq!(out.safety_mode, 7);
    assert_eq!(c.status().program_state, ProgramState::Stopped);
    assert_eq!(c.status().last_stop, Some(StopReason::EmergencyStop));
    assert_eq!(c.status().joint_velocity, [0.0; 6]);
    let _ = c.unlock_protective_stop();
    assert_eq!(
        c.status().safety,
        SafetyMode::RobotEmergencyStop,
        "unlock does not clear it"
    );
    c.restart_safety();
    assert_eq!(c.status().safety, SafetyMode::Normal);
}

#[test]
fn the_reported_wrench_has_torques_about_the_flange_plus_the_bias() {
    let mut c = controller_with(Box::new(Push {
        steps: 0,
        after: 0,
        force: 20.0,
    }));
    c.cycle(&InputBank::default());
    let out = c.outputs();
    let (_, tool) = lab_equipment().expect("stdlib equipment");
    let flange = ur5e::forward(&HOME);
    let lever = (flange * tool.flange.inverse()).translation.vector - flange.translation.vector;
    let torque = lever.cross(&Vector3::new(0.0, 0.0, 20.0));
    let expected = [0.0, 0.0, 20.0, torque.x, torque.y, torque.z];
    for i in 0..6 {
        assert!(
            (out.tcp_force[i] - expected[i] - SENSOR_BIAS[i]).abs() < 1e-12,
            "component {i}"
        );
    }
    assert!(
        lever.norm() > 0.05,
        "the scoop's TCP is well away from the flange"
    );
}

#[test]
fn a_program_that_is_not_shovels_never_reaches_the_controller() {
    let c = controller();
    assert!(parse_program("def rtde_control():\n  sync()\nend\n").is_err());
    assert_eq!(c.status().runtime_state, RuntimeState::Stopped);
    assert_eq!(c.status().program_state, ProgramState::NotRunning);
}

#[test]
fn at_home_the_scoop_is_clear_of_the_bed_and_reads_only_the_bias() {
    let (cell, tool) = lab_equipment().expect("stdlib equipment");
    let terrain = crate::check::terrain::stdlib_terrain("pebbles").expect("std::terrains::pebbles");
    let model = crate::terrain::TerrainModel::new(&terrain, &cell, &tool, 0).expect("terrain");
    let mut c = Controller::new(&tool, &cell, Box::new(model));
    for _ in 0..10 {
        c.cycle(&InputBank::default());
    }
    assert_eq!(c.outputs().tcp_force, SENSOR_BIAS);
    assert_eq!(c.status().held_volume_m3, 0.0);
    assert_eq!(c.status().safety, SafetyMode::Normal);
}
