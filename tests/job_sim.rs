//! Jobs in the simulator (`run::job`): scoop after scoop on one terrain that remembers, the
//! whole job preflighted before the first scoop, and the stop policies. The physics stated: a
//! scoop where one was dug finds the kerf and brings up less; scoops on untouched ground fill as
//! on a fresh bed; every dumped cm³ left the bed.

use crate::support;
use shovel::job::{AfterStop, Dump, Job, JobEnd, Surface};
use shovel::run::job::{JobTrial, plan_job, simulate_job};
use shovel::run::simulate::{Pace, SimArm, TrialSetup, simulate_trial};
use std::sync::atomic::AtomicBool;

const ABLATION: &str = "scripts/paper/ablation.dig";

fn ablation(name: &str) -> shovel::routine::Routine {
    support::routine(&support::repo().join(ABLATION), name)
}

fn terrain(name: &str) -> shovel::terrain::spec::Terrain {
    shovel::check::terrain::stdlib_terrain(name).expect("a stdlib terrain")
}

fn setup(seed: u64) -> TrialSetup {
    TrialSetup {
        seed,
        pace: Pace::Fast,
        arm: SimArm::ideal(),
    }
}

/// `routine` at each of `entries` (its own entry moved by (dx, dy) m), with `after_stop`.
fn job(routine: &str, offsets: &[(f64, f64)], after_stop: AfterStop) -> Job {
    let routine = ablation(routine);
    let entries = offsets
        .iter()
        .map(|(dx, dy)| {
            let mut start = routine.start;
            start.entry.x += dx;
            start.entry.y += dy;
            start
        })
        .collect();
    let scoops = offsets.len();
    Job {
        name: "test".into(),
        span: routine.span,
        routines: vec![routine],
        entries,
        scoops,
        surface: Surface::Assume,
        dump: Dump {
            at: nalgebra::Vector3::new(0.30, -0.55, 0.0),
            tilt_rad: 120f64.to_radians(),
            hold_s: 1.0,
            shake: None,
        },
        end: JobEnd::Home,
        after_stop,
        target_volume_cm3: None,
        time_budget_s: None,
    }
}

fn settings() -> shovel::robot::approach::ApproachSettings {
    shovel::robot::config::RobotConfig::default().approach.settings()
}

fn run_job(job: &Job, terrain_name: &str, seed: u64) -> JobTrial {
    let plan = plan_job(job, &job.routines[0].cell.home, &settings()).unwrap_or_else(|e| panic!("{e}"));
    simulate_job(
        job,
        &plan,
        &terrain(terrain_name),
        &setup(seed),
        None,
        &AtomicBool::new(false),
    )
    .expect("simulates")
}

fn volumes(trial: &JobTrial) -> Vec<f64> {
    trial
        .scoops
        .iter()
        .map(|s| s.metrics.volume_cm3.unwrap_or(f64::NAN))
        .collect()
}

/// Six scoops at one entry point with the surface assumed where it was: the first fills as a
/// single trial does (same bed, same seed). The pebbles spilled back into its kerf let the next
/// two fill again, each cutting deeper, until the trench reaches the plan's depth; from the
/// fourth on the scoop moves through its own empty trench and brings up under a tenth of the
/// first. Fresh beds would give the first's volume every time. Nothing is made or lost: the bed
/// fell by what was dumped, what is still held, heaped and falling, and what left the box.
#[test]
fn scoops_at_one_spot_dig_a_trench_down_to_the_plan_and_then_cut_air() {
    let trial = run_job(&job("raic_pds", &[(0.0, 0.0); 6], AfterStop::Skip), "pebbles", 0);
    let v = volumes(&trial);
    assert_eq!(v.len(), 6, "{trial:?}");
    let routine = ablation("raic_pds");
    let planned = shovel::pipeline::compile_and_preflight(&routine, &shovel::robot::preflight::HOME)
        .expect("preflight");
    let single = simulate_trial(
        &routine,
        &planned,
        &terrain("pebbles"),
        0,
        Pace::Fast,
        None,
        &AtomicBool::new(false),
    )
    .expect("simulates")
    .metrics;
    assert!(
        (v[0] - single.volume_cm3.expect("a volume")).abs() < 1e-9,
        "{v:?} vs {single:?}"
    );
    assert!(v[2] <= v[0], "{v:?}");
    assert!(
        v[3..].iter().all(|later| *later < 0.1 * v[0]),
        "the trench is dug: {v:?}"
    );
    assert!((trial.total_volume_cm3 - v.iter().sum::<f64>()).abs() < 1e-9);
    let b = trial.balance;
    assert!((b.dumped * 1e6 - trial.total_volume_cm3).abs() < 1e-6, "{b:?}");
    let accounted = b.dumped + b.held + b.heaped + b.falling + b.lost;
    assert!((b.bed_loss - accounted).abs() < 1e-9, "{b:?}");
}

/// Scoops side by side, 15 cm apart across the drag (the scoop is narrower): each cuts untouched
/// ground and fills as the first does, to 10 %.
#[test]
fn scoops_on_untouched_ground_each_fill_as_on_a_fresh_bed() {
    let trial = run_job(
        &job(
            "raic_pds",
            &[(0.0, -0.15), (0.0, 0.0), (0.0, 0.15)],
            AfterStop::Skip,
        ),
        "pebbles",
        0,
    );
    let v = volumes(&trial);
    assert_eq!(v.len(), 3, "{trial:?}");
    for later in &v[1..] {
        assert!((later - v[0]).abs() < 0.1 * v[0], "{v:?}");
    }
}

/// Preflight covers the whole job: with its 7th entry (inside the box, in its far corner) beyond
/// the arm's reach the job is refused before the first scoop, naming scoop 7 and where it is.
#[test]
fn a_job_whose_seventh_scoop_is_out_of_reach_is_refused_naming_it() {
    let path = support::repo().join("tests/fixtures/jobs/seventh_unreachable.dig");
    let job = shovel::load_job(&path, Some("seven")).expect("checks");
    let Err(refused) = plan_job(&job, &job.routines[0].cell.home, &settings()) else {
        panic!("the job was planned, but its seventh entry is out of reach");
    };
    assert_eq!(
        (refused.scoop, refused.part.as_str()),
        (7, "the scoop"),
        "{refused}"
    );
    let said = refused.to_string();
    assert!(
        said.starts_with("scoop 7 at (0.750, 0.450, -0.100) m, heading 180.0°: the scoop: "),
        "{said}"
    );
    assert!(said.contains("a UR5e reaches about 0.85 m"), "{said}");
    // The same from the command line: nothing runs, the job's line is named.
    let out = support::shovel(&[
        "sim",
        "tests/fixtures/jobs/seventh_unreachable.dig",
        "--job",
        "seven",
    ]);
    let stderr = support::text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("preflight refuses job `seven`: scoop 7 at (0.750, 0.450, -0.100) m"),
        "{stderr}"
    );
    assert!(stderr.contains("seventh_unreachable.dig:5:5"), "{stderr}");
    assert!(out.stdout.is_empty(), "nothing ran");
}

/// The policies after a protective stop, on gravel where plain RAIC + PDS stops in most trials:
/// `retry` runs the same entry again with the primitives, `skip` goes on to the next entry,
/// `stop` ends the job there.
#[test]
fn after_a_protective_stop_the_job_retries_skips_or_stops_as_told() {
    // The first seed whose first scoop stops (deterministic: the seed decides the bed).
    let offsets = [(0.0, -0.15), (0.0, 0.15)];
    let seed = (0..12)
        .find(|seed| {
            run_job(&job("raic_pds", &offsets[..1], AfterStop::Skip), "gravel", *seed).scoops[0]
                .metrics
                .pstop
        })
        .expect("a seed in 0–11 where RAIC + PDS stops on gravel");

    let retry = AfterStop::Retry(Box::new(ablation("raic_primitives")));
    let trial = run_job(&job("raic_pds", &offsets, retry), "gravel", seed);
    let first_two: Vec<(usize, bool, &str)> = trial
        .scoops
        .iter()
        .take(2)
        .map(|s| (s.scoop, s.retry, s.metrics.routine.as_str()))
        .collect();
    assert_eq!(
        first_two,
        [(1, false, "raic_pds"), (1, true, "raic_primitives")],
        "{trial:?}"
    );
    assert!(trial.scoops.iter().all(|s| s.scoop <= 2), "{trial:?}");

    let skipped = run_job(&job("raic_pds", &offsets, AfterStop::Skip), "gravel", seed);
    let order: Vec<(usize, bool)> = skipped.scoops.iter().map(|s| (s.scoop, s.retry)).collect();
    assert_eq!(order, [(1, false), (2, false)]);

    let stopped = run_job(&job("raic_pds", &offsets, AfterStop::Stop), "gravel", seed);
    assert_eq!(stopped.scoops.len(), 1);
    assert_eq!(
        stopped.ended_early.as_deref(),
        Some("a protective stop in scoop 1")
    );
}

/// A volume target ends the job once the dumped total reaches it.
#[test]
fn a_volume_target_ends_the_job_once_reached() {
    let mut two_needed = job(
        "raic_pds",
        &[(0.0, -0.15), (0.0, 0.0), (0.0, 0.15)],
        AfterStop::Skip,
    );
    two_needed.target_volume_cm3 = Some(200.0);
    let trial = run_job(&two_needed, "pebbles", 0);
    assert_eq!(trial.scoops.len(), 2, "{trial:?}");
    assert!(trial.total_volume_cm3 >= 200.0);
    assert!(
        trial
            .ended_early
            .as_deref()
            .is_some_and(|e| e.contains("the target 200 cm³ reached")),
        "{trial:?}"
    );
}
