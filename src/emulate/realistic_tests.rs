//! The controller on the realistic arm and sensor (`emulate --arm realistic`), and the speed
//! slider's schedule, stepped cycle by cycle.

use super::*;
use crate::backend::realistic::{ArmModel, SensorSettings};
use crate::emulate::program::{PayloadSet, ProgramSettings};
use crate::terrain::resistance::GRAVITY;

fn realistic(sensor: SensorSettings, tool_mass_kg: Option<f64>) -> Controller {
    let mut c = in_air();
    c.set_arm(&ArmModel::Realistic(sensor), tool_mass_kg);
    c
}

fn program(lookahead_time_s: f64, gain: f64, payload: Option<PayloadSet>) -> ProgramSettings {
    ProgramSettings {
        watchdog: None,
        lookahead_time_s,
        gain,
        payload,
        ..ProgramSettings::default()
    }
}

/// Streams a ramp of 0.5 rad/s on the base joint for `periods` cycles; the lag (s) at the end.
fn ramp_lag(c: &mut Controller, periods: usize) -> f64 {
    let mut bank = InputBank::default();
    let speed = 0.5;
    let mut target = HOME;
    for k in 1..=periods {
        target[0] = HOME[0] + speed * k as f64 * CYCLE_S;
        bank.write_int(24, 1);
        bank.write_int(25, k as i32);
        for (i, q) in target.iter().enumerate() {
            bank.write_double(24 + i, *q);
        }
        bank.packages += 1;
        c.cycle(&bank);
    }
    (target[0] - c.status().joints[0]) / speed
}

/// The ideal arm follows a ramp with no lag; the realistic one a lookahead time late (to a
/// cycle), for the published measurement's settings and for UR's defaults.
#[test]
fn the_realistic_servo_follows_a_ramp_one_lookahead_time_late() {
    let mut ideal = in_air();
    ideal.start_program(program(0.03, 1200.0, None)).expect("starts");
    assert!(ramp_lag(&mut ideal, 500).abs() < 1e-9);
    for (lookahead, gain) in [(0.03, 1200.0), (0.1, 300.0)] {
        let mut c = realistic(SensorSettings::noise_free(), None);
        c.start_program(program(lookahead, gain, None)).expect("starts");
        let lag = ramp_lag(&mut c, 500);
        assert!(
            (lag - lookahead).abs() <= CYCLE_S,
            "({lookahead}, {gain}): {lag:.4} s"
        );
    }
}

/// At rest in free air the realistic sensor reads its offset plus noise of the set σ.
#[test]
fn at_rest_the_realistic_sensor_reads_its_offset_with_noise() {
    let mut c = realistic(SensorSettings::default(), None);
    let bank = InputBank::default();
    let n = 5000;
    let readings: Vec<f64> = (0..n)
        .map(|_| {
            c.cycle(&bank);
            c.outputs().tcp_force[2]
        })
        .collect();
    let mean = readings.iter().sum::<f64>() / n as f64;
    let sd = (readings.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    assert!((sd - 1.75).abs() < 0.05 * 1.75, "σ = {sd}");
    // 10 s of drift at 0.02 N/√s spreads by 0.06 N; the mean's noise is 0.025 N.
    assert!((mean - SENSOR_BIAS[2]).abs() < 0.3, "{mean}");
}

/// A 1.2 kg tool with no payload set weighs 1.2 g N on the reading; once a program sets 1.0 kg
/// only the 0.2 kg left over does; with the tool's mass unknown the payload is taken as right.
#[test]
fn the_tool_weight_the_payload_leaves_unmodelled_is_in_the_reading() {
    let bank = InputBank::default();
    let force_z = |c: &mut Controller| {
        c.cycle(&bank);
        c.outputs().tcp_force[2] - SENSOR_BIAS[2]
    };
    let mut c = realistic(SensorSettings::noise_free(), Some(1.2));
    assert!((force_z(&mut c) + 1.2 * GRAVITY).abs() < 1e-9);
    let payload = PayloadSet {
        mass_kg: 1.0,
        cog_m: [0.0; 3],
        inertia_kg_m2: [0.0; 6],
    };
    c.start_program(program(0.1, 300.0, Some(payload)))
        .expect("starts");
    assert!((force_z(&mut c) + 0.2 * GRAVITY).abs() < 1e-9);
    let mut unknown = realistic(SensorSettings::noise_free(), None);
    assert!(force_z(&mut unknown).abs() < 1e-9);
}

/// The slider follows its schedule at the controller times given, in time order whatever
/// order they were given in, and the output reports it.
#[test]
fn the_speed_slider_follows_its_schedule() {
    let mut c = in_air();
    c.set_speed_schedule(vec![
        SpeedChange {
            at_s: 0.1,
            fraction: 1.0,
        },
        SpeedChange {
            at_s: 0.05,
            fraction: 0.3,
        },
    ]);
    let bank = InputBank::default();
    let mut fractions = Vec::new();
    for _ in 0..60 {
        c.cycle(&bank);
        fractions.push(c.outputs().speed_scaling);
    }
    // Cycle k (from 1) ends at k · 2 ms: 0.05 s is cycle 25, 0.1 s cycle 50.
    assert!(fractions[..24].iter().all(|f| *f == 1.0), "{fractions:?}");
    assert!(fractions[24..49].iter().all(|f| *f == 0.3), "{fractions:?}");
    assert!(fractions[49..].iter().all(|f| *f == 1.0), "{fractions:?}");
}
