//! Terrain step benchmark (`cargo bench --bench terrain`): one paper-sized scoop in gravel with
//! force chains and swivel (penetrate 7 cm at 150°, drag 25 cm at 4 cm/s, rotate, lift), stepped
//! at 2 ms. Goal: under 1.2 µs per step (the whole simulated tick has 2 µs).

use nalgebra::{Isometry3, Point3, Vector3};
use shovel::geometry::{Pose, pose};
use shovel::routine::{Cell, Tool};
use shovel::terrain::TerrainModel;
use shovel::terrain::spec::{Jamming, Material, Terrain};
use std::f64::consts::PI;

const DT: f64 = 0.002;

fn main() {
    divan::main();
}

fn cell() -> Cell {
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

fn tool() -> Tool {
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

fn gravel() -> Terrain {
    Terrain {
        name: "gravel".into(),
        material: Material {
            density: 1600.0,
            friction: 36f64.to_radians(),
            wall_friction: 25f64.to_radians(),
            cohesion: 0.0,
            grain: 0.035,
            repose: 38f64.to_radians(),
            penetration: 2.6e5,
            jamming: Some(Jamming {
                stiffness: 1500.0,
                strength: 3.0,
                scatter: 0.4,
                drop: 0.6,
                reversal: 0.07,
            }),
            fibres: None,
        },
        resolution: 0.005,
        rock: None,
        bedrock: None,
    }
}

/// Penetrate + drag with swivel 3π/16 at π rad/s, then the rotation about the pivot and a lift.
fn paper_poses() -> Vec<Pose> {
    let entry = Vector3::new(0.62, 0.0, -0.10);
    let pitch = PI / 6.0;
    let u = Vector3::new(-pitch.cos(), 0.0, -pitch.sin());
    let swivel = |k: usize| 3.0 * PI / 16.0 * (PI * k as f64 * DT).sin();
    let mut poses = Vec::new();
    let n1 = 3500;
    for k in 0..=n1 {
        poses.push(pose(
            entry + u * (0.14 * k as f64 / n1 as f64),
            PI + swivel(k),
            pitch,
            0.0,
        ));
    }
    let bottom = entry + u * 0.14;
    let n2 = 3125;
    for k in 1..=n2 {
        let p = bottom - Vector3::x() * (0.25 * k as f64 / n2 as f64);
        poses.push(pose(p, PI + swivel(n1 + k), pitch, 0.0));
    }
    let start = *poses.last().expect("poses");
    let pivot_local = Vector3::new(-0.10, 0.0, 0.0);
    let pivot = start * Point3::from(pivot_local);
    let yaw_end = swivel(n1 + n2);
    let n3 = 1000;
    for k in 1..=n3 {
        let s = k as f64 / n3 as f64;
        let attitude = pose(
            Vector3::zeros(),
            PI + yaw_end * (1.0 - s),
            pitch * (1.0 - 2.0 * s),
            0.0,
        );
        let position = pivot.coords - attitude.rotation * pivot_local;
        poses.push(Pose::from_parts(position.into(), attitude.rotation));
    }
    let top = *poses.last().expect("poses");
    for k in 1..=1000 {
        let mut p = top;
        p.translation.vector.z += 0.15 * k as f64 / 1000.0;
        poses.push(p);
    }
    poses
}

#[divan::bench(sample_count = 20)]
fn paper_scoop_in_gravel(bencher: divan::Bencher) {
    let poses = paper_poses();
    let (terrain, cell, tool) = (gravel(), cell(), tool());
    bencher
        .counter(divan::counter::ItemsCount::new(poses.len() - 1))
        .with_inputs(|| TerrainModel::new(&terrain, &cell, &tool, 7).expect("valid terrain"))
        .bench_local_refs(|model| {
            let mut sum = 0.0;
            for w in poses.windows(2) {
                sum += model.step(&w[0], &w[1], DT)[0];
            }
            sum
        });
}
