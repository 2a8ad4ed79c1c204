//! From the wrench the controller reports to the `f` the control loop uses: the
//! external wrench on the tool at the TCP, in base (= world) axes, translation first.
//!
//! Each tick, in order: shift the torques from the point the controller reports them about to
//! the TCP ([`shift_to_tcp`]; not needed when the controller already reports at the TCP), subtract
//! the bias measured at rest before the routine ([`BiasEstimator`]), then an optional first-order
//! low-pass ([`WrenchFilter`]). Everything here is plain arithmetic on stack values: it runs in
//! the 500 Hz tick, which must not allocate.

use crate::geometry::Pose;
use crate::trajectory::DT;
use nalgebra::{Vector3, Vector6};
use serde::Deserialize;
use std::f64::consts::PI;

/// The point the controller reports torques about (`[wrench] reported_at`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReportedAt {
    /// About the flange centre: what a controller with no TCP configured reports, and what
    /// shovel sets up, since it keeps the tool transform itself.
    #[default]
    Flange,
    /// Already about shovel's TCP (the controller's TCP was set to the scoop's cutting edge).
    Tcp,
}

/// The lever arm r = p_tcp − p_flange in base axes, from the two poses in the base frame.
pub fn lever_arm(flange: &Pose, tcp: &Pose) -> Vector3<f64> {
    tcp.translation.vector - flange.translation.vector
}

/// Moves the reference point of a wrench by `lever_arm` (from the old point to the new one):
/// the force is unchanged, the torque becomes τ_new = τ_old − r × F.
pub fn shift_to_tcp(wrench: &Vector6<f64>, lever_arm: &Vector3<f64>) -> Vector6<f64> {
    let force = wrench.fixed_rows::<3>(0).into_owned();
    let torque = wrench.fixed_rows::<3>(3) - lever_arm.cross(&force);
    Vector6::new(force.x, force.y, force.z, torque.x, torque.y, torque.z)
}

/// The mean of the first `samples` wrenches fed to it (already at the TCP), taken with the arm
/// at rest at the hover pose: what the sensor reads with no contact (offset, cable pull,
/// payload error), to be subtracted from every later reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiasEstimator {
    samples: usize,
    count: usize,
    sum: Vector6<f64>,
}

impl BiasEstimator {
    /// `samples` is clamped to at least 1.
    pub fn new(samples: usize) -> Self {
        BiasEstimator {
            samples: samples.max(1),
            count: 0,
            sum: Vector6::zeros(),
        }
    }

    /// Adds one reading; true once enough have been seen (later readings are ignored).
    pub fn add(&mut self, wrench_at_tcp: &Vector6<f64>) -> bool {
        if self.count < self.samples {
            self.sum += wrench_at_tcp;
            self.count += 1;
        }
        self.is_complete()
    }

    pub fn is_complete(&self) -> bool {
        self.count >= self.samples
    }

    /// The bias, once complete.
    pub fn bias(&self) -> Option<Vector6<f64>> {
        self.is_complete().then(|| self.sum / self.count as f64)
    }
}

/// Turns raw readings into `f`, one call per tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchFilter {
    reported_at: ReportedAt,
    /// Low-pass blend factor in (0, 1]; `None` when filtering is off.
    alpha: Option<f64>,
    bias: Vector6<f64>,
    /// The previous output; `None` until the first reading (the filter starts at it, so a
    /// fresh filter has no start-up transient).
    last: Option<Vector6<f64>>,
}

impl WrenchFilter {
    /// A filter for readings every `dt` seconds; `cutoff_hz` ≤ 0 turns the low-pass off.
    /// The blend is the discretised RC filter's: α = dt / (dt + 1/(2π f_c)).
    pub fn new(reported_at: ReportedAt, cutoff_hz: f64, dt: f64) -> Self {
        let alpha = (cutoff_hz > 0.0).then(|| dt / (dt + 1.0 / (2.0 * PI * cutoff_hz)));
        WrenchFilter {
            reported_at,
            alpha,
            bias: Vector6::zeros(),
            last: None,
        }
    }

    /// A filter for the 500 Hz loop.
    pub fn at_control_rate(reported_at: ReportedAt, cutoff_hz: f64) -> Self {
        Self::new(reported_at, cutoff_hz, DT)
    }

    /// The raw reading moved to the TCP (what [`BiasEstimator`] averages).
    pub fn at_tcp(&self, raw: &Vector6<f64>, lever_arm: &Vector3<f64>) -> Vector6<f64> {
        match self.reported_at {
            ReportedAt::Flange => shift_to_tcp(raw, lever_arm),
            ReportedAt::Tcp => *raw,
        }
    }

    pub fn set_bias(&mut self, bias: Vector6<f64>) {
        self.bias = bias;
    }

    pub fn bias(&self) -> Vector6<f64> {
        self.bias
    }

    /// Forgets the filter's history (the next reading passes through unfiltered).
    pub fn reset(&mut self) {
        self.last = None;
    }

    /// `f` for this tick: shifted to the TCP, bias removed, low-passed.
    pub fn apply(&mut self, raw: &Vector6<f64>, lever_arm: &Vector3<f64>) -> Vector6<f64> {
        let unbiased = self.at_tcp(raw, lever_arm) - self.bias;
        let Some(alpha) = self.alpha else {
            return unbiased;
        };
        let out = match self.last {
            Some(last) => last + (unbiased - last) * alpha,
            None => unbiased,
        };
        self.last = Some(out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    fn close(a: &Vector6<f64>, b: &Vector6<f64>) -> bool {
        (a - b).amax() < 1e-12
    }

    #[test]
    fn a_pure_force_at_an_offset_gives_the_lever_arm_torque_at_the_tcp() {
        // 10 N down acting at a TCP 0.2 m along base x from the flange: about the flange the
        // sensor sees τ = r × F = (0.2, 0, 0) × (0, 0, −10) = (0, 2, 0) N·m; at the TCP, none.
        let flange = Pose::from_parts(Translation3::new(0.3, 0.1, 0.5), UnitQuaternion::identity());
        let tcp = Pose::from_parts(Translation3::new(0.5, 0.1, 0.5), UnitQuaternion::identity());
        let r = lever_arm(&flange, &tcp);
        let at_flange = Vector6::new(0.0, 0.0, -10.0, 0.0, 2.0, 0.0);
        assert!(close(
            &shift_to_tcp(&at_flange, &r),
            &Vector6::new(0.0, 0.0, -10.0, 0.0, 0.0, 0.0)
        ));
        // A force through the flange centre shows up as −r × F about the TCP.
        let through_flange = Vector6::new(0.0, 5.0, 0.0, 0.0, 0.0, 0.0);
        let shifted = shift_to_tcp(&through_flange, &r);
        assert!(
            close(&shifted, &Vector6::new(0.0, 5.0, 0.0, 0.0, 0.0, -1.0)),
            "{shifted}"
        );
        // Reported at the TCP already: untouched.
        let filter = WrenchFilter::at_control_rate(ReportedAt::Tcp, 0.0);
        assert_eq!(filter.at_tcp(&at_flange, &r), at_flange);
    }

    #[test]
    fn subtracting_the_bias_measured_at_rest_gives_zero_at_rest() {
        let r = Vector3::new(0.0, 0.0, -0.15);
        let at_rest = Vector6::new(1.5, -0.7, 3.2, 0.05, -0.02, 0.01);
        let mut filter = WrenchFilter::at_control_rate(ReportedAt::Flange, 10.0);
        let mut estimator = BiasEstimator::new(250);
        assert_eq!(estimator.bias(), None);
        let mut ticks = 0;
        while !estimator.add(&filter.at_tcp(&at_rest, &r)) {
            ticks += 1;
        }
        assert_eq!(ticks, 249);
        filter.set_bias(estimator.bias().unwrap());
        for _ in 0..10 {
            assert!(filter.apply(&at_rest, &r).amax() < 1e-12);
        }
    }

    #[test]
    fn the_low_pass_reaches_63_percent_after_one_time_constant() {
        let cutoff_hz = 5.0;
        let tau = 1.0 / (2.0 * PI * cutoff_hz);
        let mut filter = WrenchFilter::at_control_rate(ReportedAt::Tcp, cutoff_hz);
        let r = Vector3::zeros();
        filter.apply(&Vector6::zeros(), &r);
        // The step arrives with the sample at t = 0.
        let step = Vector6::repeat(1.0);
        let mut t = 0.0;
        while filter.apply(&step, &r).x < 1.0 - (-1.0f64).exp() {
            t += DT;
        }
        assert!((t - tau).abs() <= DT, "63 % at {t} s, τ = {tau} s");
    }

    #[test]
    fn cutoff_zero_passes_readings_through_unchanged() {
        let mut filter = WrenchFilter::at_control_rate(ReportedAt::Tcp, 0.0);
        let r = Vector3::new(0.1, 0.2, 0.3);
        for k in 0..20 {
            let raw = Vector6::from_fn(|i, _| ((k * 7 + i) as f64).sin() * 30.0);
            assert_eq!(filter.apply(&raw, &r), raw);
        }
    }
}
