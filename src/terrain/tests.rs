//! Whole-model tests: synthetic PDS drives (test_support::pds) through the terrain.

use super::test_support::*;
use super::*;
use crate::geometry::pose;
use nalgebra::Vector3;
use std::f64::consts::PI;

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    sum / n.max(1) as f64
}

fn force_norm(w: &Vector6<f64>) -> f64 {
    w.fixed_rows::<3>(0).norm()
}

fn paper_swivel() -> Modifiers {
    Modifiers {
        swivel: Some((3.0 * PI / 16.0, PI)),
        twist: None,
    }
}

fn assert_balanced(b: &VolumeBalance) {
    let accounted = b.held + b.heaped + b.falling + b.returned + b.lost;
    assert!((b.removed - accounted).abs() < 1e-12, "{b:?}");
    assert!((b.bed_loss - (b.removed - b.returned)).abs() < 1e-9, "{b:?}");
}

/// A drag through the bed fills the scoop, and the volume the height map lost is exactly what the
/// scoop holds plus the heap, minus nothing: removed = held + heaped + returned + lost.
#[test]
fn drag_fills_the_scoop_and_conserves_volume() {
    let mut m = model(&terrain(sand()), 1);
    let (poses, phases) = pds(entry(), 0.07, 0.25, 0.04, Modifiers::default());
    run(&mut m, &poses[..=phases.scoop_start]);
    assert!(
        m.held_volume() > 0.99 * 900e-6,
        "full after a 25 cm drag: {}",
        m.held_volume()
    );
    assert_balanced(&m.volume_balance());
    run(&mut m, &poses[phases.scoop_start..]);
    let b = m.volume_balance();
    assert_balanced(&b);
    // Closed at 30° edge-up the scoop keeps what fits under a repose slope from its edge.
    assert!(b.held > 0.7 * 900e-6 && b.held < 900e-6, "{b:?}");
    assert!(b.removed > 1.5e-3, "the trench is about 10 × 7 × 25 cm: {b:?}");
}

/// Above the surface nothing touches the scoop: zero wrench.
#[test]
fn no_force_above_the_surface() {
    let mut m = model(&terrain(gravel()), 1);
    let poses: Vec<_> = (0..500)
        .map(|k| pose(Vector3::new(0.6 - 1e-4 * k as f64, 0.0, -0.05), PI, PI / 6.0, 0.0))
        .collect();
    for (w, _) in run(&mut m, &poses) {
        assert_eq!(w, Vector6::zeros());
    }
    assert_eq!(m.held_volume(), 0.0);
}

/// Granular resistance dissipates: without chains or obstacles the work of the resistive parts
/// on the scoop, through penetration, drag with swivel, closing and lift, is never positive at
/// any point of the run; the only positive power is the bed's elastic release ahead of the edge
/// (at most F · ELASTIC_TRAVEL per release), a vanishing share of what is dissipated.
#[test]
fn resistance_opposes_motion() {
    let mut m = model(&terrain(sand()), 2);
    let (poses, _) = pds(entry(), 0.07, 0.25, 0.04, paper_swivel());
    let (mut work, mut released) = (0.0, 0.0);
    for (k, (_, parts)) in run(&mut m, &poses).iter().enumerate() {
        let twist = crate::geometry::diff(&poses[k + 1], &poses[k]) / DT;
        let resistive = parts.cutting + parts.plates + parts.bulldozing;
        let power = resistive.dot(&twist);
        work += power * DT;
        released += power.max(0.0) * DT;
        assert!(
            work <= 1e-12,
            "step {k}: the resistance has done {work} J of positive work"
        );
    }
    assert!(work < 0.0);
    assert!(
        released <= 0.01 * -work,
        "released {released} J of {} J dissipated",
        -work
    );
}

/// Deeper cuts take more force (FEE: F ∝ d² for a cohesionless bed).
#[test]
fn deeper_cuts_take_more_force() {
    let drag_force = |depth: f64| {
        let mut m = model(&terrain(sand()), 3);
        let (poses, phases) = pds(entry(), depth, 0.10, 0.04, Modifiers::default());
        let out = run(&mut m, &poses[..=phases.scoop_start]);
        mean(out[phases.drag_start..].iter().map(|(w, _)| w[0]))
    };
    let (shallow, deep) = (drag_force(0.03), drag_force(0.06));
    assert!(
        shallow > 1.0,
        "dragging toward −x is resisted by +x force: {shallow}"
    );
    assert!(deep > 1.8 * shallow, "{deep} vs {shallow}");
}

/// In gravel the chains build under monotone drag and give way (saw-tooth); a swivel that
/// reverses the shear every half period at the same mean drag speed carries a lower mean force.
#[test]
fn reversing_shear_lowers_the_mean_force_in_gravel() {
    let drag = |modifiers: Modifiers| {
        let mut m = model(&terrain(gravel()), 4);
        let (poses, phases) = pds(entry(), 0.07, 0.25, 0.04, modifiers);
        let out = run(&mut m, &poses[..=phases.scoop_start]);
        let drag = &out[phases.drag_start..];
        let chains = mean(drag.iter().map(|(_, p)| force_norm(&p.chains)));
        let total = mean(drag.iter().map(|(w, _)| force_norm(w)));
        let drops = drag
            .windows(2)
            .filter(|w| force_norm(&w[1].1.chains) < 0.8 * force_norm(&w[0].1.chains))
            .count();
        (chains, total, drops)
    };
    let (monotone_chains, monotone_total, monotone_drops) = drag(Modifiers::default());
    let (swivel_chains, swivel_total, _) = drag(paper_swivel());
    assert!(
        monotone_chains > 5.0 && monotone_drops > 3,
        "{monotone_chains} N, {monotone_drops} releases"
    );
    assert!(
        swivel_chains < 0.7 * monotone_chains,
        "{swivel_chains} vs {monotone_chains}"
    );
    assert!(
        swivel_total < monotone_total,
        "{swivel_total} vs {monotone_total}"
    );
}

/// Fine sand has no chains at all.
#[test]
fn no_chains_without_jamming() {
    let mut m = model(&terrain(sand()), 5);
    let (poses, _) = pds(entry(), 0.07, 0.25, 0.04, Modifiers::default());
    assert!(
        run(&mut m, &poses)
            .iter()
            .all(|(_, p)| p.chains == Vector6::zeros())
    );
}

/// Lowering the level scoop onto the buried rock: no contact above its top (z = −0.15), then an
/// upward force along the outward normal that grows with penetration at the given stiffness.
#[test]
fn rock_contact_grows_with_penetration() {
    let mut m = model(&rock_in(sand()), 6);
    // Level, heading 180°: the floor spans x ∈ [tcp, tcp + 0.15]; centred over the rock.
    // The nearest element centre is 1.8 cm off the rock's axis, so contact starts ≈ 3.4 mm below
    // the rock's top (the elements' 2.5 cm spacing).
    let at = |z: f64| pose(Vector3::new(0.305, 0.0, z), PI, 0.0, 0.0);
    let mut previous = at(-0.14);
    let mut last = 0.0;
    for k in 1..=40 {
        let z = -0.14 - 0.0005 * k as f64;
        let next = at(z);
        m.step(&previous, &next, DT);
        let contact = m.wrench_parts().obstacles;
        if z > -0.15 {
            assert_eq!(contact, Vector6::zeros(), "z {z}");
        } else if z < -0.1545 {
            assert!(contact[2] > last, "z {z}: {contact}");
            assert!(contact[2] > 10.0 * contact[0].abs().max(contact[1].abs()));
            last = contact[2];
        }
        previous = next;
    }
    // 1 cm into a 5 cm sphere the deepest element is ≈ 1 cm in: k × 1 cm = 2 kN.
    assert!(last > 1000.0 && last < 2100.0, "{last}");
}

/// Rolling a full scoop 90° in the air spills most of it back onto the bed.
#[test]
fn rolling_a_full_scoop_spills_most() {
    let mut m = model(&terrain(sand()), 7);
    let (poses, _) = pds(entry(), 0.07, 0.25, 0.04, Modifiers::default());
    run(&mut m, &poses);
    let full = m.held_volume();
    // Level the scoop in the air (pitch −30° → 0), then roll it 90° about its long axis.
    let top = poses[poses.len() - 1].translation.vector;
    let level: Vec<_> = (0..=250)
        .map(|k| pose(top, PI, -PI / 6.0 * (1.0 - k as f64 / 250.0), 0.0))
        .collect();
    run(&mut m, &level);
    let level_full = m.held_volume();
    assert!(level_full > 0.6 * full && level_full <= full);
    let rolled: Vec<_> = (0..=500)
        .map(|k| pose(top, PI, 0.0, 0.5 * PI * k as f64 / 500.0))
        .collect();
    run(&mut m, &rolled);
    assert!(
        m.held_volume() < 0.3 * level_full,
        "{} of {level_full}",
        m.held_volume()
    );
    let b = m.volume_balance();
    assert_balanced(&b);
    assert!(b.returned > 0.0);
}

/// Mulch fibres drag a share of the load back out as the scoop leaves the bed.
#[test]
fn mulch_pullback_reduces_the_held_volume_on_lift() {
    let held = |fibres: bool| {
        let mut material = mulch();
        if !fibres {
            material.fibres = None;
        }
        let mut m = model(&terrain(material), 8);
        let (poses, _) = pds(entry(), 0.07, 0.25, 0.04, Modifiers::default());
        let out = run(&mut m, &poses);
        let tether = out.iter().map(|(_, p)| force_norm(&p.fibres)).fold(0.0, f64::max);
        (m.held_volume(), tether)
    };
    let ((tangled, tether), (loose, no_tether)) = (held(true), held(false));
    assert!(tangled < 0.85 * loose, "{tangled} vs {loose}");
    assert!(tether > 0.0 && no_tether == 0.0);
}

/// Same seed, bit-identical wrenches; another seed, another trial.
#[test]
fn trials_are_deterministic_per_seed() {
    let (poses, _) = pds(entry(), 0.07, 0.25, 0.04, paper_swivel());
    let trial = |seed| {
        let mut m = model(&terrain(gravel()), seed);
        run(&mut m, &poses)
            .into_iter()
            .map(|(w, _)| w)
            .collect::<Vec<_>>()
    };
    let (a, b, c) = (trial(11), trial(11), trial(12));
    assert!(
        a.iter()
            .zip(&b)
            .all(|(x, y)| x.iter().zip(y.iter()).all(|(p, q)| p.to_bits() == q.to_bits()))
    );
    assert_ne!(a, c);
}

/// A non-finite pose or a non-positive period changes nothing and returns zero.
#[test]
fn invalid_steps_are_ignored() {
    let mut m = model(&terrain(sand()), 9);
    let inside = pose(Vector3::new(0.5, 0.0, -0.15), PI, PI / 6.0, 0.0);
    let nan = pose(Vector3::new(f64::NAN, 0.0, -0.15), PI, PI / 6.0, 0.0);
    assert_eq!(m.step(&inside, &nan, DT), Vector6::zeros());
    assert_eq!(m.step(&inside, &inside, 0.0), Vector6::zeros());
    assert_eq!(m.step(&inside, &inside, f64::NAN), Vector6::zeros());
    assert_eq!(m.volume_balance().removed, 0.0);
}

/// Impossible geometry is an error, not a panic.
#[test]
fn impossible_geometry_is_an_error() {
    let mut fine = terrain(sand());
    fine.resolution = 1e-4;
    assert!(matches!(
        TerrainModel::new(&fine, &lab_cell(), &scoop(), 1),
        Err(TerrainError::Resolution { .. })
    ));
    let mut flat_tool = scoop();
    flat_tool.side_height = 0.0;
    assert!(matches!(
        TerrainModel::new(&terrain(sand()), &lab_cell(), &flat_tool, 1),
        Err(TerrainError::Tool { .. })
    ));
}

/// `stdlib/terrains.dig` parses cleanly and defines every terrain SPEC §4.4 names.
#[test]
fn stdlib_terrains_parse() {
    use crate::parse::ast::Item;
    let text = include_str!("../../stdlib/terrains.dig");
    let (file, diagnostics) = crate::parse::parse_file(crate::source::FileId(0), text);
    assert!(diagnostics.is_empty(), "{diagnostics:#?}");
    let names: Vec<_> = file
        .items
        .iter()
        .filter_map(|item| match item {
            Item::Definition(d) if d.kind.name == "terrain" => Some(d.name.name.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(
        names,
        [
            "pebbles",
            "gravel",
            "slate",
            "mulch",
            "soil",
            "rock_in_soil",
            "slope_in_gravel"
        ]
    );
}

/// A steady drag at constant depth and speed gives a smooth cutting force, also when the arm's
/// position wobbles from tick to tick by its repeatability (±30 µm, a UR5e's rated ±0.03 mm):
/// the wedge fails under the edge's path, and one tick of that wobble moves the edge by ~0.1 mm,
/// which changes the cut's depth — the only thing the FEE force depends on here — by a hundredth
/// of a millimetre. From one tick to the next the force may change by no more than its depth
/// sensitivity over one height-map cell h (the jump of a cell crossing), w γ N_γ ((d + h)² − d²)
/// with the heap's surcharge term w q h N_q on top; a force that follows the tick's velocity
/// direction instead jumps by a large share of itself.
#[test]
fn steady_drag_gives_a_smooth_cutting_force() {
    let material = sand();
    let depth = 0.05;
    let (mut poses, phases) = pds(entry(), depth, 0.15, 0.04, Modifiers::default());
    let mut rng = fastrand::Rng::with_seed(11);
    let repeatability = 30e-6;
    for p in &mut poses[phases.drag_start + 1..=phases.scoop_start] {
        p.translation.vector.x += repeatability * (2.0 * rng.f64() - 1.0);
        p.translation.vector.z += repeatability * (2.0 * rng.f64() - 1.0);
    }
    let bed = terrain(material.clone());
    let mut m = model(&bed, 5);
    let out = run(&mut m, &poses[..=phases.scoop_start]);
    // Steady from one cell of drag on (the turn from the plunge into the drag is over).
    let settled = phases.drag_start + (0.01 / (0.04 * DT)) as usize;
    let factors = resistance::EarthmovingFactors::solve(PI / 6.0, material.friction, material.wall_friction)
        .expect("wedge");
    let (w, h, gamma) = (0.10, bed.resolution, material.density * GRAVITY);
    // The heap's surcharge is at most its whole weight on the wedge's surface.
    let heap_limit = w * 0.06 * 0.06 / (2.0 * material.repose.tan());
    let wedge = depth * (1.0 / (PI / 6.0).tan() + 1.0 / factors.failure_angle.tan());
    let surcharge = gamma * heap_limit / (w * wedge);
    let cell_jump = w * gamma * factors.n_gamma * ((depth + h).powi(2) - depth * depth)
        + w * surcharge * h * factors.n_surcharge;
    let mut worst = (0.0f64, 0usize);
    for k in settled..out.len() {
        let change = (out[k].1.cutting - out[k - 1].1.cutting)
            .fixed_rows::<3>(0)
            .norm();
        if change > worst.0 {
            worst = (change, k);
        }
    }
    let mean_force = mean(out[settled..].iter().map(|(_, p)| force_norm(&p.cutting)));
    assert!(mean_force > 1.0, "the drag cuts: {mean_force} N");
    assert!(
        worst.0 < cell_jump,
        "step {}: the cutting force jumped {:.2} N (mean {mean_force:.2} N); a cell crossing may jump {cell_jump:.2} N",
        worst.1,
        worst.0
    );
}
