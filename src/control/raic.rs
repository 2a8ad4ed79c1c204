//! The RAIC attractor update (the paper's eqs. 7–12), with the project's errata: pose
//! differences are world-frame "plan minus attractor", translation first, and the damping gain
//! has a deadband (`max(|f| − c, 0)`), so at zero load D = F = I and the attractor is the plan.
//! Pure functions over plain values; the loop calls [`attractor_update`] once per tick.

use crate::geometry::{Pose, diff, integrate};
use crate::routine::{Band, Controller};
use nalgebra::Vector6;

/// Per-axis cutoffs c_i and band widths 1/s_i (N on translation axes, N·m on rotation axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deadband {
    pub cutoff: Vector6<f64>,
    pub width: Vector6<f64>,
}

impl Deadband {
    /// c_i and 1/s_i as fractions of the controller's force / torque limit.
    pub fn scaled(band: &Band, force_limit: f64, torque_limit: f64) -> Deadband {
        let per_axis = |fraction: f64| {
            Vector6::new(
                fraction * force_limit,
                fraction * force_limit,
                fraction * force_limit,
                fraction * torque_limit,
                fraction * torque_limit,
                fraction * torque_limit,
            )
        };
        Deadband {
            cutoff: per_axis(band.cutoff),
            width: per_axis(band.band),
        }
    }

    /// φ_i(f_i) = clip(1 − s_i · max(|f_i| − c_i, 0), 0, 1). A zero width is a step at c_i.
    pub fn gain(&self, wrench: &Vector6<f64>) -> Vector6<f64> {
        Vector6::from_fn(|i, _| {
            let excess = (wrench[i].abs() - self.cutoff[i]).max(0.0);
            if self.width[i] > 0.0 {
                (1.0 - excess / self.width[i]).clamp(0.0, 1.0)
            } else if excess > 0.0 {
                0.0
            } else {
                1.0
            }
        })
    }
}

/// The RAIC tuning: the feedforward (D) and feedback (F) deadbands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RaicTuning {
    pub feedforward: Deadband,
    pub feedback: Deadband,
}

impl RaicTuning {
    pub fn of(controller: &Controller) -> RaicTuning {
        let (force, torque) = (controller.force_limit, controller.torque_limit);
        RaicTuning {
            feedforward: Deadband::scaled(&controller.feedforward, force, torque),
            feedback: Deadband::scaled(&controller.feedback, force, torque),
        }
    }
}

/// What one attractor update computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttractorStep {
    /// T_att(t + dt).
    pub attractor: Pose,
    /// diag(D) and diag(F) used by this tick.
    pub feedforward_gain: Vector6<f64>,
    pub feedback_gain: Vector6<f64>,
    /// D·d': the attractor's feedforward motion this tick (the impedance damper's reference).
    pub feedforward_motion: Vector6<f64>,
}

/// φ̃_i = max(0, tanh(f_i · e_i)): the exit term. A force that points the way the plan lies
/// from the attractor (the plan retreats along the felt force) reopens both gains.
pub fn exit_gain(wrench: &Vector6<f64>, error: &Vector6<f64>) -> Vector6<f64> {
    Vector6::from_fn(|i, _| {
        // tanh keeps the sign, so a product that is not positive (or NaN) gives 0 without it.
        let product = wrench[i] * error[i];
        if product > 0.0 { product.tanh() } else { 0.0 }
    })
}

/// A plan–attractor gap below this (m or rad) is rounding in `diff`, not a gap: without the
/// tolerance, a 1e-17 "gap" of the wrong sign would drop a whole tick of feedforward at zero load.
pub const GAP_TOLERANCE: f64 = 1e-12;

/// d'_i = d_i where the plan moves away from the attractor or along it (d_i·e_i ≥ 0), else 0:
/// where the plan comes back toward the attractor, it closes the gap without feedforward.
pub fn gap_closing_dropped(feedforward: &Vector6<f64>, error: &Vector6<f64>) -> Vector6<f64> {
    Vector6::from_fn(|i, _| {
        if feedforward[i] * error[i] >= 0.0 || error[i].abs() < GAP_TOLERANCE {
            feedforward[i]
        } else {
            0.0
        }
    })
}

/// One RAIC attractor update, eqs. 7–12: T_att(t+dt) = integrate(T_att, D·d' + F·e).
pub fn attractor_update(
    tuning: &RaicTuning,
    plan_now: &Pose,
    plan_next: &Pose,
    attractor: &Pose,
    wrench: &Vector6<f64>,
) -> AttractorStep {
    let feedforward = diff(plan_next, plan_now);
    let error = diff(plan_now, attractor);
    let kept = gap_closing_dropped(&feedforward, &error);
    let exit = exit_gain(wrench, &error);
    let feedforward_gain = tuning.feedforward.gain(wrench).sup(&exit);
    let feedback_gain = tuning.feedback.gain(wrench).sup(&exit);
    let feedforward_motion = feedforward_gain.component_mul(&kept);
    let step = feedforward_motion + feedback_gain.component_mul(&error);
    AttractorStep {
        attractor: integrate(attractor, &step),
        feedforward_gain,
        feedback_gain,
        feedforward_motion,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::tests::paper;
    use crate::geometry::pose;
    use crate::routine::ControllerKind;
    use nalgebra::Vector3;

    #[test]
    fn damping_gain_is_one_inside_the_deadband_and_falls_linearly_to_zero() {
        let tuning = RaicTuning::of(&paper(ControllerKind::Raic));
        let gain = |fx: f64| {
            tuning
                .feedforward
                .gain(&Vector6::new(fx, 0.0, 0.0, 0.0, 0.0, 0.0))[0]
        };
        assert_eq!(
            gain(0.0),
            1.0,
            "zero load: the erratum's deadband gives 1, not 0.5"
        );
        assert_eq!(gain(15.0), 1.0, "c = 25 % of 60 N");
        assert!((gain(30.0) - 0.5).abs() < 1e-12, "halfway through the 30 N band");
        assert_eq!(gain(45.0), 0.0);
        assert_eq!(gain(-30.0), gain(30.0), "symmetric in the sign of the force");
        let torque = tuning
            .feedforward
            .gain(&Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 5.0))[5];
        assert!(
            (torque - 0.5).abs() < 1e-12,
            "torque axes scale with T_max = 10 N·m"
        );
    }

    /// Cutoffs and bands are fractions of F_max on the three force axes and of T_max on the three
    /// torque axes: the paper's 25 % / 50 % of 60 N and 10 N·m.
    #[test]
    fn deadbands_scale_with_the_force_limit_on_force_axes_and_the_torque_limit_on_torque_axes() {
        let band = Band {
            cutoff: 0.25,
            band: 0.5,
        };
        let scaled = Deadband::scaled(&band, 60.0, 10.0);
        assert_eq!(scaled.cutoff, Vector6::new(15.0, 15.0, 15.0, 2.5, 2.5, 2.5));
        assert_eq!(scaled.width, Vector6::new(30.0, 30.0, 30.0, 5.0, 5.0, 5.0));
    }

    /// A zero band is a step at the cutoff: 1 up to and at c, 0 beyond.
    #[test]
    fn a_zero_band_is_a_step_at_the_cutoff() {
        let step = Deadband {
            cutoff: Vector6::repeat(15.0),
            width: Vector6::zeros(),
        };
        let gain = |f: f64| step.gain(&Vector6::repeat(f));
        assert_eq!(gain(0.0), Vector6::repeat(1.0));
        assert_eq!(gain(15.0), Vector6::repeat(1.0), "at the cutoff itself");
        assert_eq!(gain(15.001), Vector6::zeros());
        assert_eq!(gain(-40.0), Vector6::zeros());
    }

    #[test]
    fn at_zero_load_the_attractor_moves_with_the_plan() {
        let tuning = RaicTuning::of(&paper(ControllerKind::Raic));
        let now = pose(Vector3::new(0.6, 0.0, -0.1), 3.0, 0.5, 0.1);
        let next = pose(Vector3::new(0.599, 0.001, -0.1005), 3.01, 0.49, 0.12);
        let step = attractor_update(&tuning, &now, &next, &now, &Vector6::zeros());
        assert_eq!(step.feedforward_gain, Vector6::repeat(1.0));
        assert_eq!(step.feedback_gain, Vector6::repeat(1.0));
        assert!(diff(&step.attractor, &next).norm() < 1e-14);
    }

    #[test]
    fn feedforward_that_would_close_the_gap_is_dropped() {
        // Attractor 1 cm ahead of the plan in x; the plan moves +x toward it: d·e < 0.
        let d = Vector6::new(0.001, -0.001, 0.0, 0.0, 0.0, 0.0);
        let e = Vector6::new(-0.01, -0.01, 0.0, 0.0, 0.0, 0.0);
        let kept = gap_closing_dropped(&d, &e);
        assert_eq!(kept[0], 0.0, "x: the plan comes back toward the attractor");
        assert_eq!(
            kept[1], -0.001,
            "y: the plan moves away from it, feedforward kept"
        );
    }

    #[test]
    fn under_heavy_load_the_attractor_stops_following() {
        let tuning = RaicTuning::of(&paper(ControllerKind::Raic));
        let now = pose(Vector3::new(0.6, 0.0, -0.1), 0.0, 0.0, 0.0);
        let next = pose(Vector3::new(0.601, 0.0, -0.1), 0.0, 0.0, 0.0);
        // 50 N opposing +x motion, attractor on the plan: e = 0 so no exit term.
        let wrench = Vector6::new(-50.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let step = attractor_update(&tuning, &now, &next, &now, &wrench);
        assert_eq!(step.feedforward_gain[0], 0.0);
        assert!(diff(&step.attractor, &now).norm() < 1e-15, "the attractor holds");
    }

    #[test]
    fn exit_term_reopens_the_gains_when_the_plan_retreats_along_the_force() {
        // Terrain pushes −x; the plan lies 2 cm behind the attractor in −x (it retreated).
        let f = Vector6::new(-50.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let e = Vector6::new(-0.02, 0.0, 0.0, 0.0, 0.0, 0.0);
        let exit = exit_gain(&f, &e);
        assert!((exit[0] - 1.0f64.tanh()).abs() < 1e-15, "f·e = 1 N·m");
        let opposite = exit_gain(&f, &(-e));
        assert_eq!(opposite[0], 0.0, "a plan ahead, into the force, gets no exit");
    }
}
