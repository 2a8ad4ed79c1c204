//! Swivel and twist, the paper's oscillatory primitives, as [`Modifier`]s of the
//! compiler (checked routine → sampled trajectory): θ_swivel(t) = A·sin(ω (t − t0)) on yaw and
//! φ_twist(t) = A·sin(ω (t − t0)) on roll, exactly as written — the oscillation starts at full
//! rate at t0. The compiler asks them only on [t0, t2] and unwinds their value at t2 over the
//! scoop rotation.

use super::modifier::{Modifier, ModifierContext, Offset};
use crate::routine::Oscillation;

/// A·sin(ω (t − t0)) (rad), t − t0 in seconds.
fn sine(oscillation: &Oscillation, time_since_start: f64) -> f64 {
    oscillation.amplitude * (oscillation.omega * time_since_start).sin()
}

/// Yaw oscillation about the world z axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swivel(pub Oscillation);

impl Modifier for Swivel {
    fn offset(&self, time_since_start: f64, _context: &ModifierContext) -> Offset {
        Offset::yaw(sine(&self.0, time_since_start))
    }

    fn name(&self) -> &str {
        "swivel"
    }
}

/// Roll oscillation about the tool's own x̂ (its long axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Twist(pub Oscillation);

impl Modifier for Twist {
    fn offset(&self, time_since_start: f64, _context: &ModifierContext) -> Offset {
        Offset::roll(sine(&self.0, time_since_start))
    }

    fn name(&self) -> &str {
        "twist"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::Phase;
    use std::f64::consts::PI;

    const CONTEXT: ModifierContext = ModifierContext {
        phase: Phase::Drag,
        t0: 0.0,
        t1: 1.0,
        t2: 2.0,
    };

    /// Swivel moves yaw only, twist roll only, both A·sin(ω t) and zero at t0.
    #[test]
    fn swivel_is_yaw_and_twist_is_roll() {
        let wave = Oscillation {
            amplitude: PI / 8.0,
            omega: PI,
        };
        let swivel = Swivel(wave).offset(0.5, &CONTEXT);
        assert_eq!(swivel, Offset::yaw(PI / 8.0));
        let twist = Twist(wave).offset(0.25, &CONTEXT);
        assert!((twist.roll - PI / 8.0 * (PI / 4.0).sin()).abs() < 1e-15);
        assert_eq!((twist.yaw, twist.pitch), (0.0, 0.0));
        assert_eq!(Swivel(wave).offset(0.0, &CONTEXT), Offset::ZERO);
        // The names a non-finite offset's error gives.
        assert_eq!((Swivel(wave).name(), Twist(wave).name()), ("swivel", "twist"));
    }
}
