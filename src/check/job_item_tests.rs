//! The job reader: the patterns' entry points, the defaults, and each rule's diagnostic.

use super::*;
use crate::check::scope::Workspace;

/// A routine at (0.62, 0, −0.10) m, heading 180°, in the stdlib's lab cell, and `job` after it.
fn check(job: &str) -> (Vec<Job>, Vec<String>) {
    let text = format!(
        "routine cut {{ start {{ at: (0.62 m, 0 m, -0.10 m), heading: 180 deg }}, penetrate {{ attack: 150 deg, depth: 5 cm }}, scoop {{ close: 30 deg, lift: 10 cm }} }}\n\
         routine other = cut {{ penetrate: {{ depth: 4 cm }} }}\n{job}"
    );
    let mut ws = Workspace::new();
    let file = ws.sources.add("job.dig", None, &text);
    let module = ws.load_module(file, "job", false);
    let jobs = crate::check::check_module_items(&mut ws, module).jobs;
    let messages = ws
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.message.clone())
        .collect();
    (jobs, messages)
}

fn one(job: &str) -> Job {
    let (jobs, errors) = check(job);
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(jobs.len(), 1);
    jobs.into_iter().next().expect("one job")
}

fn refused(job: &str) -> String {
    let (jobs, errors) = check(job);
    assert!(jobs.is_empty(), "the job checked: {jobs:?}");
    errors.join("\n")
}

const DUMP: &str = "dump { at: (0.30 m, -0.55 m, 0.0 m), tilt: 120 deg }";

fn xy(job: &Job) -> Vec<(f64, f64)> {
    job.entries
        .iter()
        .map(|s| {
            (
                (s.entry.x * 1000.0).round() / 1000.0,
                (s.entry.y * 1000.0).round() / 1000.0,
            )
        })
        .collect()
}

#[test]
fn a_line_puts_an_entry_every_spacing_from_its_start_and_keeps_a_whole_end() {
    let job = one(&format!(
        "job j {{ routine: cut, line {{ from: (0.62 m, -0.15 m), to: (0.62 m, 0.15 m), spacing: 7.5 cm }}, {DUMP} }}"
    ));
    assert_eq!(
        xy(&job),
        [
            (0.62, -0.15),
            (0.62, -0.075),
            (0.62, 0.0),
            (0.62, 0.075),
            (0.62, 0.15)
        ]
    );
    // At the routine's height and heading; one scoop per entry; the defaults.
    assert!(
        job.entries
            .iter()
            .all(|s| s.entry.z == -0.10 && s.heading == std::f64::consts::PI)
    );
    assert_eq!(job.scoops, 5);
    assert_eq!(
        (job.surface, job.end, &job.after_stop),
        (Surface::Assume, JobEnd::Home, &AfterStop::Stop)
    );
    assert_eq!((job.target_volume_cm3, job.time_budget_s), (None, None));
    assert_eq!((job.dump.hold_s, job.dump.shake), (1.0, None));
    // A spacing that does not divide the length stops short of the end.
    let short = one(&format!(
        "job j {{ routine: cut, line {{ from: (0.62 m, 0 m), to: (0.50 m, 0 m), spacing: 5 cm, heading: 170 deg }}, {DUMP} }}"
    ));
    assert_eq!(xy(&short), [(0.62, 0.0), (0.57, 0.0), (0.52, 0.0)]);
    assert!(
        short
            .entries
            .iter()
            .all(|s| (s.heading - 170f64.to_radians()).abs() < 1e-12)
    );
}

#[test]
fn a_grid_is_dug_row_by_row_columns_along_x() {
    let job = one(&format!(
        "job j {{ routine: cut, grid {{ corner: (0.54 m, -0.12 m), rows: 2, columns: 3, spacing: (8 cm, 12 cm) }}, {DUMP} }}"
    ));
    assert_eq!(
        xy(&job),
        [
            (0.54, -0.12),
            (0.62, -0.12),
            (0.7, -0.12),
            (0.54, 0.0),
            (0.62, 0.0),
            (0.7, 0.0)
        ]
    );
}

#[test]
fn points_are_dug_as_written_and_routines_in_turn() {
    let job = one(&format!(
        "job j {{ routines {{ a: cut, b: other }}, points {{ far: (0.70 m, 0.1 m, -0.11 m), near: (0.40 m, 0 m, -0.10 m) }}, until {{ scoops: 5, volume: 500 cm^3, time: 10 min }}, after_stop: \"skip\", end: \"stay\", {DUMP} }}"
    ));
    assert_eq!(xy(&job), [(0.7, 0.1), (0.4, 0.0)]);
    assert_eq!(job.entries[0].entry.z, -0.11);
    let names: Vec<&str> = (0..4)
        .map(|k| job.scoop(k).map_or("", |(r, _)| r.name.as_str()))
        .collect();
    assert_eq!(names, ["cut", "other", "cut", "other"]);
    assert_eq!(
        job.scoop(3).map(|(_, e)| e.entry.x),
        Some(0.40),
        "entries are used in turn too"
    );
    assert_eq!(job.scoops, 5);
    assert!((job.target_volume_cm3.expect("a volume") - 500.0).abs() < 1e-9);
    assert_eq!(job.time_budget_s, Some(600.0));
    assert_eq!((job.end, &job.after_stop), (JobEnd::Stay, &AfterStop::Skip));
}

#[test]
fn a_touch_a_shake_and_a_retry_are_read_with_their_units() {
    let job = one(
        "job j { routine: cut, line { from: (0.62 m, 0 m), to: (0.62 m, 0.1 m), spacing: 5 cm },
          touch { speed: 5 mm/s, force: 8 N, above: 2 cm, depth: 12 cm },
          dump { at: (0.30 m, -0.55 m, 0.0 m), tilt: 110 deg, hold: 2 s, shake { amplitude: 8 deg, frequency: 1 Hz, cycles: 2 } },
          after_stop: \"retry\", retry: other }",
    );
    assert_eq!(
        job.surface,
        Surface::Touch(Touch {
            speed_m_s: 0.005,
            force_n: 8.0,
            above_m: 0.02,
            depth_m: 0.12
        })
    );
    assert_eq!(job.surface.deepest_m(), 0.12);
    let shake = job.dump.shake.expect("a shake");
    assert!((shake.amplitude_rad - 8f64.to_radians()).abs() < 1e-12);
    assert!((shake.frequency_hz - 1.0).abs() < 1e-12);
    assert_eq!((shake.cycles, shake.duration_s()), (2, 2.0));
    assert_eq!(job.dump.hold_s, 2.0);
    assert!(matches!(&job.after_stop, AfterStop::Retry(r) if r.name == "other"));
    let defaults = one(&format!(
        "job j {{ routine: cut, points {{ a: (0.62 m, 0 m, -0.10 m) }}, touch {{}}, {DUMP} }}"
    ));
    assert_eq!(
        defaults.surface,
        Surface::Touch(Touch {
            speed_m_s: 0.005,
            force_n: 5.0,
            above_m: 0.03,
            depth_m: 0.10
        })
    );
}

#[test]
fn each_rule_refuses_with_its_own_message() {
    let line = "line { from: (0.62 m, 0 m), to: (0.62 m, 0.1 m), spacing: 5 cm }";
    let cases = [
        (
            format!("job j {{ routine: cut, {DUMP} }}"),
            "job `j` has no entry points",
        ),
        (
            format!("job j {{ routine: cut, {line}, points {{ a: (0.6 m, 0 m, -0.1 m) }}, {DUMP} }}"),
            "job `j` lays out its entry points twice",
        ),
        (
            format!("job j {{ {line}, {DUMP} }}"),
            "job `j` is missing `routine`",
        ),
        (
            format!("job j {{ routine: cut, routines {{ a: cut }}, {line}, {DUMP} }}"),
            "names both `routine` and `routines`",
        ),
        (
            format!("job j {{ routines {{}}, {line}, {DUMP} }}"),
            "job `j` has an empty `routines`",
        ),
        (
            format!("job j {{ routine: cut, {line} }}"),
            "job `j` is missing `dump`",
        ),
        (
            format!("job j {{ routine: cut, {line}, {DUMP}, after_stop: \"retry\" }}"),
            "retries after a stop, but names no routine to retry with",
        ),
        (
            format!("job j {{ routine: cut, {line}, {DUMP}, retry: other }}"),
            "names a `retry` routine, but `after_stop` is \"stop\"",
        ),
        (
            format!(
                "job j {{ routine: cut, line {{ from: (0.62 m, 0.3 m), to: (0.62 m, 0.55 m), spacing: 10 cm }}, {DUMP} }}"
            ),
            "entry 3 of the `line` is at (0.620 m, 0.500 m)",
        ),
        (
            format!(
                "job j {{ routine: cut, line {{ from: (0.62 m, 0 m), to: (0.62 m, 0 m), spacing: 5 cm }}, {DUMP} }}"
            ),
            "starts where it ends",
        ),
        (
            format!("job j {{ routine: cut, {line}, dump {{ at: (0.5 m, 0 m, 0 m), tilt: 120 deg }} }}"),
            "is over the box of cell `lab`",
        ),
        (
            format!("job j {{ routine: cut, {line}, touch {{ force: 60 N }}, {DUMP} }}"),
            "is not below cell `lab`'s protective-stop force 60.0 N",
        ),
        (
            format!("job j {{ routine: cut, {line}, touch {{ speed: 2 cm/s }}, {DUMP} }}"),
            "`speed` is 0.02 m/s, but it must be above 0 m/s and at most 0.01 m/s",
        ),
        (
            format!("job j {{ routine: cut, {line}, {DUMP}, until {{ scoops: 2.5 }} }}"),
            "`scoops` must be a whole number",
        ),
        (
            format!(
                "job j {{ routine: cut, grid {{ corner: (0.2 m, -0.4 m), rows: 40, columns: 30, spacing: (1 cm, 1 cm) }}, {DUMP} }}"
            ),
            "lays out more than 1000 entry points",
        ),
        (
            format!("job j {{ routine: cut, {line}, {DUMP}, after_stop: \"skipp\" }}"),
            "`after_stop` is \"skipp\", but it must be one of",
        ),
    ];
    for (job, expected) in cases {
        let said = refused(&job);
        assert!(
            said.contains(expected),
            "{job}\nsaid: {said}\nexpected: {expected}"
        );
    }
}

/// An entry outside the box is reported at the pattern that laid it out (the `line` block), not
/// at the job.
#[test]
fn an_entry_outside_the_box_is_reported_at_its_pattern() {
    let job = "job j { routine: cut, line { from: (0.62 m, 0.3 m), to: (0.62 m, 0.55 m), spacing: 10 cm }, dump { at: (0.30 m, -0.55 m, 0.0 m), tilt: 120 deg } }";
    let text = format!(
        "routine cut {{ start {{ at: (0.62 m, 0 m, -0.10 m), heading: 180 deg }}, penetrate {{ attack: 150 deg, depth: 5 cm }}, scoop {{ close: 30 deg, lift: 10 cm }} }}\n{job}"
    );
    let mut ws = Workspace::new();
    let file = ws.sources.add("job.dig", None, &text);
    let module = ws.load_module(file, "job", false);
    crate::check::check_module_items(&mut ws, module);
    let diag = ws
        .diagnostics
        .iter()
        .find(|d| d.message.starts_with("entry 3"))
        .expect("the entry's error");
    let pattern = text.find("{ from:").expect("the line's block");
    assert_eq!(diag.span.start as usize, pattern, "{diag:?}");
}
