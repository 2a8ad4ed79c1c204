//! A checked `calibration` item, as plain data: what the checker ([`super`]) reads out of the
//! value tree and every step of `shovel calibrate` (`crate::calibrate`) works from — the cells with their routines,
//! terrain trees and measurements, the free parameters with their ranges, the objective's
//! settings and the optimiser's. Terrains stay value trees here: candidates are placed into them
//! by path and read back by the checker's terrain reader ([`super::params`]).

use crate::check::tree::ItemKind;
use crate::check::tree::Node;
use crate::routine::Routine;
use crate::source::Span;
use crate::units::Dim;
use serde::{Deserialize, Serialize};

/// A `calibration` item, checked.
#[derive(Debug, Clone)]
pub struct Calibration {
    pub name: String,
    /// The item's name (reports point here).
    pub span: Span,
    /// Simulated trials per cell and candidate; trial k uses seed `seed + k` for every
    /// candidate (common random numbers).
    pub trials: u32,
    pub seed: u64,
    /// Fitted cells first, in the order written, then the predictions.
    pub cells: Vec<Cell>,
    pub free: Vec<FreeParam>,
    pub objective: Settings,
    pub search: Search,
}

impl Calibration {
    /// The cells the objective sums over.
    pub fn fitted(&self) -> impl Iterator<Item = &Cell> {
        self.cells.iter().filter(|c| c.role == Role::Fit)
    }
}

/// Whether a cell is fitted or only predicted with the fitted parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Fit,
    /// Listed under `predict`, or a cell without `measured` values: simulated with the fitted
    /// parameters and reported (against its measurements, if it has any), never fitted.
    Predict,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Fit => "fitted",
            Role::Predict => "predicted",
        }
    }
}

/// One experimental condition: a routine (with the cell's controller, if it names one) on a
/// terrain, and what the lab measured.
#[derive(Debug, Clone)]
pub struct Cell {
    pub name: String,
    pub span: Span,
    pub role: Role,
    pub routine: Routine,
    /// The terrain's expanded item tree, before any candidate is placed into it.
    pub terrain: Node,
    /// The terrain item's name (`pebbles`): cells are ranked per terrain.
    pub terrain_name: String,
    pub measured: Option<Measured>,
}

/// Measured means over `trials` trials; a metric the lab did not measure is `None` and costs
/// nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// How many trials the measured means are over (n of the binomial deviance).
    pub trials: u32,
    /// Share of trials that P-stopped (ratio).
    pub pstop_rate: Option<f64>,
    /// Mean completion (ratio).
    pub completion: Option<f64>,
    /// Mean volume with P-stopped trials counted as 0 (cm³).
    pub volume_cm3: Option<f64>,
}

/// A free parameter: a numeric field of an item (a terrain, or an item a terrain uses, such as
/// its `model`) and the range the fit may move it in.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeParam {
    /// `pebbles.friction`, `granular.chains.scatter`.
    pub key: String,
    /// The kind and name of the item it belongs to (`terrain`, `pebbles`).
    pub kind: ItemKind,
    pub item: String,
    /// The field's path inside that item (`["friction"]`, `["chains", "scatter"]`).
    pub path: Vec<String>,
    pub dim: Dim,
    /// The range's ends in SI, `low < high`.
    pub low: f64,
    pub high: f64,
    /// The item's own value (SI), where the search starts (clamped into the range).
    pub start: f64,
    /// The unit the range was written in: fitted values are printed in it.
    pub unit: DisplayUnit,
    /// The range as written.
    pub span: Span,
}

/// A unit to print values in: `deg` with the factor from SI (π/180).
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    /// Empty for a plain number.
    pub text: String,
    pub scale: f64,
}

impl DisplayUnit {
    /// The unit people write values of `dim` in when the range gives none: angles in degrees,
    /// the rest in SI.
    pub fn default_for(dim: Dim) -> DisplayUnit {
        match dim {
            Dim::ANGLE => DisplayUnit {
                text: "deg".into(),
                scale: std::f64::consts::PI / 180.0,
            },
            d => DisplayUnit {
                text: d.si_unit(),
                scale: 1.0,
            },
        }
    }
}

/// The objective's weights and scales (the `objective` block).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub pstop: f64,
    pub completion: f64,
    pub volume: f64,
    /// The completion difference that costs 1 (ratio; default 15 points).
    pub completion_scale: f64,
    /// v0, added to both volumes (cm³; default 5).
    pub volume_floor_cm3: f64,
    /// The volume ratio that costs 1, and the tolerance band (default 1.33).
    pub volume_factor: f64,
    /// What a P-stopped trial's volume counts as, in the measured means and the simulated ones.
    pub pstop_volume: PstopVolume,
}

/// How the measured volumes count a P-stopped trial (the `objective`'s `pstop_volume`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PstopVolume {
    /// As 0 cm³ (the paper's sweep convention).
    Zero,
    /// As what the scoop held when it stopped.
    Held,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            pstop: 1.0,
            completion: 1.0,
            volume: 1.0,
            completion_scale: 0.15,
            volume_floor_cm3: 5.0,
            volume_factor: 1.33,
            pstop_volume: PstopVolume::Zero,
        }
    }
}

/// The optimiser's settings (the `search` block; flags override them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Search {
    /// Generations to run at most.
    pub generations: u32,
    /// Candidates per generation (λ).
    pub population: u32,
    /// The optimiser's own seed (the trials' seeds are the calibration's `seed`).
    pub seed: u64,
    /// Initial step size σ0 in search coordinates: a share of every range.
    pub step: f64,
    /// Stop after the generation in which this many candidates have been evaluated.
    pub max_evaluations: Option<u64>,
}

impl Search {
    pub const DEFAULT_GENERATIONS: u32 = 40;
    pub const DEFAULT_STEP: f64 = 0.25;

    /// CMA-ES's usual population for `dims` parameters: 4 + ⌊3 ln n⌋.
    pub fn default_population(dims: usize) -> u32 {
        4 + (3.0 * (dims.max(1) as f64).ln()).floor() as u32
    }
}
