//! Loop and simulator benchmarks (`cargo bench --bench sim`): one control tick (RAIC and
//! standard impedance, no I/O), the whole simulated tick (control + arm IK + terrain step) in
//! the middle of a drag, and one scoop end to end on each stdlib terrain. Goals (the README's
//! Benchmarks table): the control tick ≤ 1 µs median; the whole simulated tick ≤ 2 µs, i.e. one
//! scoop on gravel ≥ 1000× faster than real time on one core.

use nalgebra::Vector6;
use shovel::backend::sim::SimBackend;
use shovel::backend::{Backend, Safety, State};

use shovel::control::{Control, ControlState, plan_at};
use shovel::pipeline;
use shovel::robot::preflight::Planned;
use shovel::routine::Routine;
use shovel::run::simulate::{Pace, simulate_trial};
use shovel::terrain::TerrainModel;
use shovel::terrain::spec::Terrain;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

fn main() {
    divan::main();
}

const TERRAINS: [&str; 7] = [
    "pebbles",
    "gravel",
    "slate",
    "mulch",
    "soil",
    "rock_in_soil",
    "slope_in_gravel",
];

fn ablation(name: &str) -> (Routine, Planned) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scripts/paper/ablation.dig");
    pipeline::load_routine(&path, Some(name)).unwrap_or_else(|e| panic!("{e}"))
}

fn terrain(name: &str) -> Terrain {
    shovel::check::terrain::stdlib_terrain(name).expect("stdlib terrain")
}

#[divan::bench(args = ["raic_primitives", "impedance_primitives"])]
fn control_tick(bencher: divan::Bencher, routine: &str) {
    let (routine, planned) = ablation(routine);
    let trajectory = planned.trajectory();
    let control = Control::new(&routine.controller, &routine.cell);
    let index = trajectory.samples.len() / 2;
    let (now, next) = plan_at(trajectory, index);
    let mut state = ControlState::start(*now);
    // A load inside RAIC's band, so every gain is computed on the slow path.
    let wrench = Vector6::new(-28.0, 6.0, 9.0, 0.4, -1.2, 0.3);
    bencher.bench_local(|| divan::black_box(control.tick(&mut state, now, next, divan::black_box(&wrench))));
}

/// 1,000 consecutive simulated ticks from the middle of the drag: read → control → command (arm
/// IK + terrain step), closed loop. The routine and terrain are one that runs without a P-stop
/// (`raic_pds` on pebbles and on gravel, seed 0), so every tick does the full work; `-realistic`
/// runs it on the realistic arm and sensor (`sim --arm realistic`: the servo's delay line, its
/// forward kinematics and the sensor's twelve normal deviates a tick). Divide the time by 1,000
/// for one tick.
#[divan::bench(args = ["pebbles", "gravel", "pebbles-realistic"], sample_count = 50)]
fn simulated_ticks_1000(bencher: divan::Bencher, case: &str) {
    let (routine, planned) = ablation("raic_pds");
    let trajectory = planned.trajectory();
    let control = Control::new(&routine.controller, &routine.cell);
    let (terrain_name, realistic) = match case.strip_suffix("-realistic") {
        Some(name) => (name, true),
        None => (case, false),
    };
    let model = TerrainModel::new(&terrain(terrain_name), &routine.cell, &routine.tool, 0).expect("terrain");
    let arm = if realistic {
        shovel::backend::realistic::ArmModel::realistic()
    } else {
        shovel::backend::realistic::ArmModel::Ideal
    };
    let mut backend = SimBackend::new(&routine.tool, &routine.cell, model).with_arm(&arm, 0.1, 300.0, 1000);
    let mut state = State {
        pose: trajectory.samples[0].pose,
        wrench: Vector6::zeros(),
        joints: *planned.entry_joints(),
        joint_velocity: [0.0; 6],
        safety: Safety::Normal,
    };
    let mut control_state = ControlState::start(trajectory.samples[0].pose);
    backend
        .start(&trajectory.samples[0].pose, planned.entry_joints())
        .expect("start");
    let tick = |backend: &mut SimBackend<TerrainModel>,
                control_state: &mut ControlState,
                state: &mut State,
                index| {
        backend.read(state).expect("read");
        let (now, next) = plan_at(trajectory, index);
        let out = control.tick(control_state, now, next, &state.wrench);
        backend.command(&out.command).expect("the arm follows");
    };
    // The loop as it runs, up to the middle of the drag.
    let middle = (trajectory.phases.t1 + trajectory.phases.t2) / 2.0;
    let start_index = (middle / shovel::trajectory::DT) as usize;
    for index in 0..start_index {
        tick(&mut backend, &mut control_state, &mut state, index);
    }
    assert_eq!(
        state.safety,
        Safety::Normal,
        "the bench needs a run that is still cutting"
    );
    bencher
        .with_inputs(|| (backend.clone(), control_state, state))
        .bench_local_values(|(mut backend, mut control_state, mut state)| {
            for index in start_index..start_index + 1000 {
                tick(&mut backend, &mut control_state, &mut state, index);
            }
            divan::black_box(state.wrench)
        });
}

/// The terrain step alone, open loop along the compiled plan of the ablation's primitives
/// routine (swivel 3π/16 at π rad/s, dive 0.5; ~8,600 steps) on each terrain: the arm follows
/// the plan exactly, so this is the terrain's share of the tick. Divide by the step count.
#[divan::bench(args = TERRAINS, sample_count = 10)]
fn terrain_steps_along_the_plan(bencher: divan::Bencher, terrain_name: &str) {
    let (routine, planned) = ablation("raic_primitives");
    let trajectory = planned.trajectory();
    let terrain = terrain(terrain_name);
    bencher
        .counter(divan::counter::ItemsCount::new(trajectory.samples.len() - 1))
        .with_inputs(|| TerrainModel::new(&terrain, &routine.cell, &routine.tool, 7).expect("terrain"))
        .bench_local_refs(|model| {
            let mut sum = 0.0;
            for pair in trajectory.samples.windows(2) {
                sum += model.step(&pair[0].pose, &pair[1].pose, shovel::trajectory::DT)[0];
            }
            sum
        });
}

/// One whole scoop (one trial of `raic_pds`, seed 0, no recording) on each terrain, from the
/// terrain's construction to the end of the run (which on some terrains is a P-stop: see the
/// README's results for how far each gets).
#[divan::bench(args = TERRAINS, sample_count = 10, sample_size = 1)]
fn scoop(bencher: divan::Bencher, terrain_name: &str) {
    let (routine, planned) = ablation("raic_pds");
    let terrain = terrain(terrain_name);
    let interrupt = AtomicBool::new(false);
    bencher.bench_local(|| {
        simulate_trial(&routine, &planned, &terrain, 0, Pace::Fast, None, &interrupt).expect("trial")
    });
}

/// A 20-scoop job on pebbles (`run::job`, one core): ten entry points 8 cm apart across the box,
/// each dug twice (the second pass re-cuts the first's trenches), a touch before every scoop,
/// the whole job planned first (every scoop at three surface heights, the approaches and dumps)
/// and the load dumped after each (tests/fixtures/jobs/twenty_scoops.dig). Goal (issue 15):
/// under 1 s.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn job_20_scoops(bencher: divan::Bencher) {
    use shovel::run::job::{plan_job, simulate_job};
    use shovel::run::simulate::{SimArm, TrialSetup};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/jobs/twenty_scoops.dig");
    let job = shovel::load_job(&path, Some("twenty")).unwrap_or_else(|e| panic!("{e}"));
    let settings = shovel::robot::config::RobotConfig::default().approach.settings();
    let terrain = terrain("pebbles");
    let setup = TrialSetup {
        seed: 0,
        pace: Pace::Fast,
        arm: SimArm::ideal(),
    };
    let interrupt = AtomicBool::new(false);
    bencher.bench_local(|| {
        let plan = plan_job(&job, &job.routines[0].cell.home, &settings).unwrap_or_else(|e| panic!("{e}"));
        let trial = simulate_job(&job, &plan, &terrain, &setup, None, &interrupt).expect("job");
        assert_eq!(trial.scoops.len(), 20);
        trial
    });
}

/// The recorder end to end: 10,000 ticks (20 s of a run) written, serialised and finished to an
/// MCAP file. It bounds how fast a recorded trial can run (the loop waits for the writer).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn record_ticks_10000(bencher: divan::Bencher) {
    use shovel::record::{Recorder, RunInfo, Stage, TickRecord};
    let (_, planned) = ablation("raic_primitives");
    let trajectory = planned.trajectory();
    let path = std::env::temp_dir().join(format!("shovel-bench-{}.mcap", std::process::id()));
    let info = RunInfo {
        routine: "raic_primitives".into(),
        source: String::new(),
        controller: "raic_paper".into(),
        terrain: "gravel".into(),
        seed: 0,
        pstop_limits: None,
    };
    bencher.bench_local(|| {
        let mut recorder = Recorder::create(&path, &info).expect("create");
        for tick in 0..10_000u64 {
            let sample = &trajectory.samples[tick as usize % trajectory.samples.len()];
            recorder.tick(&TickRecord {
                tick,
                plan: sample.pose,
                attractor: sample.pose,
                tool: sample.pose,
                measured: sample.pose,
                wrench: Vector6::new(-20.0, 1.0, -8.0, 0.1, 1.2, 0.0),
                feedforward: [1.0; 6],
                feedback: [0.8; 6],
                joints: *planned.entry_joints(),
                joint_velocity: [0.01; 6],
                phase: Stage::Plan(sample.phase),
            });
        }
        recorder.finish().expect("finish")
    });
    let _ = std::fs::remove_file(&path);
}
