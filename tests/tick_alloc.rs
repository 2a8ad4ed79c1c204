//! The 500 Hz tick allocates nothing (SPEC §3.3): a counting global allocator (per thread, so
//! parallel tests don't disturb each other) watches the control law alone, the terrain step, and
//! the whole simulated loop on a real routine and terrain.

mod support;

use nalgebra::Vector6;
use shovel::backend::sim::SimBackend;
use shovel::control::{Control, ControlState, plan_at};
use shovel::run::run;
use shovel::terrain::TerrainModel;
use shovel::terrain::spec::Terrain;
use std::sync::atomic::AtomicBool;

#[path = "support/counting.rs"]
mod counting;
use counting::allocations_during;

#[global_allocator]
static ALLOCATOR: counting::Counting = counting::Counting;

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
        let (trajectory, _) =
            shovel::pipeline::compile_and_preflight(&routine, &shovel::robot::preflight::HOME)
                .expect("preflight passes");
        let control = Control::new(&routine.controller, &routine.cell);
        let mut state = ControlState::start(trajectory.samples[0].pose);
        // A load that moves through every gain regime: 0 → 80 N and back.
        let count = allocations_during(|| {
            for index in 0..trajectory.samples.len() {
                let load = 80.0 * ((index as f64) * 0.003).sin().abs();
                let wrench = Vector6::new(-load, 0.2 * load, 0.1 * load, 0.0, 0.05 * load, 0.0);
                let (now, next) = plan_at(&trajectory, index);
                std::hint::black_box(control.tick(&mut state, now, next, &wrench));
            }
        });
        assert_eq!(count, 0, "{name}: the control tick allocated {count} times");
    }
}

#[test]
fn the_whole_simulated_loop_allocates_nothing_once_started() {
    let routine = ablation("raic_primitives");
    let (trajectory, _) = shovel::pipeline::compile_and_preflight(&routine, &shovel::robot::preflight::HOME)
        .expect("preflight passes");
    for terrain_name in ["gravel", "mulch", "rock_in_soil"] {
        let terrain = stdlib_terrain(terrain_name);
        let model = TerrainModel::new(&terrain, &routine.cell, &routine.tool, 7).expect("terrain builds");
        let mut backend = SimBackend::new(&routine.tool, &routine.cell, model);
        let control = Control::new(&routine.controller, &routine.cell);
        let interrupt = AtomicBool::new(false);
        let mut ticks = 0;
        let count = allocations_during(|| {
            let outcome = run(
                &mut backend,
                &trajectory,
                &control,
                &trajectory.joints[0],
                None,
                &interrupt,
            );
            ticks = outcome.ticks;
        });
        assert!(ticks > 1000, "{terrain_name}: the run lasted only {ticks} ticks");
        assert_eq!(count, 0, "{terrain_name}: {ticks} ticks allocated {count} times");
    }
}
