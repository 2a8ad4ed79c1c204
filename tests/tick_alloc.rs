//! The 500 Hz tick allocates nothing: a counting global allocator (per thread, so
//! parallel tests don't disturb each other) watches the control law alone, the terrain step, and
//! the whole simulated loop on a real routine and terrain.

use crate::support;

use nalgebra::Vector6;
use shovel::backend::sim::SimBackend;
use shovel::control::{Control, ControlState, plan_at};
use shovel::run::run;
use shovel::terrain::TerrainModel;
use shovel::terrain::spec::Terrain;
use std::sync::atomic::AtomicBool;

use crate::support::counting;
use counting::allocations_during;

fn stdlib_terrain(name: &str) -> Terrain {
    shovel::check::terrain::stdlib_terrain(name).expect("stdlib terrain")
}

fn ablation(name: &str) -> shovel::routine::Routine {
    support::routine(&support::repo().join("scripts/paper/ablation.dig"), name)
}

#[test]
fn the_control_tick_allocates_nothing() {
    for name in ["raic_primitives", "impedance_primitives"] {
        let routine = ablation(name);
        let planned = shovel::pipeline::compile_and_preflight(&routine, &shovel::robot::preflight::HOME)
            .expect("preflight passes");
        let trajectory = planned.trajectory();
        let control = Control::new(&routine.controller, &routine.cell);
        let mut state = ControlState::start(trajectory.samples[0].pose);
        // A load that moves through every gain regime: 0 → 80 N and back.
        let count = allocations_during(|| {
            for index in 0..trajectory.samples.len() {
                let load = 80.0 * ((index as f64) * 0.003).sin().abs();
                let wrench = Vector6::new(-load, 0.2 * load, 0.1 * load, 0.0, 0.05 * load, 0.0);
                let (now, next) = plan_at(trajectory, index);
                std::hint::black_box(control.tick(&mut state, now, next, &wrench));
            }
        });
        assert_eq!(count, 0, "{name}: the control tick allocated {count} times");
    }
}

#[test]
fn the_whole_simulated_loop_allocates_nothing_once_started() {
    let routine = ablation("raic_primitives");
    let planned = shovel::pipeline::compile_and_preflight(&routine, &shovel::robot::preflight::HOME)
        .expect("preflight passes");
    for terrain_name in ["gravel", "mulch", "rock_in_soil"] {
        let terrain = stdlib_terrain(terrain_name);
        let model = TerrainModel::new(&terrain, &routine.cell, &routine.tool, 7).expect("terrain builds");
        let mut backend = SimBackend::new(&routine.tool, &routine.cell, model);
        let control = Control::new(&routine.controller, &routine.cell);
        let interrupt = AtomicBool::new(false);
        let mut ticks = 0;
        let count = allocations_during(|| {
            let outcome = run(&mut backend, &planned, &control, None, &interrupt);
            ticks = outcome.ticks;
        });
        assert!(ticks > 1000, "{terrain_name}: the run lasted only {ticks} ticks");
        assert_eq!(count, 0, "{terrain_name}: {ticks} ticks allocated {count} times");
    }
}

/// The same on the realistic arm and sensor (`sim --arm realistic`): the servo's delay line, the
/// sensor's random numbers and the bias measured at the start allocate nothing either.
#[test]
fn the_simulated_loop_on_the_realistic_arm_allocates_nothing_once_started() {
    use shovel::backend::realistic::ArmModel;
    let routine = ablation("raic_pds");
    let planned = shovel::pipeline::compile_and_preflight(&routine, &shovel::robot::preflight::HOME)
        .expect("preflight passes");
    let terrain = stdlib_terrain("pebbles");
    let model = TerrainModel::new(&terrain, &routine.cell, &routine.tool, 7).expect("terrain builds");
    let mut backend = SimBackend::new(&routine.tool, &routine.cell, model).with_arm(
        &ArmModel::realistic(),
        0.03,
        1200.0,
        1000,
    );
    let control = Control::new(&routine.controller, &routine.cell);
    let interrupt = AtomicBool::new(false);
    let mut ticks = 0;
    let count = allocations_during(|| {
        ticks = run(&mut backend, &planned, &control, None, &interrupt).ticks;
    });
    assert!(ticks > 1000, "the run lasted only {ticks} ticks");
    assert_eq!(count, 0, "{ticks} ticks allocated {count} times");
}

/// The robot's tick — read the state package off the RTDE socket, decode it, the scoop pose by
/// forward kinematics, the wrench pipeline, IK for the command, write the command package —
/// allocates nothing either, here against the in-process virtual UR5e (whose own threads are
/// not counted: the counter is per thread).
#[test]
fn the_robot_tick_over_rtde_allocates_nothing_once_started() {
    use shovel::backend::Backend;
    use shovel::backend::ur5e::Ur5eBackend;
    use shovel::backend::ur5e::link::Link;
    use shovel::backend::{Safety, State};
    use shovel::emulate::Emulator;
    use shovel::robot::preflight::HOME;
    use shovel::robot::program::{ServoSettings, program};
    use shovel::robot::wrench::{ReportedAt, WrenchFilter};
    use std::time::Duration;

    let ip = std::net::IpAddr::V4(std::net::Ipv4Addr::new(127, 0, 0, 60));
    let handle = Emulator::start(support::lab(ip)).expect("emulator");
    let routine = ablation("raic_pds");
    let link = Link::connect(
        handle.rtde_address(),
        Duration::from_secs(2),
        Duration::from_millis(500),
    )
    .expect("RTDE");
    let mut backend = Ur5eBackend::new(
        link,
        &routine.tool,
        &routine.cell,
        WrenchFilter::at_control_rate(ReportedAt::Flange, 30.0),
    );
    shovel::backend::ur5e::script::upload(
        handle.script_addresses()[2],
        &program(&ServoSettings::default(), &Default::default()),
        Duration::from_secs(2),
    )
    .expect("upload");
    backend.wait_until_ready().expect("the program starts");
    let at_home = backend.scoop_pose(&HOME);
    backend.start(&at_home, &HOME).expect("the arm is at HOME");
    let mut state = State {
        pose: at_home,
        wrench: Vector6::zeros(),
        joints: HOME,
        joint_velocity: [0.0; 6],
        safety: Safety::Normal,
    };
    // Warm up one tick (first-use paths), then count 500 ticks holding the pose.
    backend.read(&mut state).expect("read");
    backend.command(&at_home).expect("command");
    let count = allocations_during(|| {
        for _ in 0..500 {
            backend.read(&mut state).expect("read");
            backend.command(&at_home).expect("command");
        }
    });
    assert_eq!(count, 0, "the robot tick allocated {count} times in 500 ticks");
    assert_eq!(state.safety, Safety::Normal);
    backend.stop().expect("the program stops");
    handle.shutdown();
}
