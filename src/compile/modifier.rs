//! Modifiers, the compiler's extension point (checked routine → sampled trajectory): a modifier
//! adds an attitude offset — and optionally a translation in the scoop frame — on top of the
//! primitive pose, as a function of the time since t0 and of the phase. Swivel and twist
//! (`oscillation.rs`) are modifiers; user primitives (Rhai, compiled ahead of time into sample
//! tables) will be too.
//!
//! The compiler asks a modifier only during penetrate and drag, t ∈ [t0, t2], once per sample;
//! the sample at t2 is asked with the phase of the motion that ends there. Over the scoop
//! rotation the compiler unwinds every offset's value at t2 to zero together with pitch —
//! offset(t2) · (1 − σ) for the rotation's time scaling σ — so a modifier need not know about
//! the scoop at all. After the rotation every offset is zero.

use crate::trajectory::Phase;
use nalgebra::Vector3;
use std::ops::{Add, AddAssign, Mul};

/// Yaw, pitch and roll offsets (rad), added to the primitive's Euler angles, and a translation
/// of the edge in the scoop frame (m), applied on top of the primitive pose as p + R·translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Offset {
    pub yaw: f64,
    pub pitch: f64,
    pub roll: f64,
    pub translation: Vector3<f64>,
}

impl Offset {
    pub const ZERO: Offset = Offset {
        yaw: 0.0,
        pitch: 0.0,
        roll: 0.0,
        translation: Vector3::new(0.0, 0.0, 0.0),
    };

    pub fn yaw(yaw: f64) -> Self {
        Offset { yaw, ..Self::ZERO }
    }

    pub fn roll(roll: f64) -> Self {
        Offset { roll, ..Self::ZERO }
    }

    pub fn is_finite(&self) -> bool {
        self.yaw.is_finite()
            && self.pitch.is_finite()
            && self.roll.is_finite()
            && self.translation.iter().all(|x| x.is_finite())
    }
}

impl Default for Offset {
    fn default() -> Self {
        Self::ZERO
    }
}

impl Add for Offset {
    type Output = Offset;
    fn add(self, other: Offset) -> Offset {
        Offset {
            yaw: self.yaw + other.yaw,
            pitch: self.pitch + other.pitch,
            roll: self.roll + other.roll,
            translation: self.translation + other.translation,
        }
    }
}

impl AddAssign for Offset {
    fn add_assign(&mut self, other: Offset) {
        *self = *self + other;
    }
}

impl Mul<f64> for Offset {
    type Output = Offset;
    fn mul(self, factor: f64) -> Offset {
        Offset {
            yaw: self.yaw * factor,
            pitch: self.pitch * factor,
            roll: self.roll * factor,
            translation: self.translation * factor,
        }
    }
}

/// What a modifier knows besides the time: the phase of the sample and the phase boundaries that
/// are fixed before any offset is asked for (the scoop's end depends on the offsets at t2, so t3
/// and t_end are not known yet).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModifierContext {
    /// `Penetrate` or `Drag`.
    pub phase: Phase,
    /// Start of penetration (s); always 0.
    pub t0: f64,
    /// Penetrate → drag (s).
    pub t1: f64,
    /// Drag → scoop (s): the modifier's offset here is unwound over the scoop rotation.
    pub t2: f64,
}

/// An attitude (and optional translation) offset on top of the primitive pose.
pub trait Modifier {
    /// The offset at `time_since_start` = t − t0 (s), t ∈ [t0, t2]. Must be finite.
    fn offset(&self, time_since_start: f64, context: &ModifierContext) -> Offset;
    /// The name errors use (`swivel`, `twist`, a primitive's name).
    fn name(&self) -> &str;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scaling an offset scales every component; adding adds them.
    #[test]
    fn an_offset_scales_and_adds_componentwise() {
        let offset = Offset {
            yaw: 1.0,
            pitch: 2.0,
            roll: 3.0,
            translation: Vector3::new(4.0, 5.0, 6.0),
        };
        let half = offset * 0.5;
        assert_eq!(
            (half.yaw, half.pitch, half.roll, half.translation),
            (0.5, 1.0, 1.5, Vector3::new(2.0, 2.5, 3.0))
        );
        let mut sum = half;
        sum += half;
        assert_eq!(sum, offset);
    }
}
