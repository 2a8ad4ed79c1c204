//! `servoj` as the arm follows it: late by about its lookahead time. The one published
//! measurement (Universal_Robots_Client_Library issue #86, a UR10e streaming joint targets at
//! 500 Hz with `servoj(q, 0, 0, 0.002, 0.03, 1200)`) found the actual joints 34 ms behind the
//! targets by cross-correlation, of which 4–6 ms was the round trip alone (`sync()` in place of
//! `servoj`): the servo itself lags by its lookahead time. The gain's effect is not published;
//! the model lets it set how that lag splits into smoothing and dead time: a first-order
//! low-pass with τ = lookahead_time · 300 / gain (at most the lookahead time; the ideal model's
//! constant) after a pure delay of lookahead_time − τ. A ramp is then followed exactly
//! lookahead_time late for every gain; at UR's default (0.1 s, 300) all of it is smoothing.

use crate::robot::ur5e::Joints;

/// The longest delay line: the script manual's largest lookahead time, 0.2 s, at 2 ms.
const MAX_DELAY_PERIODS: usize = 100;

/// The servo's delay line and low-pass, for one program's `lookahead_time` and `gain`.
#[derive(Debug, Clone)]
pub struct ServoLag {
    delay_periods: usize,
    time_constant_s: f64,
    /// 1 − e^(−dt/τ): the exact first-order step over one period.
    blend: f64,
    /// The last `delay_periods` targets, a ring; `next` is the oldest (the one leaving).
    line: [Joints; MAX_DELAY_PERIODS],
    next: usize,
}

impl ServoLag {
    /// A servo at rest at `joints`, stepped every `dt` seconds.
    pub fn new(lookahead_time_s: f64, gain: f64, dt: f64, joints: &Joints) -> ServoLag {
        let time_constant_s = (lookahead_time_s * 300.0 / gain).min(lookahead_time_s).max(dt);
        let delay_s = (lookahead_time_s - time_constant_s).max(0.0);
        let delay_periods = ((delay_s / dt).round() as usize).min(MAX_DELAY_PERIODS);
        ServoLag {
            delay_periods,
            time_constant_s,
            blend: 1.0 - (-dt / time_constant_s).exp(),
            line: [*joints; MAX_DELAY_PERIODS],
            next: 0,
        }
    }

    /// The pure delay (s) before the low-pass.
    pub fn delay_s(&self, dt: f64) -> f64 {
        self.delay_periods as f64 * dt
    }

    pub fn time_constant_s(&self) -> f64 {
        self.time_constant_s
    }

    /// Forgets the targets in flight: the servo holds `joints` (after a stop, or a new program).
    pub fn hold(&mut self, joints: &Joints) {
        self.line = [*joints; MAX_DELAY_PERIODS];
    }

    /// One period: `target` enters the delay line, and the joints at `joints` move toward the
    /// target that leaves it, at `speed_fraction` of the low-pass's pace (speed scaling slows
    /// the program's time) and no joint faster than `joint_speed` (rad/s). Returns the joint
    /// velocities over the period.
    pub fn step(
        &mut self,
        joints: &Joints,
        target: &Joints,
        speed_fraction: f64,
        joint_speed: f64,
        dt: f64,
    ) -> Joints {
        let followed = if self.delay_periods == 0 {
            *target
        } else {
            let leaving = self.line[self.next];
            self.line[self.next] = *target;
            self.next = (self.next + 1) % self.delay_periods;
            leaving
        };
        std::array::from_fn(|i| {
            let velocity = speed_fraction * self.blend * (followed[i] - joints[i]) / dt;
            velocity.clamp(-joint_speed, joint_speed)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.002;

    /// Follows a ramp of `speed` rad/s on joint 1 for `seconds`; the lag (s) at the end: how long
    /// ago the target was where the joint is now.
    fn ramp_lag(lookahead_s: f64, gain: f64, speed: f64, seconds: f64) -> f64 {
        let mut servo = ServoLag::new(lookahead_s, gain, DT, &[0.0; 6]);
        let mut joints = [0.0; 6];
        let periods = (seconds / DT) as usize;
        for k in 1..=periods {
            let target = [speed * k as f64 * DT, 0.0, 0.0, 0.0, 0.0, 0.0];
            let velocity = servo.step(&joints, &target, 1.0, std::f64::consts::PI, DT);
            joints[0] += velocity[0] * DT;
        }
        periods as f64 * DT - joints[0] / speed
    }

    /// The published measurement's settings (0.03 s, gain 1200) and UR's defaults (0.1 s, 300):
    /// a ramp is followed one lookahead time late, to within one period.
    #[test]
    fn a_ramp_is_followed_one_lookahead_time_late() {
        for (lookahead, gain) in [(0.03, 1200.0), (0.1, 300.0), (0.2, 100.0), (0.05, 2000.0)] {
            let lag = ramp_lag(lookahead, gain, 0.2, 2.0);
            assert!(
                (lag - lookahead).abs() <= DT,
                "({lookahead}, {gain}): lag {lag:.4} s"
            );
        }
    }

    /// The gain splits the lag: at gain 1200 and 0.03 s, 7.5 ms of smoothing after 22 ms of dead
    /// time (the delay line holds 11 periods); at 300 and 0.1 s all of it is smoothing.
    #[test]
    fn the_gain_splits_the_lag_into_dead_time_and_smoothing() {
        let fast = ServoLag::new(0.03, 1200.0, DT, &[0.0; 6]);
        assert!((fast.time_constant_s() - 0.0075).abs() < 1e-12);
        assert!((fast.delay_s(DT) - 0.022).abs() < 1e-12);
        let default = ServoLag::new(0.1, 300.0, DT, &[0.0; 6]);
        assert!((default.time_constant_s() - 0.1).abs() < 1e-12);
        assert_eq!(default.delay_s(DT), 0.0);
        // A step moves nothing during the dead time, then 1 − 1/e of the way in one τ.
        let mut servo = fast.clone();
        let (mut joints, step) = ([0.0; 6], [0.1, 0.0, 0.0, 0.0, 0.0, 0.0]);
        for _ in 0..11 {
            let velocity = servo.step(&joints, &step, 1.0, 1000.0, DT);
            assert_eq!(velocity, [0.0; 6], "still in the delay line");
            joints[0] += velocity[0] * DT;
        }
        for _ in 0..4 {
            let velocity = servo.step(&joints, &step, 1.0, 1000.0, DT);
            joints[0] += velocity[0] * DT;
        }
        // 4 periods = 8 ms ≈ τ after the dead time.
        let expected = 0.1 * (1.0 - (-0.008_f64 / 0.0075).exp());
        assert!(
            (joints[0] - expected).abs() < 1e-12,
            "{} vs {expected}",
            joints[0]
        );
    }

    /// Half speed scaling halves the pace; the joint speed limit caps it; `hold` empties the line.
    #[test]
    fn speed_scaling_slows_the_servo_and_the_joint_limit_caps_it() {
        let mut full = ServoLag::new(0.1, 300.0, DT, &[0.0; 6]);
        let mut half = full.clone();
        let target = [0.01, 0.0, 0.0, 0.0, 0.0, 0.0];
        let v_full = full.step(&[0.0; 6], &target, 1.0, 10.0, DT)[0];
        let v_half = half.step(&[0.0; 6], &target, 0.5, 10.0, DT)[0];
        assert!(v_full > 0.0 && (v_half - 0.5 * v_full).abs() < 1e-12);
        let far = [100.0, -100.0, 0.0, 0.0, 0.0, 0.0];
        let capped = full.step(&[0.0; 6], &far, 1.0, std::f64::consts::PI, DT);
        assert_eq!(capped[..2], [std::f64::consts::PI, -std::f64::consts::PI]);
        let mut delayed = ServoLag::new(0.03, 1200.0, DT, &[0.0; 6]);
        delayed.step(&[0.0; 6], &target, 1.0, 10.0, DT);
        delayed.hold(&[0.0; 6]);
        for _ in 0..20 {
            assert_eq!(delayed.step(&[0.0; 6], &[0.0; 6], 1.0, 10.0, DT), [0.0; 6]);
        }
    }
}
