//! JUnit XML for CI systems (`shovel test --junit OUT.xml`): one `<testsuite>` per script file,
//! one `<testcase>` per test item (classname = the file, name = the test), a `<failure>` carrying
//! the one-line reason and the full report of what was measured.

use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};
use std::time::Duration;

/// A test's result as reports show it (the CLI renders diagnostics into `detail`).
#[derive(Debug, Clone)]
pub struct Reported {
    /// The script file, as given on the command line.
    pub file: String,
    pub name: String,
    /// `file:line:col` of the test item.
    pub location: String,
    pub passed: bool,
    /// One line: why it failed, or what it measured.
    pub summary: String,
    /// Every expectation with its measured value, or the rendered diagnostic.
    pub detail: String,
    pub trials: usize,
    /// The test's `expect` lines: JUnit's assertions.
    pub expectations: usize,
    pub elapsed: Duration,
}

/// The report, grouped by file in the order the tests came.
pub fn report(results: &[Reported]) -> Report {
    let mut report = Report::new("shovel test");
    let mut files: Vec<&str> = Vec::new();
    for r in results {
        if !files.contains(&r.file.as_str()) {
            files.push(&r.file);
        }
    }
    for file in files {
        let mut suite = TestSuite::new(file);
        let mut time = Duration::ZERO;
        for r in results.iter().filter(|r| r.file == file) {
            let status = if r.passed {
                TestCaseStatus::success()
            } else {
                let mut status = TestCaseStatus::non_success(NonSuccessKind::Failure);
                status
                    .set_message(r.summary.as_str())
                    .set_description(r.detail.as_str());
                status
            };
            let mut case = TestCase::new(r.name.as_str(), status);
            case.set_classname(file)
                .set_time(r.elapsed)
                .set_assertions(r.expectations)
                .set_system_out(format!("{}\n{}", r.location, r.detail));
            time += r.elapsed;
            suite.add_test_case(case);
        }
        suite.set_time(time);
        report.add_test_suite(suite);
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reported(file: &str, name: &str, passed: bool) -> Reported {
        Reported {
            file: file.into(),
            name: name.into(),
            location: format!("{file}:3:6"),
            passed,
            summary: if passed {
                "ok".into()
            } else {
                "volume 300 cm³ < 400 cm³".into()
            },
            detail: "volume >= 400 cm³: measured 300 cm³ <&>".into(),
            trials: 6,
            expectations: 4,
            elapsed: Duration::from_millis(1500),
        }
    }

    #[test]
    fn one_suite_per_file_one_case_per_test_and_failures_carry_the_reason() {
        let results = [
            reported("a.dig", "holds", true),
            reported("b.dig", "spills", false),
            reported("a.dig", "fills", true),
        ];
        let xml = report(&results).to_string().expect("serialises");
        let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
        let suites: Vec<_> = doc
            .descendants()
            .filter(|n| n.has_tag_name("testsuite"))
            .collect();
        assert_eq!(suites.len(), 2);
        assert_eq!(suites[0].attribute("name"), Some("a.dig"));
        assert_eq!(suites[0].attribute("tests"), Some("2"));
        assert_eq!(suites[1].attribute("failures"), Some("1"));
        let failure = doc
            .descendants()
            .find(|n| n.has_tag_name("failure"))
            .expect("a failure element");
        assert_eq!(failure.attribute("message"), Some("volume 300 cm³ < 400 cm³"));
        // Markup in the detail is escaped, not interpreted.
        assert!(failure.text().is_some_and(|t| t.contains("<&>")));
        // A case's assertions are its expectations (4), not its trials (6).
        let case = doc
            .descendants()
            .find(|n| n.has_tag_name("testcase"))
            .expect("a test case");
        assert_eq!(case.attribute("assertions"), Some("4"));
    }
}
