//! Whole-model tests: synthetic PDS drives (test_support::pds) and hand-made motions through the
//! terrain, each stating the physics it checks.

use super::test_support::*;
use super::*;
use crate::geometry::pose;
use crate::terrain::spec::Material;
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

/// `terrain` with the bed's packing fixed (no trial-to-trial scatter).
fn packed(mut terrain: Terrain, packing: f64) -> Terrain {
    terrain.model.packing = packing;
    terrain.model.packing_scatter = 0.0;
    terrain
}

/// What the shipped scoop holds level-full of `material`: its capacity down to half a grain below
/// the rim.
fn held_capacity(material: &Material) -> f64 {
    let tool = scoop();
    let held = tool.side_height - 0.5 * material.thickness;
    tool.capacity * held / tool.side_height
        * super::contents::wall_packing(
            tool.width,
            tool.length,
            held,
            material.grain,
            material.thickness,
            material.roundness,
        )
}

fn assert_balanced(b: &VolumeBalance) {
    let accounted = b.held + b.heaped + b.falling + b.returned + b.lost + b.dumped;
    assert!((b.removed - accounted).abs() < 1e-12, "{b:?}");
    assert!((b.bed_loss - (b.removed - b.returned)).abs() < 1e-9, "{b:?}");
}

/// A drag through the bed fills the scoop, and every bit of the cut is accounted for:
/// removed = held + heaped + falling + returned + lost; closed at 30° edge-up the scoop keeps
/// what fits under a repose slope from its edge (about 150 cm³ of its 168 cm³ level-full).
#[test]
fn drag_fills_the_scoop_and_conserves_volume() {
    let capacity = held_capacity(&sand());
    let mut m = model(&terrain(sand()), 1);
    let (poses, phases) = pds(entry(), 0.07, 0.25, 0.04, Modifiers::default());
    run(&mut m, &poses[..=phases.scoop_start]);
    assert!(
        m.held_volume() > 0.99 * capacity,
        "full after a 25 cm drag: {}",
        m.held_volume()
    );
    assert_balanced(&m.volume_balance());
    run(&mut m, &poses[phases.scoop_start..]);
    let b = m.volume_balance();
    assert_balanced(&b);
    assert!(b.held > 0.8 * capacity && b.held < capacity, "{b:?}");
    assert!(b.removed > 1.0e-3, "the kerf is about 7 × 7 × 25 cm: {b:?}");
    // Dumped, the load leaves the terrain; the bed stays cut, and the books still balance.
    let bed_before = m.heightmap().heights.iter().sum::<f64>();
    assert_eq!(m.dump(), b.held);
    assert_eq!(m.held_volume(), 0.0);
    let after = m.volume_balance();
    assert_balanced(&after);
    assert_eq!((after.dumped, after.bed_loss), (b.held, b.bed_loss));
    assert_eq!(m.heightmap().heights.iter().sum::<f64>(), bed_before);
    assert_eq!(m.dump(), 0.0, "an empty scoop dumps nothing");
}

/// Above the surface nothing touches the scoop: zero wrench.
#[test]
fn no_force_above_the_surface() {
    let mut m = model(&stdlib("gravel"), 1);
    let poses: Vec<_> = (0..500)
        .map(|k| pose(Vector3::new(0.6 - 1e-4 * k as f64, 0.0, -0.05), PI, PI / 6.0, 0.0))
        .collect();
    for (w, _) in run(&mut m, &poses) {
        assert_eq!(w, Vector6::zeros());
    }
    assert_eq!(m.held_volume(), 0.0);
}

/// Granular resistance dissipates: in a bed without chains (loose), through penetration, drag
/// with swivel, closing and lift, the work of the resistive parts on the scoop is negative; the
/// only positive power is the elastic release of the bed's millimetre of engagement and of
/// friction's stick, a small share of what is dissipated.
#[test]
fn resistance_opposes_motion() {
    let mut m = model(&packed(terrain(sand()), 0.0), 2);
    let (poses, _) = pds(entry(), 0.07, 0.25, 0.04, paper_swivel());
    let (mut work, mut released) = (0.0, 0.0);
    for (k, (_, parts)) in run(&mut m, &poses).iter().enumerate() {
        assert_eq!(parts.chains, Vector6::zeros(), "a loose bed has no chains");
        let twist = crate::geometry::diff(&poses[k + 1], &poses[k]) / DT;
        let resistive = parts.cutting + parts.plates + parts.faces + parts.bulldozing;
        let power = resistive.dot(&twist);
        work += power * DT;
        released += power.max(0.0) * DT;
    }
    assert!(work < 0.0);
    assert!(
        released <= 0.05 * -work,
        "released {released} J of {} J dissipated",
        -work
    );
}

/// Deeper cuts take more force (F ∝ d² for a cohesionless bed).
#[test]
fn deeper_cuts_take_more_force() {
    let drag_force = |depth: f64| {
        let mut m = model(&packed(terrain(sand()), 0.0), 3);
        let (poses, phases) = pds(entry(), depth, 0.10, 0.04, Modifiers::default());
        let out = run(&mut m, &poses[..=phases.scoop_start]);
        mean(out[phases.drag_start..].iter().map(|(w, _)| w[0]))
    };
    let (shallow, deep) = (drag_force(0.03), drag_force(0.06));
    assert!(
        shallow > 0.5,
        "dragging toward −x is resisted by +x force: {shallow}"
    );
    assert!(deep > 1.8 * shallow, "{deep} vs {shallow}");
}

/// A swivel's second swing meets loosened bed (literature pebbles): a side plate sweeping sideways at depth through
/// intact bed loosens it (the bed there reads relative density 0 afterwards), and sweeping the
/// same ground again it meets less resistance, by the dense bed's excess 1 + dilatancy · D_r.
#[test]
fn a_swivels_second_swing_meets_loosened_bed() {
    let bed = packed(literature("pebbles"), 0.8);
    let mut m = model(&bed, 4);
    // The scoop level at 5 cm depth, heading 180°, moved sideways (+y) by 4 cm and back, twice;
    // each pass pushes its +y side plate into the bed beside it.
    let at = |y: f64| pose(Vector3::new(0.45, y, -0.15), PI, 0.0, 0.0);
    let sweep = |from: f64, to: f64| -> Vec<Pose> {
        (0..=400)
            .map(|k| at(from + (to - from) * k as f64 / 400.0))
            .collect()
    };
    // Mid-body (the body lies behind the edge, toward +x at heading 180°), beside the +ŷ plate.
    let probe = Vector3::new(0.49, -0.06, -0.13);
    assert_eq!(m.density_at(&probe), Some(0.8), "intact before the first swing");
    // Heading 180°: the scoop's +ŷ points to world −y, so moving toward −y pushes the +ŷ plate.
    let first = run(&mut m, &sweep(0.0, -0.04));
    run(&mut m, &sweep(-0.04, 0.0));
    let second = run(&mut m, &sweep(0.0, -0.04));
    assert_eq!(m.density_at(&probe), Some(0.0), "the swing loosened it");
    let side_force = |out: &[(Vector6<f64>, WrenchParts)]| mean(out[100..].iter().map(|(_, p)| p.plates[1]));
    let (f1, f2) = (side_force(&first), side_force(&second));
    assert!(f1 > 0.5, "the first swing pushes into the bed: {f1} N");
    let excess = 1.0 + bed.model.dilatancy * 0.8;
    assert!(
        f2 < f1 / (0.8 * excess),
        "second swing {f2} N vs first {f1} N (dense/loose {excess})"
    );
}

/// The tool stops sinking on overburden: the floor of a level scoop in its own 5 cm kerf bears
/// on the bed beside the kerf — pressed down it meets RFT bearing of the overburden's depth —
/// where the kerf's own floor, cut to the edge, would offer none.
#[test]
fn the_tool_stops_sinking_on_overburden() {
    let bed = packed(stdlib("pebbles"), 0.5);
    let mut m = model(&bed, 5);
    let level = |x: f64, z: f64| pose(Vector3::new(x, 0.0, z), PI, 0.0, 0.0);
    // Cut a kerf: in at 5 cm depth from x = 0.62 and 12 cm along it.
    let cut: Vec<_> = (0..=1500)
        .map(|k| level(0.62 - 0.12 * k as f64 / 1500.0, -0.15))
        .collect();
    run(&mut m, &cut);
    // Then press straight down by 5 mm.
    let press: Vec<_> = (0..=250)
        .map(|k| level(0.50, -0.15 - 0.005 * k as f64 / 250.0))
        .collect();
    let out = run(&mut m, &press);
    let upward = out[200..]
        .iter()
        .map(|(_, p)| p.plates[2])
        .fold(f64::INFINITY, f64::min);
    // The floor (7 × 8 cm) with 5 cm of bed on three sides of it and the open kerf behind: the
    // overburden is about 3.75 cm; at least half of 5 cm of loose bed bears on it.
    let floor = scoop().width * scoop().length;
    let least = m.bed.zeta(0.0) * 0.025 * floor;
    assert!(
        upward > least,
        "pressed down, the floor bears {upward} N (at least {least} N)"
    );
}

/// In gravel the chains build under monotone drag and give way (saw-tooth), and a swivel that
/// turns the face past the buckling angle every half period collapses them: buckles happen,
/// and the mean chain force falls. The buckling angle is set to the prior's 20° (the paper's
/// swivel swings ±34°): the mechanism, not the fitted value, is under test.
#[test]
fn a_swivel_buckles_the_chains_in_gravel() {
    let drag = |modifiers: Modifiers| {
        let mut gravel = packed(stdlib("gravel"), 0.6);
        gravel.model.chains.buckling = 20f64.to_radians();
        let mut m = model(&gravel, 4);
        let (poses, phases) = pds(entry(), 0.07, 0.25, 0.04, modifiers);
        let out = run(&mut m, &poses[..=phases.scoop_start]);
        let chains = mean(
            out[phases.drag_start..]
                .iter()
                .map(|(_, p)| force_norm(&p.chains)),
        );
        (chains, m.counters())
    };
    let (monotone, plain) = drag(Modifiers::default());
    let (swivelled, swivel) = drag(paper_swivel());
    assert!(
        monotone > 2.0 && plain.chain_releases > 3,
        "{monotone} N, {plain:?}"
    );
    assert_eq!(plain.chain_buckles, 0, "a straight cut never turns its face");
    assert!(swivel.chain_buckles > 3, "{swivel:?}");
    assert!(swivelled < 0.7 * monotone, "{swivelled} vs {monotone}");
}

/// A loose bed has no chains: where the packing is zero there is no dense excess to carry.
#[test]
fn no_chains_in_a_loose_bed() {
    let mut m = model(&packed(stdlib("gravel"), 0.0), 5);
    let (poses, _) = pds(entry(), 0.07, 0.25, 0.04, Modifiers::default());
    assert!(
        run(&mut m, &poses)
            .iter()
            .all(|(_, p)| p.chains == Vector6::zeros())
    );
}

/// Arching (the literature's materials and constants): a 7 cm mouth in 3.5 cm gravel (D/d = 2)
/// clogs in most plain cuts before the scoop is full; in 5 mm pebbles (D/d = 14) the scoop fills; a swivel breaks the gravel's arches (the
/// mouth's walls turn past the buckling angle), they form again, and more gets in.
#[test]
fn gravel_arches_at_the_mouth_and_a_swivel_breaks_the_arches() {
    let cut = |terrain: &Terrain, modifiers: Modifiers, seed: u64| {
        let mut m = model(terrain, seed);
        let (poses, phases) = pds(entry(), 0.07, 0.25, 0.04, modifiers);
        run(&mut m, &poses[..=phases.scoop_start]);
        (m.held_volume(), m.counters().arches)
    };
    let capacity = held_capacity(&literature("pebbles").material);
    // Pebbles may arch while the cut is a few pebbles deep; the arches fail as it deepens.
    let (pebbles, _) = cut(&literature("pebbles"), Modifiers::default(), 6);
    assert!(pebbles > 0.99 * capacity, "{pebbles} of {capacity}");
    let gravel = literature("gravel");
    let (mut plain, mut swivelled, mut plain_arches, mut swivel_arches) = (0.0, 0.0, 0, 0);
    for seed in 0..6 {
        let (v, arches) = cut(&gravel, Modifiers::default(), seed);
        plain += v / 6.0;
        plain_arches += arches;
        let (v, arches) = cut(&gravel, paper_swivel(), seed);
        swivelled += v / 6.0;
        swivel_arches += arches;
    }
    assert!(
        plain_arches >= 4,
        "plain cuts in gravel clog: {plain_arches} arches in 6"
    );
    assert!(swivelled > 1.1 * plain, "swivel {swivelled} vs plain {plain}");
    assert!(
        swivel_arches > plain_arches,
        "the swivel breaks arches that form again: {swivel_arches} vs {plain_arches}"
    );
}

/// The buried stone is rock, not soil: edge samples inside it cut nothing, so the bed above the
/// stone's top is never lowered below it; the stone pushes the edge back out along its normal.
#[test]
fn edge_samples_inside_the_stone_cut_no_soil() {
    let stone = stdlib("rock_in_soil");
    let rock = stone.rock.expect("a stone");
    let mut m = model(&stone, 7);
    // Forced (kinematically) straight through the stone, 1 cm below its top.
    let level = |x: f64| {
        pose(
            Vector3::new(x, 0.0, rock.center.z + rock.radius - 0.01),
            PI,
            0.0,
            0.0,
        )
    };
    let through: Vec<_> = (0..=2500)
        .map(|k| level(0.50 - 0.25 * k as f64 / 2500.0))
        .collect();
    let out = run(&mut m, &through);
    let top = rock.center.z + rock.radius;
    let view = m.heightmap();
    let column = ((rock.center.x - view.origin[0]) / view.cell) as usize;
    let row = ((0.0 - view.origin[1]) / view.cell) as usize;
    let over_centre = view.heights[row * view.columns + column];
    assert!(
        over_centre >= top - 1e-9,
        "the bed over the stone is at {over_centre}, its top at {top}"
    );
    let pushed = out.iter().map(|(_, p)| p.obstacles[0]).fold(0.0, f64::max);
    assert!(pushed > 100.0, "the stone pushes the edge back: {pushed} N");
}

/// Lowering the level scoop onto the buried stone: no contact above its top, then an upward force along the outward normal that grows with penetration, and equals the contact's
/// stiffness (the tool's in series with the stone's bedding) times the deepest element's
/// penetration of the sphere.
#[test]
fn rock_contact_grows_with_penetration() {
    let stone = stdlib("rock_in_soil");
    let rock = stone.rock.expect("a stone");
    let mut m = model(&stone, 6);
    // Level, heading 180°: the floor spans x ∈ [tcp, tcp + 0.08]; centred over the stone.
    let at = |z: f64| pose(Vector3::new(0.34, 0.0, z), PI, 0.0, 0.0);
    let top = rock.center.z + rock.radius;
    let mut previous = at(top + 0.01);
    let mut last = 0.0;
    let bottom = top - 0.01;
    for k in 1..=40 {
        let z = top + 0.01 - 0.0005 * k as f64;
        let next = at(z);
        m.step(&previous, &next, DT);
        let contact = m.wrench_parts().obstacles;
        if z > top {
            assert_eq!(contact, Vector6::zeros(), "z {z}");
        } else if contact[2] > 0.0 {
            assert!(contact[2] >= last, "z {z}: {contact}");
            assert!(contact[2] > 5.0 * contact[0].abs().max(contact[1].abs()));
            last = contact[2];
        }
        previous = next;
    }
    // The floor's elements touch the sphere symmetrically: the push is k × the deepest
    // penetration, along their common vertical normal component.
    let (deepest, upward) = m
        .plates
        .elements
        .iter()
        .filter(|e| e.plate.is_steel())
        .map(|e| {
            let offset = (at(bottom) * nalgebra::Point3::from(e.position)).coords - rock.center;
            (rock.radius - offset.norm(), offset.z / offset.norm())
        })
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    let series = 1.0 / (1.0 / rock.stiffness + 1.0 / rock.bedding);
    let expected = series * deepest * upward;
    assert!(deepest > 0.0, "the floor reaches into the stone");
    assert!(
        (last - expected).abs() < 0.02 * expected,
        "{last} N vs {expected}"
    );
}

/// Rolling a full scoop 90° in the air spills most of it back onto the bed.
#[test]
fn rolling_a_full_scoop_spills_most() {
    let mut m = model(&terrain(sand()), 7);
    let (poses, _) = pds(entry(), 0.07, 0.25, 0.04, Modifiers::default());
    run(&mut m, &poses);
    let full = m.held_volume();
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

/// Mulch fibres drag a share of the load back out as the scoop leaves the bed, pulling the tool
/// back toward the exit point while the tether pays out.
#[test]
fn mulch_pullback_reduces_the_held_volume_on_lift() {
    let held = |fibres: bool| {
        let mut mulch = stdlib("mulch");
        if !fibres {
            mulch.material.fibres = None;
        }
        let mut m = model(&mulch, 8);
        let (poses, _) = pds(entry(), 0.07, 0.25, 0.04, Modifiers::default());
        let out = run(&mut m, &poses);
        let tether = out.iter().map(|(_, p)| force_norm(&p.fibres)).fold(0.0, f64::max);
        (m.held_volume(), tether)
    };
    let ((tangled, tether), (loose, no_tether)) = (held(true), held(false));
    assert!(tangled < 0.9 * loose, "{tangled} vs {loose}");
    assert!(tether > 0.0 && no_tether == 0.0);
}

/// Same seed, bit-identical wrenches; another seed, another trial.
#[test]
fn trials_are_deterministic_per_seed() {
    let (poses, _) = pds(entry(), 0.07, 0.25, 0.04, paper_swivel());
    let trial = |seed| {
        let mut m = model(&stdlib("gravel"), seed);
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

/// The bed's packing is drawn per trial around the model's mean with its scatter.
#[test]
fn packing_scatters_from_trial_to_trial() {
    let pebbles = stdlib("pebbles");
    let draws: Vec<f64> = (0..400).map(|seed| model(&pebbles, seed).packing()).collect();
    let mean = draws.iter().sum::<f64>() / draws.len() as f64;
    let sd = (draws.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / draws.len() as f64).sqrt();
    assert!((mean - pebbles.model.packing).abs() < 0.03, "{mean}");
    assert!((sd - pebbles.model.packing_scatter).abs() < 0.03, "{sd}");
    assert!(draws.iter().all(|d| (0.0..=1.0).contains(d)));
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

/// `stdlib/terrains.dig` defines the model and every terrain the library names, and each one
/// reads cleanly.
#[test]
fn stdlib_terrains_read() {
    for name in [
        "pebbles",
        "gravel",
        "slate",
        "mulch",
        "soil",
        "rock_in_soil",
        "slope_in_gravel",
    ] {
        let terrain = stdlib(name);
        assert_eq!(terrain.model, granular(), "{name} uses the shared model");
    }
}

/// A steady drag at constant depth and speed gives a smooth force, also when the arm's position
/// wobbles from tick to tick by its repeatability (±30 µm, a UR5e's rated ±0.03 mm): the bed
/// fails under the edge's path, so one tick's wobble changes the force by no more than a few
/// per cent of itself.
#[test]
fn steady_drag_gives_a_smooth_force() {
    let (mut poses, phases) = pds(entry(), 0.05, 0.15, 0.04, Modifiers::default());
    let mut rng = fastrand::Rng::with_seed(11);
    let repeatability = 30e-6;
    for p in &mut poses[phases.drag_start + 1..=phases.scoop_start] {
        p.translation.vector.x += repeatability * (2.0 * rng.f64() - 1.0);
        p.translation.vector.z += repeatability * (2.0 * rng.f64() - 1.0);
    }
    let mut m = model(&packed(terrain(sand()), 0.0), 5);
    let out = run(&mut m, &poses[..=phases.scoop_start]);
    let settled = phases.drag_start + (0.02 / (0.04 * DT)) as usize;
    let mean_force = mean(out[settled..].iter().map(|(w, _)| force_norm(w)));
    let worst = out[settled..]
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).fixed_rows::<3>(0).norm())
        .fold(0.0, f64::max);
    assert!(mean_force > 1.0, "the drag cuts: {mean_force} N");
    assert!(
        worst < 0.05 * mean_force,
        "a tick changed the force by {worst} N of {mean_force} N"
    );
}

/// The closed loop at 500 Hz: a medium that keeps every tick's raw terrain force.
struct Logged {
    model: TerrainModel,
    forces: Vec<Vector3<f64>>,
}

impl crate::backend::sim::Medium for Logged {
    fn step(&mut self, from: &Pose, to: &Pose, dt: f64) -> Vector6<f64> {
        let w = self.model.step(from, to, dt);
        self.forces.push(w.fixed_rows::<3>(0).into_owned());
        w
    }
    fn held_volume(&self) -> f64 {
        self.model.held_volume()
    }
}

/// Numerics do not decide outcomes: in the closed loop (controller, arm and terrain at 500 Hz)
/// the raw terrain force seldom zig-zags. Over the four ablation routines on every material,
/// fewer than 1 % of ticks carry a period-2 jump — the force changing by more than 5 N and
/// changing back by more than 5 N on the next tick — the signature of a resistance switching
/// on the tick's velocity instead of the tool's path.
#[test]
fn period_two_force_jumps_are_under_one_percent_of_ticks() {
    use crate::backend::sim::SimBackend;
    use crate::control::Control;
    use std::sync::atomic::AtomicBool;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/paper/ablation.dig");
    let mut ws = crate::check::scope::Workspace::new();
    let checked = crate::pipeline::check_file(&mut ws, &path).expect("read ablation.dig");
    let (mut ticks, mut zigzags) = (0usize, 0usize);
    for routine in &checked.routines {
        let planned = crate::pipeline::compile_and_preflight(routine, &crate::robot::preflight::HOME)
            .expect("preflight");
        for name in ["pebbles", "gravel", "slate", "mulch", "soil"] {
            let medium = Logged {
                model: TerrainModel::new(&stdlib(name), &routine.cell, &routine.tool, 0).expect("terrain"),
                forces: Vec::new(),
            };
            let mut backend = SimBackend::new(&routine.tool, &routine.cell, medium);
            let control = Control::new(&routine.controller, &routine.cell);
            crate::run::run(&mut backend, &planned, &control, None, &AtomicBool::new(false));
            let f = &backend.medium.forces;
            let mut here = 0;
            for k in 1..f.len().saturating_sub(1) {
                let (before, after) = (f[k] - f[k - 1], f[k + 1] - f[k]);
                if before.norm() > 5.0 && after.norm() > 5.0 && before.dot(&after) < 0.0 {
                    here += 1;
                }
            }
            assert!(
                here * 100 < f.len().max(1),
                "{} on {name}: {here} of {} ticks",
                routine.name,
                f.len()
            );
            ticks += f.len();
            zigzags += here;
        }
    }
    assert!(ticks > 100_000, "{ticks} ticks");
    assert!(zigzags * 100 < ticks, "{zigzags} period-2 jumps in {ticks} ticks");
}

/// Spilled material lands where it spilled: a spill on one spot gathers until a batch, then
/// rises the bed around that spot (and only there), and what landed is counted as returned.
#[test]
fn a_spill_lands_on_the_bed_where_it_spilled() {
    let mut model = model(&terrain(sand()), 0);
    let at = Vector3::new(0.45, 0.05, 0.0);
    let far = Vector3::new(0.30, -0.10, 0.0);
    let before = |m: &TerrainModel, p: &Vector3<f64>| m.map.height_at(p.x, p.y).expect("in the box");
    let (at_before, far_before) = (before(&model, &at), before(&model, &far));
    model.put_back(at, 0.5 * FALLING_BATCH);
    assert_eq!(before(&model, &at), at_before, "half a batch waits to land");
    model.put_back(at, 0.5 * FALLING_BATCH);
    assert!(before(&model, &at) > at_before, "a batch lands on its spot");
    assert_eq!(before(&model, &far), far_before, "and nowhere far from it");
    assert!(
        (model.returned - FALLING_BATCH).abs() < 1e-15,
        "{}",
        model.returned
    );
}
