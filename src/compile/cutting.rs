//! The cutting motion — penetrate then drag — as the compiler (checked routine → sampled
//! trajectory) samples it: plain PDS (`pds.rs`) or, with a dive of s > 0 over a drag of
//! positive length, the dive path (`dive.rs`). Both give, per sample index, the edge position and
//! the path's pitch before any modifier; `dive: off`, s = 0 and a dive without a drag are plain
//! PDS, sample for sample.

use super::dive::DiveMotion;
use super::error::CompileError;
use super::pds::{PdsMotion, PdsPoints};
use crate::routine::Routine;
use nalgebra::Vector3;

/// The primitive's edge position (world, m) and pitch (rad) at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    pub position: Vector3<f64>,
    pub pitch: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum CuttingMotion {
    Pds(PdsMotion),
    Dive(DiveMotion),
}

impl CuttingMotion {
    pub(crate) fn plan(routine: &Routine, points: &PdsPoints) -> Result<Self, CompileError> {
        let curve = routine.dive.map_or(0.0, |dive| dive.curve);
        match routine.drag {
            Some(drag) if curve > 0.0 && drag.length > 0.0 => Ok(CuttingMotion::Dive(DiveMotion::new(
                routine,
                points,
                curve,
                drag.length,
                drag.speed,
            )?)),
            _ => Ok(CuttingMotion::Pds(PdsMotion::new(routine, *points)?)),
        }
    }

    /// Index of the first sample labelled `drag` (= [`Self::end`] without a drag).
    pub(crate) fn drag_start(&self) -> usize {
        match self {
            CuttingMotion::Pds(pds) => pds.drag_start(),
            CuttingMotion::Dive(dive) => dive.drag_start(),
        }
    }

    /// Index of the last sample, at rest at p_de: the sample at t2.
    pub(crate) fn end(&self) -> usize {
        match self {
            CuttingMotion::Pds(pds) => pds.end(),
            CuttingMotion::Dive(dive) => dive.end(),
        }
    }

    pub(crate) fn at(&self, k: usize) -> PathPoint {
        match self {
            CuttingMotion::Pds(pds) => pds.at(k),
            CuttingMotion::Dive(dive) => dive.at(k),
        }
    }
}
