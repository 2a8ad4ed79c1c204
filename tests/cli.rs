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
    let commands: [Vec<&str>; 5] = [
        vec!["check", "--format", "json", "tests/fixtures/check/ranges.dig"],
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
