//! The simulator on the realistic arm and sensor (`sim --arm realistic`).

use super::*;
use crate::backend::realistic::SensorSettings;
use crate::compile::compile;
use crate::compile::test_routines::stdlib_paper_routine as paper_routine;
use crate::robot::preflight::{HOME, Planned};

/// The stdlib routine, planned, on the realistic arm with `sensor`, UR's default servo (0.1 s,
/// gain 300) and a 1000-reading bias; started at the plan's first sample. The scoop's mount is
/// shifted off its axis: the stdlib's is its own inverse, which would hide a mount applied the
/// wrong way round.
fn started<M: Medium>(medium: M, sensor: SensorSettings) -> (SimBackend<M>, Planned) {
    let mut routine = paper_routine();
    crate::compile::test_routines::offset_mount(&mut routine.tool);
    let trajectory = compile(&routine).expect("compiles");
    let samples = trajectory.samples.clone();
    let planned = Planned::prove(trajectory, &samples, &routine.cell, &HOME).expect("preflight");
    let mut backend = SimBackend::new(&routine.tool, &routine.cell, medium).with_arm(
        &ArmModel::Realistic(sensor),
        0.1,
        300.0,
        1000,
    );
    backend
        .start(&samples[0].pose, planned.entry_joints())
        .expect("start");
    (backend, planned)
}

fn state() -> State {
    State {
        pose: Pose::identity(),
        wrench: Vector6::zeros(),
        joints: [0.0; 6],
        joint_velocity: [0.0; 6],
        safety: Safety::Normal,
    }
}

/// The tool follows the plan late: after 3 s the tool is far nearer where the plan was 0.1 s
/// (the lookahead time) ago than where it is now, and the state reports the servo's joints.
#[test]
fn the_tool_follows_the_plan_one_lookahead_time_late() {
    let (mut backend, planned) = started(Air, SensorSettings::noise_free());
    let samples = &planned.trajectory().samples;
    let now = 1500;
    for sample in &samples[1..=now] {
        backend.command(&sample.pose).expect("follows");
    }
    let mut read = state();
    backend.read(&mut read).expect("read");
    let at = |k: usize| (read.pose.translation.vector - samples[k].pose.translation.vector).norm();
    let (late, current) = (at(now - 50), at(now));
    assert!(current > 1e-3, "the plan moves: {current} m behind it");
    assert!(
        late < 0.1 * current,
        "{late} m from the plan 0.1 s ago, {current} m from now"
    );
    assert_ne!(
        read.joints, backend.arm.joints,
        "the servo's joints, not the commanded"
    );
}

/// At rest in free air the loop reads only the sensor's noise: the offset is gone with the bias
/// measured at the start, and the readings scatter with the set σ.
#[test]
fn at_rest_the_loop_reads_noise_about_zero() {
    let sensor = SensorSettings {
        drift_force_n_per_sqrt_s: 0.0,
        ..SensorSettings::default()
    };
    let (mut backend, planned) = started(Air, sensor);
    let start = planned.trajectory().samples[0].pose;
    let mut read = state();
    let n = 4000;
    let readings: Vec<f64> = (0..n)
        .map(|_| {
            backend.command(&start).expect("holds");
            backend.read(&mut read).expect("read");
            read.wrench[2]
        })
        .collect();
    let mean = readings.iter().sum::<f64>() / n as f64;
    let sd = (readings.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    assert!((sd - 1.75).abs() < 0.05 * 1.75, "σ = {sd}");
    // The bias's 1000 readings and these 4000: 4σ of their combined error is 0.25 N.
    assert!(
        mean.abs() < 4.0 * 1.75 * (1.0 / 1000.0 + 1.0 / 4000.0_f64).sqrt(),
        "{mean}"
    );
}

/// The safety system acts on the true wrench: a 61 N push stops the arm on its 60 N limit,
/// although the sensor, saturating at 30 N per axis here, never reports 60 N.
#[test]
fn the_protective_stop_acts_on_the_true_wrench_not_the_saturated_reading() {
    struct Floor;
    impl Medium for Floor {
        fn step(&mut self, _: &Pose, to: &Pose, _: f64) -> Vector6<f64> {
            let below = to.translation.vector.z < -0.13;
            Vector6::new(0.0, 0.0, if below { 61.0 } else { 0.0 }, 0.0, 0.0, 0.0)
        }
        fn held_volume(&self) -> f64 {
            0.0
        }
    }
    let sensor = SensorSettings {
        range_force_n: 30.0,
        ..SensorSettings::noise_free()
    };
    let (mut backend, planned) = started(Floor, sensor);
    let mut read = state();
    let mut largest: f64 = 0.0;
    for sample in &planned.trajectory().samples[1..] {
        backend.command(&sample.pose).expect("follows");
        backend.read(&mut read).expect("read");
        largest = largest.max(read.wrench.fixed_rows::<3>(0).norm());
        if read.safety == Safety::ProtectiveStop {
            break;
        }
    }
    assert_eq!(read.safety, Safety::ProtectiveStop, "largest reading {largest} N");
    let cause = backend.stop_cause.expect("a stop");
    assert!(cause.force > 60.0, "{cause:?}");
    assert!(largest < 60.0, "the sensor saturated: {largest} N");
}

/// The reading reaches the loop as the robot backend delivers it: the sensor's torques about
/// the flange shifted back to the TCP and the bias off. Held still under a constant push at the
/// TCP, the noise-free sensor gives back exactly that push, with no torque.
#[test]
fn a_push_at_the_tcp_reads_as_that_push_once_shifted_back_and_biased() {
    struct Push;
    impl Medium for Push {
        fn step(&mut self, _: &Pose, _: &Pose, _: f64) -> Vector6<f64> {
            Vector6::new(12.0, -5.0, 20.0, 0.0, 0.0, 0.0)
        }
        fn held_volume(&self) -> f64 {
            0.0
        }
    }
    let (mut backend, planned) = started(Push, SensorSettings::noise_free());
    let start = planned.trajectory().samples[0].pose;
    let mut read = state();
    for _ in 0..10 {
        backend.command(&start).expect("holds");
    }
    backend.read(&mut read).expect("read");
    let expected = Vector6::new(12.0, -5.0, 20.0, 0.0, 0.0, 0.0);
    assert!((read.wrench - expected).norm() < 1e-9, "{:?}", read.wrench);
}
