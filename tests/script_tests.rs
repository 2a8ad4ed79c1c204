//! `shovel test` as CI runs it: a test whose expectations hold passes, one that
//! cannot hold fails with what was measured, one whose routine preflight refuses fails with the
//! diagnostic; the exit code is 1 on any failure; `--junit` writes a report a CI system reads;
//! trials are the seeds `seed + k`, so a test measures what `shovel sim` measures.

use crate::support;

use support::{shovel, text};

use std::path::PathBuf;

const OUTCOMES: &str = "tests/fixtures/test/outcomes.dig";

fn temp(name: &str) -> PathBuf {
    support::temp("test-cli", name)
}

/// The block `shovel test` prints for one test: from its PASS/FAIL line to the next one.
fn block<'a>(stdout: &'a str, test: &str) -> &'a str {
    let start = stdout
        .find(&format!(" {test}  ("))
        .unwrap_or_else(|| panic!("no block for `{test}` in:\n{stdout}"));
    let line_start = stdout[..start].rfind('\n').map_or(0, |i| i + 1);
    let rest = &stdout[start..];
    let end = rest
        .find("\nPASS ")
        .into_iter()
        .chain(rest.find("\nFAIL "))
        .min()
        .unwrap_or(rest.len());
    &stdout[line_start..start + end]
}

#[test]
fn passing_failing_and_refused_tests_are_reported_and_any_failure_exits_1() {
    let junit = temp("outcomes.xml");
    let out = shovel(&["test", OUTCOMES, "--junit", junit.to_str().expect("utf-8 path")]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{}", text(&out.stderr));

    let holds = block(&stdout, "short_cut_holds");
    assert!(holds.starts_with("PASS"), "{holds}");
    assert!(holds.contains("outcomes.dig:14:6, 2 trials"), "{holds}");
    assert_eq!(holds.matches(" ok").count(), 3, "{holds}");

    // The scoop holds 900 cm³ at most: the volume line fails, the completion line holds.
    let overflows = block(&stdout, "short_cut_overflows");
    assert!(overflows.starts_with("FAIL"), "{overflows}");
    assert!(
        overflows
            .lines()
            .any(|l| l.contains("volume >= 5000 cm³") && l.ends_with("FAILED")),
        "{overflows}"
    );
    assert!(
        overflows
            .lines()
            .any(|l| l.contains("completion >= 99.0 %") && l.ends_with("ok")),
        "{overflows}"
    );

    let refused = block(&stdout, "out_of_reach_is_refused");
    assert!(refused.starts_with("FAIL"), "{refused}");
    assert!(refused.contains("0 trials"), "{refused}");
    assert!(
        refused.contains("preflight refuses routine `out_of_reach`"),
        "{refused}"
    );
    assert!(
        stdout.contains("1 passed, 2 failed (3 tests, 4 trials)"),
        "{stdout}"
    );

    let xml = std::fs::read_to_string(&junit).expect("the JUnit report is written");
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let cases: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("testcase")).collect();
    let names: Vec<_> = cases.iter().filter_map(|c| c.attribute("name")).collect();
    assert_eq!(
        names,
        [
            "short_cut_holds",
            "short_cut_overflows",
            "out_of_reach_is_refused"
        ]
    );
    assert!(cases.iter().all(|c| c.attribute("classname") == Some(OUTCOMES)));
    let failures: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("failure")).collect();
    assert_eq!(failures.len(), 2);
    let message = failures[0].attribute("message").unwrap_or_default();
    assert!(
        message.starts_with("expected volume >= 5000 cm³ (measured "),
        "{message}"
    );
    assert!(
        failures[1]
            .attribute("message")
            .is_some_and(|m| m.contains("preflight refuses")),
        "{xml}"
    );
}

#[test]
fn a_test_measures_what_sim_measures_for_the_same_seeds() {
    // `short_cut_overflows` runs 2 trials from seed 7: its measured completion and volume are
    // the means over `shovel sim --seed 7 --trials 2`.
    let sim = shovel(&[
        "sim",
        OUTCOMES,
        "--routine",
        "short_cut",
        "--seed",
        "7",
        "--trials",
        "2",
        "--json",
    ]);
    assert_eq!(sim.status.code(), Some(0), "{}", text(&sim.stderr));
    let rows: Vec<serde_json::Value> = text(&sim.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON line"))
        .collect();
    let mean_volume: f64 = rows
        .iter()
        .map(|r| r["volume_cm3"].as_f64().expect("volume"))
        .sum::<f64>()
        / rows.len() as f64;
    let out = shovel(&["test", OUTCOMES]);
    let overflows = text(&out.stdout);
    let overflows = block(&overflows, "short_cut_overflows");
    let shown = format!("measured {mean_volume:.0} cm³");
    assert!(overflows.contains(&shown), "expected `{shown}` in:\n{overflows}");
}

#[test]
fn scripts_that_do_not_check_run_no_test_and_files_without_tests_are_an_error() {
    let out = shovel(&["test", "tests/fixtures/check/tests.dig"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("`expect` has no metric `volum`"), "{stderr}");
    assert!(stderr.contains("no test was run"), "{stderr}");
    assert!(text(&out.stdout).is_empty(), "nothing ran: {}", text(&out.stdout));

    let out = shovel(&[
        "test",
        "scripts/tutorial/01_first_scoop.dig",
        "tests/fixtures/plan",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));

    let out = shovel(&["test", "tests/fixtures/plan"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("no `test` items in"),
        "{}",
        text(&out.stderr)
    );
}
