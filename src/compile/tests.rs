//! Whole-trajectory promises of the compiler: each test states the promise it
//! checks; `invariants` holds the ones every routine must keep, shared with the property test.

use super::test_routines::{paper_routine, stdlib_paper_routine, with_dive, with_swivel, with_twist};
use super::*;
use crate::geometry::{rotation_ypr, tool_x};
use crate::routine::{Drag, Routine};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// Relative slack on acceleration and rate bounds (discretisation of the dive's bend limits).
const SLACK: f64 = 1e-3;

fn position(sample: &Sample) -> Vector3<f64> {
    sample.pose.translation.vector
}

/// Pitch from the pose: x̂_z = −sin(pitch) whatever the yaw and roll.
fn pitch(sample: &Sample) -> f64 {
    (-tool_x(&sample.pose).z).clamp(-1.0, 1.0).asin()
}

/// (yaw, pitch, roll) of a pose; valid away from pitch ±π/2.
fn euler(sample: &Sample) -> (f64, f64, f64) {
    let (roll, pitch, yaw) = sample.pose.rotation.euler_angles();
    (yaw, pitch, roll)
}

/// An angle difference wrapped to (−π, π].
fn wrapped(angle: f64) -> f64 {
    let a = angle.rem_euclid(2.0 * PI);
    if a > PI { a - 2.0 * PI } else { a }
}

fn is_translation(phase: Phase) -> bool {
    matches!(phase, Phase::Penetrate | Phase::Drag)
}

fn sine(oscillation: Option<crate::routine::Oscillation>, t: f64) -> f64 {
    oscillation.map_or(0.0, |o| o.amplitude * (o.omega * t).sin())
}

/// Every promise a trajectory of `routine` (no extra modifiers) keeps.
fn invariants(routine: &Routine, trajectory: &Trajectory) -> Result<(), String> {
    let samples = &trajectory.samples;
    let points = entry_points(routine);
    let phases = trajectory.phases;
    let heading = routine.start.heading;
    let accel = routine.cell.linear_accel;
    let p = routine.start.entry;
    let check = |ok: bool, what: String| if ok { Ok(()) } else { Err(what) };

    // Samples exactly DT apart from t = 0; arc length from 0, monotone.
    for (k, sample) in samples.iter().enumerate() {
        check(
            sample.t == k as f64 * DT,
            format!("sample {k} at t = {}", sample.t),
        )?;
    }
    check(
        trajectory.arc_length.len() == samples.len(),
        "arc length per sample".into(),
    )?;
    check(trajectory.arc_length[0] == 0.0, "arc length starts at 0".into())?;
    check(
        trajectory.arc_length.windows(2).all(|w| w[1] >= w[0]),
        "arc length monotone".into(),
    )?;

    // Starts at p with yaw θ_base, pitch π − α, roll 0.
    let first = &samples[0];
    check(position(first) == p, format!("starts at {:?}", position(first)))?;
    let start = rotation_ypr(heading, PI - routine.penetrate.attack, 0.0);
    check(
        first.pose.rotation.angle_to(&start) < 1e-12,
        "start attitude".into(),
    )?;

    // Phase order and boundaries on the sample grid.
    let order = |phase: Phase| Phase::ALL.iter().position(|&p| p == phase).unwrap_or(0);
    check(
        samples.windows(2).all(|w| order(w[0].phase) <= order(w[1].phase)),
        "phase order".into(),
    )?;
    for sample in samples {
        let expected = if sample.t < phases.t1 {
            Phase::Penetrate
        } else if sample.t < phases.t2 {
            Phase::Drag
        } else if sample.t < phases.t3 {
            Phase::Scoop
        } else {
            Phase::Lift
        };
        check(
            sample.phase == expected,
            format!("phase at {}: {}", sample.t, sample.phase),
        )?;
    }
    check(
        phases.t0 == 0.0 && phases.t_end == samples[samples.len() - 1].t,
        "t0, t_end".into(),
    )?;
    check(
        phases.t1 > 0.0 && phases.t1 <= phases.t2 && phases.t2 <= phases.t3,
        "t1 ≤ t2 ≤ t3".into(),
    )?;
    check(phases.t3 < phases.t_end, "lift has samples".into())?;
    let has_drag = routine.drag.is_some_and(|d| d.length > 0.0);
    check(
        has_drag == (phases.t1 < phases.t2),
        "drag phase iff a drag".into(),
    )?;

    // Never deeper than d during penetrate and drag; the drag ends at p_de.
    let k2 = (phases.t2 / DT).round() as usize;
    for sample in samples.iter().filter(|s| is_translation(s.phase)) {
        let z = position(sample).z;
        check(
            z >= p.z - routine.penetrate.depth - 1e-12,
            format!("depth {z} at {}", sample.t),
        )?;
    }
    let at_t2 = position(&samples[k2]);
    check(
        (at_t2 - points.p_de).norm() < 1e-12,
        format!("drag ends at {at_t2:?}, not p_de"),
    )?;

    // Swivel and twist are A·sin(ω t) on every sample of [t0, t2].
    for sample in samples.iter().take(k2 + 1) {
        let (yaw, _, roll) = euler(sample);
        let swivel = sine(routine.swivel, sample.t);
        let twist = sine(routine.twist, sample.t);
        check(
            wrapped(yaw - heading - swivel).abs() < 1e-9,
            format!("yaw at {}", sample.t),
        )?;
        check(
            wrapped(roll - twist).abs() < 1e-9,
            format!("roll at {}", sample.t),
        )?;
    }

    // Velocity continuous, acceleration bounded, on the translations (second differences).
    let bound = accel * (1.0 + SLACK) + 1e-9;
    for (k, w) in samples.windows(3).enumerate() {
        let translating =
            w.iter().all(|s| is_translation(s.phase)) || w.iter().all(|s| s.phase == Phase::Lift);
        if translating {
            let second = (position(&w[2]) - 2.0 * position(&w[1]) + position(&w[0])) / (DT * DT);
            check(
                second.norm() <= bound,
                format!("accel {} at sample {}", second.norm(), k + 1),
            )?;
        }
    }

    // Scoop: the pivot stays put, no Euler angle faster than `rate`, angular accel bounded.
    let pivot = |s: &Sample| position(s) + s.pose.rotation * routine.tool.pivot;
    let k3 = (phases.t3 / DT).round() as usize;
    let scoop = &samples[k2..=k3];
    for sample in scoop {
        check(
            (pivot(sample) - pivot(&scoop[0])).norm() < 1e-12,
            format!("pivot moves at {}", sample.t),
        )?;
    }
    let rate = routine.scoop.rate * (1.0 + 1e-9) + 1e-12;
    let angular_bound = routine.cell.angular_accel * (1.0 + 1e-6) + 1e-6;
    let rates: Vec<[f64; 3]> = scoop
        .windows(2)
        .map(|w| {
            let (a, b) = (euler(&w[0]), euler(&w[1]));
            [wrapped(b.0 - a.0) / DT, (b.1 - a.1) / DT, wrapped(b.2 - a.2) / DT]
        })
        .collect();
    for (j, r) in rates.iter().enumerate() {
        check(
            r.iter().all(|r| r.abs() <= rate),
            format!("scoop rate {r:?} at {j}"),
        )?;
    }
    for (j, w) in rates.windows(2).enumerate() {
        let ok = (0..3).all(|i| ((w[1][i] - w[0][i]) / DT).abs() <= angular_bound);
        check(ok, format!("scoop angular accel at {j}"))?;
    }

    // Ends h above p at yaw θ_base, pitch −β, roll 0.
    let last = &samples[samples.len() - 1];
    let end_z = position(last).z;
    check(
        (end_z - (p.z + routine.scoop.lift)).abs() < 1e-12,
        format!("ends at z = {end_z}"),
    )?;
    let closed = rotation_ypr(heading, -routine.scoop.close, 0.0);
    check(
        last.pose.rotation.angle_to(&closed) < 1e-12,
        "end attitude".into(),
    )?;

    let curve = routine.dive.map_or(0.0, |d| d.curve);
    if curve > 0.0 && has_drag {
        dive_invariants(routine, trajectory)
    } else {
        pds_invariants(routine, trajectory)
    }
}

/// Plain PDS: pitch π − α throughout, a sample exactly at p_ds and at rest there.
fn pds_invariants(routine: &Routine, trajectory: &Trajectory) -> Result<(), String> {
    let samples = &trajectory.samples;
    let points = entry_points(routine);
    let k1 = (trajectory.phases.t1 / DT).round() as usize;
    let at_corner = position(&samples[k1]);
    if at_corner != points.p_ds {
        return Err(format!("sample at t1 is {at_corner:?}, not p_ds"));
    }
    // At rest: the neighbours are within ½ a DT² of the corner.
    let rest = 0.5 * routine.cell.linear_accel * DT * DT * (1.0 + 1e-6);
    for neighbour in [k1 - 1, k1 + 1] {
        let gap = (position(&samples[neighbour]) - at_corner).norm();
        if neighbour < samples.len() && is_translation(samples[neighbour].phase) && gap > rest {
            return Err(format!("not at rest at p_ds: {gap}"));
        }
    }
    let attack_pitch = PI - routine.penetrate.attack;
    for sample in samples.iter().filter(|s| is_translation(s.phase)) {
        if (pitch(sample) - attack_pitch).abs() > 1e-9 {
            return Err(format!("pitch {} at {}", pitch(sample), sample.t));
        }
    }
    Ok(())
}

/// Dive: pitch along the tangent (between the chords to the neighbouring samples), turning no
/// faster than the cell's rate, and no corner: on a convex path each chord's direction lies
/// between the tangents at its ends, so consecutive chords differ by at most two periods of
/// pitch turning, 2·rate·DT (a PDS corner would be π − α).
fn dive_invariants(routine: &Routine, trajectory: &Trajectory) -> Result<(), String> {
    let samples = &trajectory.samples;
    let rate = routine.cell.max_rate;
    for w in samples
        .windows(2)
        .filter(|w| w.iter().all(|s| is_translation(s.phase)))
    {
        let pitch_rate = (pitch(&w[1]) - pitch(&w[0])).abs() / DT;
        if pitch_rate > rate * (1.0 + SLACK) {
            return Err(format!("pitch rate {pitch_rate} rad/s at {}", w[1].t));
        }
    }
    let turn_bound = 2.0 * rate * DT * (1.0 + SLACK);
    for (k, w) in samples.windows(3).enumerate() {
        if !w.iter().all(|s| is_translation(s.phase)) {
            continue;
        }
        let (before, after) = (
            position(&w[1]) - position(&w[0]),
            position(&w[2]) - position(&w[1]),
        );
        if before.norm() < 1e-9 || after.norm() < 1e-9 {
            continue;
        }
        let turn = before.angle(&after);
        if turn > turn_bound {
            return Err(format!("corner of {turn} rad at sample {}", k + 1));
        }
        // The path is convex, so the tangent at the middle sample lies between the chords
        // to its neighbours.
        let chord_pitch = |d: Vector3<f64>| -d.z.atan2(d.x.hypot(d.y));
        let (low, high) = (
            chord_pitch(before).min(chord_pitch(after)),
            chord_pitch(before).max(chord_pitch(after)),
        );
        let middle = pitch(&w[1]);
        if middle < low - 1e-9 || middle > high + 1e-9 {
            return Err(format!(
                "pitch {middle} outside the chords' [{low}, {high}] at sample {}",
                k + 1
            ));
        }
    }
    Ok(())
}

/// The paper routine, with the shipped scoop and cell, keeps every invariant, in about
/// 7 + 6.4 + 2.5 + 2 s.
#[test]
fn paper_routine_keeps_every_invariant() {
    let routine = stdlib_paper_routine();
    let trajectory = compile(&routine).unwrap();
    invariants(&routine, &trajectory).unwrap();
    assert_eq!(trajectory.routine, "paper");
    assert_eq!(trajectory.tool, routine.tool);
    assert!(
        trajectory.len() > 7000 && trajectory.len() < 10_000,
        "{}",
        trajectory.len()
    );
    // Penetration 0.14 m at 2 cm/s: 0.14/0.02 + 0.02/0.25 = 7.08 s.
    assert!((trajectory.phases.t1 - 7.08).abs() < DT + 1e-12);
}

/// With swivel, twist and a dive, every invariant still holds.
#[test]
fn primitives_keep_every_invariant() {
    for curve in [0.0, 1e-6, 0.01, 0.5, 1.0] {
        let routine = with_dive(
            with_twist(
                with_swivel(stdlib_paper_routine(), 3.0 * PI / 16.0, PI),
                PI / 12.0,
                2.0 * PI,
            ),
            curve,
        );
        let trajectory = compile(&routine).unwrap();
        invariants(&routine, &trajectory).unwrap_or_else(|e| panic!("curve {curve}: {e}"));
    }
}

/// `dive: off`, `curve: 0`, and a dive without a drag are plain PDS, sample for sample.
#[test]
fn zero_dive_is_pds_sample_for_sample() {
    let pds = compile(&paper_routine()).unwrap();
    assert_eq!(compile(&with_dive(paper_routine(), 0.0)).unwrap(), pds);
    let mut no_drag = paper_routine();
    no_drag.drag = None;
    let mut no_drag_dive = with_dive(paper_routine(), 0.7);
    no_drag_dive.drag = Some(Drag {
        length: 0.0,
        speed: 0.04,
    });
    assert_eq!(
        compile(&no_drag).unwrap().samples,
        compile(&no_drag_dive).unwrap().samples
    );
}

/// A dive starts at the PDS attitude, reaches the drag level with pitch 0, ends at p_de.
#[test]
fn dive_blends_into_a_level_drag() {
    let routine = with_dive(paper_routine(), 0.5);
    let trajectory = compile(&routine).unwrap();
    let k2 = (trajectory.phases.t2 / DT).round() as usize;
    assert!(pitch(&trajectory.samples[k2]).abs() < 1e-12);
    assert!((pitch(&trajectory.samples[0]) - PI / 6.0).abs() < 1e-12);
    // The penetrate share of the path: 0.14 / 0.39 of its length.
    let k1 = (trajectory.phases.t1 / DT).round() as usize;
    let travelled = trajectory.arc_length[k1] / trajectory.arc_length[k2];
    assert!((travelled - 0.14 / 0.39).abs() < 1e-3, "{travelled}");
}

/// The rotation alone lifting the edge to h or above is an error naming both heights.
#[test]
fn rotation_above_the_lift_height_is_an_error() {
    let mut routine = paper_routine();
    routine.scoop.lift = 0.04;
    let error = compile(&routine).unwrap_err();
    assert!(matches!(error, CompileError::RotationAboveLift { .. }));
    assert_eq!(
        error.to_string(),
        "the scoop rotation alone lifts the edge to 0.050 m above the entry point, at or above the \
         lift height `h` = 0.040 m"
    );
    assert!(error.hint().is_some_and(|h| h.contains("pivot")));
}

/// The limits the language allows — a drag of length 0 (`length: >= 0`) and a scoop that does
/// not turn (`close: 0 deg`) — compile to finite poses: a motion of length zero is complete at
/// its start, never 0/0.
#[test]
fn a_zero_drag_and_a_zero_turn_compile_to_finite_poses() {
    let mut routine = paper_routine();
    routine.drag = Some(Drag {
        length: 0.0,
        speed: 0.04,
    });
    routine.scoop.close = 0.0;
    let trajectory = compile(&routine).expect("a zero drag and no turn compile");
    for sample in &trajectory.samples {
        let pose = &sample.pose;
        assert!(
            pose.translation.vector.iter().all(|v| v.is_finite())
                && pose.rotation.coords.iter().all(|v| v.is_finite()),
            "a non-finite pose at t = {} s",
            sample.t
        );
    }
    invariants(&routine, &trajectory).unwrap();
}

/// A dive ten times the paper's speed (0.3 m/s asked): its acceleration stays within the cell's
/// limit and its pitch turns no faster than the cell's rate, and it stays below 0.27 m/s (as the
/// same path without the bend does, 0.250 m/s, by the acceleration limit alone: whether the
/// bend's own v²κ and v·κ limits bind here is not shown by this test).
#[test]
fn a_fast_dive_keeps_the_acceleration_and_rate_limits() {
    let mut routine = with_dive(paper_routine(), 0.2);
    routine.penetrate.speed = 0.3;
    routine.drag = Some(Drag {
        length: 0.25,
        speed: 0.3,
    });
    let trajectory = compile(&routine).expect("compiles");
    invariants(&routine, &trajectory).unwrap();
    dive_invariants(&routine, &trajectory).unwrap();
    let peak = trajectory
        .samples
        .windows(2)
        .filter(|w| w.iter().all(|s| is_translation(s.phase)))
        .map(|w| (position(&w[1]) - position(&w[0])).norm() / DT)
        .fold(0.0, f64::max);
    assert!(peak < 0.9 * 0.3, "peak {peak} m/s");
}

/// Nonsense the checker should have caught is an error, never a panic or a hang.
#[test]
fn degenerate_routines_are_errors() {
    let mut slow = paper_routine();
    slow.penetrate.speed = 1e-7;
    assert!(matches!(compile(&slow), Err(CompileError::TooLong { .. })));
    let mut stuck = paper_routine();
    stuck.cell.linear_accel = 0.0;
    assert!(compile(&stuck).is_err());
    let mut nan = with_dive(paper_routine(), 0.5);
    nan.drag = Some(Drag {
        length: f64::NAN,
        speed: 0.04,
    });
    assert!(compile(&nan).is_err());
    let mut slow_dive = with_dive(paper_routine(), 0.5);
    slow_dive.penetrate.speed = 1e-9;
    assert!(compile(&slow_dive).is_err());
    let mut flat = paper_routine();
    flat.penetrate.attack = PI;
    assert!(compile(&flat).is_err());
    let mut nearly_flat = with_dive(paper_routine(), 0.5);
    nearly_flat.penetrate.attack = PI - 1e-12;
    assert!(matches!(compile(&nearly_flat), Err(CompileError::TooLong { .. })));
    // A curve below what f64 can resolve is an error or a trajectory, never a panic.
    for curve in [1e-300, 1e-14, 1e-9, 1e-6] {
        match compile(&with_dive(paper_routine(), curve)) {
            Ok(trajectory) => invariants(&with_dive(paper_routine(), curve), &trajectory).unwrap(),
            Err(error) => assert!(matches!(error, CompileError::DiveTooSharp { .. }), "{error}"),
        }
    }
}

/// A rotation with nothing to turn (dive levels the scoop, β = 0) has no scoop samples.
#[test]
fn nothing_to_rotate() {
    let mut routine = with_dive(paper_routine(), 1.0);
    routine.scoop.close = 0.0;
    let trajectory = compile(&routine).unwrap();
    assert_eq!(trajectory.phases.t2, trajectory.phases.t3);
    invariants(&routine, &trajectory).unwrap();
}

/// A yaw and pitch offset plus a scoop-frame translation, constant over time.
struct Nudge;

impl Modifier for Nudge {
    fn offset(&self, _time_since_start: f64, _context: &ModifierContext) -> Offset {
        Offset {
            yaw: 0.1,
            pitch: 0.05,
            roll: 0.0,
            translation: Vector3::new(0.0, 0.0, 0.01),
        }
    }
    fn name(&self) -> &str {
        "nudge"
    }
}

/// Extra modifiers add to the Euler angles, translate by R·t, and unwind over the scoop.
#[test]
fn extra_modifiers_add_on_top_and_unwind() {
    let routine = paper_routine();
    let trajectory = compile_with(&routine, &[&Nudge]).unwrap();
    let rotation = rotation_ypr(PI + 0.1, PI / 6.0 + 0.05, 0.0);
    let first = &trajectory.samples[0];
    assert!(first.pose.rotation.angle_to(&rotation) < 1e-12);
    assert!(
        (position(first) - (routine.start.entry + rotation * Vector3::new(0.0, 0.0, 0.01))).norm() < 1e-15
    );
    let last = &trajectory.samples[trajectory.len() - 1];
    assert!(last.pose.rotation.angle_to(&rotation_ypr(PI, -PI / 6.0, 0.0)) < 1e-12);
    assert!((position(last).z - (routine.start.entry.z + 0.10)).abs() < 1e-12);
    // The rotation starts where the drag ended, the translation still applied: no 2 cm jump.
    let k2 = (trajectory.phases.t2 / DT).round() as usize;
    let step = position(&trajectory.samples[k2 + 1]) - position(&trajectory.samples[k2]);
    assert!(
        step.norm() < 1e-3,
        "the edge jumps {} m into the scoop",
        step.norm()
    );
    // The scoop rotation is timed by the largest change, pitch 30° + 0.05 + 30°.
    let rotation_time = trajectory.phases.t3 - trajectory.phases.t2;
    let plain = compile(&routine).unwrap();
    assert!(rotation_time > plain.phases.t3 - plain.phases.t2);
}

/// A modifier returning NaN is an error naming it.
#[test]
fn non_finite_offsets_are_errors() {
    struct Broken;
    impl Modifier for Broken {
        fn offset(&self, time: f64, _context: &ModifierContext) -> Offset {
            if time > 1.0 {
                Offset::yaw(f64::NAN)
            } else {
                Offset::ZERO
            }
        }
        fn name(&self) -> &str {
            "broken"
        }
    }
    let error = compile_with(&paper_routine(), &[&Broken]).unwrap_err();
    assert!(
        error
            .to_string()
            .starts_with("modifier `broken` returned a non-finite offset")
    );
}

/// Swivel offsets are asked with the phase of the sample; t1 and t2 are known to modifiers.
#[test]
fn modifiers_see_the_phase_times() {
    use std::cell::RefCell;
    struct Spy(RefCell<Vec<(f64, ModifierContext)>>);
    impl Modifier for Spy {
        fn offset(&self, time: f64, context: &ModifierContext) -> Offset {
            self.0.borrow_mut().push((time, *context));
            Offset::ZERO
        }
        fn name(&self) -> &str {
            "spy"
        }
    }
    let spy = Spy(RefCell::new(Vec::new()));
    let trajectory = compile_with(&paper_routine(), &[&spy]).unwrap();
    let calls = spy.0.into_inner();
    let phases = trajectory.phases;
    assert!(calls.iter().all(|(_, c)| c.t1 == phases.t1 && c.t2 == phases.t2));
    assert!(
        calls
            .iter()
            .all(|(t, c)| (*t < phases.t1) == (c.phase == Phase::Penetrate))
    );
    assert!(calls.iter().all(|(t, _)| *t <= phases.t2));
    // Asked once per sample of [t0, t2] (t2 itself once).
    assert_eq!(calls.len(), (phases.t2 / DT).round() as usize + 1);

    // Without a drag, t2 = t1 ends the penetration: the sample there is asked as `Penetrate`.
    let mut no_drag = paper_routine();
    no_drag.drag = Some(Drag {
        length: 0.0,
        speed: 0.04,
    });
    let spy = Spy(RefCell::new(Vec::new()));
    let trajectory = compile_with(&no_drag, &[&spy]).unwrap();
    assert_eq!(trajectory.phases.t1, trajectory.phases.t2);
    let calls = spy.0.into_inner();
    assert_eq!(calls.len(), (trajectory.phases.t2 / DT).round() as usize + 1);
    assert!(
        calls.iter().all(|(_, c)| c.phase == Phase::Penetrate),
        "{calls:?}"
    );
}

/// A routine may last [`MAX_DURATION`] in all, t_end = 600 s (300,000 periods, 300,001 samples),
/// and not one period more: the refusal names the whole routine and the duration it would have.
#[test]
fn a_routine_may_last_exactly_the_longest_duration_and_not_a_period_more() {
    let routine_with_drag = |length: f64| {
        let mut routine = paper_routine();
        routine.drag = Some(Drag { length, speed: 0.001 });
        routine
    };
    let end_periods = |length: f64| match compile(&routine_with_drag(length)) {
        Ok(trajectory) => {
            assert_eq!(
                trajectory.samples.len() as f64,
                (trajectory.phases.t_end / DT).round() + 1.0
            );
            Ok((trajectory.phases.t_end / DT).round() as usize)
        }
        Err(CompileError::TooLong { motion, duration }) => {
            assert_eq!(motion, "routine");
            Err((duration / DT).round() as usize)
        }
        Err(other) => panic!("{other}"),
    };
    // The rest of the routine lasts t_end − L/v: a drag that brings t_end to 600 s, then lengths
    // around it half a period of drag apart.
    let short = 0.5;
    let rest = end_periods(short).expect("a short routine compiles") as f64 * DT - short / 0.001;
    let aimed = (MAX_DURATION - rest) * 0.001;
    let mut accepted = Vec::new();
    let mut refused = Vec::new();
    for step in -10..=10 {
        match end_periods(aimed + step as f64 * 0.5 * DT * 0.001) {
            Ok(periods) => accepted.push(periods),
            Err(periods) => refused.push(periods),
        }
    }
    let longest = (MAX_DURATION / DT).round() as usize;
    assert_eq!(accepted.iter().max(), Some(&longest), "accepted {accepted:?}");
    assert!(accepted.contains(&(longest - 1)), "accepted {accepted:?}");
    assert_eq!(refused.iter().min(), Some(&(longest + 1)), "refused {refused:?}");
}

fn any_routine() -> impl Strategy<Value = Routine> {
    (
        (
            95.0f64..175.0,
            0.01f64..0.15,
            0.0f64..0.4,
            prop_oneof![Just(0.0), Just(1.0), 0.0f64..1.0],
        ),
        (
            0.0f64..FRAC_PI_2 - 1e-3,
            0.0f64..4.0 * PI,
            0.0f64..FRAC_PI_2 - 1e-3,
            0.0f64..4.0 * PI,
        ),
        (-2.0 * PI..2.0 * PI, 0.005f64..0.05, 0.01f64..0.08, any::<bool>()),
    )
        .prop_map(
            |(
                (attack, depth, drag, curve),
                (swivel, swivel_omega, twist, twist_omega),
                (heading, pen_speed, drag_speed, has_drag),
            )| {
                let mut routine = with_dive(
                    with_twist(
                        with_swivel(stdlib_paper_routine(), swivel, swivel_omega),
                        twist,
                        twist_omega,
                    ),
                    curve,
                );
                routine.start.heading = heading;
                routine.penetrate.attack = attack.to_radians();
                routine.penetrate.depth = depth;
                routine.penetrate.speed = pen_speed;
                routine.drag = has_drag.then_some(Drag {
                    length: drag,
                    speed: drag_speed,
                });
                routine
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Random valid routines compile without panicking and keep every invariant (or report
    /// that the rotation alone reaches the lift height, or a bend below f64 resolution).
    #[test]
    fn random_routines_keep_every_invariant(routine in any_routine()) {
        match compile(&routine) {
            Ok(trajectory) => {
                if let Err(e) = invariants(&routine, &trajectory) {
                    prop_assert!(false, "{e}");
                }
            }
            Err(CompileError::RotationAboveLift { .. } | CompileError::DiveTooSharp { .. }) => {}
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}
