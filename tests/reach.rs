//! The default tool's reachability promise: paper-sized routines (d = 7 cm,
//! l = 25 cm, α = 150°) pass preflight — IK on one continuous branch, joint limits and speeds,
//! the box — from every entry point with x ∈ [0.55, 0.70] m, y ∈ [−0.2, 0.2] m on the surface
//! and every heading in [150°, 210°], with and without the ablation's primitives.

use crate::support;

use shovel::cli::render::render_text;

#[test]
fn paper_sized_routines_pass_preflight_over_the_promised_grid() {
    let mut text = String::new();
    let mut count = 0;
    for x_cm in [55, 60, 65, 70] {
        for y_cm in [-20, -10, 0, 10, 20] {
            for heading in [150, 165, 180, 195, 210] {
                let name = format!("r_{x_cm}_{}_{heading}", y_cm + 100);
                text.push_str(&format!(
                    "routine {name} {{\n    start {{ at: ({x_cm} cm, {y_cm} cm, -0.10 m), heading: {heading} deg }},\n    \
                     penetrate {{ attack: 150 deg, depth: 7 cm }},\n    drag {{ length: 25 cm }},\n    scoop {{ close: 30 deg, lift: 10 cm }},\n}}\n\
                     routine {name}_prims = {name} {{ swivel: {{ amplitude: 3*pi/16 rad, frequency: pi rad/s }}, dive: {{ curve: 0.5 }} }}\n"
                ));
                count += 2;
            }
        }
    }
    let (ws, routines, diagnostics) = support::check_text("reach_grid", &text);
    assert!(
        diagnostics.is_empty(),
        "{} of {count} routines fail:\n{}",
        diagnostics.len(),
        render_text(&ws.sources, &diagnostics, false)
    );
    assert_eq!(routines.len(), count);

    // The margins the README quotes for the mount: the wrist well away from its singularity, and
    // joint speeds well under π rad/s for the plain routines at the default speeds.
    let mut min_wrist = f64::INFINITY;
    let mut peak_plain = 0.0f64;
    for routine in &routines {
        let planned = shovel::pipeline::compile_and_preflight(routine, &shovel::robot::preflight::HOME)
            .expect("passed above");
        let passed = planned.report();
        min_wrist = min_wrist.min(passed.min_wrist_clearance);
        if routine.swivel.is_none() {
            peak_plain = peak_plain.max(passed.peak_joint_speed.0);
        }
    }
    eprintln!("min |sin q5| = {min_wrist:.3}, peak joint speed (plain) = {peak_plain:.3} rad/s");
    assert!(min_wrist >= 0.8, "min |sin q5| = {min_wrist}");
    assert!(peak_plain <= 1.6, "peak joint speed {peak_plain} rad/s");
}
