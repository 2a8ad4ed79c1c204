//! # Compile: checked routine → sampled trajectory
//!
//! The third stage of the pipeline (parse → check → **compile** → control → backend). It turns a
//! [`Routine`] into the scoop-tip pose every control period [`DT`], labelled with its phase:
//!
//! 1. `validate`: the numbers the compiler divides by are finite and in range;
//! 2. the cutting motion ([`cutting`]): plain PDS ([`pds`]) — penetration p → p_ds, at rest at
//!    the corner, drag p_ds → p_de — or the smooth dive path ([`dive`], along a [`bezier`]) as one motion;
//! 3. [`Modifier`]s on top — swivel and twist ([`oscillation`]), any extra ones passed to
//!    [`compile_with`], then the routine's user primitives (Rhai, [`crate::primitive`], asked
//!    for every sample before any pose is built) — each an attitude offset (and optional
//!    scoop-frame translation) per sample on [t0, t2];
//! 4. the scoop rotation about the tool's pivot, unwinding every offset, then the lift (`scoop`).
//!
//! Every motion is timed by a rest-to-rest [`profile`] with bounded acceleration, stretched to a
//! whole number of periods, so samples are exactly DT apart, the first at t = 0, and each
//! motion's last sample is exactly its end pose. Attitudes are R = Rz(yaw)·Ry(pitch)·Rx(roll)
//! ([`crate::geometry::rotation_ypr`]): yaw is θ_base plus the yaw offsets, pitch the path's
//! pitch plus the pitch offsets, roll the roll offsets; a modifier translation t moves the edge
//! to p + R·t.
//!
//! Phases: samples with t < t1 are `penetrate`, t1 ≤ t < t2 `drag`, t2 ≤ t < t3 `scoop`, from t3
//! on `lift`; every boundary is a sample time. The sample at rest at p_ds is the first `drag`
//! sample, the one at p_de the first `scoop` sample. Without a drag, t1 = t2.
//!
//! # Choices the paper leaves open
//! - Profiles are time-optimal trapezoids (triangles when short) at the phase speed and the
//!   cell's `linear_accel` (`angular_accel` for the rotation), then uniformly slowed to whole
//!   periods.
//! - Dive: the speed changes between penetrate and drag speed on the faster phase's side of the
//!   boundary, so neither phase exceeds its own speed. On the bend the speed is also held to
//!   v²κ ≤ a/2 and v·κ ≤ the cell's `max_rate` (the pitch follows the tangent), with the
//!   tangential acceleration limited so that the total stays within `linear_accel`. t1 is the
//!   first sample whose arc length reaches the penetrate share. A dive without a drag (l = 0)
//!   is plain PDS (the Bézier degenerates to the penetration line).
//! - Scoop: the three Euler angles move linearly in one shared σ; its trapezoid runs over the
//!   largest angle change at `scoop.rate` with `angular_accel`. Swivel, twist and every extra
//!   modifier unwind as offset(t2)·(1 − σ), translation included; they are asked at t2 with the
//!   phase that ends there. The edge's linear speed during the rotation follows from `rate` and
//!   the pivot's lever arm and is left to preflight.
//! - The rotation-height check uses the edge's highest sample during the rotation.
//! - A trajectory may last at most [`MAX_DURATION`] (10 minutes).

pub mod bezier;
pub mod cutting;
pub mod dive;
pub mod error;
pub mod modifier;
pub mod oscillation;
pub mod pds;
pub mod profile;
mod scoop;
pub mod user_primitive;
mod validate;

#[cfg(test)]
pub(crate) mod test_routines;
#[cfg(test)]
mod tests;

pub use bezier::Bezier;
pub use dive::DivePath;
pub use error::CompileError;
pub use modifier::{Modifier, ModifierContext, Offset};
pub use oscillation::{Swivel, Twist};
pub use pds::{PdsPoints, entry_points};
pub use profile::MAX_DURATION;

use crate::geometry::{Pose, rotation_ypr};
use crate::routine::Routine;
use crate::trajectory::{DT, Phase, PhaseTimes, Sample, Trajectory};
use cutting::CuttingMotion;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use scoop::{Lift, ScoopRotation, check_rotation_height};

/// Most samples a trajectory may have: [`MAX_DURATION`] at [`DT`].
pub const MAX_SAMPLES: usize = (MAX_DURATION / DT) as usize + 1;

/// Compiles a checked routine with its own swivel and twist.
pub fn compile(routine: &Routine) -> Result<Trajectory, CompileError> {
    compile_with(routine, &[])
}

/// Compiles with extra modifiers on top of the routine's own swivel and twist (user primitives).
pub fn compile_with(routine: &Routine, extra: &[&dyn Modifier]) -> Result<Trajectory, CompileError> {
    validate::validate(routine)?;
    let swivel = routine.swivel.map(Swivel);
    let twist = routine.twist.map(Twist);
    let mut modifiers: Vec<&dyn Modifier> = Vec::with_capacity(2 + extra.len());
    if let Some(swivel) = &swivel {
        modifiers.push(swivel);
    }
    if let Some(twist) = &twist {
        modifiers.push(twist);
    }
    modifiers.extend_from_slice(extra);

    // Plan every motion first, so the output is allocated once.
    let points = entry_points(routine);
    let cutting = CuttingMotion::plan(routine, &points)?;
    let (k1, k2) = (cutting.drag_start(), cutting.end());
    let context = ModifierContext {
        phase: Phase::Penetrate,
        t0: 0.0,
        t1: k1 as f64 * DT,
        t2: k2 as f64 * DT,
    };
    // User primitives run here, once per sample, before any pose is built.
    let tables = routine
        .primitives
        .iter()
        .map(|primitive| primitive.tabulate(&context, k1, k2))
        .collect::<Result<Vec<_>, _>>()?;
    modifiers.extend(tables.iter().map(|t| t as &dyn Modifier));
    let phase_ending_at_t2 = if k1 < k2 { Phase::Drag } else { Phase::Penetrate };
    let at_t2 = cutting.at(k2);
    let offset_at_t2 = total_offset(
        &modifiers,
        k2,
        &ModifierContext {
            phase: phase_ending_at_t2,
            ..context
        },
    )?;
    let rotation = ScoopRotation::new(routine, &at_t2.position, at_t2.pitch, offset_at_t2)?;
    let lift = Lift::new(routine, &rotation)?;
    let k3 = k2 + rotation.periods();
    let k_end = k3 + lift.periods();
    if k_end >= MAX_SAMPLES {
        return Err(CompileError::TooLong {
            motion: "routine",
            duration: k_end as f64 * DT,
        });
    }
    let label = |k: usize| {
        if k < k1 {
            Phase::Penetrate
        } else if k < k2 {
            Phase::Drag
        } else if k < k3 {
            Phase::Scoop
        } else {
            Phase::Lift
        }
    };

    let mut out = Output::with_capacity(k_end + 1);
    let heading = routine.start.heading;
    let mut attitude = AttitudeCache::default();
    for k in 0..=k2 {
        let point = cutting.at(k);
        let offset = if k == k2 {
            offset_at_t2
        } else {
            let phase = if k < k1 { Phase::Penetrate } else { Phase::Drag };
            total_offset(&modifiers, k, &ModifierContext { phase, ..context })?
        };
        let rotation = attitude.rotation(heading + offset.yaw, point.pitch + offset.pitch, offset.roll);
        let edge = point.position + rotation * offset.translation;
        out.push(
            k,
            Isometry3::from_parts(Translation3::from(edge), rotation),
            label(k),
        );
    }
    // The edge's highest point from t2 to t3 (the last pushed sample is the one at t2).
    let mut highest = out
        .samples
        .last()
        .map_or(f64::NEG_INFINITY, |s| s.pose.translation.vector.z);
    for j in 1..=rotation.periods() {
        let pose = rotation.at(j);
        highest = highest.max(pose.translation.vector.z);
        out.push(k2 + j, pose, label(k2 + j));
    }
    check_rotation_height(routine, highest)?;
    for j in 1..=lift.periods() {
        out.push(k3 + j, lift.at(j), Phase::Lift);
    }

    Ok(Trajectory {
        routine: routine.name.clone(),
        samples: out.samples,
        phases: PhaseTimes {
            t0: 0.0,
            t1: k1 as f64 * DT,
            t2: k2 as f64 * DT,
            t3: k3 as f64 * DT,
            t_end: k_end as f64 * DT,
        },
        arc_length: out.arc_length,
        tool: routine.tool.clone(),
    })
}

/// The sum of every modifier's offset at sample `k`; an error naming the first non-finite one.
fn total_offset(
    modifiers: &[&dyn Modifier],
    k: usize,
    context: &ModifierContext,
) -> Result<Offset, CompileError> {
    let time = k as f64 * DT;
    let mut total = Offset::ZERO;
    for modifier in modifiers {
        let offset = modifier.offset(time - context.t0, context);
        if !offset.is_finite() {
            return Err(CompileError::NonFiniteOffset {
                name: modifier.name().to_string(),
                time,
            });
        }
        total += offset;
    }
    Ok(total)
}

/// R = Rz(yaw)·Ry(pitch)·Rx(roll), recomputed only when an angle changes (plain PDS holds one
/// attitude for thousands of samples).
#[derive(Default)]
struct AttitudeCache {
    last: Option<([f64; 3], UnitQuaternion<f64>)>,
}

impl AttitudeCache {
    fn rotation(&mut self, yaw: f64, pitch: f64, roll: f64) -> UnitQuaternion<f64> {
        let angles = [yaw, pitch, roll];
        match self.last {
            Some((last, rotation)) if last == angles => rotation,
            _ => {
                let rotation = rotation_ypr(yaw, pitch, roll);
                self.last = Some((angles, rotation));
                rotation
            }
        }
    }
}

/// The samples and the edge's cumulative path length, appended together.
struct Output {
    samples: Vec<Sample>,
    arc_length: Vec<f64>,
}

impl Output {
    fn with_capacity(capacity: usize) -> Self {
        Output {
            samples: Vec::with_capacity(capacity),
            arc_length: Vec::with_capacity(capacity),
        }
    }

    fn push(&mut self, k: usize, pose: Pose, phase: Phase) {
        let travelled = match (self.samples.last(), self.arc_length.last()) {
            (Some(previous), Some(length)) => {
                length + (pose.translation.vector - previous.pose.translation.vector).norm()
            }
            _ => 0.0,
        };
        self.samples.push(Sample {
            t: k as f64 * DT,
            pose,
            phase,
        });
        self.arc_length.push(travelled);
    }
}
