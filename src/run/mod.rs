//! The 500 Hz loop: read the backend's state → [`Control::tick`] → command, until the
//! tool has arrived at the plan's final pose, the settle timeout passes, a P-stop or E-stop, a
//! guard trip, a backend error or an interrupt. The loop is generic over [`Backend`]; the same
//! code drives the simulator and the robot. Each tick hands a plain [`TickRecord`] to the
//! recorder (which serialises it on its own thread) and the loop itself allocates nothing.

pub mod job;
pub mod metrics;
pub mod park;
pub mod progress;
pub mod realtime;
pub mod robot;
pub mod robot_job;
pub mod simulate;

use crate::backend::{Backend, Safety, State};
use crate::control::guard::Trip;
use crate::control::{Control, ControlState, SETTLE_TIMEOUT, arrived, plan_at};
use crate::geometry::Pose;
use crate::record::{Level, Recorder, Stage, TickRecord};
use crate::robot::preflight::Planned;
use crate::trajectory::DT;
use nalgebra::Vector6;
use progress::Progress;
use std::sync::atomic::{AtomicBool, Ordering};

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    /// The plan ended and the tool arrived within 2 mm and 1° of its final pose.
    Completed,
    /// The plan ended but the tool did not arrive within the settle timeout (a warning).
    SettleTimeout,
    /// The backend reported a protective stop at this tick.
    ProtectiveStop {
        tick: u64,
    },
    EmergencyStop {
        tick: u64,
    },
    /// The controller's guard refused a command; the arm held its last good pose.
    Guard {
        tick: u64,
        trip: Trip,
    },
    /// The backend failed (the message names what and where); the arm was stopped.
    Failed {
        tick: u64,
        message: String,
    },
    /// Interrupted (Ctrl-C); the arm was stopped.
    Interrupted {
        tick: u64,
    },
}

impl Ending {
    /// The `ending` field of a metrics line.
    pub fn name(&self) -> &'static str {
        match self {
            Ending::Completed => "completed",
            Ending::SettleTimeout => "settle_timeout",
            Ending::ProtectiveStop { .. } => "pstop",
            Ending::EmergencyStop { .. } => "estop",
            Ending::Guard { .. } => "guard",
            Ending::Failed { .. } => "failed",
            Ending::Interrupted { .. } => "interrupted",
        }
    }

    pub fn is_pstop(&self) -> bool {
        matches!(self, Ending::ProtectiveStop { .. } | Ending::EmergencyStop { .. })
    }
}

/// What the loop measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub ending: Ending,
    /// Ticks executed; the simulated / wall time of the run is `ticks · DT`.
    pub ticks: u64,
    /// Completion %: 100 when the plan ran to its end, else the share of the edge
    /// path reached.
    pub completion: f64,
    /// Largest |f| (N) and |τ| (N·m) the tool felt.
    pub peak_force: f64,
    pub peak_torque: f64,
    /// The measured tool pose at the end.
    pub final_pose: Pose,
}

impl Outcome {
    pub fn duration(&self) -> f64 {
        self.ticks as f64 * DT
    }
}

/// Runs `planned` on `backend` from the joints preflight proved for it, recording
/// every tick when a recorder is given and stopping early when `interrupt` is set.
pub fn run<B: Backend>(
    backend: &mut B,
    planned: &Planned,
    control: &Control,
    mut recorder: Option<&mut Recorder>,
    interrupt: &AtomicBool,
) -> Outcome {
    let trajectory = planned.trajectory();
    let start_joints = planned.entry_joints();
    let Some(first) = trajectory.samples.first() else {
        return Outcome {
            ending: Ending::Completed,
            ticks: 0,
            completion: 100.0,
            peak_force: 0.0,
            peak_torque: 0.0,
            final_pose: Pose::identity(),
        };
    };
    let last = trajectory.samples.len() - 1;
    let final_plan = trajectory.samples[last].pose;
    let settle_ticks = (SETTLE_TIMEOUT / DT).round() as usize;
    let mut state = State {
        pose: first.pose,
        wrench: Vector6::zeros(),
        joints: *start_joints,
        joint_velocity: [0.0; 6],
        safety: Safety::Normal,
    };
    let mut control_state = ControlState::start(first.pose);
    let mut progress = Progress::new();
    let (mut peak_force, mut peak_torque) = (0.0f64, 0.0f64);
    let mut index = 0usize;

    let ending = 'ticks: {
        if let Err(error) = backend.start(&first.pose, start_joints) {
            break 'ticks Ending::Failed {
                tick: 0,
                message: format!("starting the backend: {error}"),
            };
        }
        loop {
            let tick = index as u64;
            if let Err(error) = backend.read(&mut state) {
                break 'ticks Ending::Failed {
                    tick,
                    message: format!("reading the robot state: {error}"),
                };
            }
            peak_force = peak_force.max(state.wrench.fixed_rows::<3>(0).norm());
            peak_torque = peak_torque.max(state.wrench.fixed_rows::<3>(3).norm());
            progress.update(trajectory, &state.pose.translation.vector);
            let (plan_now, plan_next) = plan_at(trajectory, index);
            let phase = Stage::of((index <= last).then(|| trajectory.samples[index].phase));
            let mut record = TickRecord {
                tick,
                plan: *plan_now,
                attractor: control_state.attractor,
                tool: control_state.tool.pose,
                measured: state.pose,
                wrench: state.wrench,
                feedforward: [0.0; 6],
                feedback: [0.0; 6],
                joints: state.joints,
                joint_velocity: state.joint_velocity,
                phase,
            };
            let halted = match state.safety {
                Safety::Normal => None,
                Safety::ProtectiveStop => Some(Ending::ProtectiveStop { tick }),
                Safety::EmergencyStop => Some(Ending::EmergencyStop { tick }),
            };
            if let Some(ending) = halted {
                // Motion halts and the attractor is no longer updated; the record shows the gains
                // this tick computed from its state, on a copy that nothing commands.
                if let Some(r) = recorder.as_deref_mut() {
                    let mut probe = control_state;
                    let out = control.tick(&mut probe, plan_now, plan_next, &state.wrench);
                    record.feedforward = out.feedforward_gain.into();
                    record.feedback = out.feedback_gain.into();
                    r.tick(&record);
                }
                break 'ticks ending;
            }
            if interrupt.load(Ordering::Relaxed) {
                break 'ticks Ending::Interrupted { tick };
            }
            if index >= last && arrived(&state.pose, &final_plan) {
                break 'ticks Ending::Completed;
            }
            if index >= last + settle_ticks {
                break 'ticks Ending::SettleTimeout;
            }
            let out = control.tick(&mut control_state, plan_now, plan_next, &state.wrench);
            record.feedforward = out.feedforward_gain.into();
            record.feedback = out.feedback_gain.into();
            if let Some(r) = recorder.as_deref_mut() {
                r.tick(&record);
            }
            if let Some(trip) = out.trip {
                break 'ticks Ending::Guard { tick, trip };
            }
            if let Err(error) = backend.command(&out.command) {
                break 'ticks Ending::Failed {
                    tick,
                    message: error.to_string(),
                };
            }
            index += 1;
        }
    };
    let stop_error = backend.stop().err().map(|e| e.to_string());
    let ending = match (ending, stop_error) {
        (Ending::Failed { tick, message }, Some(stop)) => Ending::Failed {
            tick,
            message: format!("{message}; stopping the arm also failed: {stop}"),
        },
        (Ending::Failed { tick, message }, None) => Ending::Failed { tick, message },
        (_, Some(stop)) => Ending::Failed {
            tick: index as u64,
            message: format!("stopping the arm failed: {stop}"),
        },
        (ending, None) => ending,
    };
    // 100 for a run that reached the end of its plan; otherwise (a P-stop, and also an interrupt
    // or a failure, where the paper is silent) the share of the edge path actually reached.
    let completion = match ending {
        Ending::Completed | Ending::SettleTimeout => 100.0,
        _ => progress.percent(trajectory),
    };
    if let Some(r) = recorder {
        let (level, text) = describe(&ending);
        r.event(index as u64, level, text);
    }
    Outcome {
        ending,
        ticks: index as u64,
        completion,
        peak_force,
        peak_torque,
        final_pose: state.pose,
    }
}

/// The `/events` line for how a run ended.
fn describe(ending: &Ending) -> (Level, String) {
    let at = |tick: &u64| *tick as f64 * DT;
    match ending {
        Ending::Completed => (
            Level::Info,
            "run completed: the tool reached the final pose".into(),
        ),
        Ending::SettleTimeout => (
            Level::Warning,
            format!(
                "settle timeout: the tool did not reach the final pose within {SETTLE_TIMEOUT} s after the plan ended"
            ),
        ),
        Ending::ProtectiveStop { tick } => (
            Level::Warning,
            format!("protective stop at t = {:.3} s", at(tick)),
        ),
        Ending::EmergencyStop { tick } => (Level::Error, format!("emergency stop at t = {:.3} s", at(tick))),
        Ending::Guard { tick, trip } => (
            Level::Error,
            format!(
                "guard at t = {:.3} s: {trip}; the arm holds its last good pose",
                at(tick)
            ),
        ),
        Ending::Failed { tick, message } => (
            Level::Error,
            format!("failed at t = {:.3} s: {message}; the arm was stopped", at(tick)),
        ),
        Ending::Interrupted { tick } => (
            Level::Warning,
            format!("interrupted at t = {:.3} s; the arm was stopped", at(tick)),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::sim::{Air, SimBackend};
    use crate::compile::test_routines::{stdlib_paper_routine as paper_routine, with_swivel};
    use crate::pipeline::compile_and_preflight;
    use crate::robot::preflight::HOME;

    /// Runs `routine` through the loop on `medium` from preflight's start joints.
    fn run_on<M: crate::backend::sim::Medium>(
        routine: &crate::routine::Routine,
        medium: M,
        interrupt: bool,
    ) -> (crate::trajectory::Trajectory, Outcome) {
        let planned = compile_and_preflight(routine, &HOME).expect("preflight");
        let control = Control::new(&routine.controller, &routine.cell);
        let mut backend = SimBackend::new(&routine.tool, &routine.cell, medium);
        let outcome = run(
            &mut backend,
            &planned,
            &control,
            None,
            &AtomicBool::new(interrupt),
        );
        (planned.trajectory().clone(), outcome)
    }

    #[test]
    fn at_zero_load_the_loop_completes_at_the_final_pose_with_full_completion() {
        let routine = with_swivel(paper_routine(), 0.3, std::f64::consts::PI);
        let (trajectory, outcome) = run_on(&routine, Air, false);
        assert_eq!(outcome.ending, Ending::Completed);
        assert_eq!(outcome.completion, 100.0);
        assert_eq!(outcome.peak_force, 0.0);
        let last = trajectory.samples.len() as u64 - 1;
        assert!(
            outcome.ticks >= last && outcome.ticks < last + 1500,
            "{} ticks",
            outcome.ticks
        );
        assert!(arrived(
            &outcome.final_pose,
            &trajectory.samples[last as usize].pose
        ));
    }

    /// The same wrench everywhere, holding nothing.
    struct Steady(Vector6<f64>);

    impl crate::backend::sim::Medium for Steady {
        fn step(&mut self, _: &Pose, _: &Pose, _: f64) -> Vector6<f64> {
            self.0
        }
        fn held_volume(&self) -> f64 {
            0.0
        }
    }

    /// A steady 5 N lift everywhere, under every limit.
    fn steady_lift() -> Steady {
        Steady(Vector6::new(0.0, 0.0, 5.0, 0.0, 0.0, 0.0))
    }

    /// The spring (750 N/m) holds the tool 6.7 mm off the final pose under a steady 5 N, more
    /// than the 2 mm of "arrived": the run ends on the settle timeout, 3 s (1,500 ticks) after the
    /// plan, and counts as complete.
    #[test]
    fn a_tool_held_off_the_final_pose_ends_on_the_settle_timeout_3_s_after_the_plan() {
        let (trajectory, outcome) = run_on(&paper_routine(), steady_lift(), false);
        assert_eq!(outcome.ending, Ending::SettleTimeout);
        let last = trajectory.samples.len() as u64 - 1;
        assert_eq!(outcome.ticks, last + 1500, "3 s at 2 ms");
        assert_eq!(outcome.completion, 100.0);
        let offset = (outcome.final_pose.translation.vector
            - trajectory.samples[last as usize].pose.translation.vector)
            .norm();
        assert!((offset - 5.0 / 750.0).abs() < 5e-4, "held {offset} m off");
    }

    /// Pushes up with 80 N once the edge is 4 cm below the surface (z = −0.14 m).
    struct HardPan;

    impl crate::backend::sim::Medium for HardPan {
        fn step(&mut self, _: &Pose, to: &Pose, _: f64) -> Vector6<f64> {
            let below = to.translation.vector.z < -0.14;
            Vector6::new(0.0, 0.0, if below { 80.0 } else { 0.0 }, 0.0, 0.0, 0.0)
        }
        fn held_volume(&self) -> f64 {
            0.0
        }
    }

    #[test]
    fn a_pstop_ends_the_run_with_the_share_of_the_edge_path_reached() {
        // The force rule alone, unfiltered: the stop comes on the tick the edge reaches the pan.
        let mut routine = paper_routine();
        routine.cell.limits.about = crate::routine::TorquePoint::Tcp;
        routine.cell.limits.filter_hz = None;
        let (trajectory, outcome) = run_on(&routine, HardPan, false);
        assert!(
            matches!(outcome.ending, Ending::ProtectiveStop { .. }),
            "{:?}",
            outcome.ending
        );
        // 4 cm of the 7 cm penetration: the path to there over the whole edge path.
        let reached = trajectory
            .samples
            .iter()
            .position(|s| s.pose.translation.vector.z < -0.14)
            .expect("the plan goes deeper");
        let expected =
            100.0 * trajectory.arc_length[reached] / trajectory.arc_length.last().expect("samples");
        assert!(
            (outcome.completion - expected).abs() < 0.5,
            "{} vs {expected}",
            outcome.completion
        );
        assert_eq!(outcome.peak_force, 80.0);
    }

    /// Pushes the tool back along +x (against the drag, which runs toward the base) with 30 N:
    /// under every limit, and enough to hold the spring 4 cm short of the plan.
    fn held_back() -> Steady {
        Steady(Vector6::new(30.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    }

    /// A run that outlasts its plan counts as complete (100 %), by the rule, even where the
    /// tool stands short of the path's end; and its duration is its ticks at 2 ms.
    #[test]
    fn a_settle_timeout_is_complete_even_short_of_the_end_and_lasts_its_ticks() {
        let mut routine = paper_routine();
        routine.controller.kind = crate::routine::ControllerKind::Impedance;
        let (trajectory, outcome) = run_on(&routine, held_back(), false);
        assert_eq!(outcome.ending, Ending::SettleTimeout);
        assert_eq!(outcome.completion, 100.0);
        let mut progress = crate::run::progress::Progress::new();
        for _ in 0..trajectory.samples.len() {
            progress.update(&trajectory, &outcome.final_pose.translation.vector);
        }
        assert!(
            progress.percent(&trajectory) < 99.0,
            "the tool stands short of the end: {} %",
            progress.percent(&trajectory)
        );
        assert_eq!(outcome.duration(), outcome.ticks as f64 * DT);
        let last = trajectory.samples.len() as f64 - 1.0;
        assert!((outcome.duration() - (last * DT + SETTLE_TIMEOUT)).abs() < 1e-9);
    }

    /// The names the metrics line carries, and which endings count as a stop.
    #[test]
    fn each_ending_has_its_name_and_only_the_safety_stops_count_as_stops() {
        let trip = crate::control::guard::Trip::Speed {
            speed: 1.0,
            limit: 0.5,
        };
        let endings = [
            (Ending::Completed, "completed", false),
            (Ending::SettleTimeout, "settle_timeout", false),
            (Ending::ProtectiveStop { tick: 1 }, "pstop", true),
            (Ending::EmergencyStop { tick: 1 }, "estop", true),
            (Ending::Guard { tick: 1, trip }, "guard", false),
            (
                Ending::Failed {
                    tick: 1,
                    message: "x".into(),
                },
                "failed",
                false,
            ),
            (Ending::Interrupted { tick: 1 }, "interrupted", false),
        ];
        for (ending, name, stop) in endings {
            assert_eq!(ending.name(), name);
            assert_eq!(ending.is_pstop(), stop, "{name}");
        }
    }

    /// The `/events` line gives the tick's time: tick 1,500 is t = 3.000 s.
    #[test]
    fn the_end_event_names_the_time_of_its_tick() {
        let (level, text) = describe(&Ending::ProtectiveStop { tick: 1500 });
        assert_eq!(level, Level::Warning);
        assert_eq!(text, "protective stop at t = 3.000 s");
        let (level, text) = describe(&Ending::Interrupted { tick: 250 });
        assert_eq!(level, Level::Warning);
        assert!(text.starts_with("interrupted at t = 0.500 s"), "{text}");
        assert_eq!(describe(&Ending::EmergencyStop { tick: 1 }).0, Level::Error);
    }

    #[test]
    fn an_interrupt_stops_the_loop_at_once() {
        let routine = paper_routine();
        let (_, outcome) = run_on(&routine, Air, true);
        assert_eq!(outcome.ending, Ending::Interrupted { tick: 0 });
        assert_eq!(outcome.ticks, 0);
    }
}
