//! What can go wrong turning a checked routine into a sampled trajectory. The compiler knows no
//! spans: each error is a bare message (lowercase, names in backticks, units shown) and the
//! caller attaches the routine's span. Most variants guard against input the checker should
//! already have refused (NaN, non-positive speeds); they exist so that the compiler never
//! panics or loops, whatever it is given.

/// A compile error; `Display` is the diagnostic message, [`CompileError::hint`] its hint.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompileError {
    /// A routine parameter outside the range the compiler can work with.
    #[error("`{field}` is {}, but it must be {requirement}", quantity(.value, .unit))]
    InvalidParameter {
        field: &'static str,
        value: f64,
        unit: &'static str,
        requirement: &'static str,
    },
    /// The scoop rotation about the pivot raises the edge to the lift height or above.
    #[error(
        "the scoop rotation alone lifts the edge to {reached:.3} m above the entry point, \
         at or above the lift height `h` = {lift:.3} m"
    )]
    RotationAboveLift { reached: f64, lift: f64 },
    /// A motion (or the whole routine) would last longer than [`super::MAX_DURATION`].
    #[error("the {motion} would last {duration:.1} s, but a trajectory may last at most {limit:.0} s", limit = super::MAX_DURATION)]
    TooLong { motion: &'static str, duration: f64 },
    /// A speed or acceleration bound that cannot time a motion (zero, negative or NaN).
    #[error("the {motion} cannot be timed: its speed or acceleration bound is not a positive number")]
    Untimeable { motion: &'static str },
    /// A modifier returned NaN or infinity.
    #[error("modifier `{name}` returned a non-finite offset at t = {time:?} s")]
    NonFiniteOffset { name: String, time: f64 },
    /// The dive curve is so tight that its arc length cannot be tabulated.
    #[error(
        "the dive path with `dive.curve` = {curve:?} and `drag.length` = {drag_length:?} m bends \
         too sharply to be sampled"
    )]
    DiveTooSharp { curve: f64, drag_length: f64 },
    /// A user primitive's script failed (threw, broke a sandbox bound, returned a bad offset).
    /// (Boxed: it carries the script's location and text, and every other variant is small.)
    #[error(transparent)]
    Primitive(Box<crate::primitive::PrimitiveError>),
}

impl From<Box<crate::primitive::PrimitiveError>> for CompileError {
    fn from(err: Box<crate::primitive::PrimitiveError>) -> Self {
        CompileError::Primitive(err)
    }
}

/// `0.02 m/s`, or the bare number for a ratio (empty unit).
fn quantity(value: &f64, unit: &str) -> String {
    if unit.is_empty() {
        value.to_string()
    } else {
        format!("{value} {unit}")
    }
}

impl CompileError {
    /// A suggestion to show under the message, where there is an obvious one.
    pub fn hint(&self) -> Option<&'static str> {
        match self {
            CompileError::RotationAboveLift { .. } => {
                Some("raise `scoop.lift`, or move the tool's pivot closer to the cutting edge")
            }
            CompileError::TooLong { .. } => Some("raise the phase speeds or shorten the motion"),
            CompileError::DiveTooSharp { .. } => Some("use `dive: off`, or a larger `curve`"),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hints say what to change for the errors a user can cause by a value; the guards
    /// against what the checker already refuses have none.
    #[test]
    fn each_error_a_value_can_cause_has_its_hint() {
        let too_long = CompileError::TooLong {
            motion: "drag",
            duration: 4000.0,
        };
        assert_eq!(
            too_long.hint(),
            Some("raise the phase speeds or shorten the motion")
        );
        let sharp = CompileError::DiveTooSharp {
            curve: 1e-12,
            drag_length: 0.25,
        };
        assert_eq!(sharp.hint(), Some("use `dive: off`, or a larger `curve`"));
        let above = CompileError::RotationAboveLift {
            reached: 0.12,
            lift: 0.1,
        };
        assert!(above.hint().is_some_and(|h| h.contains("scoop.lift")));
        assert_eq!(CompileError::Untimeable { motion: "drag" }.hint(), None);
    }
}
