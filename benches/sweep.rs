//! The Fig. 4-sized sweep (`cargo bench --bench sweep`): the five panels of
//! `scripts/paper/primitives.dig` — swivel amplitude, swivel frequency, twist amplitude, twist
//! frequency, dive curve — each three levels plus the PDS baseline, on pebbles, gravel, slate and
//! mulch, six trials each: 5 × 4 × 4 × 6 = 480 trials, run as a user runs them, through the
//! `shovel sweep` binary (check, preflight, the parallel trials, CSV and SVG). Goal: under 30 s
//! for all five on the project's 2-core machine.

use std::path::PathBuf;
use std::process::Command;

fn main() {
    divan::main();
}

/// The panels as `--routine`, `--set` pairs; the baseline is always `pds`.
pub const PANELS: [(&str, &str); 5] = [
    (
        "swivel_amplitude_low",
        "swivel.amplitude=pi/16 rad,pi/8 rad,3*pi/16 rad",
    ),
    (
        "swivel_amplitude_low",
        "swivel.frequency=pi rad/s,2*pi rad/s,4*pi rad/s",
    ),
    (
        "twist_amplitude_low",
        "twist.amplitude=pi/12 rad,pi/6 rad,pi/4 rad",
    ),
    (
        "twist_amplitude_low",
        "twist.frequency=pi rad/s,2*pi rad/s,4*pi rad/s",
    ),
    ("dive_low", "dive.curve=0.33,0.66,1.0"),
];

fn sweep(panel: usize, out: &std::path::Path) {
    let (routine, set) = PANELS[panel];
    let status = Command::new(env!("CARGO_BIN_EXE_shovel"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "sweep",
            "scripts/paper/primitives.dig",
            "--routine",
            routine,
            "--baseline",
            "pds",
        ])
        .args([
            "--set",
            set,
            "--terrain",
            "pebbles,gravel,slate,mulch",
            "--trials",
            "6",
            "--out",
        ])
        .arg(out.join(format!("panel-{}", panel + 1)))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .expect("run shovel sweep");
    assert!(status.success(), "panel {} failed: {status}", panel + 1);
}

fn out_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shovel-bench-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// All five panels, one after the other, each in parallel over its 96 trials.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn fig4_five_panels() {
    let dir = out_dir();
    for panel in 0..PANELS.len() {
        sweep(panel, &dir);
    }
}
