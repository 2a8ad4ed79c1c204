//! The calibration's report as numbers, then as text (`table.txt`, also printed) and CSV
//! (`table.csv`): per cell the measured and simulated P-stop rate, completion and volume (P-stops
//! as 0), each simulated value ± its standard error over the trials (the sample standard
//! deviation over √m), the cell's cost and whether each metric is within tolerance; per terrain
//! whether the conditions' volumes rank as measured; the fitted values beside their ranges.

use super::error::CalibrateError;
use super::evaluate::CellOutcome;
use super::objective::{self, Ranking, Settings, Within};
use crate::check::calibration::spec::{Calibration, Measured, Role};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const TEXT_FILE: &str = "table.txt";
pub const CSV_FILE: &str = "table.csv";

/// Everything the outputs show.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub calibration: String,
    pub file: String,
    pub trials: u32,
    pub seed: u64,
    pub params: Vec<ParamRow>,
    /// The objective at the items' own values, at the best candidate, and at the fitted values
    /// as printed (rounded), which are simulated again (`None`: not evaluated).
    pub start_objective: Option<f64>,
    pub best_objective: Option<f64>,
    pub fit_objective: Option<f64>,
    pub candidates: usize,
    pub generations: usize,
    pub population: u32,
    pub cells: Vec<CellRow>,
    pub rankings: Vec<(String, Ranking)>,
    /// `None` when the run finished; otherwise what the outputs are (best so far, …).
    pub interrupted: Option<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ParamRow {
    pub key: String,
    pub low: String,
    pub high: String,
    pub start: String,
    pub fitted: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct CellRow {
    pub name: String,
    pub role: Role,
    pub routine: String,
    pub controller: String,
    pub terrain: String,
    pub measured: Option<Measured>,
    /// `None` when the cell was not run (an interrupted calibration's predictions).
    pub outcome: Option<CellOutcome>,
    /// The cell's weighted share of the objective (fitted and predicted cells alike).
    pub cost: Option<f64>,
    pub within: Within,
}

impl CellRow {
    pub fn new(calibration: &Calibration, cell: usize, outcome: Option<CellOutcome>) -> CellRow {
        let c = &calibration.cells[cell];
        let settings = &calibration.objective;
        let cost = outcome
            .as_ref()
            .and_then(|o| super::evaluate::cost(c.measured.as_ref(), o, settings));
        let within = match (&c.measured, &outcome) {
            (Some(m), Some(CellOutcome::Ran(sim))) => Within::of(m, sim, settings),
            _ => Within::default(),
        };
        CellRow {
            name: c.name.clone(),
            role: c.role,
            routine: c.routine.name.clone(),
            controller: c.routine.controller.name.clone(),
            terrain: c.terrain_name.clone(),
            measured: c.measured,
            outcome,
            cost,
            within,
        }
    }

    fn simulated(&self) -> Option<&objective::Simulated> {
        match &self.outcome {
            Some(CellOutcome::Ran(sim)) => Some(sim),
            _ => None,
        }
    }
}

/// Per terrain (in the order the cells name them), the ranking of its conditions' volumes,
/// over the cells that have a measured and a simulated volume (terrains with two or more).
pub fn rankings(cells: &[CellRow]) -> Vec<(String, Ranking)> {
    let mut terrains: Vec<&str> = Vec::new();
    for c in cells {
        if !terrains.contains(&c.terrain.as_str()) {
            terrains.push(&c.terrain);
        }
    }
    terrains
        .into_iter()
        .filter_map(|t| {
            let volumes: Vec<(f64, f64)> = cells
                .iter()
                .filter(|c| c.terrain == t)
                .filter_map(|c| Some((c.measured?.volume_cm3?, c.simulated()?.volume_cm3)))
                .collect();
            (volumes.len() >= 2).then(|| (t.to_owned(), objective::ranking(&volumes)))
        })
        .collect()
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn flag(x: Option<bool>) -> &'static str {
    match x {
        Some(true) => "yes",
        Some(false) => "no",
        None => "",
    }
}

/// Rows of cells padded to common column widths, two spaces apart.
fn aligned(rows: &[Vec<String>]) -> String {
    let columns = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..columns)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for row in rows {
        let mut line = String::new();
        for (c, cell) in row.iter().enumerate() {
            line.push_str(cell);
            if c + 1 < row.len() {
                let pad = widths[c] - cell.chars().count() + 2;
                line.push_str(&" ".repeat(pad));
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

impl Report {
    /// The report as people read it (`table.txt`, and standard output).
    pub fn text(&self, settings: &Settings) -> String {
        let mut out = String::new();
        if let Some(note) = &self.interrupted {
            out.push_str(&format!("interrupted: {note}\n"));
        }
        out.push_str(&format!(
            "calibration `{}` of `{}`: {} simulated trial{} a cell (seeds {}–{}), {} candidates in {} generation{} of {}\n\n",
            self.calibration,
            self.file,
            self.trials,
            if self.trials == 1 { "" } else { "s" },
            self.seed,
            self.seed.saturating_add(u64::from(self.trials).saturating_sub(1)),
            self.candidates,
            self.generations,
            if self.generations == 1 { "" } else { "s" },
            self.population,
        ));
        let mut rows = vec![vec![
            "parameter".to_owned(),
            "range".to_owned(),
            "start".to_owned(),
            "fitted".to_owned(),
        ]];
        for p in &self.params {
            rows.push(vec![
                p.key.clone(),
                format!("{} to {}", p.low, p.high),
                p.start.clone(),
                p.fitted.clone(),
            ]);
        }
        out.push_str(&aligned(&rows));
        let objective = |x: Option<f64>| x.map_or("—".to_owned(), |v| format!("{v:.3}"));
        let fit = match (self.fit_objective, self.best_objective) {
            (Some(fit), Some(best)) if fit.to_bits() != best.to_bits() => format!(
                "{} at the fitted values ({} when the search ran them)",
                objective(Some(fit)),
                objective(Some(best))
            ),
            (Some(fit), _) => format!(
                "{} at the fitted values, the best candidate",
                objective(Some(fit))
            ),
            (None, best) => format!(
                "{} at the best candidate (the fitted values were not run again)",
                objective(best)
            ),
        };
        out.push_str(&format!(
            "objective: {} at the start, {fit}\n\nper cell at the fitted values, measured / simulated:\n",
            objective(self.start_objective),
        ));
        let mut rows = vec![
            [
                "cell",
                "role",
                "terrain",
                "P-stop rate",
                "completion",
                "volume (cm³)",
                "cost",
                "within tolerance",
            ]
            .map(str::to_owned)
            .to_vec(),
        ];
        let dash = || "—".to_owned();
        for c in &self.cells {
            let m = c.measured.as_ref();
            let sim = c.simulated();
            // "measured / simulated ± se".
            let pair = |measured: Option<String>, f: &dyn Fn(&objective::Simulated) -> String| {
                let simulated = match (&c.outcome, sim) {
                    (_, Some(s)) => f(s),
                    (Some(CellOutcome::Infeasible(_)), _) => "infeasible".to_owned(),
                    _ => "not run".to_owned(),
                };
                format!("{} / {simulated}", measured.unwrap_or_else(dash))
            };
            let within = match c.within.all() {
                Some(true) => "yes".to_owned(),
                Some(false) => {
                    let out: Vec<&str> = [
                        ("P-stop rate", c.within.pstop),
                        ("completion", c.within.completion),
                        ("volume", c.within.volume),
                    ]
                    .into_iter()
                    .filter(|(_, w)| *w == Some(false))
                    .map(|(name, _)| name)
                    .collect();
                    format!("no: {}", out.join(", "))
                }
                None => dash(),
            };
            rows.push(vec![
                c.name.clone(),
                c.role.name().to_owned(),
                c.terrain.clone(),
                pair(m.and_then(|m| m.pstop_rate).map(pct), &|s| {
                    format!("{:.0} ± {:.0} %", 100.0 * s.pstop_rate(), 100.0 * s.pstop_se())
                }),
                pair(m.and_then(|m| m.completion).map(pct), &|s| {
                    format!("{:.1} ± {:.1} %", 100.0 * s.completion, 100.0 * s.completion_se)
                }),
                pair(m.and_then(|m| m.volume_cm3).map(|v| format!("{v:.1}")), &|s| {
                    format!("{:.1} ± {:.1}", s.volume_cm3, s.volume_se_cm3)
                }),
                c.cost.map_or_else(dash, |v| format!("{v:.3}")),
                within,
            ]);
        }
        out.push_str(&aligned(&rows));
        for c in &self.cells {
            if let Some(CellOutcome::Infeasible(why)) = &c.outcome {
                out.push_str(&format!(
                    "cell `{}` is infeasible at these values: {why}\n",
                    c.name
                ));
            }
        }
        if !self.rankings.is_empty() {
            let parts: Vec<String> = self
                .rankings
                .iter()
                .map(|(terrain, r)| {
                    format!(
                        "{terrain} {} ({} of {} pairs in the measured order)",
                        if r.matches() { "matches" } else { "does not match" },
                        r.concordant,
                        r.pairs
                    )
                })
                .collect();
            out.push_str(&format!(
                "ranking of the conditions by volume: {}\n",
                parts.join("; ")
            ));
        }
        let counts = match settings.pstop_volume {
            objective::PstopVolume::Zero => "count a P-stop as 0 cm³",
            objective::PstopVolume::Held => "count a P-stopped trial at what it held",
        };
        out.push_str(&format!(
            "± is the standard error of the mean over the simulated trials; volumes {counts}. \
             Within tolerance: P-stop rate within ±{:.0} points, completion within ±{:.0} points, volume within ×{} (with a {} cm³ floor).\n",
            100.0 * objective::PSTOP_TOLERANCE,
            100.0 * objective::COMPLETION_TOLERANCE,
            settings.volume_factor,
            settings.volume_floor_cm3,
        ));
        out
    }

    /// One CSV row per cell; rates and completion in percent, volumes in cm³, numbers at full
    /// precision, empty where there is nothing.
    pub fn write_csv(&self, path: &Path) -> Result<(), CalibrateError> {
        let fail = |e: csv::Error| CalibrateError::Write {
            path: path.display().to_string(),
            source: std::io::Error::other(e),
        };
        let mut writer = csv::Writer::from_writer(Vec::new());
        writer.write_record(CSV_HEADER).map_err(fail)?;
        let num = |x: Option<f64>| x.map_or_else(String::new, |v| v.to_string());
        for c in &self.cells {
            let m = c.measured.as_ref();
            let s = c.simulated();
            let ranking = self
                .rankings
                .iter()
                .find(|(t, _)| *t == c.terrain)
                .map(|(_, r)| r.matches());
            let problem = match &c.outcome {
                Some(CellOutcome::Infeasible(why)) => why.clone(),
                None => "not run".to_owned(),
                _ => String::new(),
            };
            let row = [
                c.name.clone(),
                c.role.name().to_owned(),
                c.routine.clone(),
                c.controller.clone(),
                c.terrain.clone(),
                m.map_or_else(String::new, |m| m.trials.to_string()),
                s.map_or_else(String::new, |s| s.trials.to_string()),
                num(m.and_then(|m| m.pstop_rate).map(|r| 100.0 * r)),
                num(s.map(|s| 100.0 * s.pstop_rate())),
                num(s.map(|s| 100.0 * s.pstop_se())),
                num(m.and_then(|m| m.completion).map(|r| 100.0 * r)),
                num(s.map(|s| 100.0 * s.completion)),
                num(s.map(|s| 100.0 * s.completion_se)),
                num(m.and_then(|m| m.volume_cm3)),
                num(s.map(|s| s.volume_cm3)),
                num(s.map(|s| s.volume_se_cm3)),
                num(c.cost),
                flag(c.within.pstop).to_owned(),
                flag(c.within.completion).to_owned(),
                flag(c.within.volume).to_owned(),
                flag(c.within.all()).to_owned(),
                flag(ranking).to_owned(),
                problem,
            ];
            writer.write_record(&row).map_err(fail)?;
        }
        let bytes = writer.into_inner().map_err(|e| fail(e.into_error().into()))?;
        crate::output::replace(path, bytes).map_err(|source| CalibrateError::Write {
            path: path.display().to_string(),
            source,
        })
    }
}

/// The columns of `table.csv`.
pub const CSV_HEADER: [&str; 23] = [
    "cell",
    "role",
    "routine",
    "controller",
    "terrain",
    "measured_trials",
    "simulated_trials",
    "pstop_rate_measured_pct",
    "pstop_rate_simulated_pct",
    "pstop_rate_se_pct",
    "completion_measured_pct",
    "completion_simulated_pct",
    "completion_se_pct",
    "volume_measured_cm3",
    "volume_simulated_cm3",
    "volume_se_cm3",
    "cost",
    "pstop_within",
    "completion_within",
    "volume_within",
    "within",
    "terrain_ranking_matches",
    "problem",
];

/// The summary a manifest keeps of the report.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Verdict {
    pub cells_within: usize,
    pub cells_judged: usize,
    pub rankings_matching: usize,
    pub rankings: usize,
}

impl Report {
    pub fn verdict(&self) -> Verdict {
        let judged: Vec<bool> = self.cells.iter().filter_map(|c| c.within.all()).collect();
        Verdict {
            cells_within: judged.iter().filter(|w| **w).count(),
            cells_judged: judged.len(),
            rankings_matching: self.rankings.iter().filter(|(_, r)| r.matches()).count(),
            rankings: self.rankings.len(),
        }
    }
}
