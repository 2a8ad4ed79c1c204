//! The command line as scripts and CI use it: exit codes, the plan CSV contract,
//! machine-readable diagnostics.

use crate::support;

use std::process::{Command, Output};

struct Run {
    output: Output,
}

impl Run {
    fn new(args: &[&str]) -> Run {
        let output = Command::new(env!("CARGO_BIN_EXE_shovel"))
            .args(args)
            .current_dir(support::repo())
            .output()
            .expect("run shovel");
        Run { output }
    }

    fn code(&self) -> i32 {
        self.output.status.code().unwrap_or(-1)
    }

    fn stdout(&self) -> String {
        String::from_utf8_lossy(&self.output.stdout).into_owned()
    }

    fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.output.stderr).into_owned()
    }
}

#[test]
fn check_of_the_library_and_the_stdlib_succeeds() {
    // The stdlib's sources on disk are checked as the stdlib's own: `defaults routine` is allowed.
    let run = Run::new(&["check", "scripts/", "stdlib/"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    assert!(run.stderr().contains("0 errors"), "{}", run.stderr());
}

#[test]
fn check_of_a_bad_script_exits_1_and_names_file_line_and_column() {
    let run = Run::new(&["check", "--color", "never", "tests/fixtures/check/ranges.dig"]);
    assert_eq!(run.code(), 1);
    assert!(
        run.stderr().contains("tests/fixtures/check/ranges.dig:"),
        "{}",
        run.stderr()
    );
    assert!(run.stderr().contains("out of range"), "{}", run.stderr());
}

#[test]
fn check_json_gives_positions_for_every_diagnostic() {
    let run = Run::new(&["check", "--format", "json", "tests/fixtures/check/ranges.dig"]);
    assert_eq!(run.code(), 1);
    let report: serde_json::Value = serde_json::from_str(&run.stdout()).expect("one JSON document");
    let diagnostics = report["diagnostics"].as_array().expect("diagnostics array");
    assert!(diagnostics.len() >= 3, "{report}");
    for d in diagnostics {
        assert!(d["line"].as_u64().is_some_and(|l| l >= 1));
        assert!(d["column"].as_u64().is_some_and(|c| c >= 1));
        assert!(d["file"].as_str().is_some_and(|f| f.ends_with("ranges.dig")));
        assert_eq!(d["severity"], "error");
    }
    assert_eq!(report["errors"].as_u64(), Some(diagnostics.len() as u64));
}

#[test]
fn plan_csv_has_the_contract_header_and_exact_values() {
    let script = "scripts/tutorial/01_first_scoop.dig";
    let run = Run::new(&["plan", script]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let text = run.stdout();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x,y,z,qx,qy,qz,qw,phase"));

    // The same trajectory from the library: the CSV must reproduce it bit for bit.
    let routine = support::routine(&support::repo().join(script), "first_scoop");
    let trajectory = shovel::compile::compile(&routine).expect("compiles");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), trajectory.len());
    for (row, sample) in rows.iter().zip(&trajectory.samples) {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields.len(), 9, "{row}");
        // Shortest round-trip text, in exponent form when tiny: never a run of zeros.
        assert!(fields.iter().all(|f| f.len() <= 24), "{row}");
        let numbers: Vec<f64> = fields[..8].iter().map(|f| f.parse().expect("a number")).collect();
        let p = sample.pose.translation.vector;
        let q = sample.pose.rotation.quaternion();
        let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
        assert_eq!(numbers[0], sample.t);
        assert_eq!(&numbers[1..4], &[p.x, p.y, p.z]);
        assert_eq!(&numbers[4..8], &[sign * q.i, sign * q.j, sign * q.k, sign * q.w]);
        assert!(numbers[7] >= 0.0, "qw must be non-negative: {row}");
        assert_eq!(fields[8], sample.phase.name());
    }
}

#[test]
fn plan_json_holds_the_same_rows() {
    let out = std::env::temp_dir().join(format!("shovel-plan-{}.json", std::process::id()));
    let out_arg = out.display().to_string();
    let run = Run::new(&[
        "plan",
        "scripts/tutorial/01_first_scoop.dig",
        "--format",
        "json",
        "-o",
        &out_arg,
    ]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("written")).expect("json");
    let csv = Run::new(&["plan", "scripts/tutorial/01_first_scoop.dig"]).stdout();
    let rows = json.as_array().expect("array");
    assert_eq!(rows.len() + 1, csv.lines().count());
    let first: Vec<&str> = csv.lines().nth(1).expect("row").split(',').collect();
    assert_eq!(rows[0]["t"].as_f64(), Some(0.0));
    assert_eq!(rows[0]["x"].as_f64(), first[1].parse().ok());
    assert_eq!(rows[0]["phase"], "penetrate");
    let _ = std::fs::remove_file(out);
}

#[test]
fn plan_needs_a_routine_name_when_the_file_has_several() {
    let run = Run::new(&["plan", "scripts/paper/obstacles.dig"]);
    assert_eq!(run.code(), 2);
    assert!(run.stderr().contains("--routine"), "{}", run.stderr());
    let run = Run::new(&["plan", "scripts/paper/obstacles.dig", "--routine", "rock_rn"]);
    assert_eq!(run.code(), 2);
    assert!(
        run.stderr().contains("did you mean `rock_run`"),
        "{}",
        run.stderr()
    );
    let run = Run::new(&["plan", "scripts/paper/obstacles.dig", "--routine", "rock_run"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
}

#[test]
fn usage_errors_exit_2_and_missing_files_exit_1() {
    assert_eq!(Run::new(&["frobnicate"]).code(), 2);
    assert_eq!(Run::new(&["plan"]).code(), 2);
    let run = Run::new(&["check", "no/such/file.dig"]);
    assert_eq!(run.code(), 1);
    assert!(run.stderr().contains("no/such/file.dig"), "{}", run.stderr());
}

#[test]
fn plan_warns_about_preflight_but_still_writes_the_plan() {
    let run = Run::new(&["plan", "--color", "never", "tests/fixtures/plan/unreachable.dig"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    assert!(
        run.stderr().starts_with("Warning: preflight refuses"),
        "{}",
        run.stderr()
    );
    assert!(run.stdout().starts_with("t,x,y,z,qx,qy,qz,qw,phase\n"));
}

/// The same class of mistake gives the same exit code in every subcommand: a flag that names
/// something that does not exist (or is not of its kind) is a command-line error, 2; a script
/// that does not check is 1. `run` and `emulate` refuse before connecting or binding.
#[test]
fn the_same_mistake_exits_with_the_same_code_in_every_subcommand() {
    let file = "scripts/paper/ablation.dig";
    let wrong_routine: [&[&str]; 5] = [
        &["plan", file, "--routine", "raic_pdss"],
        &["sim", file, "--routine", "raic_pdss"],
        &["plot", file, "--routine", "raic_pdss", "-o", "/nonexistent/x.svg"],
        &["run", file, "--routine", "raic_pdss", "--robot", "127.0.0.1"],
        &["sweep", file, "--routine", "raic_pdss", "--set", "dive.curve=0.5"],
    ];
    for args in wrong_routine {
        let run = Run::new(args);
        assert_eq!(run.code(), 2, "{args:?}: {}", run.stderr());
        assert!(
            run.stderr().contains("did you mean `raic_pds`"),
            "{args:?}: {}",
            run.stderr()
        );
    }
    let wrong_terrain: [&[&str]; 3] = [
        &["sim", file, "--routine", "raic_pds", "--terrain", "gravle"],
        &[
            "sweep",
            file,
            "--routine",
            "raic_pds",
            "--set",
            "dive.curve=0.5",
            "--terrain",
            "gravle",
        ],
        &["emulate", "--bind", "127.0.0.9", "--terrain", "gravle"],
    ];
    for args in wrong_terrain {
        let run = Run::new(args);
        assert_eq!(run.code(), 2, "{args:?}: {}", run.stderr());
        assert!(run.stderr().contains("--terrain"), "{args:?}: {}", run.stderr());
    }
    let not_a_controller: [&[&str]; 2] = [
        &["sim", file, "--routine", "raic_pds", "--controller", "gravel"],
        &[
            "sweep",
            file,
            "--routine",
            "raic_pds",
            "--set",
            "dive.curve=0.5",
            "--controller",
            "gravel",
        ],
    ];
    for args in not_a_controller {
        let run = Run::new(args);
        assert_eq!(run.code(), 2, "{args:?}: {}", run.stderr());
        assert!(
            run.stderr().contains("not a controller"),
            "{args:?}: {}",
            run.stderr()
        );
    }
    let bad = support::repo().join("tests/fixtures/check/units.dig");
    let bad = bad.to_str().expect("a UTF-8 path");
    for command in ["plan", "sim", "plot", "sweep", "check", "test"] {
        let mut args = vec![command, bad];
        if command == "plot" {
            args.extend(["-o", "/nonexistent/x.svg"]);
        }
        if command == "sweep" {
            args.extend(["--set", "dive.curve=0.5"]);
        }
        let run = Run::new(&args);
        assert_eq!(run.code(), 1, "{args:?}: {}", run.stderr());
    }
}

/// A reader that stops reading (`shovel sim … --json | head -1`) ends every subcommand that
/// writes results quietly, with 141 (128 + SIGPIPE, as `cat` gives), never a panic; a recording
/// being written is finished all the same.
#[test]
fn a_reader_that_closes_early_ends_each_subcommand_quietly_with_141() {
    let recording = support::temp("cli", "closed-pipe.mcap");
    let sweep_out = support::temp("cli", "closed-pipe-sweep");
    let recording_arg = recording.display().to_string();
    let sweep_arg = sweep_out.display().to_string();
    let commands: [Vec<&str>; 8] = [
        vec!["check", "--format", "json", "tests/fixtures/check/ranges.dig"],
        vec!["completions", "bash"],
        vec!["test", "--format", "json", "tests/fixtures/test/outcomes.dig"],
        vec!["plan", "scripts/tutorial/01_first_scoop.dig"],
        vec![
            "sim",
            "scripts/tutorial/01_first_scoop.dig",
            "--trials",
            "3",
            "--json",
            "--record",
            &recording_arg,
        ],
        // The recording `sim` just finished, as a table.
        vec!["record", "export", &recording_arg, "--topic", "/wrench"],
        vec!["test", "tests/fixtures/test/outcomes.dig"],
        vec![
            "sweep",
            "tests/fixtures/sweep/short.dig",
            "--routine",
            "short",
            "--set",
            "dive.curve=0.5",
            "--trials",
            "1",
            "--out",
            &sweep_arg,
        ],
    ];
    for args in &commands {
        // The reading end is closed before shovel starts: its first write meets no reader. (A
        // pipe handed over open and closed after the spawn could still be held for a moment
        // by another test's child between its fork and exec, and take the write.)
        let (reader, writer) = std::io::pipe().expect("a pipe");
        drop(reader);
        let output = Command::new(env!("CARGO_BIN_EXE_shovel"))
            .args(args)
            .current_dir(support::repo())
            .stdout(writer)
            .stderr(std::process::Stdio::piped())
            .output()
            .expect("run shovel");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(141), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    let bytes = std::fs::read(&recording).expect("the recording exists");
    assert!(
        bytes.ends_with(b"\x89MCAP0\r\n"),
        "the recording is finished with its footer magic"
    );
}

/// An output that names a file the run reads — the script itself, through another spelling or
/// a hard link — is a command-line mistake (2), refused before anything is written: the script
/// is left as it was.
#[test]
fn an_output_over_an_input_is_refused_and_the_input_kept() {
    let dir = support::temp("cli", "clobber");
    std::fs::create_dir_all(&dir).expect("temp dir");
    let script = dir.join("victim.dig");
    std::fs::copy(
        support::repo().join("scripts/tutorial/01_first_scoop.dig"),
        &script,
    )
    .expect("copy");
    let tests = dir.join("tests.dig");
    std::fs::copy(support::repo().join("tests/fixtures/test/outcomes.dig"), &tests).expect("copy");
    let linked = dir.join("linked.dig");
    std::fs::hard_link(&script, &linked).expect("hard link");
    let original = std::fs::read(&script).expect("read");
    let (s, t, l) = (
        script.display().to_string(),
        tests.display().to_string(),
        linked.display().to_string(),
    );
    let same_by_another_name = format!("{}/../clobber/victim.dig", dir.display());
    let commands: [Vec<&str>; 5] = [
        vec!["sim", &s, "--record", &s],
        vec!["plan", &s, "-o", &same_by_another_name],
        vec!["plot", &s, "-o", &l],
        vec!["test", &t, "--junit", &t],
        vec!["run", &s, "--robot", "127.0.0.1", "--record", &s],
    ];
    for args in &commands {
        let run = Run::new(args);
        assert_eq!(run.code(), 2, "{args:?}: {}", run.stderr());
        assert!(
            run.stderr().contains("would overwrite"),
            "{args:?}: {}",
            run.stderr()
        );
    }
    assert_eq!(
        std::fs::read(&script).expect("read"),
        original,
        "the script is untouched"
    );
    assert_eq!(
        std::fs::read(&tests).expect("read"),
        std::fs::read(support::repo().join("tests/fixtures/test/outcomes.dig")).expect("read")
    );
}

/// `shovel completions SHELL` prints a script for each shell clap_complete knows, naming the
/// subcommands (nested ones too); nothing on standard error.
#[test]
fn completions_print_a_script_for_each_shell() {
    for shell in ["bash", "zsh", "fish", "powershell", "elvish"] {
        let run = Run::new(&["completions", shell]);
        assert_eq!(run.code(), 0, "{shell}: {}", run.stderr());
        assert!(run.stderr().is_empty(), "{shell}: {}", run.stderr());
        let script = run.stdout();
        for word in ["shovel", "check", "sweep", "merge", "--format"] {
            assert!(script.contains(word), "{shell}: no `{word}` in the script");
        }
        if shell == "bash" {
            // `shovel completions bash | bash -n`: the script parses as bash.
            let mut check = Command::new("bash")
                .arg("-n")
                .stdin(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("bash");
            use std::io::Write as _;
            check
                .stdin
                .take()
                .expect("stdin")
                .write_all(script.as_bytes())
                .expect("write the script");
            let checked = check.wait_with_output().expect("bash -n");
            assert!(
                checked.status.success(),
                "bash -n: {}",
                String::from_utf8_lossy(&checked.stderr)
            );
        }
    }
    let run = Run::new(&["completions", "tcsh"]);
    assert_eq!(run.code(), 2, "an unknown shell is a usage error");
}

/// Every page `shovel man` writes — one per subcommand, nested `sweep merge` included — is
/// checked in under docs/man/ byte for byte, and nothing else is there: a changed flag or help
/// text without regenerated pages (`cargo run -- man docs/man`) fails here.
#[test]
fn man_pages_in_docs_are_the_generated_ones_one_per_subcommand() {
    let pages = shovel::cli::man::pages().expect("the pages render");
    let written = support::temp("cli", "man");
    let out = written.display().to_string();
    let run = Run::new(&["man", &out]);
    assert_eq!(run.code(), 0, "{}", run.stderr());

    let names = |dir: &std::path::Path| {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .expect("a directory")
            .map(|e| e.expect("an entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    let mut expected: Vec<String> = pages.iter().map(|(name, _)| name.clone()).collect();
    expected.sort();
    let checked_in = support::repo().join("docs/man");
    assert_eq!(
        names(&checked_in),
        expected,
        "docs/man/ holds exactly the generated pages"
    );
    assert_eq!(
        names(&written),
        expected,
        "`shovel man DIR` writes the same pages"
    );
    for (name, text) in &pages {
        let in_docs = std::fs::read(checked_in.join(name)).expect("read a page");
        assert!(
            in_docs == *text,
            "docs/man/{name} is stale: regenerate with `cargo run -- man docs/man`"
        );
        assert_eq!(&std::fs::read(written.join(name)).expect("read a page"), text);
    }

    fn subcommand_pages(cmd: &clap::Command, prefix: &str, out: &mut Vec<String>) {
        for sub in cmd
            .get_subcommands()
            .filter(|s| !s.is_hide_set() && s.get_name() != "help")
        {
            let name = format!("{prefix}-{}", sub.get_name());
            out.push(format!("{name}.1"));
            subcommand_pages(sub, &name, out);
        }
    }
    let mut wanted = vec!["shovel.1".to_owned()];
    subcommand_pages(&cli_command(), "shovel", &mut wanted);
    assert!(wanted.contains(&"shovel-sweep-merge.1".to_owned()));
    for page in &wanted {
        assert!(expected.contains(page), "no man page {page}");
    }
}

fn cli_command() -> clap::Command {
    <shovel::cli::args::Cli as clap::CommandFactory>::command()
}

/// Every positional and flag of every subcommand says what it is for (the text `--help`, the
/// man pages and the completions show); only clap's own `--help` and `--version` are exempt.
/// Every subcommand has its one-line description and examples.
#[test]
fn every_argument_and_subcommand_is_described() {
    fn walk(cmd: &clap::Command, path: &str, missing: &mut Vec<String>) {
        for arg in cmd.get_arguments() {
            let id = arg.get_id().as_str();
            if id == "help" || id == "version" {
                continue;
            }
            if arg.get_help().is_none() && arg.get_long_help().is_none() {
                missing.push(format!("{path} {id}: no help"));
            }
        }
        if cmd.get_about().is_none() {
            missing.push(format!("{path}: no about"));
        }
        if cmd.get_after_help().is_none() && cmd.get_after_long_help().is_none() {
            missing.push(format!("{path}: no examples"));
        }
        for sub in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
            walk(sub, &format!("{path} {}", sub.get_name()), missing);
        }
    }
    let mut missing = Vec::new();
    walk(&cli_command(), "shovel", &mut missing);
    assert!(missing.is_empty(), "{missing:#?}");
}

/// The examples at the end of `--help` are commands that parse, and every repository file they
/// name exists: they can be tried from a checkout as written.
#[test]
fn help_examples_parse_and_name_files_that_exist() {
    /// Words as a shell splits them (single quotes only), up to a redirection or `&&`.
    fn words(line: &str) -> Vec<String> {
        let mut words = Vec::new();
        let mut word = String::new();
        let mut quoted = false;
        for c in line.chars() {
            match c {
                '\'' => quoted = !quoted,
                ' ' if !quoted => {
                    if !word.is_empty() {
                        words.push(std::mem::take(&mut word));
                    }
                }
                _ => word.push(c),
            }
        }
        words.push(word);
        let end = words.iter().position(|w| w == ">" || w == "&&");
        words.truncate(end.unwrap_or(words.len()));
        words
    }
    fn walk(cmd: &clap::Command, examples: &mut Vec<String>) {
        if let Some(text) = cmd.get_after_help() {
            examples.extend(
                text.to_string()
                    .lines()
                    .filter_map(|l| l.strip_prefix("  "))
                    .map(str::to_owned),
            );
        }
        for sub in cmd.get_subcommands() {
            walk(sub, examples);
        }
    }
    let mut examples = Vec::new();
    walk(&cli_command(), &mut examples);
    assert!(examples.len() > 20, "{examples:?}");
    for example in &examples {
        let words = words(example);
        assert_eq!(words[0], "shovel", "{example}");
        if let Err(err) = cli_command().try_get_matches_from(&words) {
            panic!("`{example}` does not parse: {err}");
        }
        for word in &words {
            if ["scripts/", "stdlib/", "tests/"]
                .iter()
                .any(|d| word.starts_with(d))
            {
                assert!(support::repo().join(word).exists(), "`{example}`: no {word}");
            }
        }
    }
}

/// `--version` names the package version and the commit it was built from (or `unknown`
/// outside a git checkout).
#[test]
fn version_names_the_package_version_and_the_commit() {
    let run = Run::new(&["--version"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let line = run.stdout();
    let want = format!("shovel {} (commit ", env!("CARGO_PKG_VERSION"));
    assert!(line.starts_with(&want), "{line}");
    assert!(line.trim_end().ends_with(')'), "{line}");
}

/// `--format json` is the flag for machine output in every subcommand that prints results;
/// `sim --json` and `run --json` stay as its older spelling and give the same bytes, and
/// saying both ways at once is a usage error.
#[test]
fn format_json_and_json_are_the_same_output() {
    let script = "scripts/tutorial/01_first_scoop.dig";
    let spelled = Run::new(&["sim", script, "--trials", "2", "--format", "json"]);
    let old = Run::new(&["sim", script, "--trials", "2", "--json"]);
    assert_eq!(spelled.code(), 0, "{}", spelled.stderr());
    assert_eq!(old.code(), 0, "{}", old.stderr());
    assert_eq!(spelled.stdout(), old.stdout());
    assert_eq!(spelled.stdout().lines().count(), 2);
    for line in spelled.stdout().lines() {
        let metrics: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
        assert_eq!(metrics["routine"], "first_scoop");
    }
    assert_eq!(Run::new(&["sim", script, "--json", "--format", "text"]).code(), 2);

    use clap::Parser;
    use shovel::cli::args::{Cli, Command as Sub, Format};
    for args in [
        &["shovel", "run", script, "--robot", "h", "--json"][..],
        &["shovel", "run", script, "--robot", "h", "--format", "json"],
    ] {
        match Cli::try_parse_from(args).expect("parses").command {
            Sub::Run(run) => assert_eq!(run.format(), Format::Json),
            other => panic!("{other:?}"),
        }
    }
}

/// `test --format json` is one document: every test with its expectations and what was
/// measured, and the counts; the exit code is the text output's.
#[test]
fn test_format_json_reports_every_test_and_expectation() {
    let run = Run::new(&["test", "--format", "json", "tests/fixtures/test/outcomes.dig"]);
    let text = Run::new(&["test", "tests/fixtures/test/outcomes.dig"]);
    assert_eq!(run.code(), text.code());
    let report: serde_json::Value = serde_json::from_str(&run.stdout()).expect("one JSON document");
    let tests = report["tests"].as_array().expect("tests");
    let passed = report["passed"].as_u64().expect("passed");
    let failed = report["failed"].as_u64().expect("failed");
    assert_eq!(passed + failed, tests.len() as u64);
    assert_eq!(text.stdout().matches("PASS ").count() as u64, passed);
    assert_eq!(text.stdout().matches("FAIL ").count() as u64, failed);
    for test in tests {
        assert!(test["name"].as_str().is_some(), "{test}");
        assert!(
            test["location"]
                .as_str()
                .is_some_and(|l| l.starts_with("tests/fixtures/test/outcomes.dig:")),
            "{test}"
        );
        for e in test["expectations"].as_array().expect("expectations") {
            assert!(
                e["expectation"].as_str().is_some() && e["holds"].as_bool().is_some(),
                "{e}"
            );
        }
    }
}

/// A directory with no script in it — a typo, the wrong folder — is not "checked, 0 errors":
/// `check` and `test` say so and exit 1 (the class of a missing file), also when another path
/// given does hold scripts.
#[test]
fn a_directory_without_scripts_is_an_error_for_check_and_test() {
    let dir = support::temp("cli", "no-scripts");
    std::fs::create_dir_all(dir.join("nested")).expect("temp dir");
    std::fs::write(dir.join("notes.txt"), "routine x {}").expect("write");
    let empty = dir.display().to_string();
    let good = "scripts/tutorial/01_first_scoop.dig";
    for args in [vec!["check", &empty], vec!["check", good, &empty]] {
        let run = Run::new(&args);
        assert_eq!(run.code(), 1, "{args:?}: {}", run.stderr());
        assert!(
            run.stderr()
                .contains(&format!("no .dig or .rhai file under `{empty}`")),
            "{args:?}: {}",
            run.stderr()
        );
    }
    let run = Run::new(&["check", "--format", "json", good, &empty]);
    assert_eq!(run.code(), 1);
    let report: serde_json::Value = serde_json::from_str(&run.stdout()).expect("JSON");
    assert_eq!(report["errors"], 1, "{report}");
    assert!(
        report["io_errors"][0]
            .as_str()
            .is_some_and(|e| e.contains("no .dig")),
        "{report}"
    );
    for args in [vec!["test", &empty], vec!["test", good, &empty]] {
        let run = Run::new(&args);
        assert_eq!(run.code(), 1, "{args:?}: {}", run.stderr());
        assert!(
            run.stderr().contains(&format!("no .dig file under `{empty}`")),
            "{args:?}: {}",
            run.stderr()
        );
        assert!(!run.stdout().contains("PASS"), "nothing runs: {}", run.stdout());
    }
}

/// A script with nothing in it (empty, or whitespace and comments) checks, with a warning that
/// names it: exit 0.
#[test]
fn an_empty_script_is_checked_with_a_warning_naming_it() {
    let blank = support::temp("cli", "blank.dig");
    std::fs::write(&blank, "// nothing written yet\n\n   \n").expect("write");
    let zero = support::temp("cli", "zero.dig");
    std::fs::write(&zero, "").expect("write");
    for file in [&blank, &zero] {
        let path = file.display().to_string();
        let run = Run::new(&["check", "--color", "never", &path]);
        assert_eq!(run.code(), 0, "{}", run.stderr());
        assert!(run.stderr().contains("empty: no items"), "{}", run.stderr());
        assert!(run.stderr().contains(&format!("{path}:1:1")), "{}", run.stderr());
        assert!(run.stderr().contains("0 errors, 1 warning"), "{}", run.stderr());
    }
}

/// A `.rhai` file given to `check` is checked as a user primitive — compiled in the sandbox,
/// its `params` and `offset` found, `params`' units read — not parsed as a `.dig` script;
/// its errors name file:line:col with the line. Directories include their `.rhai` files.
#[test]
fn check_of_a_rhai_file_checks_it_as_a_primitive() {
    let run = Run::new(&["check", "--color", "never", "scripts/tutorial/rake.rhai"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    assert!(run.stderr().contains("1 primitive: 0 errors"), "{}", run.stderr());

    let run = Run::new(&[
        "check",
        "--color",
        "never",
        "tests/fixtures/primitives/bad_unit.rhai",
    ]);
    assert_eq!(run.code(), 1, "{}", run.stderr());
    assert!(
        run.stderr()
            .contains("tests/fixtures/primitives/bad_unit.rhai:3:8"),
        "{}",
        run.stderr()
    );
    assert!(run.stderr().contains(r#"#{ depth: "cms" }"#), "{}", run.stderr());
    assert!(run.stderr().contains("did you mean `cm`"), "{}", run.stderr());

    let careless = support::temp("cli", "careless.rhai");
    std::fs::write(
        &careless,
        "fn params() { #{ amplitude: \"m\" } }\nfn offset(t, phase) {\n  #{ z: t }\n}\n",
    )
    .expect("write");
    let path = careless.display().to_string();
    let run = Run::new(&["check", "--color", "never", "--format", "json", &path]);
    assert_eq!(run.code(), 1, "{}", run.stderr());
    let report: serde_json::Value = serde_json::from_str(&run.stdout()).expect("JSON");
    let d = &report["diagnostics"][0];
    assert_eq!(d["file"], path.as_str(), "{report}");
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64()),
        (Some(2), Some(4)),
        "{report}"
    );
    assert!(
        d["message"]
            .as_str()
            .is_some_and(|m| m.contains("`offset` takes 3 parameters")),
        "{report}"
    );
    assert_eq!(report["primitives"], 1);

    let syntax = support::temp("cli", "syntax.rhai");
    std::fs::write(&syntax, "fn params() {\n  #{ amplitude: \"m\" \n}\n").expect("write");
    let path = syntax.display().to_string();
    let run = Run::new(&["check", "--color", "never", &path]);
    assert_eq!(run.code(), 1, "{}", run.stderr());
    assert!(run.stderr().contains(&format!("{path}:")), "{}", run.stderr());
    assert!(run.stderr().contains("cannot be compiled"), "{}", run.stderr());

    // The stdlib's primitives are checked with the rest of stdlib/.
    let run = Run::new(&["check", "stdlib/"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    assert!(run.stderr().contains("3 primitives"), "{}", run.stderr());
}

/// Careless input gets a message that says where: a script saved as Latin-1 names the line and
/// column of the first byte that is not UTF-8, and a missing path under `--format json` is
/// still a JSON report (its `io_errors`), with exit 1.
#[test]
fn careless_input_is_reported_where_it_is_and_in_the_format_asked() {
    let latin1 = support::temp("cli", "latin1.dig");
    std::fs::write(&latin1, b"// the angle\nlet attack = 30\xb0\n").expect("write");
    let run = Run::new(&["check", latin1.to_str().expect("utf-8")]);
    assert_eq!(run.code(), 1, "{}", run.stderr());
    assert!(
        run.stderr()
            .contains("not UTF-8 text: line 2, column 16 (byte 0xb0)"),
        "{}",
        run.stderr()
    );

    let run = Run::new(&["check", "--format", "json", "nosuch.dig"]);
    assert_eq!(run.code(), 1);
    let report: serde_json::Value = serde_json::from_str(&run.stdout()).expect("a JSON report");
    assert_eq!(report["errors"], 1);
    assert!(
        report["io_errors"][0]
            .as_str()
            .is_some_and(|e| e.contains("nosuch.dig")),
        "{report}"
    );
}

/// Garbage given as a script (here 2,000 random characters on one line) makes dozens of
/// errors, each repeating its long line: the terminal gets the first ten and a count of the
/// rest, and `--format json` still lists every one.
#[test]
fn garbage_input_shows_ten_reports_and_counts_the_rest() {
    let path = support::temp("cli", "random.dig");
    let alphabet = b"abcdefghij{}();:,. 0123456789=+-*/\"";
    let mut state: u64 = 1;
    let text: String = (0..2000)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            char::from(alphabet[(state >> 33) as usize % alphabet.len()])
        })
        .collect();
    std::fs::write(&path, text).expect("write");
    let file = path.to_str().expect("utf-8");
    let json = Run::new(&["check", "--format", "json", file]);
    let report: serde_json::Value = serde_json::from_str(&json.stdout()).expect("a JSON report");
    let all = report["diagnostics"].as_array().map_or(0, Vec::len);
    assert!(all > 10, "{all} diagnostics: not enough to test the cap");
    let run = Run::new(&["check", file]);
    assert_eq!(run.code(), 1);
    let stderr = run.stderr();
    assert_eq!(stderr.matches("Error:").count(), 10, "{stderr}");
    assert!(stderr.contains(&format!("and {} more in", all - 10)), "{stderr}");
    assert!(stderr.len() < 40_000, "{} bytes", stderr.len());
}

/// A misspelt `--set` key is one error, in the flag, with the field it was meant for.
#[test]
fn a_misspelt_set_key_is_one_error_with_a_suggestion() {
    let out = support::temp("cli", "misspelt-set");
    let run = Run::new(&[
        "sweep",
        "scripts/paper/primitives.dig",
        "--routine",
        "swivel_amplitude_low",
        "--set",
        "swivel.amplitdue=pi/16 rad",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(run.code(), 2, "{}", run.stderr());
    assert_eq!(run.stderr().matches("Error:").count(), 1, "{}", run.stderr());
    assert!(
        run.stderr().contains("did you mean `amplitude`?"),
        "{}",
        run.stderr()
    );
}
