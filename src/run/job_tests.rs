//! The job planner and the job in the simulator, on small jobs of the paper routine: what the
//! plan proves and times, and what each ending rule and policy does to the run.

use super::*;
use crate::compile::test_routines::stdlib_paper_routine;
use crate::job::{Dump, Touch};
use crate::robot::config::RobotConfig;
use crate::run::simulate::{Pace, SimArm};
use nalgebra::Vector3;

fn settings() -> ApproachSettings {
    RobotConfig::default().approach.settings()
}

/// The paper routine at `offsets` (dy, m) across its own entry, the dump beside the box.
fn job(offsets: &[f64], surface: Surface) -> Job {
    let routine = stdlib_paper_routine();
    let entries: Vec<Start> = offsets
        .iter()
        .map(|dy| {
            let mut start = routine.start;
            start.entry.y += dy;
            start
        })
        .collect();
    Job {
        name: "unit".into(),
        span: routine.span,
        scoops: entries.len(),
        routines: vec![routine],
        entries,
        surface,
        dump: Dump {
            at: Vector3::new(0.30, -0.55, 0.0),
            tilt_rad: 100f64.to_radians(),
            hold_s: 0.5,
            shake: None,
        },
        end: JobEnd::Home,
        after_stop: AfterStop::Skip,
        target_volume_cm3: None,
        time_budget_s: None,
    }
}

const TOUCH: Touch = Touch {
    speed_m_s: 0.01,
    force_n: 5.0,
    above_m: 0.02,
    depth_m: 0.05,
};

fn planned(job: &Job) -> JobPlan {
    plan_job(job, &job.routines[0].cell.home, &settings()).unwrap_or_else(|e| panic!("{e}"))
}

fn simulate(job: &Job, plan: &JobPlan, terrain: &str) -> JobTrial {
    let terrain = crate::check::terrain::stdlib_terrain(terrain).expect("a stdlib terrain");
    let setup = TrialSetup {
        seed: 0,
        pace: Pace::Fast,
        arm: SimArm::ideal(),
    };
    simulate_job(job, plan, &terrain, &setup, None, &AtomicBool::new(false)).expect("simulates")
}

#[test]
fn the_plan_proves_and_times_every_scoop_its_approach_and_dump_and_the_move_home() {
    let job = job(&[-0.1, 0.1], Surface::Assume);
    let plan = planned(&job);
    assert_eq!(plan.scoops.len(), 2);
    for (scoop, entry) in plan.scoops.iter().zip(&job.entries) {
        assert_eq!(scoop.entry, *entry);
        assert_eq!(
            scoop.scoop.routine.start, *entry,
            "the routine is placed at its entry"
        );
        assert!(scoop.retry.is_none());
        // A joint move and a 5 cm descent at 1 cm/s, at least; a tilt there and back.
        assert!(
            scoop.approach_s > 5.0 && scoop.approach_s < 60.0,
            "{}",
            scoop.approach_s
        );
        assert!(
            scoop.dump_s > 2.0 * 0.5 && scoop.dump_s < 60.0,
            "{}",
            scoop.dump_s
        );
    }
    assert!(plan.home_s > 0.2, "{}", plan.home_s);
    // Exactly: the first approach from home, the move home from where the last dump ends.
    let first = &plan.scoops[0].scoop;
    let entry_pose = first.planned.trajectory().samples[0].pose;
    let (tool, cell) = (&first.routine.tool, &first.routine.cell);
    let approach = crate::robot::approach::plan(
        &cell.home,
        &entry_pose,
        first.planned.entry_joints(),
        tool,
        cell,
        &settings(),
    )
    .expect("approach");
    let samples = approach.rise.len() + approach.joint_move.len() + approach.descent.len();
    assert!((plan.scoops[0].approach_s - samples as f64 * DT).abs() < 1e-12);
    let last = &plan.scoops[1].scoop;
    let end = *last.planned.joints().last().expect("joints");
    let dumped = dump::plan(
        &end,
        &job.dump,
        last.routine.start.heading,
        tool,
        cell,
        &settings(),
    )
    .expect("dump");
    assert!((plan.scoops[1].dump_s - dumped.duration_s()).abs() < 1e-12);
    let home = retract::home(
        &dumped.end(&end),
        tool,
        cell,
        settings().rise_speed_m_s,
        settings().joint_speed_rad_s,
    )
    .expect("home");
    assert!(
        (plan.home_s - home.targets().len() as f64 * DT).abs() < 1e-12,
        "{}",
        plan.home_s
    );
    let stay = Job {
        end: JobEnd::Stay,
        ..job.clone()
    };
    assert_eq!(
        super::plan_job(&stay, &stay.routines[0].cell.home, &settings())
            .map(|p| p.home_s)
            .ok(),
        Some(0.0)
    );
    // More scoops than entries: the entries are used again, in order.
    let twice = Job { scoops: 4, ..job };
    let plan = planned(&twice);
    let ys: Vec<f64> = plan.scoops.iter().map(|s| s.entry.entry.y).collect();
    assert_eq!(ys, [-0.1, 0.1, -0.1, 0.1]);
}

#[test]
fn a_refusal_names_the_scoop_its_entry_and_the_part_that_failed() {
    // The third entry far out in the box's corner, beyond the arm's reach.
    let mut far = job(&[0.0, 0.1], Surface::Assume);
    far.entries.push(Start {
        entry: Vector3::new(0.75, 0.45, -0.10),
        heading: far.entries[0].heading,
    });
    far.scoops = 3;
    let refused = plan_job(&far, &far.routines[0].cell.home, &settings()).expect_err("out of reach");
    assert_eq!((refused.scoop, refused.part.as_str()), (3, "the scoop"));
    assert!(
        refused
            .to_string()
            .starts_with("scoop 3 at (0.750, 0.450, -0.100) m, heading 180.0°: the scoop: "),
        "{refused}"
    );
    // A touch proves the deepest surface it may find too: 20 cm below is under the box's floor.
    let deep = job(
        &[0.0],
        Surface::Touch(Touch {
            depth_m: 0.2,
            ..TOUCH
        }),
    );
    let refused = plan_job(&deep, &deep.routines[0].cell.home, &settings()).expect_err("too deep");
    assert_eq!(refused.part, "the scoop on the deepest surface a touch may find");
    // A dump out of reach is the dump's refusal.
    let mut unreachable = job(&[0.0], Surface::Assume);
    unreachable.dump.at = Vector3::new(2.0, 0.0, 0.0);
    let refused = plan_job(&unreachable, &unreachable.routines[0].cell.home, &settings()).expect_err("dump");
    assert_eq!((refused.scoop, refused.part.as_str()), (1, "the dump"));
}

#[test]
fn a_job_dumps_every_load_and_counts_its_time() {
    let job = job(&[-0.15, 0.15], Surface::Assume);
    let plan = planned(&job);
    let trial = simulate(&job, &plan, "pebbles");
    assert_eq!(trial.scoops.len(), 2);
    let sum: f64 = trial
        .scoops
        .iter()
        .map(|s| s.metrics.volume_cm3.unwrap_or(f64::NAN))
        .sum();
    assert!(
        (trial.total_volume_cm3 - sum).abs() < 1e-9 && sum > 200.0,
        "{trial:?}"
    );
    assert!((trial.balance.dumped * 1e6 - sum).abs() < 1e-6);
    let expected: f64 = plan
        .scoops
        .iter()
        .zip(&trial.scoops)
        .map(|(p, s)| p.approach_s + s.metrics.duration_s + p.dump_s)
        .sum::<f64>()
        + plan.home_s;
    assert!(
        (trial.duration_s - expected).abs() < 1e-9,
        "{} vs {expected}",
        trial.duration_s
    );
    assert_eq!((trial.pstops, trial.ended_early.as_deref()), (0, None));
    let last = trial.scoops.last().expect("a scoop");
    assert!((last.job_time_s + plan.home_s - trial.duration_s).abs() < 1e-9);
    assert_eq!(trial.scoops[1].scoop, 2);
    assert!(
        trial.surface.heights.len() as u32 == trial.surface.columns * trial.surface.rows
            && !trial.surface.heights.is_empty()
    );
}

#[test]
fn a_volume_target_and_a_time_budget_end_the_job_early_and_say_why() {
    let base = job(&[-0.15, 0.0, 0.15], Surface::Assume);
    let plan = planned(&base);
    let target = Job {
        target_volume_cm3: Some(100.0),
        ..base.clone()
    };
    let trial = simulate(&target, &plan, "pebbles");
    assert_eq!(trial.scoops.len(), 1, "{trial:?}");
    assert!(
        trial
            .ended_early
            .as_deref()
            .is_some_and(|e| e.contains("the target 100 cm³ reached")),
        "{trial:?}"
    );
    // A budget that fits one scoop's approach, run and dump, not two.
    let one = plan.scoops[0].approach_s
        + plan.scoops[0].scoop.planned.trajectory().duration()
        + plan.scoops[0].dump_s;
    let budget = Job {
        time_budget_s: Some(one * 1.5),
        ..base.clone()
    };
    let trial = simulate(&budget, &plan, "pebbles");
    assert_eq!(trial.scoops.len(), 1, "{trial:?}");
    assert!(
        trial
            .ended_early
            .as_deref()
            .is_some_and(|e| e.starts_with("scoop 2 would end at")),
        "{trial:?}"
    );
    // Two and a half scoops' worth: two run (the job time so far and the next scoop's plan add
    // up), the third would not fit.
    let two = Job {
        time_budget_s: Some(one * 2.5),
        ..base
    };
    let trial = simulate(&two, &plan, "pebbles");
    assert_eq!(trial.scoops.len(), 2, "{trial:?}");
    assert!(
        trial
            .ended_early
            .as_deref()
            .is_some_and(|e| e.starts_with("scoop 3 would end at")),
        "{trial:?}"
    );
}

#[test]
fn a_touch_finds_the_surface_by_force_and_the_scoop_starts_there() {
    let job = job(&[0.0], Surface::Touch(TOUCH));
    let plan = planned(&job);
    // The approach with a touch ends over the entry: its descent is the touch's, timed as it runs.
    let assumed = planned(&Job {
        surface: Surface::Assume,
        ..job.clone()
    });
    let first = &assumed.scoops[0].scoop;
    let (tool, cell) = (&first.routine.tool, &first.routine.cell);
    let entry_pose = first.planned.trajectory().samples[0].pose;
    let approach = crate::robot::approach::plan(
        &cell.home,
        &entry_pose,
        first.planned.entry_joints(),
        tool,
        cell,
        &settings(),
    )
    .expect("approach");
    let to_hover = (approach.rise.len() + approach.joint_move.len()) as f64 * DT;
    assert!(
        (plan.scoops[0].approach_s - to_hover).abs() < 1e-12,
        "{} vs {to_hover}",
        plan.scoops[0].approach_s
    );
    let trial = simulate(&job, &plan, "pebbles");
    let scoop = &trial.scoops[0];
    let depth = scoop.touch_depth_m.expect("a touch");
    // 5 N builds 1.5–2 cm into fresh pebbles (the virtual UR5e's touch: 1.8 cm).
    assert!((0.015..0.0195).contains(&depth), "{depth}");
    assert!(
        (scoop.entry[2] - (job.entries[0].entry.z - depth)).abs() < 1e-12,
        "{scoop:?}"
    );
    // Its time: the descent from `above` to the contact at the touch's speed, on top of the rest.
    let without = plan.scoops[0].approach_s + scoop.metrics.duration_s + plan.scoops[0].dump_s + plan.home_s;
    let descent = (TOUCH.above_m + depth) / TOUCH.speed_m_s;
    assert!(
        (trial.duration_s - without - descent).abs() < 1e-9,
        "{} {without} {descent}",
        trial.duration_s
    );
    // No surface within `depth` (a threshold no bed reaches): a refused scoop, and `stop` ends
    // the job there.
    let never = Job {
        surface: Surface::Touch(Touch {
            force_n: 59.0,
            depth_m: 0.01,
            ..TOUCH
        }),
        after_stop: AfterStop::Stop,
        ..job
    };
    let plan = super::plan_job(&never, &never.routines[0].cell.home, &settings()).expect("plans");
    let trial = simulate(&never, &plan, "pebbles");
    assert_eq!(trial.scoops.len(), 1);
    assert!(
        trial.scoops[0]
            .refused
            .as_deref()
            .is_some_and(|r| r.contains("found no surface within 1 cm")),
        "{trial:?}"
    );
    assert_eq!(trial.scoops[0].metrics.ending, "refused");
    assert_eq!(trial.ended_early.as_deref(), Some("scoop 1 was refused"));
    assert_eq!(trial.total_volume_cm3, 0.0);
}

#[test]
fn after_a_refused_scoop_skip_goes_on_and_retry_tries_the_other_routine_once() {
    let refusing = Surface::Touch(Touch {
        force_n: 59.0,
        depth_m: 0.01,
        ..TOUCH
    });
    let skip = job(&[-0.1, 0.1], refusing);
    let plan = planned(&skip);
    let trial = simulate(&skip, &plan, "pebbles");
    let order: Vec<(usize, bool)> = trial.scoops.iter().map(|s| (s.scoop, s.retry)).collect();
    assert_eq!(order, [(1, false), (2, false)]);
    assert_eq!(trial.ended_early, None);
    let mut other = stdlib_paper_routine();
    other.name = "other".into();
    let retry = Job {
        after_stop: AfterStop::Retry(Box::new(other)),
        ..skip
    };
    let plan = planned(&retry);
    assert!(
        plan.scoops
            .iter()
            .all(|s| s.retry.as_ref().is_some_and(|r| r.routine.name == "other"))
    );
    let trial = simulate(&retry, &plan, "pebbles");
    let order: Vec<(usize, bool, &str)> = trial
        .scoops
        .iter()
        .map(|s| (s.scoop, s.retry, s.metrics.routine.as_str()))
        .collect();
    assert_eq!(
        order,
        [
            (1, false, "paper"),
            (1, true, "other"),
            (2, false, "paper"),
            (2, true, "other")
        ]
    );
}

/// Every scoop that P-stops is counted (a cell whose stop force any cut passes), and a target
/// reached on the last scoop is no early end.
#[test]
fn protective_stops_are_counted_and_a_target_met_by_the_last_scoop_ends_nothing_early() {
    let mut touchy = job(&[-0.15, 0.15], Surface::Assume);
    for routine in &mut touchy.routines {
        routine.cell.limits.force = 8.0;
    }
    let plan = planned(&touchy);
    let trial = simulate(&touchy, &plan, "pebbles");
    assert_eq!((trial.scoops.len(), trial.pstops), (2, 2), "{trial:?}");
    assert!(trial.scoops.iter().all(|s| s.metrics.pstop));
    let once = job(&[0.0], Surface::Assume);
    let last = Job {
        target_volume_cm3: Some(50.0),
        ..once
    };
    let plan = planned(&last);
    let trial = simulate(&last, &plan, "pebbles");
    assert!(trial.total_volume_cm3 >= 50.0);
    assert_eq!((trial.scoops.len(), trial.ended_early.as_deref()), (1, None));
}
