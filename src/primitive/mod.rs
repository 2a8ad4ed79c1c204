//! # User primitives (Rhai): the scripts
//!
//! A researcher's oscillatory primitive, written in Rhai: a script declares its
//! parameters with their units and a function of time and phase that returns an offset on top
//! of the routine's pose. The checker loads the script ([`script`]) and unit-checks the fields a
//! routine gives its part, which a [`crate::routine::Routine`] carries as [`UserPrimitive`]s;
//! the compiler asks the script once per sample of penetrate and drag
//! ([`crate::compile::user_primitive`]) and feeds the answers in like swivel and twist — never
//! inside the 500 Hz loop. This module knows nothing of the stages that use it.
//! Every script runs in one sandboxed engine ([`sandbox`]); every problem is a
//! [`PrimitiveError`] located in the script ([`error`]).
//!
//! # The script API
//! ```rhai
//! // Parameters: name → unit string, in the language's units ("m", "rad", "rad/s", "" for a
//! // plain number). A routine must give each one, with a matching dimension; a "rad/s"
//! // parameter also takes Hz (ω = 2π f), like the built-in `frequency`. The script receives SI
//! // values (m, rad, rad/s, s).
//! fn params() { #{ amplitude: "m", frequency: "rad/s" } }
//!
//! // Asked at every 2 ms sample t ∈ [t0, t2] (t in s since the start of penetration):
//! //   phase.name  "penetrate" or "drag"
//! //   phase.t0    start of penetration (0), phase.t1 penetrate → drag, phase.t2 drag → scoop
//! //   p           the parameters, e.g. p.amplitude
//! // Returns a map with any of yaw, pitch, roll (rad, added to the routine's Euler angles) and
//! // x, y, z (m, a translation of the edge in the scoop frame); missing keys are 0.
//! fn offset(t, phase, p) {
//!     if phase.name != "drag" { return #{}; }
//!     #{ z: p.amplitude * sin(p.frequency * (t - phase.t1)) }
//! }
//! ```
//! Over the scoop rotation the compiler unwinds the offset at t2 to zero, as it does swivel's
//! and twist's. Only the functions run: top-level statements are never evaluated. Integers are
//! accepted where numbers are expected (`sin(1)`, `#{ yaw: 0 }`); `PI()` is π.

pub mod error;
pub mod sandbox;
pub mod script;

pub use error::PrimitiveError;
pub use script::{Param, Script};

use crate::source::Span;
use std::sync::Arc;

/// A primitive as a routine uses it: the script, and the value (SI) of each parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct UserPrimitive {
    /// The part's name in the routine (`chop`).
    pub name: String,
    pub script: Arc<Script>,
    /// Every declared parameter, in the script's order, in SI units.
    pub values: Vec<(String, f64)>,
    /// The part in the routine (diagnostics point here too).
    pub span: Span,
}

#[cfg(test)]
mod tests {
    /// Sweeps compile routines on rayon threads: a routine with primitives must cross them.
    #[test]
    fn routines_with_primitives_are_send_and_sync() {
        fn assert_shareable<T: Clone + Send + Sync>() {}
        assert_shareable::<crate::routine::Routine>();
        assert_shareable::<super::UserPrimitive>();
        assert_shareable::<&'static rhai::Engine>();
    }
}
