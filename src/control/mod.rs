//! The control loop's per-tick law: the RAIC attractor update ([`raic`]), the
//! impedance step ([`impedance`]) and the [`guard`]. [`Control::tick`] is one pure step over
//! explicit state — no allocation, no locks, no clock: time is the plan's tick index the caller
//! passes in. The loop that reads a backend, calls it and sends the command is `crate::run`.

pub mod guard;
pub mod impedance;
pub mod raic;

use crate::geometry::{Pose, diff};
use crate::routine::{Cell, Controller, ControllerKind};
use crate::trajectory::{DT, Sample, Trajectory};
use guard::{Guard, Trip};
use impedance::{Impedance, ToolState, impedance_step};
use nalgebra::Vector6;
use raic::{RaicTuning, attractor_update};

/// A controller ready to run: gains, tuning and guard resolved to per-axis vectors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Control {
    pub kind: ControllerKind,
    pub tuning: RaicTuning,
    pub impedance: Impedance,
    pub guard: Guard,
}

/// What persists between ticks: T_att(t) and the controller pose T(t) with its velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlState {
    pub attractor: Pose,
    pub tool: ToolState,
}

impl ControlState {
    /// A run starts with the tool at rest on the plan's first pose: T_att(0) = T(0) = T_plan(0).
    pub fn start(plan_first: Pose) -> ControlState {
        ControlState {
            attractor: plan_first,
            tool: ToolState::at_rest(plan_first),
        }
    }
}

/// What one tick computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickOutput {
    /// T(t + dt): the pose to command (the last good one if the guard tripped).
    pub command: Pose,
    /// diag(D) and diag(F) this tick used (all 1 for standard impedance).
    pub feedforward_gain: Vector6<f64>,
    pub feedback_gain: Vector6<f64>,
    /// Why the guard held the pose, if it did.
    pub trip: Option<Trip>,
}

impl Control {
    pub fn new(controller: &Controller, cell: &Cell) -> Control {
        Control {
            kind: controller.kind,
            tuning: RaicTuning::of(controller),
            impedance: Impedance::of(controller),
            guard: Guard::for_cell(cell),
        }
    }

    /// One tick: attractor update → impedance step → guard. `wrench` is the external wrench on
    /// the tool at the TCP, world axes.
    pub fn tick(
        &self,
        state: &mut ControlState,
        plan_now: &Pose,
        plan_next: &Pose,
        wrench: &Vector6<f64>,
    ) -> TickOutput {
        let (attractor_next, feedforward_motion, feedforward_gain, feedback_gain) = match self.kind {
            ControllerKind::Raic => {
                let step = attractor_update(&self.tuning, plan_now, plan_next, &state.attractor, wrench);
                (
                    step.attractor,
                    step.feedforward_motion,
                    step.feedforward_gain,
                    step.feedback_gain,
                )
            }
            ControllerKind::Impedance => (
                *plan_next,
                diff(plan_next, plan_now),
                Vector6::repeat(1.0),
                Vector6::repeat(1.0),
            ),
        };
        let next = impedance_step(
            &self.impedance,
            &state.tool,
            &attractor_next,
            &(feedforward_motion / DT),
            wrench,
            DT,
        );
        match self.guard.check(&state.tool.pose, &next.pose, DT) {
            Ok(()) => {
                state.attractor = attractor_next;
                state.tool = next;
                TickOutput {
                    command: next.pose,
                    feedforward_gain,
                    feedback_gain,
                    trip: None,
                }
            }
            Err(trip) => {
                state.tool.velocity = Vector6::zeros();
                TickOutput {
                    command: state.tool.pose,
                    feedforward_gain,
                    feedback_gain,
                    trip: Some(trip),
                }
            }
        }
    }
}

/// The plan pose a tick at `index` reads as T_plan(t) and T_plan(t + dt); after the plan ends it
/// stays at its final pose.
pub fn plan_at(trajectory: &Trajectory, index: usize) -> (&Pose, &Pose) {
    let last = trajectory.samples.len().saturating_sub(1);
    let now = &trajectory.samples[index.min(last)].pose;
    let next = &trajectory.samples[(index + 1).min(last)].pose;
    (now, next)
}

/// Position and attitude tolerances of "the tool has reached the final pose".
pub const ARRIVED_M: f64 = 0.002;
pub const ARRIVED_RAD: f64 = std::f64::consts::PI / 180.0;
/// How long the loop waits after the plan for the tool to arrive (s).
pub const SETTLE_TIMEOUT: f64 = 3.0;

/// Whether `pose` is within 2 mm and 1° of `target`.
pub fn arrived(pose: &Pose, target: &Pose) -> bool {
    let error = diff(target, pose);
    error.fixed_rows::<3>(0).norm() <= ARRIVED_M && error.fixed_rows::<3>(3).norm() <= ARRIVED_RAD
}

/// The motion the loop will command at zero load: the plan passed through the controller with
/// f = 0, until the tool arrives (or the settle timeout). This, not the plan, is what preflight
/// checks. Settle samples carry the plan's last phase.
pub fn commanded_at_zero_load(control: &Control, trajectory: &Trajectory) -> Result<Vec<Sample>, Trip> {
    let Some(first) = trajectory.samples.first() else {
        return Ok(Vec::new());
    };
    let settle_ticks = (SETTLE_TIMEOUT / DT).round() as usize;
    let mut commanded = Vec::with_capacity(trajectory.samples.len() + settle_ticks);
    commanded.push(*first);
    let mut state = ControlState::start(first.pose);
    let last = trajectory.samples.len() - 1;
    let final_pose = trajectory.samples[last].pose;
    for index in 0..last + settle_ticks {
        if index >= last && arrived(&state.tool.pose, &final_pose) {
            break;
        }
        let (now, next) = plan_at(trajectory, index);
        let out = control.tick(&mut state, now, next, &Vector6::zeros());
        if let Some(trip) = out.trip {
            return Err(trip);
        }
        commanded.push(Sample {
            t: (index + 1) as f64 * DT,
            pose: out.command,
            phase: trajectory.samples[(index + 1).min(last)].phase,
        });
    }
    Ok(commanded)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::compile::test_routines::{paper_routine, with_dive, with_swivel};
    use crate::geometry::pose;
    use nalgebra::Vector3;

    /// At zero load the commanded motion is timed and labelled like the plan — sample k at
    /// t = k·DT with the plan's phase, the last phase through the settle — and ends on the first
    /// sample after the plan that has arrived, before the settle timeout. A soft spring
    /// (50 N/m, ζ ≈ 1) lags the plan, so the tool has to settle after it.
    #[test]
    fn the_motion_commanded_at_zero_load_follows_the_plan_and_ends_on_arrival() {
        let mut routine = paper_routine();
        routine.controller.stiffness.linear = 50.0;
        routine.controller.damping.linear = 14.0;
        let trajectory = compile(&routine).expect("compiles");
        let control = Control::new(&routine.controller, &routine.cell);
        let commanded = commanded_at_zero_load(&control, &trajectory).expect("no trip at zero load");
        let plan = &trajectory.samples;
        let last = plan.len() - 1;
        assert!(
            commanded.len() > plan.len(),
            "the tool lags the plan and settles after it"
        );
        assert!(commanded.len() < plan.len() + (SETTLE_TIMEOUT / DT) as usize / 2);
        for (k, sample) in commanded.iter().enumerate() {
            assert!(
                (sample.t - k as f64 * DT).abs() < 1e-12,
                "sample {k} at {}",
                sample.t
            );
            assert_eq!(sample.phase, plan[k.min(last)].phase, "sample {k}");
        }
        assert_eq!(commanded[0].pose, plan[0].pose);
        let final_pose = plan[last].pose;
        let end = commanded.len() - 1;
        assert!(arrived(&commanded[end].pose, &final_pose));
        assert!(
            commanded[last..end]
                .iter()
                .all(|s| !arrived(&s.pose, &final_pose)),
            "it stops at the first arrival after the plan, not later"
        );
    }

    /// "Arrived" is within 2 mm and 1° of the final pose, each on its own.
    #[test]
    fn arrived_means_within_2_mm_and_1_degree() {
        let target = pose(Vector3::new(0.3, 0.0, -0.1), 0.0, 0.5, 0.0);
        let off = |dx: f64, yaw_deg: f64| {
            pose(
                target.translation.vector + Vector3::new(dx, 0.0, 0.0),
                yaw_deg.to_radians(),
                0.5,
                0.0,
            )
        };
        assert!(arrived(&off(0.0019, 0.0), &target));
        assert!(!arrived(&off(0.0021, 0.0), &target));
        assert!(arrived(&off(0.0, 0.99), &target));
        assert!(!arrived(&off(0.0, 1.01), &target));
        assert!(!arrived(&off(0.0021, 1.01), &target));
    }

    /// The paper's controller (K, B and the RAIC tuning) of either kind.
    pub(crate) fn paper(kind: ControllerKind) -> Controller {
        Controller {
            kind,
            ..paper_routine().controller
        }
    }

    #[test]
    fn at_zero_load_the_attractor_equals_the_plan_every_tick_and_the_tool_tracks_it() {
        let routine = with_dive(
            with_swivel(
                paper_routine(),
                3.0 * std::f64::consts::PI / 16.0,
                std::f64::consts::PI,
            ),
            0.5,
        );
        let trajectory = compile(&routine).expect("the paper routine compiles");
        let control = Control::new(&paper(ControllerKind::Raic), &routine.cell);
        let mut state = ControlState::start(trajectory.samples[0].pose);
        let mut worst_tracking: f64 = 0.0;
        for index in 0..trajectory.samples.len() - 1 {
            let (now, next) = plan_at(&trajectory, index);
            let out = control.tick(&mut state, now, next, &Vector6::zeros());
            assert_eq!(out.feedforward_gain, Vector6::repeat(1.0));
            assert_eq!(out.feedback_gain, Vector6::repeat(1.0));
            assert!(out.trip.is_none());
            assert!(
                diff(&state.attractor, next).norm() < 1e-9,
                "tick {index}: attractor off the plan by {}",
                diff(&state.attractor, next).norm()
            );
            let error = diff(next, &out.command);
            worst_tracking = worst_tracking.max(error.fixed_rows::<3>(0).norm());
        }
        // The damper's reference is the feedforward velocity, so the lag stays small.
        assert!(
            worst_tracking < 0.005,
            "tool lags the plan by up to {worst_tracking} m"
        );
    }

    /// A wall at x = 0.60 m, stiff as a buried rock, pushing back along −x.
    fn wall(pose: &Pose) -> Vector6<f64> {
        const STIFFNESS: f64 = 2.0e4;
        let penetration = (pose.translation.vector.x - 0.60).max(0.0);
        Vector6::new(-STIFFNESS * penetration, 0.0, 0.0, 0.0, 0.0, 0.0)
    }

    /// A straight plan along +x at 4 cm/s from x = 0.58 m for `advance_s`, then back for `retreat_s`.
    fn plan_into_wall(advance_s: f64, retreat_s: f64) -> Vec<Pose> {
        let speed = 0.04;
        let mut poses = Vec::new();
        let mut x = 0.58;
        let ticks = |s: f64| (s / DT) as usize;
        for _ in 0..ticks(advance_s) {
            poses.push(pose(Vector3::new(x, 0.0, -0.15), 0.0, 0.0, 0.0));
            x += speed * DT;
        }
        for _ in 0..ticks(retreat_s) {
            poses.push(pose(Vector3::new(x, 0.0, -0.15), 0.0, 0.0, 0.0));
            x -= speed * DT;
        }
        poses
    }

    /// Runs `plan` against the wall; returns the peak |f| and the final attractor−plan gap.
    fn push(kind: ControllerKind, plan: &[Pose]) -> (f64, f64) {
        let routine = paper_routine();
        let control = Control::new(&paper(kind), &routine.cell);
        let mut state = ControlState::start(plan[0]);
        let mut peak: f64 = 0.0;
        for pair in plan.windows(2) {
            let f = wall(&state.tool.pose);
            peak = peak.max(f.fixed_rows::<3>(0).norm());
            let out = control.tick(&mut state, &pair[0], &pair[1], &f);
            assert!(out.trip.is_none());
        }
        let gap = diff(&plan[plan.len() - 1], &state.attractor).norm();
        (peak, gap)
    }

    #[test]
    fn against_a_rigid_wall_raic_stays_under_f_max_where_impedance_exceeds_it() {
        // The plan runs 10 cm into the wall.
        let plan = plan_into_wall(3.0, 0.0);
        let (impedance_peak, _) = push(ControllerKind::Impedance, &plan);
        let (raic_peak, _) = push(ControllerKind::Raic, &plan);
        assert!(
            impedance_peak > 60.0,
            "standard impedance reaches {impedance_peak} N"
        );
        assert!(raic_peak < 60.0, "RAIC reaches {raic_peak} N");
    }

    #[test]
    fn the_exit_term_lets_the_attractor_follow_a_plan_that_retreats_along_the_force() {
        // Push 10 cm into the wall, then the plan comes back out the way the force points.
        let plan = plan_into_wall(3.0, 3.0);
        let (_, gap) = push(ControllerKind::Raic, &plan);
        assert!(gap < 0.002, "the attractor ends {gap} from the plan");
    }

    #[test]
    fn a_plan_that_retreats_along_the_force_frees_an_attractor_held_by_it() {
        // 40 N pushing −x: D = F = 0 without the exit term, so only it can move the attractor.
        let tuning = RaicTuning::of(&paper(ControllerKind::Raic));
        let attractor = pose(Vector3::new(0.61, 0.0, -0.15), 0.0, 0.0, 0.0);
        let force = Vector6::new(-40.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert_eq!(tuning.feedback.gain(&force)[0], 0.0);
        let behind = pose(Vector3::new(0.59, 0.0, -0.15), 0.0, 0.0, 0.0);
        let step = attractor_update(&tuning, &behind, &behind, &attractor, &force);
        let moved = diff(&attractor, &step.attractor)[0];
        let expected = 0.02 * (40.0f64 * 0.02).tanh();
        assert!((moved - expected).abs() < 1e-12, "moved {moved} toward the plan");
        let ahead = pose(Vector3::new(0.63, 0.0, -0.15), 0.0, 0.0, 0.0);
        let step = attractor_update(&tuning, &ahead, &ahead, &attractor, &force);
        assert_eq!(
            step.attractor, attractor,
            "a plan deeper into the force gets no exit"
        );
    }

    #[test]
    fn the_guard_holds_the_last_good_pose_on_a_non_finite_wrench() {
        let routine = paper_routine();
        let control = Control::new(&paper(ControllerKind::Raic), &routine.cell);
        let here = pose(Vector3::new(0.6, 0.0, -0.15), 0.0, 0.0, 0.0);
        let mut state = ControlState::start(here);
        let out = control.tick(&mut state, &here, &here, &Vector6::repeat(f64::NAN));
        assert_eq!(out.trip, Some(Trip::NotFinite));
        assert_eq!(out.command, here);
        assert_eq!(state.tool.pose, here);
    }

    #[test]
    fn the_guard_refuses_a_jump_faster_than_the_arm() {
        let routine = paper_routine();
        let control = Control::new(&paper(ControllerKind::Impedance), &routine.cell);
        let here = pose(Vector3::new(0.6, 0.0, -0.15), 0.0, 0.0, 0.0);
        let mut state = ControlState::start(here);
        // 10⁶ N on the unit mass: 2,000 m/s after one 2 ms tick, far past the 1 m/s bound.
        let shove = Vector6::new(1.0e6, 0.0, 0.0, 0.0, 0.0, 0.0);
        let out = control.tick(&mut state, &here, &here, &shove);
        assert!(matches!(out.trip, Some(Trip::Speed { .. })), "{:?}", out.trip);
        assert_eq!(out.command, here);
    }
}
