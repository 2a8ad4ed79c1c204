//! The compiler's own guard (checked routine → sampled trajectory): the checker already refuses
//! bad ranges with spans and hints, but the compiler is also called on routines built in code
//! (sweeps, tests), so before planning it makes sure every number it divides by or loops over
//! is finite and in range. A routine that passes cannot make the compiler panic or hang.

use super::error::CompileError;
use crate::routine::Routine;
use std::f64::consts::{FRAC_PI_2, PI};

fn require(
    field: &'static str,
    value: f64,
    unit: &'static str,
    requirement: &'static str,
    ok: bool,
) -> Result<(), CompileError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(CompileError::InvalidParameter {
            field,
            value,
            unit,
            requirement,
        })
    }
}

fn positive(field: &'static str, value: f64, unit: &'static str) -> Result<(), CompileError> {
    require(field, value, unit, "positive", value > 0.0)
}

fn finite(field: &'static str, value: f64, unit: &'static str) -> Result<(), CompileError> {
    require(field, value, unit, "finite", true)
}

/// Every parameter the compiler uses, in the order of the routine's parts.
pub(crate) fn validate(routine: &Routine) -> Result<(), CompileError> {
    for coordinate in routine.start.entry.iter() {
        finite("start.at", *coordinate, "m")?;
    }
    finite("start.heading", routine.start.heading, "rad")?;
    let attack = routine.penetrate.attack;
    require(
        "penetrate.attack",
        attack,
        "rad",
        "between π/2 and π (90° and 180°), exclusive",
        attack > FRAC_PI_2 && attack < PI,
    )?;
    positive("penetrate.depth", routine.penetrate.depth, "m")?;
    positive("penetrate.speed", routine.penetrate.speed, "m/s")?;
    if let Some(drag) = routine.drag {
        require(
            "drag.length",
            drag.length,
            "m",
            "zero or positive",
            drag.length >= 0.0,
        )?;
        positive("drag.speed", drag.speed, "m/s")?;
    }
    let close = routine.scoop.close;
    require(
        "scoop.close",
        close,
        "rad",
        "between −π/2 and π/2 (−90° and 90°), inclusive",
        close.abs() <= FRAC_PI_2,
    )?;
    finite("scoop.lift", routine.scoop.lift, "m")?;
    positive("scoop.rate", routine.scoop.rate, "rad/s")?;
    positive("scoop.speed", routine.scoop.speed, "m/s")?;
    let oscillations = [
        (routine.swivel, "swivel.amplitude", "swivel.frequency"),
        (routine.twist, "twist.amplitude", "twist.frequency"),
    ];
    for (oscillation, amplitude, frequency) in oscillations {
        if let Some(oscillation) = oscillation {
            finite(amplitude, oscillation.amplitude, "rad")?;
            finite(frequency, oscillation.omega, "rad/s")?;
        }
    }
    if let Some(dive) = routine.dive {
        require(
            "dive.curve",
            dive.curve,
            "",
            "between 0 and 1",
            (0.0..=1.0).contains(&dive.curve),
        )?;
    }
    positive("cell.linear_accel", routine.cell.linear_accel, "m/s^2")?;
    positive("cell.angular_accel", routine.cell.angular_accel, "rad/s^2")?;
    positive("cell.max_rate", routine.cell.max_rate, "rad/s")?;
    for coordinate in routine.tool.pivot.iter() {
        finite("tool.pivot", *coordinate, "m")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::test_routines::paper_routine;

    /// The paper routine passes; a NaN or non-positive speed is a message naming the field
    /// with its unit.
    #[test]
    fn bad_numbers_are_named() {
        assert_eq!(validate(&paper_routine()), Ok(()));
        let mut routine = paper_routine();
        routine.penetrate.speed = -0.02;
        let message = validate(&routine).unwrap_err().to_string();
        assert_eq!(message, "`penetrate.speed` is -0.02 m/s, but it must be positive");
        routine.penetrate.speed = f64::NAN;
        assert!(validate(&routine).is_err());
        let mut routine = paper_routine();
        routine.penetrate.attack = PI;
        assert!(validate(&routine).is_err());
    }

    /// Zero is not positive, the attack's range excludes its ends (a 90° attack never leaves
    /// the surface), and a non-finite number is refused wherever any finite one would do.
    #[test]
    fn zero_an_excluded_end_and_a_non_finite_number_are_refused() {
        let mut zero_speed = paper_routine();
        zero_speed.scoop.speed = 0.0;
        assert_eq!(
            validate(&zero_speed).unwrap_err().to_string(),
            "`scoop.speed` is 0 m/s, but it must be positive"
        );
        let mut right_angle = paper_routine();
        right_angle.penetrate.attack = FRAC_PI_2;
        assert!(validate(&right_angle).is_err());
        let mut just_inside = paper_routine();
        just_inside.penetrate.attack = FRAC_PI_2 + 1e-9;
        assert_eq!(validate(&just_inside), Ok(()));
        let mut lost = paper_routine();
        lost.start.heading = f64::INFINITY;
        assert!(
            validate(&lost)
                .unwrap_err()
                .to_string()
                .starts_with("`start.heading` is inf rad"),
        );
    }

    /// The checker takes `close` in [−90°, 90°], ends included; so does the compiler, and the
    /// closed scoop then points straight up or down.
    #[test]
    fn close_accepts_the_checkers_range_ends_included() {
        for close in [FRAC_PI_2, -FRAC_PI_2] {
            let mut routine = paper_routine();
            routine.scoop.close = close;
            routine.scoop.lift = 0.25;
            assert_eq!(validate(&routine), Ok(()));
            let trajectory = crate::compile::compile(&routine).expect("compiles");
            let last = trajectory.samples.last().expect("samples").pose;
            let axis = last.rotation * nalgebra::Vector3::x();
            assert!((axis.z - close.sin()).abs() < 1e-9, "x̂ at {close} rad: {axis}");
        }
        let mut routine = paper_routine();
        routine.scoop.close = FRAC_PI_2 + 1e-9;
        assert!(validate(&routine).is_err());
    }
}
