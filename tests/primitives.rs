//! User primitives end to end: the stdlib's Rhai swivel and twist compile to the
//! native trajectories, `chop` moves the edge as its script says, a primitive's fields are
//! unit-checked, `--set` reaches them, and hostile or broken scripts are refused with a
//! diagnostic at the script's line. Trajectories are kept short (a 10 cm drag): the scripts run
//! at compile time, and a debug build runs them several times slower than a release build.

use crate::support;

use shovel::check::{self, scope::Workspace, tree::set_path};
use shovel::cli::render::render_text;
use shovel::compile;
use shovel::diag::{Diagnostic, Severity};
use shovel::pipeline;
use shovel::routine::Routine;
use shovel::trajectory::Trajectory;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    support::repo().join("tests/fixtures/primitives").join(name)
}

/// A short paper-geometry routine; `parts` adds parts to it.
fn routine_text(uses: &str, parts: &str) -> String {
    format!(
        "{uses}\n\
         routine r {{\n\
             start     {{ at: (0.62 m, 0 m, -0.10 m), heading: 180 deg }},\n\
             penetrate {{ attack: 150 deg, depth: 6 cm, speed: 2 cm/s }},\n\
             drag      {{ length: 10 cm, speed: 4 cm/s }},\n\
             scoop     {{ close: 30 deg, lift: 10 cm }},\n\
             {parts}\n\
         }}\n"
    )
}

/// Checks a script text; the routine `r` must check cleanly.
fn checked(name: &str, text: &str) -> Routine {
    let dir = std::env::temp_dir().join(format!("shovel-primitives-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("{name}.dig"));
    std::fs::write(&path, text).expect("write script");
    let mut ws = Workspace::new();
    let file = pipeline::check_file(&mut ws, &path).expect("readable");
    assert!(
        ws.diagnostics.is_empty(),
        "{}",
        render_text(&ws.sources, &ws.diagnostics, false)
    );
    file.routines.into_iter().next().expect("routine r")
}

/// Samples agree: same times and phases, positions within `tol` m, attitudes within `tol` rad.
fn assert_same_trajectory(a: &Trajectory, b: &Trajectory, tol: f64) {
    assert_eq!(a.len(), b.len());
    assert_eq!(a.phases, b.phases);
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert_eq!((x.t, x.phase), (y.t, y.phase));
        let dp = (x.pose.translation.vector - y.pose.translation.vector).norm();
        let dr = x.pose.rotation.angle_to(&y.pose.rotation);
        assert!(dp <= tol && dr <= tol, "t = {}: {dp} m, {dr} rad apart", x.t);
    }
}

/// The stdlib's Rhai swivel and twist are the paper's eqs. 2 and 3 as the native parts compute
/// them: the same trajectory to 1e-12 (m and rad), with both oscillations at once, the
/// frequency given once in rad/s and once in Hz.
#[test]
fn rhai_swivel_and_twist_compile_to_the_native_trajectory() {
    let native = checked(
        "native",
        &routine_text(
            "",
            "swivel { amplitude: pi/8 rad, frequency: pi rad/s },\n\
             twist { amplitude: pi/12 rad, frequency: 1 Hz },",
        ),
    );
    let rhai = checked(
        "rhai",
        &routine_text(
            "use std::primitives::swivel as rhai_swivel;\nuse std::primitives::twist as rhai_twist;",
            "rhai_swivel { amplitude: pi/8 rad, frequency: pi rad/s },\n\
             rhai_twist { amplitude: pi/12 rad, frequency: 1 Hz },",
        ),
    );
    assert!(native.primitives.is_empty());
    assert_eq!(rhai.primitives.len(), 2);
    assert_eq!((rhai.swivel, rhai.twist), (None, None));
    let omega_twist = rhai.primitives[1].values.iter().find(|(n, _)| n == "frequency");
    assert_eq!(
        omega_twist.map(|(_, w)| *w),
        Some(2.0 * PI),
        "1 Hz is ω = 2π rad/s"
    );
    let native = compile::compile(&native).expect("native compiles");
    let rhai = compile::compile(&rhai).expect("rhai compiles");
    assert_same_trajectory(&native, &rhai, 1e-12);
    // And the oscillation is really there (the comparison is not between two plain paths).
    let plain = compile::compile(&checked("plain", &routine_text("", ""))).expect("plain");
    let yaw_spread = native
        .samples
        .iter()
        .zip(&plain.samples)
        .map(|(a, b)| a.pose.rotation.angle_to(&b.pose.rotation))
        .fold(0.0, f64::max);
    assert!(yaw_spread > 0.3, "largest attitude difference {yaw_spread} rad");
}

/// `chop` moves the edge along the scoop's ẑ by A·sin(ω (t − t1)) during the drag and leaves
/// penetration alone: against the same routine without it, the position difference expressed
/// in the scoop frame is (0, 0, A·sin(ω (t − t1))) to 1e-12 m, the attitude is unchanged, and
/// the scoop rotation unwinds the offset (the final poses agree).
#[test]
fn chop_moves_the_edge_along_the_scoop_normal_during_the_drag() {
    let (amplitude, omega) = (0.01, 2.0 * PI);
    let chop = checked(
        "chop",
        &routine_text(
            "use std::primitives::chop;",
            "chop { amplitude: 1 cm, frequency: 1 Hz },",
        ),
    );
    let with = compile::compile(&chop).expect("chop compiles");
    let without = compile::compile(&Routine {
        primitives: Vec::new(),
        ..chop.clone()
    })
    .expect("plain compiles");
    assert_eq!(with.phases, without.phases);
    let t1 = with.phases.t1;
    let mut drag_samples = 0;
    for (a, b) in with.samples.iter().zip(&without.samples) {
        if a.t > with.phases.t2 {
            break;
        }
        assert!(a.pose.rotation.angle_to(&b.pose.rotation) < 1e-12, "t = {}", a.t);
        let in_scoop_frame =
            b.pose.rotation.inverse() * (a.pose.translation.vector - b.pose.translation.vector);
        let expected_z = if a.phase.name() == "drag" || a.t == with.phases.t2 {
            drag_samples += 1;
            amplitude * (omega * (a.t - t1)).sin()
        } else {
            0.0
        };
        assert!(
            (in_scoop_frame - nalgebra::Vector3::new(0.0, 0.0, expected_z)).norm() < 1e-12,
            "t = {}: offset {in_scoop_frame:?}, expected z = {expected_z}",
            a.t
        );
    }
    assert!(drag_samples > 1000, "{drag_samples} drag samples");
    let (end_a, end_b) = (
        with.samples.last().expect("samples"),
        without.samples.last().expect("samples"),
    );
    assert!((end_a.pose.translation.vector - end_b.pose.translation.vector).norm() < 1e-9);
}

/// Integers are accepted where numbers are expected: `sin(1)`, `#{ yaw: 0 }`, an integer
/// parameter value; the routine compiles to the plain trajectory.
#[test]
fn integers_are_numbers_in_scripts() {
    let path = fixture("lenient.rhai");
    let routine = checked(
        "lenient",
        &routine_text(
            &format!("use \"{}\" as lenient;", path.display()),
            "lenient { gain: 3 },",
        ),
    );
    let plain = Routine {
        primitives: Vec::new(),
        ..routine.clone()
    };
    assert_same_trajectory(
        &compile::compile(&routine).expect("compiles"),
        &compile::compile(&plain).expect("compiles"),
        1e-12,
    );
}

/// `--set chop.amplitude=...` goes through the same tree and checks: the value lands in the
/// routine, and a wrong dimension is the usual diagnostic. `chop: off` removes the primitive.
#[test]
fn set_reaches_a_primitive_field_and_checks_its_dimension() {
    let path = support::repo().join("scripts/tutorial/03_chop.dig");
    let mut ws = Workspace::new();
    let file = pipeline::check_file(&mut ws, &path).expect("readable");
    assert!(ws.diagnostics.is_empty());
    let plain = file
        .routines
        .iter()
        .find(|r| r.name == "plain_drag")
        .expect("plain_drag");
    assert!(plain.primitives.is_empty(), "`chop: off` removes it");
    let mut set = |text: &str| {
        let mut tree = check::routine_tree(&mut ws, file.module, "chop_drag").expect("tree");
        let value = ws.eval_text_in(file.module, "--set chop.amplitude", text)?;
        set_path(&mut tree, &["chop", "amplitude"], value);
        check::finish_routine(&mut ws, &tree)
    };
    let routine = set("2 cm").expect("2 cm is a length");
    assert_eq!(routine.primitives[0].values[0], ("amplitude".to_string(), 0.02));
    assert!(set("2 deg").is_none());
    let message = &ws.diagnostics.last().expect("a diagnostic").message;
    assert!(
        message.contains("`amplitude` expects a length, found an angle"),
        "{message}"
    );
}

/// What a failing script is reported as: the diagnostic of compiling (or checking) a routine
/// that uses it, with the script's file name and the line the problem is on.
fn failure(script: &str) -> (String, usize, Diagnostic) {
    let path = fixture(script);
    let text = routine_text(&format!("use \"{}\" as hostile;", path.display()), "hostile {},");
    let (ws, _, diagnostics) = support::check_text(script.trim_end_matches(".rhai"), &text);
    let diag = diagnostics
        .iter()
        .find(|d| d.severity == Severity::Error)
        .unwrap_or_else(|| panic!("{script} was accepted"))
        .clone();
    let file = ws.sources.get(diag.span.file);
    let (line, _) = file.line_col(diag.span.start as usize);
    (file.name.clone(), line, diag)
}

fn assert_refused(script: &str, line: usize, message: &str) {
    let (file, at, diag) = failure(script);
    assert!(file.ends_with(script), "{script}: reported in {file}");
    assert_eq!(at, line, "{script}: {}", diag.message);
    assert!(diag.message.contains(message), "{script}: {}", diag.message);
}

/// Each hostile script is stopped by the sandbox's bounds, at the line where it breaks them.
#[test]
fn hostile_scripts_are_refused_at_their_line() {
    // A broken bound carries no line of its own in rhai: it is reported at `fn offset`.
    assert_refused("endless_loop.rhai", 4, "Too many operations");
    assert_refused("deep_recursion.rhai", 8, "Stack overflow");
    assert_refused("huge_string.rhai", 4, "Length of string too large");
    assert_refused("import_file.rhai", 2, "'import' is a reserved keyword");
    assert_refused("eval.rhai", 5, "'eval' is disabled");
}

/// A script every call of which ends but takes thousands of steps is not an endless loop: the
/// routine's total budget stops it, and the message says it is bounded but too heavy.
#[test]
fn a_bounded_but_heavy_script_is_stopped_by_the_routine_budget_and_told_so() {
    let (file, line, diag) = failure("heavy_loop.rhai");
    assert!(file.ends_with("heavy_loop.rhai"), "{file}");
    assert_eq!(line, 5, "at `fn offset`: {}", diag.message);
    assert!(
        diag.message.contains("budget of 50000000 operations"),
        "{}",
        diag.message
    );
    let hint = diag.hints.join(" ");
    assert!(hint.contains("bounded, but too heavy"), "{hint}");
    assert!(!hint.contains("does not end"), "not called endless: {hint}");
}

/// Scripts that throw, return the wrong shape or a non-finite number are compile errors at the
/// script's line, labelled with the routine.
#[test]
fn broken_scripts_are_compile_errors_in_the_script() {
    assert_refused("throws.rhai", 6, "the drag is not supported");
    assert_refused("wrong_shape.rhai", 4, "`offset` returned f64, not a map");
    assert_refused("not_finite.rhai", 4, "yaw = inf, which is not finite");
    assert_refused("bad_unit.rhai", 3, "unknown unit `cms`");
    let (_, _, diag) = failure("throws.rhai");
    assert!(
        diag.message.starts_with("routine `r` cannot be compiled"),
        "{}",
        diag.message
    );
    assert!(diag.message.contains("at t = "), "{}", diag.message);
    assert!(
        diag.extra_labels
            .iter()
            .any(|l| l.message.contains("`hostile` is used by routine `r`"))
    );
}

/// `dimensions.dig` produces exactly the diagnostics marked `//~ error: text` on their lines.
#[test]
fn primitive_fields_are_unit_checked() {
    let path = fixture("dimensions.dig");
    let text = std::fs::read_to_string(&path).expect("fixture");
    let (ws, _, diagnostics) = support::check(&path);
    let mut expected: Vec<(usize, String)> = text
        .lines()
        .enumerate()
        .flat_map(|(i, line)| {
            line.split("//~ error:")
                .skip(1)
                .map(move |m| (i + 1, m.trim().to_string()))
        })
        .collect();
    let mut unexpected = Vec::new();
    for diag in &diagnostics {
        let file = ws.sources.get(diag.span.file);
        // A script's own problem is shown in the script: it counts on the `use` line.
        let line = if file.name == path.display().to_string() {
            file.line_col(diag.span.start as usize).0
        } else {
            diag.extra_labels
                .iter()
                .map(|l| ws.sources.get(l.span.file).line_col(l.span.start as usize).0)
                .next()
                .unwrap_or(0)
        };
        match expected
            .iter()
            .position(|(l, m)| *l == line && diag.message.contains(m.as_str()))
        {
            Some(i) => {
                expected.remove(i);
            }
            None => unexpected.push(format!("{line}: {}", diag.message)),
        }
    }
    assert!(
        expected.is_empty() && unexpected.is_empty(),
        "missing: {expected:#?}\nunexpected: {unexpected:#?}\n{}",
        render_text(&ws.sources, &diagnostics, false)
    );
}

/// The tutorial's chop routine passes preflight (its trajectory is the plain one plus the chop).
#[test]
fn the_chop_tutorial_checks_and_passes_preflight() {
    let routine = support::routine(
        Path::new(&support::repo().join("scripts/tutorial/03_chop.dig")),
        "chop_drag",
    );
    assert_eq!(routine.primitives.len(), 1);
    assert_eq!(routine.primitives[0].name, "chop");
}
