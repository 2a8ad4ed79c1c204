//! `shovel plot` as users run it: a script routine's side and top views and a
//! recording's traces, read back from the SVG as XML; and the clear errors for a missing file,
//! a file that is neither a script nor a recording, and an MCAP file that is not a shovel run.

use crate::support;

use support::{shovel, text};

use shovel::plot::{routine, style, traces};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Output;

fn temp(name: &str) -> PathBuf {
    support::temp("plot", name)
}

fn arg(path: &Path) -> &str {
    path.to_str().expect("a UTF-8 temp path")
}

/// The SVG's `<text>` contents and its elements, as a plot reader sees them.
struct Svg {
    texts: Vec<String>,
    /// (tag, fill, stroke) of every element.
    shapes: Vec<(String, String, String)>,
}

impl Svg {
    fn read(path: &Path) -> Svg {
        let source = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let doc = roxmltree::Document::parse(&source).unwrap_or_else(|e| panic!("not XML: {e}"));
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        let mut texts = Vec::new();
        let mut shapes = Vec::new();
        for node in doc.descendants().filter(|n| n.is_element()) {
            let tag = node.tag_name().name().to_owned();
            if tag == "text" {
                texts.push(node.text().unwrap_or("").trim().to_owned());
            }
            let attr = |name| node.attribute(name).unwrap_or("").to_uppercase();
            shapes.push((tag, attr("fill"), attr("stroke")));
        }
        Svg { texts, shapes }
    }

    fn has_text(&self, wanted: &str) -> bool {
        self.texts.iter().any(|t| t == wanted)
    }

    fn count(&self, tag: &str, fill_in: &BTreeSet<String>) -> usize {
        self.shapes
            .iter()
            .filter(|(t, fill, _)| t == tag && fill_in.contains(fill))
            .count()
    }
}

const FIRST_SCOOP: &str = "scripts/tutorial/01_first_scoop.dig";
const ABLATION: &str = "scripts/paper/ablation.dig";

#[test]
fn a_script_routine_plots_a_side_and_a_top_view_with_every_scoop_outline_tinted() {
    let out_path = temp("first_scoop.svg");
    let out = shovel(&["plot", FIRST_SCOOP, "-o", arg(&out_path)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let svg = Svg::read(&out_path);
    for title in [routine::SIDE_VIEW, routine::TOP_VIEW] {
        assert!(svg.has_text(title), "panel `{title}` missing: {:?}", svg.texts);
    }
    for label in [routine::EDGE_PATH, routine::TERRAIN_BOX, routine::SURFACE] {
        assert!(svg.has_text(label), "legend entry `{label}` missing");
    }

    // The same figure built through the library: one tinted polygon per outline per view.
    let (_, routines, diagnostics) = support::check(&support::repo().join(FIRST_SCOOP));
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let trajectory = shovel::compile::compile(&routines[0]).expect("compiles");
    let figure = routine::figure(&routines[0], &trajectory, routine::outline_step(trajectory.len()));
    let outlines: Vec<_> = figure.panels.iter().flat_map(|p| p.outlines.iter()).collect();
    let tints: BTreeSet<String> = outlines
        .iter()
        .map(|o| style::tint_color(o.tint).hex().to_uppercase())
        .collect();
    assert!(outlines.len() >= 2 * 20, "{} outlines", outlines.len());
    assert_eq!(svg.count("polygon", &tints), outlines.len());
    assert!(
        svg.texts.iter().any(|t| t.contains("routine `first_scoop`")),
        "{:?}",
        svg.texts
    );
}

#[test]
fn routine_picks_one_of_several_and_a_wrong_name_is_a_usage_error() {
    let out_path = temp("raic_primitives.svg");
    let out = shovel(&[
        "plot",
        ABLATION,
        "--routine",
        "raic_primitives",
        "-o",
        arg(&out_path),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let svg = Svg::read(&out_path);
    assert!(svg.texts.iter().any(|t| t.contains("raic_primitives")));

    let out = shovel(&["plot", ABLATION, "-o", arg(&temp("none.svg"))]);
    assert_eq!(out.status.code(), Some(2), "several routines and none chosen");
    assert!(text(&out.stderr).contains("--routine"), "{}", text(&out.stderr));
}

#[test]
fn a_recording_plots_plan_attractor_tool_wrench_and_gains_with_phases_and_the_pstop() {
    // RAIC + PDS on gravel, seed 1: the plan runs through penetration and drag while the tool
    // stalls, and the arm stops when the plan scoops (tests/raic_stall.rs).
    let recording = temp("raic_pds.mcap");
    let out = shovel(&[
        "sim",
        ABLATION,
        "--routine",
        "raic_pds",
        "--terrain",
        "gravel",
        "--seed",
        "1",
        "--record",
        arg(&recording),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out_path = temp("raic_pds.svg");
    let out = shovel(&["plot", arg(&recording), "-o", arg(&out_path)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));

    let svg = Svg::read(&out_path);
    let titles = traces::POSITION.into_iter().chain([
        traces::FORCE,
        traces::TORQUE,
        traces::FEEDFORWARD,
        traces::FEEDBACK,
    ]);
    for title in titles {
        assert!(svg.has_text(title), "panel `{title}` missing: {:?}", svg.texts);
    }
    for label in [
        traces::PLAN,
        traces::ATTRACTOR,
        traces::TOOL,
        traces::FORCE_NORM,
        traces::TORQUE_NORM,
        "rz",
    ] {
        assert!(svg.has_text(label), "series `{label}` missing");
    }
    // The cell's limits (stdlib `lab`: 60 N, 10 N·m) come from the recording's metadata.
    assert!(
        svg.has_text("P-stop limit 60 N") && svg.has_text("P-stop limit 10 N·m"),
        "{:?}",
        svg.texts
    );
    assert!(svg.has_text(traces::PSTOP));
    assert!(
        svg.texts.iter().any(|t| t.contains("P-stop at t =")),
        "{:?}",
        svg.texts
    );
    // Penetration and drag are shaded in all seven panels and named once.
    for phase in ["penetrate", "drag"] {
        assert_eq!(svg.texts.iter().filter(|t| *t == phase).count(), 1, "{phase}");
        let color = BTreeSet::from([style::phase_color(phase).hex().to_uppercase()]);
        assert_eq!(svg.count("rect", &color), 7, "{phase} bands");
    }
}

fn assert_user_error(out: &Output, needles: &[&str]) {
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "`{needle}` not in: {stderr}");
    }
}

#[test]
fn a_missing_file_is_a_clear_error_and_writes_nothing() {
    let out_path = temp("missing.svg");
    let out = shovel(&["plot", "no/such/run.mcap", "-o", arg(&out_path)]);
    assert_user_error(&out, &["cannot read `no/such/run.mcap`"]);
    assert!(!out_path.exists());
}

#[test]
fn a_file_that_is_neither_a_script_nor_a_recording_is_refused_by_name() {
    let notes = temp("notes.txt");
    std::fs::write(&notes, "not a plot input\n").expect("write");
    let out = shovel(&["plot", arg(&notes), "-o", arg(&temp("notes.svg"))]);
    assert_user_error(
        &out,
        &["notes.txt", "neither a `.dig` script nor an MCAP recording"],
    );

    let fake = temp("fake.mcap");
    std::fs::write(&fake, "routine r {}\n").expect("write");
    let out = shovel(&["plot", arg(&fake), "-o", arg(&temp("fake.svg"))]);
    assert_user_error(&out, &["fake.mcap", "not an MCAP file"]);
}

#[test]
fn an_mcap_file_without_the_run_channels_is_not_a_shovel_recording() {
    let path = temp("foreign.mcap");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&path).expect("create"));
        let mut writer = mcap::Writer::new(file).expect("writer");
        let channel = writer
            .add_channel(0, "/plan", "json", &Default::default())
            .expect("channel");
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        };
        let plan = br#"{"pose": {"position": {"x": 0.6, "y": 0, "z": -0.1}}}"#;
        writer.write_to_known_channel(&header, plan).expect("message");
        writer.finish().expect("finish");
    }
    let out = shovel(&["plot", arg(&path), "-o", arg(&temp("foreign.svg"))]);
    assert_user_error(
        &out,
        &["foreign.mcap", "not a shovel recording", "`/wrench`", "`/gains`"],
    );
    let stderr = text(&out.stderr);
    assert!(!stderr.contains("`/plan`"), "`/plan` is there: {stderr}");
}

#[test]
fn routine_on_a_recording_is_a_usage_error() {
    let path = temp("usage.mcap");
    let out = shovel(&["sim", FIRST_SCOOP, "--record", arg(&path)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = shovel(&[
        "plot",
        arg(&path),
        "--routine",
        "first_scoop",
        "-o",
        arg(&temp("usage.svg")),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
}
