//! How RAIC stops in the calibrated model (docs/calibration.md, "Experiment and simulation"):
//! against a face that holds more than its feedforward band lets it push (~45 N), RAIC's
//! attractor stops and the tool stalls early on the path while the plan runs on; when the plan
//! scoops, the lightly loaded rotation axes follow it and the scoop curls where the tool stands,
//! which straightens the elbow toward its singularity and past its speed limit. The stop is the
//! safety system's joint limit, not the force limit and not a jump of the attractor. Standard
//! impedance on the same seed pushes on and stops on the force instead.

use nalgebra::Vector6;
use shovel::backend::arm::ArmError;
use shovel::backend::sim::SimBackend;
use shovel::backend::{Backend, Safety, State};
use shovel::control::{Control, ControlState, plan_at};
use shovel::pipeline;
use shovel::robot::preflight::Planned;
use shovel::routine::Routine;
use shovel::run::progress::Progress;
use shovel::terrain::TerrainModel;
use shovel::trajectory::Phase;

use crate::support;

fn ablation(name: &str) -> (Routine, Planned) {
    pipeline::load_routine(&support::repo().join("scripts/paper/ablation.dig"), Some(name))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// What the run looked like when it stopped.
struct Stop {
    joint: Option<ArmError>,
    force: f64,
    phase: Phase,
    /// How far the attractor was behind the plan (m).
    attractor_behind: f64,
    /// The share of the path the tool had reached (%).
    completion: f64,
    /// Largest one-tick move of the attractor over the run (m).
    largest_attractor_step: f64,
    /// How far the tool moved while the plan scooped (m).
    moved_while_scooping: f64,
}

/// Runs `routine` on gravel with `seed` to its protective stop (the same loop as `shovel sim`).
fn run_to_stop(routine: &str, seed: u64) -> Stop {
    let (routine, planned) = ablation(routine);
    let trajectory = planned.trajectory();
    let terrain = shovel::check::terrain::stdlib_terrain("gravel").expect("stdlib gravel");
    let control = Control::new(&routine.controller, &routine.cell);
    let model = TerrainModel::new(&terrain, &routine.cell, &routine.tool, seed).expect("terrain");
    let mut backend = SimBackend::new(&routine.tool, &routine.cell, model);
    let first = trajectory.samples[0].pose;
    backend.start(&first, planned.entry_joints()).expect("start");
    let mut state = State {
        pose: first,
        wrench: Vector6::zeros(),
        joints: *planned.entry_joints(),
        joint_velocity: [0.0; 6],
        safety: Safety::Normal,
    };
    let mut control_state = ControlState::start(first);
    let mut progress = Progress::new();
    let mut largest_attractor_step: f64 = 0.0;
    let mut scoop_started_at = None;
    let last = trajectory.samples.len() - 1;
    for index in 0..last {
        backend.read(&mut state).expect("read");
        progress.update(trajectory, &state.pose.translation.vector);
        let phase = trajectory.samples[index].phase;
        if state.safety == Safety::ProtectiveStop {
            let plan = trajectory.samples[index].pose.translation.vector;
            let cause = backend.stop_cause.expect("a stop has its cause");
            return Stop {
                joint: cause.joint,
                force: cause.force,
                phase,
                attractor_behind: (plan - control_state.attractor.translation.vector).norm(),
                completion: progress.percent(trajectory),
                largest_attractor_step,
                moved_while_scooping: scoop_started_at.map_or(0.0, |at: nalgebra::Vector3<f64>| {
                    (state.pose.translation.vector - at).norm()
                }),
            };
        }
        if phase == Phase::Scoop && scoop_started_at.is_none() {
            scoop_started_at = Some(state.pose.translation.vector);
        }
        let (now, next) = plan_at(trajectory, index);
        let before = control_state.attractor.translation.vector;
        let out = control.tick(&mut control_state, now, next, &state.wrench);
        largest_attractor_step =
            largest_attractor_step.max((control_state.attractor.translation.vector - before).norm());
        backend
            .command(&out.command)
            .expect("the simulated arm takes the command");
    }
    panic!("the run did not stop");
}

#[test]
fn a_stalled_raic_tool_curls_the_scoop_where_it_stands_and_the_elbow_stops_the_arm() {
    // Seed 1 is one of RAIC + PDS's eight gravel stops in seeds 0–11; seven of the eight are this
    // (the eighth, seed 11, is the force limit at 16 % of the path).
    let stop = run_to_stop("raic_pds", 1);
    match stop.joint {
        Some(ArmError::JointSpeed {
            joint, speed, limit, ..
        }) => {
            assert_eq!(joint, 3, "the elbow");
            assert!(speed > limit);
        }
        other => panic!("expected the elbow's speed limit, got {other:?}"),
    }
    assert!(stop.force < 60.0, "under the force limit: {} N", stop.force);
    assert_eq!(stop.phase, Phase::Scoop, "the stop comes when the plan scoops");
    assert!(
        stop.completion < 25.0,
        "the tool stalled early on the path: {:.1} %",
        stop.completion
    );
    assert!(
        stop.attractor_behind > 0.15,
        "the attractor stayed with the stalled tool, {:.3} m behind the plan",
        stop.attractor_behind
    );
    assert!(
        stop.moved_while_scooping < 0.05,
        "the scoop curled in place: the tool moved {:.3} m",
        stop.moved_while_scooping
    );
    assert!(
        stop.largest_attractor_step < 1e-3,
        "no attractor jump: at most {:.2e} m a tick",
        stop.largest_attractor_step
    );
}

#[test]
fn standard_impedance_on_the_same_seed_pushes_on_and_stops_on_the_force() {
    let stop = run_to_stop("impedance_pds", 1);
    assert!(stop.joint.is_none(), "{:?}", stop.joint);
    assert!(stop.force > 60.0, "{} N", stop.force);
    assert_ne!(
        stop.phase,
        Phase::Scoop,
        "it stops while cutting, before the plan scoops"
    );
}
