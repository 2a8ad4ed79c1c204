//! `TerrainModel::step` runs inside the 500 Hz loop, which must not allocate. A
//! counting global allocator (one per test binary, hence this file) checks it over a paper-sized
//! scoop with every mechanism active: chains, arching, fibres, a stone, spills and deposits.

use nalgebra::{Vector2, Vector3};
use shovel::geometry::{Pose, pose};
use shovel::terrain::TerrainModel;
use shovel::terrain::spec::{Bedrock, Fibres, Material, Rock, Terrain};
use std::f64::consts::PI;

use crate::support;
use crate::support::counting;

#[test]
fn step_does_not_allocate() {
    let (cell, tool) = support::stdlib_equipment();
    // The shipped model and gravel (chains, arching), with mulch's fibres, a stone and bedrock.
    let gravel = shovel::check::terrain::stdlib_terrain("gravel").expect("std::terrains::gravel");
    let terrain = Terrain {
        name: "everything".into(),
        material: Material {
            cohesion: 200.0,
            fibres: Some(Fibres {
                strength: 800.0,
                scatter: 0.5,
                pullback: 0.3,
                reach: 0.08,
            }),
            ..gravel.material
        },
        rock: Some(Rock {
            center: Vector3::new(0.38, 0.0, -0.20),
            radius: 0.05,
            stiffness: 2e5,
            bedding: 1e5,
            friction: 0.45,
        }),
        bedrock: Some(Bedrock {
            from: Vector2::new(0.55, -0.18),
            to: Vector2::new(0.25, -0.13),
            stiffness: 2e5,
            friction: 0.45,
        }),
        ..gravel
    };
    let mut model = TerrainModel::new(&terrain, &cell, &tool, 3).expect("valid terrain");
    // Penetrate, drag with swivel and twist, lift and roll over (spilling): built before counting.
    let mut poses: Vec<Pose> = Vec::new();
    for k in 0..6000 {
        let t = k as f64 * 0.002;
        let depth = (t * 0.02).min(0.06);
        let x = 0.66 - (t * 0.03).min(0.30);
        let yaw = PI + 0.4 * (PI * t).sin();
        let roll = 0.3 * (2.0 * PI * t).sin();
        poses.push(pose(Vector3::new(x, 0.0, -0.10 - depth), yaw, PI / 6.0, roll));
    }
    let last = *poses.last().expect("poses");
    for k in 1..=1500 {
        let s = k as f64 / 1500.0;
        let mut p = pose(last.translation.vector, PI, PI / 6.0 * (1.0 - 3.0 * s), 1.8 * s);
        p.translation.vector.z += 0.15 * s;
        poses.push(p);
    }
    let before = counting::allocations();
    let mut checksum = 0.0;
    for w in poses.windows(2) {
        checksum += model.step(&w[0], &w[1], 0.002).norm();
    }
    let after = counting::allocations();
    assert!(checksum.is_finite() && checksum > 0.0);
    assert_eq!(after - before, 0, "step allocated {} times", after - before);
}
