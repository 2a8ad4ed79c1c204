//! Trajectory contracts checked end to end, from `.dig` source through the checker and the
//! compiler: frequencies in Hz mean cycles per second (ω = 2πf), the paper routine starts at p
//! with the penetration attitude and ends h above p with the closing pitch, samples are exactly
//! 2 ms apart, and every routine of the library keeps the phase order.

use crate::support;

use shovel::geometry::rotation_ypr;
use shovel::trajectory::{DT, Phase};
use std::f64::consts::PI;

fn routine_from(text: &str, name: &str) -> shovel::routine::Routine {
    let (ws, routines, diagnostics) = support::check_text(name, text);
    assert!(
        diagnostics.is_empty(),
        "{}",
        shovel::cli::render::render_text(&ws.sources, &diagnostics, false)
    );
    routines.into_iter().find(|r| r.name == name).expect("routine")
}

const BASE: &str = "routine base {
    start     { at: (0.62 m, 0 m, -0.10 m), heading: 180 deg },
    penetrate { attack: 150 deg, depth: 7 cm },
    drag      { length: 25 cm },
    scoop     { close: 30 deg, lift: 10 cm },
}
";

#[test]
fn half_a_hertz_is_pi_radians_per_second_sample_for_sample() {
    let hz = format!(
        "{BASE}routine hz = base {{ swivel: {{ amplitude: pi/16 rad, frequency: 0.5 Hz }}, twist: {{ amplitude: 5 deg, frequency: 1 Hz }} }};"
    );
    let rad = format!(
        "{BASE}routine rad = base {{ swivel: {{ amplitude: pi/16 rad, frequency: pi rad/s }}, twist: {{ amplitude: 5 deg, frequency: 2*pi rad/s }} }};"
    );
    let a = shovel::compile::compile(&routine_from(&hz, "hz")).expect("compiles");
    let b = shovel::compile::compile(&routine_from(&rad, "rad")).expect("compiles");
    assert_eq!(a.len(), b.len());
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert!((x.pose.translation.vector - y.pose.translation.vector).norm() < 1e-12);
        assert!(x.pose.rotation.angle_to(&y.pose.rotation) < 1e-12);
    }
}

#[test]
fn the_paper_routine_starts_and_ends_where_the_method_says() {
    let routine = routine_from(&format!("{BASE}routine paper = base {{}};"), "paper");
    let trajectory = shovel::compile::compile(&routine).expect("compiles");
    let first = &trajectory.samples[0];
    let last = &trajectory.samples[trajectory.len() - 1];
    let p = routine.start.entry;
    assert_eq!(first.t, 0.0);
    assert!((first.pose.translation.vector - p).norm() < 1e-12);
    // yaw θ_base = 180°, pitch π − α = 30° (edge down), roll 0.
    assert!(first.pose.rotation.angle_to(&rotation_ypr(PI, PI / 6.0, 0.0)) < 1e-12);
    // h above p, pitch −β with yaw θ_base, roll 0.
    assert!((last.pose.translation.z - (p.z + 0.10)).abs() < 1e-12);
    assert!(last.pose.rotation.angle_to(&rotation_ypr(PI, -PI / 6.0, 0.0)) < 1e-12);
    for (k, s) in trajectory.samples.iter().enumerate() {
        assert_eq!(s.t, k as f64 * DT);
        assert!(s.pose.translation.z >= p.z - 0.07 - 1e-12 || s.phase == Phase::Scoop);
    }
}

#[test]
fn every_library_routine_runs_penetrate_drag_scoop_lift_in_order() {
    let files = shovel::pipeline::collect_scripts(&[support::repo().join("scripts")]).expect("scripts/");
    for file in files {
        let (_, routines, _) = support::check(&file);
        for routine in routines {
            let trajectory = shovel::compile::compile(&routine).expect("compiles");
            let mut phases: Vec<Phase> = trajectory.samples.iter().map(|s| s.phase).collect();
            phases.dedup();
            let expected: Vec<Phase> = Phase::ALL
                .into_iter()
                .filter(|p| routine.drag.is_some() || *p != Phase::Drag)
                .collect();
            assert_eq!(phases, expected, "{}", routine.name);
            let t = trajectory.phases;
            assert!(
                t.t0 <= t.t1 && t.t1 <= t.t2 && t.t2 < t.t3 && t.t3 < t.t_end,
                "{}: {t:?}",
                routine.name
            );
        }
    }
}
