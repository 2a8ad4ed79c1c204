//! `DIR/calibration.json`: what a calibration was asked to do — the script and a fingerprint of
//! every script it read, the item, the trials and seed, the free parameters with their ranges,
//! the objective's and the optimiser's settings — and how it ended: complete or interrupted,
//! why the optimiser stopped, the objective at the start and at the fit, the fitted values and
//! the tolerance verdicts. Written when a run starts (so even a killed run leaves it) and again
//! when it ends. `--resume` reads it to prove the journal belongs to the same calibration.

use super::error::CalibrateError;
use super::journal;
use super::optimise::Finish;
use super::report::Verdict;
use crate::check::calibration::spec::Calibration;
use crate::check::calibration::spec::{Search, Settings};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const FILE: &str = "calibration.json";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The shovel version that ran it.
    pub shovel: String,
    /// The script as given on the command line.
    pub file: String,
    /// FNV-1a 64 of the text of every script the run read (the stdlib aside), in load order.
    pub sources_fnv64: String,
    pub calibration: String,
    pub trials: u32,
    pub seed: u64,
    pub search: Search,
    pub objective: Settings,
    pub free: Vec<FreeRecord>,
    /// Every cell's name with its role (`fitted` or `predicted`).
    pub cells: Vec<(String, String)>,
    /// False while running and after an interrupt.
    pub complete: bool,
    /// Why the optimiser stopped (`None` if it did not).
    pub finish: Option<Finish>,
    /// Candidates evaluated (the start included).
    pub candidates: usize,
    pub start_objective: Option<f64>,
    pub fit: Option<Fit>,
    pub verdict: Option<Verdict>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FreeRecord {
    pub key: String,
    /// The range's ends and the start in SI.
    pub low: f64,
    pub high: f64,
    pub start: f64,
    /// The unit fitted values are printed in.
    pub unit: String,
}

/// The fitted values (as `fitted.dig` has them) and the objective there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    pub objective: Option<f64>,
    /// The best candidate's objective as the search evaluated it (at the printed values).
    pub best_candidate_objective: f64,
    pub values: Vec<journal::Value>,
}

impl Manifest {
    /// What a run of `calibration` starts from: nothing done yet.
    pub fn new(calibration: &Calibration, file: &str, sources_fnv64: String) -> Manifest {
        Manifest {
            shovel: env!("CARGO_PKG_VERSION").to_owned(),
            file: file.to_owned(),
            sources_fnv64,
            calibration: calibration.name.clone(),
            trials: calibration.trials,
            seed: calibration.seed,
            search: calibration.search,
            objective: calibration.objective,
            free: calibration
                .free
                .iter()
                .map(|p| FreeRecord {
                    key: p.key.clone(),
                    low: p.low,
                    high: p.high,
                    start: p.start,
                    unit: p.unit.text.clone(),
                })
                .collect(),
            cells: calibration
                .cells
                .iter()
                .map(|c| (c.name.clone(), c.role.name().to_owned()))
                .collect(),
            complete: false,
            finish: None,
            candidates: 0,
            start_objective: None,
            fit: None,
            verdict: None,
        }
    }

    /// The first setting in which `other` describes a different calibration, so that its journal
    /// cannot continue this one. The budget (generations, evaluations) may differ: a resumed run
    /// may go further.
    pub fn differs_from(&self, other: &Manifest) -> Option<&'static str> {
        let budget_free = |s: &Search| Search {
            generations: 0,
            max_evaluations: None,
            ..*s
        };
        let fields: [(&'static str, bool); 9] = [
            ("shovel version", self.shovel == other.shovel),
            ("scripts' text", self.sources_fnv64 == other.sources_fnv64),
            ("calibration", self.calibration == other.calibration),
            ("trials", self.trials == other.trials),
            ("seed", self.seed == other.seed),
            (
                "search settings",
                budget_free(&self.search) == budget_free(&other.search),
            ),
            ("objective", self.objective == other.objective),
            ("free parameters", self.free == other.free),
            ("cells", self.cells == other.cells),
        ];
        fields.into_iter().find(|(_, same)| !same).map(|(name, _)| name)
    }

    pub fn read(dir: &Path) -> Result<Manifest, CalibrateError> {
        let path = dir.join(FILE);
        let text = std::fs::read_to_string(&path).map_err(|source| CalibrateError::Read {
            path: path.display().to_string(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|e| CalibrateError::Resume {
            dir: dir.display().to_string(),
            reason: format!("`{}` is not a calibration's description: {e}", path.display()),
        })
    }

    pub fn write(&self, dir: &Path) -> Result<(), CalibrateError> {
        let path = dir.join(FILE);
        let fail = |source| CalibrateError::Write {
            path: path.display().to_string(),
            source,
        };
        let text = serde_json::to_string_pretty(self).map_err(|e| fail(e.into()))?;
        crate::output::replace(&path, text + "\n").map_err(fail)
    }
}
