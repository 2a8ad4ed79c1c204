//! One simulated trial: the terrain model for a seed, the simulator backend, the loop, and the
//! metrics ([`super::metrics`]) — with the recording, when asked for, written beside it: the height
//! map at the start and the end, the run's end and its metrics on `/events`.

use super::metrics::TrialMetrics;
use super::{Outcome, run};
use crate::backend::realistic::{ArmModel, SensorSettings};
use crate::backend::sim::SimBackend;
use crate::control::Control;
use crate::record::{GridSnapshot, Level, Recorder};
use crate::robot::config::RobotConfig;
use crate::robot::preflight::Planned;
use crate::routine::Routine;
use crate::terrain::TerrainModel;
use crate::terrain::spec::Terrain;
use std::sync::atomic::AtomicBool;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum SimError {
    #[error("terrain `{terrain}`: {source}")]
    Terrain {
        terrain: String,
        source: crate::terrain::TerrainError,
    },
}

/// How fast a trial runs: as fast as the CPU allows, or at the robot's 500 Hz.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pace {
    Fast,
    Realtime,
}

/// A trial's metrics and how its loop ended.
#[derive(Debug, Clone)]
pub struct Trial {
    pub metrics: TrialMetrics,
    pub outcome: Outcome,
}

/// The simulated arm: ideal, or realistic ([`crate::backend::realistic`]) with the servo and
/// bias settings a robot run would use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimArm {
    pub model: ArmModel,
    /// `[servo] lookahead_time` and `gain`.
    pub lookahead_time_s: f64,
    pub gain: f64,
    /// `[wrench] bias_samples`.
    pub bias_samples: usize,
}

impl SimArm {
    /// The ideal arm (the servo and bias settings are not used).
    pub fn ideal() -> SimArm {
        SimArm::of(ArmModel::Ideal, &RobotConfig::default())
    }

    /// `model` with the servo and bias settings of `config`.
    pub fn of(model: ArmModel, config: &RobotConfig) -> SimArm {
        SimArm {
            model,
            lookahead_time_s: config.servo.lookahead_time,
            gain: config.servo.gain,
            bias_samples: config.wrench.bias_samples as usize,
        }
    }
}

/// Runs `planned` (compiled from `routine`) once on `terrain` with `seed`, on the ideal arm.
pub fn simulate_trial(
    routine: &Routine,
    planned: &Planned,
    terrain: &Terrain,
    seed: u64,
    pace: Pace,
    recorder: Option<&mut Recorder>,
    interrupt: &AtomicBool,
) -> Result<Trial, SimError> {
    let setup = TrialSetup {
        seed,
        pace,
        arm: SimArm::ideal(),
    };
    simulate_trial_on(routine, planned, terrain, &setup, recorder, interrupt)
}

/// A trial's seed (terrain, and the realistic sensor's noise), pace and arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialSetup {
    pub seed: u64,
    pub pace: Pace,
    pub arm: SimArm,
}

/// [`simulate_trial`] on the arm of `setup`.
pub fn simulate_trial_on(
    routine: &Routine,
    planned: &Planned,
    terrain: &Terrain,
    setup: &TrialSetup,
    mut recorder: Option<&mut Recorder>,
    interrupt: &AtomicBool,
) -> Result<Trial, SimError> {
    let seed = setup.seed;
    let model = TerrainModel::new(terrain, &routine.cell, &routine.tool, seed).map_err(|source| {
        SimError::Terrain {
            terrain: terrain.name.clone(),
            source,
        }
    })?;
    let mut backend = sim_backend(&routine.tool, &routine.cell, model, setup);
    if let Some(r) = recorder.as_deref_mut() {
        r.terrain(0, snapshot(&backend.medium));
    }
    let control = Control::new(&routine.controller, &routine.cell);
    let outcome = run(
        &mut backend,
        planned,
        &control,
        recorder.as_deref_mut(),
        interrupt,
    );
    let volume_cm3 = Some(backend.medium.held_volume() * 1e6);
    let metrics = TrialMetrics::of(routine, &terrain.name, seed, volume_cm3, &outcome);
    if let Some(r) = recorder {
        if let Some(cause) = backend.stop_cause {
            let reading = format!(
                "|f| = {:.1} N, |τ| = {:.2} N·m about the {} (cell limits {} N, {} N·m)",
                cause.force,
                cause.torque,
                routine.cell.limits.about.name(),
                routine.cell.limits.force,
                routine.cell.limits.torque
            );
            let why = match cause.joint {
                Some(limit) => {
                    format!("protective stop: the safety system's joint limit, {limit}; {reading}")
                }
                None => format!("protective stop: {reading}"),
            };
            r.event(cause.tick, Level::Warning, why);
        }
        r.terrain(outcome.ticks, snapshot(&backend.medium));
        let line = serde_json::to_string(&metrics).unwrap_or_else(|e| format!("metrics unavailable: {e}"));
        r.event(outcome.ticks, Level::Info, format!("metrics {line}"));
    }
    Ok(Trial { metrics, outcome })
}

/// The simulated arm of `setup` over `model`: its sensor seeded with the trial's seed, paced as
/// asked.
pub(crate) fn sim_backend(
    tool: &crate::routine::Tool,
    cell: &crate::routine::Cell,
    model: TerrainModel,
    setup: &TrialSetup,
) -> SimBackend<TerrainModel> {
    let arm = &setup.arm;
    let model_here = match arm.model {
        ArmModel::Realistic(sensor) => ArmModel::Realistic(SensorSettings {
            seed: setup.seed,
            ..sensor
        }),
        ArmModel::Ideal => ArmModel::Ideal,
    };
    let backend = SimBackend::new(tool, cell, model).with_arm(
        &model_here,
        arm.lookahead_time_s,
        arm.gain,
        arm.bias_samples,
    );
    match setup.pace {
        Pace::Realtime => backend.realtime(),
        Pace::Fast => backend,
    }
}

/// The height map as a recording's grid message.
pub(crate) fn snapshot(model: &TerrainModel) -> GridSnapshot {
    let view = model.heightmap();
    GridSnapshot {
        origin_x: view.origin[0],
        origin_y: view.origin[1],
        z: 0.0,
        cell_size: view.cell,
        columns: view.columns as u32,
        rows: view.rows as u32,
        heights: view.heights.iter().map(|&h| h as f32).collect(),
    }
}

/// How far a held load's weight pulls the compliant tool below its final pose at rest: m·g/K,
/// with m the held in-situ volume times the terrain's bank density and K the controller's
/// linear stiffness. A settle check within 2 mm of the pose is missed by this much on every
/// full scoop; it is physics, not a failure to settle.
pub fn load_sag_m(volume_cm3: Option<f64>, terrain: &Terrain, routine: &Routine) -> f64 {
    let mass_kg = volume_cm3.unwrap_or(0.0).max(0.0) * 1e-6 * terrain.material.density;
    let stiffness = routine.controller.stiffness.linear;
    if stiffness > 0.0 {
        mass_kg * crate::terrain::resistance::GRAVITY / stiffness
    } else {
        0.0
    }
}

/// Whether a trial that missed the settle check is still off its final pose by more than the
/// check's 2 mm once its held load's sag is allowed for: the case worth a warning.
pub fn unsettled_beyond_sag(offset_m: f64, sag_m: f64) -> bool {
    offset_m > crate::control::ARRIVED_M + sag_m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2.7 mm off with a 2.6 mm sag is settled; 2.7 mm off with nothing held is not, nor
    /// 4.7 mm with the same sag.
    #[test]
    fn only_what_the_sag_does_not_explain_is_unsettled() {
        assert!(!unsettled_beyond_sag(2.7e-3, 2.6e-3));
        assert!(unsettled_beyond_sag(2.7e-3, 0.0));
        assert!(unsettled_beyond_sag(4.7e-3, 2.6e-3));
        assert!(
            !unsettled_beyond_sag(2.0e-3, 0.0),
            "the check's own 2 mm is settled"
        );
    }

    /// 126 cm³ of 1,600 kg/m³ pebbles held by a 750 N/m spring sag 2.6 mm; nothing held, none.
    #[test]
    fn a_held_load_sags_by_its_weight_over_the_stiffness() {
        let mut routine = crate::compile::test_routines::paper_routine();
        routine.controller.stiffness.linear = 750.0;
        let mut terrain = crate::check::terrain::stdlib_terrain("pebbles").expect("std::terrains::pebbles");
        terrain.material.density = 1600.0;
        let sag = load_sag_m(Some(126.0), &terrain, &routine);
        assert!((sag - 126e-6 * 1600.0 * 9.81 / 750.0).abs() < 1e-12, "{sag}");
        assert!((sag - 2.64e-3).abs() < 0.01e-3, "{sag}");
        assert_eq!(load_sag_m(None, &terrain, &routine), 0.0);
        assert_eq!(load_sag_m(Some(0.0), &terrain, &routine), 0.0);
    }
}
