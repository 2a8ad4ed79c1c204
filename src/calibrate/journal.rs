//! `DIR/journal.jsonl`: one JSON line per evaluated candidate — its generation (0 for the
//! start) and place in it, its search coordinates, the parameter values, the objective and every
//! fitted cell's metrics — appended as each generation finishes, so an interrupted run loses at
//! most the candidates still running. `--resume` reads it back and the optimiser's replay takes
//! these evaluations instead of simulating them. The coordinates and the objective are also kept
//! as the hex bits of their `f64`s, so what is read back is exactly what was computed.
//!
//! When a run ends the journal is rewritten in the optimiser's order (the start, then each
//! generation in sampling order; entries of a longer earlier run after them), so a resumed run
//! leaves the same file as one that ran straight through.

use super::error::CalibrateError;
use super::evaluate::CellOutcome;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

pub const FILE: &str = "journal.jsonl";

/// One evaluated candidate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// 0 for the start (the items' own values), then the optimiser's generations from 1.
    pub generation: u32,
    /// Its place in the generation, in the order the optimiser sampled it.
    pub index: u32,
    /// The coordinates' bits (hex, comma-separated): the candidate's identity.
    pub key: String,
    /// Search coordinates (the optimiser's point; [`crate::check::calibration::params::share`] maps them to ranges).
    pub point: Vec<f64>,
    pub values: Vec<Value>,
    pub objective: f64,
    /// The objective's bits (hex): what a replay answers the optimiser with.
    pub objective_bits: String,
    /// Every fitted cell, in the calibration's order.
    pub cells: Vec<CellEntry>,
}

/// A parameter's value in SI and as `fitted.dig` would print it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Value {
    pub key: String,
    pub si: f64,
    pub text: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellEntry {
    pub cell: String,
    /// The cell's weighted share of the objective.
    pub cost: f64,
    pub outcome: CellOutcome,
}

/// The key of a point: its coordinates' bits in hex.
pub fn key_text(point: &[f64]) -> String {
    point
        .iter()
        .map(|x| format!("{:016x}", x.to_bits()))
        .collect::<Vec<_>>()
        .join(",")
}

fn bits(text: &str) -> Option<u64> {
    u64::from_str_radix(text, 16).ok()
}

impl Entry {
    /// The coordinates' bits, from `key`.
    pub fn key_bits(&self) -> Option<Vec<u64>> {
        self.key.split(',').map(bits).collect()
    }

    /// The objective exactly as computed.
    pub fn objective_exact(&self) -> Option<f64> {
        bits(&self.objective_bits).map(f64::from_bits)
    }
}

/// Every entry of a journal, in file order; a missing journal has none. A last line cut short
/// (the process was killed while writing it) is dropped.
pub fn read(path: &Path) -> Result<Vec<Entry>, CalibrateError> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(source) => {
            return Err(CalibrateError::Read {
                path: path.display().to_string(),
                source,
            });
        }
    };
    let complete = text.ends_with('\n');
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::with_capacity(lines.len());
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<Entry>(line) {
            Ok(entry) if entry.key_bits().is_some() && entry.objective_exact().is_some() => out.push(entry),
            _ if i + 1 == lines.len() && !complete => break,
            Ok(_) => {
                return Err(CalibrateError::Journal {
                    path: path.display().to_string(),
                    line: i + 1,
                    message: "its `key` or `objective_bits` is not hex".into(),
                });
            }
            Err(err) => {
                return Err(CalibrateError::Journal {
                    path: path.display().to_string(),
                    line: i + 1,
                    message: err.to_string(),
                });
            }
        }
    }
    Ok(out)
}

fn write_err(path: &Path) -> impl Fn(std::io::Error) -> CalibrateError + '_ {
    move |source| CalibrateError::Write {
        path: path.display().to_string(),
        source,
    }
}

fn line(entry: &Entry) -> Result<String, std::io::Error> {
    serde_json::to_string(entry)
        .map(|s| s + "\n")
        .map_err(std::io::Error::other)
}

/// An open journal that entries are appended to, each line flushed as it is written.
pub struct Journal {
    file: std::fs::File,
    path: std::path::PathBuf,
}

impl Journal {
    /// Opens the journal for appending; `fresh` empties it first.
    pub fn open(path: &Path, fresh: bool) -> Result<Journal, CalibrateError> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(!fresh)
            .write(true)
            .truncate(fresh)
            .open(path)
            .map_err(write_err(path))?;
        Ok(Journal {
            file,
            path: path.to_path_buf(),
        })
    }

    pub fn append(&mut self, entries: &[Entry]) -> Result<(), CalibrateError> {
        let mut text = String::new();
        for entry in entries {
            text.push_str(&line(entry).map_err(write_err(&self.path))?);
        }
        self.file
            .write_all(text.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(write_err(&self.path))
    }
}

/// Replaces the journal with `entries` (written beside it, then renamed over it).
pub fn rewrite(path: &Path, entries: &[Entry]) -> Result<(), CalibrateError> {
    let mut text = String::new();
    for entry in entries {
        text.push_str(&line(entry).map_err(write_err(path))?);
    }
    let temporary = path.with_extension("jsonl.new");
    std::fs::write(&temporary, text).map_err(write_err(&temporary))?;
    std::fs::rename(&temporary, path).map_err(write_err(path))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::objective::Simulated;

    fn entry(generation: u32, objective: f64) -> Entry {
        let point = vec![0.1 + f64::from(generation), 1.0 / 3.0];
        Entry {
            generation,
            index: 0,
            key: key_text(&point),
            point,
            values: vec![Value {
                key: "pebbles.friction".into(),
                si: 0.57,
                text: "32.66 deg".into(),
            }],
            objective,
            objective_bits: format!("{:016x}", objective.to_bits()),
            cells: vec![CellEntry {
                cell: "a".into(),
                cost: objective,
                outcome: CellOutcome::Ran(Simulated {
                    trials: 2,
                    pstops: 1,
                    completion: 0.7,
                    completion_se: 0.3,
                    volume_cm3: 250.0,
                    volume_se_cm3: 250.0,
                }),
            }],
        }
    }

    #[test]
    fn entries_read_back_exactly_and_a_line_cut_short_is_dropped() {
        let dir = std::env::temp_dir().join(format!("shovel-journal-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join(FILE);
        let mut journal = Journal::open(&path, true).expect("opens");
        let (a, b) = (entry(0, 0.1 + 0.2), entry(1, 1.0 / 7.0));
        journal.append(std::slice::from_ref(&a)).expect("writes");
        journal.append(std::slice::from_ref(&b)).expect("writes");
        let back = read(&path).expect("reads");
        assert_eq!(back.len(), 2);
        assert_eq!(back[0].objective_exact(), Some(0.1 + 0.2));
        assert_eq!(
            back[1].key_bits(),
            Some(b.point.iter().map(|x| x.to_bits()).collect())
        );
        let mut text = std::fs::read_to_string(&path).expect("text");
        text.push_str("{\"generation\": 2, \"ind");
        std::fs::write(&path, &text).expect("write");
        assert_eq!(read(&path).expect("reads").len(), 2);
        std::fs::write(&path, text + "\n").expect("write");
        assert!(matches!(
            read(&path),
            Err(CalibrateError::Journal { line: 3, .. })
        ));
        rewrite(&path, &[b.clone(), a.clone()]).expect("rewrites");
        let keys: Vec<String> = read(&path).expect("reads").into_iter().map(|e| e.key).collect();
        assert_eq!(keys, [b.key, a.key]);
        assert!(
            read(&dir.join("none.jsonl"))
                .expect("missing is empty")
                .is_empty()
        );
    }
}
