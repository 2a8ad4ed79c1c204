//! Fixtures for the terrain tests: the stdlib cell and scoop, a few materials and synthetic
//! PDS pose sequences.

use crate::geometry::{Pose, pose};
use crate::routine::{Cell, Tool};
use crate::terrain::spec::{Fibres, Jamming, Material, Rock, Terrain};
use crate::terrain::{TerrainModel, WrenchParts};
use nalgebra::{Isometry3, Vector3, Vector6};
use std::f64::consts::PI;

pub const DT: f64 = 0.002;

/// `std::cell::lab`.
pub fn lab_cell() -> Cell {
    Cell {
        name: "lab".into(),
        box_min: Vector3::new(0.15, -0.45, -0.30),
        box_max: Vector3::new(0.75, 0.45, -0.10),
        force_limit: 60.0,
        torque_limit: 10.0,
        max_speed: 0.25,
        max_rate: PI,
        linear_accel: 0.25,
        angular_accel: 1.0,
        joint_limit: 2.0 * PI,
        joint_speed: PI,
    }
}

/// `std::tools::scoop`.
pub fn scoop() -> Tool {
    Tool {
        name: "scoop".into(),
        width: 0.10,
        length: 0.15,
        side_height: 0.06,
        capacity: 900e-6,
        pivot: Vector3::new(-0.10, 0.0, 0.0),
        flange: Isometry3::identity(),
    }
}

/// Loose dry sand of the FEE worked check.
pub fn sand() -> Material {
    Material {
        density: 1500.0,
        friction: 32f64.to_radians(),
        wall_friction: 20f64.to_radians(),
        cohesion: 0.0,
        grain: 0.0005,
        repose: 32f64.to_radians(),
        penetration: 1.7e5,
        jamming: None,
        fibres: None,
    }
}

pub fn gravel() -> Material {
    Material {
        density: 1600.0,
        friction: 36f64.to_radians(),
        wall_friction: 25f64.to_radians(),
        grain: 0.035,
        repose: 38f64.to_radians(),
        penetration: 2.6e5,
        jamming: Some(Jamming {
            stiffness: 400.0,
            strength: 2.0,
            scatter: 0.4,
            drop: 0.6,
            reversal: 0.07,
        }),
        ..sand()
    }
}

pub fn mulch() -> Material {
    Material {
        density: 250.0,
        friction: 40f64.to_radians(),
        wall_friction: 25f64.to_radians(),
        grain: 0.02,
        repose: 40f64.to_radians(),
        penetration: 3.0e4,
        fibres: Some(Fibres {
            strength: 1000.0,
            pullback: 0.3,
            reach: 0.08,
        }),
        ..sand()
    }
}

pub fn terrain(material: Material) -> Terrain {
    Terrain {
        name: "test".into(),
        material,
        resolution: 0.005,
        rock: None,
        bedrock: None,
    }
}

pub fn rock_in(material: Material) -> Terrain {
    Terrain {
        rock: Some(Rock {
            center: Vector3::new(0.38, 0.0, -0.20),
            radius: 0.05,
            stiffness: 2e5,
        }),
        ..terrain(material)
    }
}

pub fn model(terrain: &Terrain, seed: u64) -> TerrainModel {
    TerrainModel::new(terrain, &lab_cell(), &scoop(), seed).expect("valid terrain")
}

/// Attitude oscillation (amplitude rad, ω rad/s) during penetrate + drag.
#[derive(Debug, Clone, Copy, Default)]
pub struct Modifiers {
    pub swivel: Option<(f64, f64)>,
    pub twist: Option<(f64, f64)>,
}

/// Phase boundaries (sample indices) of a [`pds`] sequence.
#[derive(Debug, Clone, Copy)]
pub struct Phases {
    pub drag_start: usize,
    pub scoop_start: usize,
}

/// A paper-like PDS at heading 180° from `entry`: penetrate at attack 150° to `depth` at 2 cm/s,
/// drag `length` at `drag_speed`, rotate about the pivot (−10 cm, 0, 0) to 30° edge-up at 30°/s
/// unwinding the oscillations, lift 15 cm at 5 cm/s.
pub fn pds(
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
    let pivot_local = Vector3::new(-0.10, 0.0, 0.0);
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
pub fn run(model: &mut TerrainModel, poses: &[Pose]) -> Vec<(Vector6<f64>, WrenchParts)> {
    poses
        .windows(2)
        .map(|w| {
            let total = model.step(&w[0], &w[1], DT);
            (total, *model.wrench_parts())
        })
        .collect()
}

/// The paper's entry point.
pub fn entry() -> Vector3<f64> {
    Vector3::new(0.62, 0.0, -0.10)
}
