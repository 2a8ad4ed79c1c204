//! Fixtures for the terrain tests: the shipped cell, scoop and terrains, a synthetic sand, and
//! synthetic PDS pose sequences.

use crate::geometry::{Pose, pose};
use crate::routine::{Cell, Tool};
use crate::terrain::spec::{Material, Model, Terrain};
use crate::terrain::{TerrainModel, WrenchParts};
use nalgebra::{Vector3, Vector6};
use std::f64::consts::PI;

pub(super) const DT: f64 = 0.002;

/// `std::cell::lab`.
pub(super) fn lab_cell() -> Cell {
    crate::compile::test_routines::stdlib_equipment().0
}

/// `std::tools::scoop`.
pub(super) fn scoop() -> Tool {
    crate::compile::test_routines::stdlib_equipment().1
}

/// A stdlib terrain (`std::terrains::NAME`).
pub(super) fn stdlib(name: &str) -> Terrain {
    crate::check::terrain::stdlib_terrain(name).unwrap_or_else(|| panic!("std::terrains::{name}"))
}

/// A material of `std::literature` with the literature's model constants: what mechanism tests
/// use, so that a re-fit of the shipped terrains does not move what they state.
pub(super) fn literature(name: &str) -> Terrain {
    let mut ws = crate::check::scope::Workspace::new();
    ws.std_item("literature", name)
        .and_then(|node| crate::check::terrain::read_terrain(&node, &mut Vec::new()))
        .unwrap_or_else(|| panic!("std::literature::{name}"))
}

/// The shipped model constants (`std::terrains::granular`).
pub(super) fn granular() -> Model {
    stdlib("pebbles").model
}

/// Loose dry sand of the FEE worked check, with a measured ζ.
pub(super) fn sand() -> Material {
    Material {
        density: 1500.0,
        friction: 32f64.to_radians(),
        wall_friction: 20f64.to_radians(),
        cohesion: 0.0,
        grain: 0.0005,
        thickness: 0.0005,
        roundness: 0.6,
        repose: 32f64.to_radians(),
        penetration: Some(1.7e5),
        fibres: None,
    }
}

/// `material` with the shipped model, no obstacles.
pub(super) fn terrain(material: Material) -> Terrain {
    Terrain {
        name: "test".into(),
        material,
        model: granular(),
        resolution: 0.005,
        rock: None,
        bedrock: None,
    }
}

pub(super) fn model(terrain: &Terrain, seed: u64) -> TerrainModel {
    TerrainModel::new(terrain, &lab_cell(), &scoop(), seed).expect("valid terrain")
}

/// Attitude oscillation (amplitude rad, ω rad/s) during penetrate + drag.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Modifiers {
    pub swivel: Option<(f64, f64)>,
    pub twist: Option<(f64, f64)>,
}

/// Phase boundaries (sample indices) of a [`pds`] sequence.
#[derive(Debug, Clone, Copy)]
pub(super) struct Phases {
    pub drag_start: usize,
    pub scoop_start: usize,
}

/// A paper-like PDS at heading 180° from `entry`: penetrate at attack 150° to `depth` at 2 cm/s,
/// drag `length` at `drag_speed`, rotate about the shipped scoop's pivot to 30° edge-up at 30°/s
/// unwinding the oscillations, lift 15 cm at 5 cm/s.
pub(super) fn pds(
    entry: Vector3<f64>,
    depth: f64,
    length: f64,
    drag_speed: f64,
    m: Modifiers,
) -> (Vec<Pose>, Phases) {
    let pitch0 = PI / 6.0;
    let u = Vector3::new(-pitch0.cos(), 0.0, -pitch0.sin());
    let mut poses = Vec::new();
    let oscillation = |t: f64| {
        let yaw = m.swivel.map_or(0.0, |(a, w)| a * (w * t).sin());
        let roll = m.twist.map_or(0.0, |(a, w)| a * (w * t).sin());
        (yaw, roll)
    };
    let penetration = depth / pitch0.sin();
    let n1 = (penetration / (0.02 * DT)).round() as usize;
    for k in 0..=n1 {
        let t = k as f64 * DT;
        let (yaw, roll) = oscillation(t);
        poses.push(pose(
            entry + u * (penetration * k as f64 / n1 as f64),
            PI + yaw,
            pitch0,
            roll,
        ));
    }
    let bottom = entry + u * penetration;
    let n2 = (length / (drag_speed * DT)).round() as usize;
    for k in 1..=n2 {
        let t = (n1 + k) as f64 * DT;
        let (yaw, roll) = oscillation(t);
        let p = bottom - Vector3::x() * (length * k as f64 / n2 as f64);
        poses.push(pose(p, PI + yaw, pitch0, roll));
    }
    let drag_end = poses.len() - 1;
    let (yaw_end, roll_end) = oscillation(drag_end as f64 * DT);
    let start = poses[drag_end];
    let pivot_local = scoop().pivot;
    let pivot = start * nalgebra::Point3::from(pivot_local);
    let n3 = ((2.0 * pitch0) / (PI / 6.0 * DT)).round() as usize;
    for k in 1..=n3 {
        let s = k as f64 / n3 as f64;
        let attitude = pose(
            Vector3::zeros(),
            PI + yaw_end * (1.0 - s),
            pitch0 * (1.0 - 2.0 * s),
            roll_end * (1.0 - s),
        );
        let position = pivot.coords - attitude.rotation * pivot_local;
        poses.push(Pose::from_parts(position.into(), attitude.rotation));
    }
    let lift_from = poses[poses.len() - 1];
    let n4 = (0.15 / (0.05 * DT)).round() as usize;
    for k in 1..=n4 {
        let mut p = lift_from;
        p.translation.vector.z += 0.15 * k as f64 / n4 as f64;
        poses.push(p);
    }
    let phases = Phases {
        drag_start: n1,
        scoop_start: drag_end,
    };
    (poses, phases)
}

/// Runs the model over consecutive poses; returns the wrench and its parts at every step.
pub(super) fn run(model: &mut TerrainModel, poses: &[Pose]) -> Vec<(Vector6<f64>, WrenchParts)> {
    poses
        .windows(2)
        .map(|w| {
            let total = model.step(&w[0], &w[1], DT);
            (total, *model.wrench_parts())
        })
        .collect()
}

/// The paper's entry point.
pub(super) fn entry() -> Vector3<f64> {
    Vector3::new(0.62, 0.0, -0.10)
}
