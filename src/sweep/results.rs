//! `DIR/results.csv`: one row per trial in job order — the job index, the setting's label, each
//! swept key as written and in SI, the terrain, trial and seed, every [`TrialMetrics`] field,
//! then the resolved routine's parameters ([`super::params`]). A setting refused by preflight
//! has its rows with `ending` = `refused` and empty metrics. Numbers are written at full
//! round-trip precision, so merged shards reproduce an unsharded run byte for byte.

use super::figure::{Observation, Outcome as Seen};
use super::grid::Axis;
use super::jobs::{Job, Plan};
use super::params;
use super::settings::Setting;
use crate::run::metrics::TrialMetrics;
use std::path::Path;
use thiserror::Error;

pub const FILE: &str = "results.csv";

/// What one job came to.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The setting was refused by preflight; nothing ran.
    Refused,
    Ran(TrialMetrics),
    /// The simulator could not run the trial (e.g. the terrain model could not be built).
    Error(String),
}

/// A results file in memory: its header and its rows (cells as written).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

#[derive(Debug, Error)]
pub enum ResultsError {
    #[error("`{path}`: {source}")]
    Csv { path: String, source: csv::Error },
    #[error("`{path}` has no column `{column}`; was it written by `shovel sweep`?")]
    MissingColumn { path: String, column: String },
    #[error("`{path}`, row {row}: `{text}` is not a job index")]
    BadJob { path: String, row: usize, text: String },
}

/// The header for a sweep over `axes` whose routines use the user primitives' parameters
/// `primitives` (`chop.amplitude`, from [`params::primitive_columns`]; written `KEY_si`).
pub fn header(axes: &[Axis], primitives: &[String]) -> Vec<String> {
    let mut header: Vec<String> = vec!["job".into(), "setting".into()];
    for axis in axes {
        header.push(axis.key.clone());
        header.push(format!("{}_si", axis.key));
    }
    header.extend(
        [
            "terrain",
            "trial",
            "seed",
            "routine",
            "controller",
            "volume_cm3",
            "pstop",
            "completion",
            "peak_force_n",
            "peak_torque_nm",
            "duration_s",
            "ending",
        ]
        .map(String::from),
    );
    header.extend(params::names().into_iter().map(String::from));
    header.extend(primitives.iter().map(|key| format!("{key}_si")));
    header
}

/// The row of one job, matching [`header`] for the sweep's axes up to the user primitives'
/// columns ([`params::primitive_values`] gives those).
pub fn row(
    job: &Job,
    setting: &Setting,
    axes: usize,
    terrain: &str,
    seed: u64,
    outcome: &Outcome,
) -> Vec<String> {
    let mut row = vec![job.index.to_string(), setting.label.clone()];
    for a in 0..axes {
        // The baseline has no swept values.
        let value = setting.values.get(a);
        row.push(value.map(|v| v.text.clone()).unwrap_or_default());
        row.push(
            value
                .and_then(|v| v.si)
                .map(|v| v.to_string())
                .unwrap_or_default(),
        );
    }
    row.extend([terrain.to_owned(), job.trial.to_string(), seed.to_string()]);
    row.push(setting.routine.name.clone());
    row.push(setting.routine.controller.name.clone());
    match outcome {
        Outcome::Ran(m) => row.extend([
            m.volume_cm3.map(|v| v.to_string()).unwrap_or_default(),
            m.pstop.to_string(),
            m.completion.to_string(),
            m.peak_force_n.to_string(),
            m.peak_torque_nm.to_string(),
            m.duration_s.to_string(),
            m.ending.to_owned(),
        ]),
        Outcome::Refused | Outcome::Error(_) => {
            row.extend(std::iter::repeat_n(String::new(), 6));
            row.push(
                if matches!(outcome, Outcome::Refused) {
                    "refused"
                } else {
                    "error"
                }
                .to_owned(),
            );
        }
    }
    row.extend(params::values(&setting.routine));
    row
}

impl Table {
    pub fn write(&self, path: &Path) -> Result<(), ResultsError> {
        let fail = |source| ResultsError::Csv {
            path: path.display().to_string(),
            source,
        };
        let mut writer = csv::Writer::from_writer(Vec::new());
        writer.write_record(&self.header).map_err(fail)?;
        for row in &self.rows {
            writer.write_record(row).map_err(fail)?;
        }
        let bytes = writer.into_inner().map_err(|e| fail(e.into_error().into()))?;
        crate::output::replace(path, bytes).map_err(|e| fail(e.into()))
    }

    pub fn read(path: &Path) -> Result<Table, ResultsError> {
        let fail = |source| ResultsError::Csv {
            path: path.display().to_string(),
            source,
        };
        let mut reader = csv::Reader::from_path(path).map_err(fail)?;
        let header = reader.headers().map_err(fail)?.iter().map(String::from).collect();
        let mut rows = Vec::new();
        for record in reader.records() {
            rows.push(record.map_err(fail)?.iter().map(String::from).collect());
        }
        Ok(Table { header, rows })
    }

    pub fn column(&self, name: &str, path: &Path) -> Result<usize, ResultsError> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| ResultsError::MissingColumn {
                path: path.display().to_string(),
                column: name.to_owned(),
            })
    }

    /// Each row's job index, in row order.
    pub fn jobs(&self, path: &Path) -> Result<Vec<usize>, ResultsError> {
        let at = self.column("job", path)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(i, row)| {
                let text = row.get(at).map_or("", String::as_str);
                text.parse().map_err(|_| ResultsError::BadJob {
                    path: path.display().to_string(),
                    row: i + 2,
                    text: text.to_owned(),
                })
            })
            .collect()
    }

    /// What the plot needs of each row: the setting and terrain (from the job index), and the
    /// volume and P-stop of a trial that ran, or that its setting was refused. Rows of trials
    /// that could not run are left out.
    pub fn observations(&self, plan: &Plan, path: &Path) -> Result<Vec<Observation>, ResultsError> {
        let jobs = self.jobs(path)?;
        let volume = self.column("volume_cm3", path)?;
        let pstop = self.column("pstop", path)?;
        let ending = self.column("ending", path)?;
        let mut out = Vec::with_capacity(self.rows.len());
        for (row, index) in self.rows.iter().zip(jobs) {
            if index >= plan.len() {
                continue;
            }
            let job = plan.job(index);
            let cell = |at: usize| row.get(at).map_or("", String::as_str);
            let outcome = match cell(ending) {
                "refused" => Seen::Refused,
                "error" | "interrupted" => continue,
                _ => Seen::Trial {
                    volume_cm3: cell(volume).parse().ok(),
                    pstop: cell(pstop) == "true",
                },
            };
            out.push(Observation {
                setting: job.setting,
                terrain: job.terrain,
                outcome,
            });
        }
        Ok(out)
    }
}
