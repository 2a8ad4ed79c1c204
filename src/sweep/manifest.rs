//! `DIR/sweep.json`: what a sweep (or one shard of it) was asked to run — the script and a
//! fingerprint of its text, the routine and baseline, the axes, terrains, trials and seed, the
//! settings' labels, the job count — and which shard it holds and whether it finished. `merge`
//! reads it to prove that shards belong together and to label the merged plot.

use super::jobs::{Plan, Shard};
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

pub const FILE: &str = "sweep.json";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The shovel version that ran it.
    pub shovel: String,
    /// The script as given on the command line.
    pub file: String,
    /// FNV-1a 64 of the script's text: shards of an edited script do not merge.
    pub source_fnv64: String,
    pub routine: String,
    pub baseline: String,
    pub controller: Option<String>,
    pub axes: Vec<AxisRecord>,
    /// Every setting's label, the baseline first (job order).
    pub settings: Vec<String>,
    /// The terrains as written.
    pub terrains: Vec<String>,
    pub trials: u32,
    pub seed: u64,
    pub jobs: usize,
    pub shard: Shard,
    /// False when the run was interrupted before every job of its shard finished.
    pub complete: bool,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct AxisRecord {
    pub key: String,
    pub values: Vec<String>,
}

#[derive(Debug, Error)]
pub enum ManifestError {
    #[error("cannot read `{path}`: {source} (is it a directory written by `shovel sweep`?)")]
    Read { path: String, source: std::io::Error },
    #[error("`{path}` is not a sweep description: {source}")]
    Parse { path: String, source: serde_json::Error },
    #[error("cannot write `{path}`: {source}")]
    Write { path: String, source: std::io::Error },
}

impl Manifest {
    pub fn plan(&self) -> Plan {
        Plan {
            settings: self.settings.len(),
            terrains: self.terrains.len(),
            trials: self.trials,
        }
    }

    /// The first field in which two manifests describe different sweeps (the shard and whether
    /// it finished do not count), or `None` when they are shards of one sweep.
    pub fn differs_from(&self, other: &Manifest) -> Option<&'static str> {
        let fields: [(&'static str, bool); 12] = [
            ("shovel version", self.shovel == other.shovel),
            ("script", self.file == other.file),
            ("script text", self.source_fnv64 == other.source_fnv64),
            ("routine", self.routine == other.routine),
            ("baseline", self.baseline == other.baseline),
            ("controller", self.controller == other.controller),
            ("--set values", self.axes == other.axes),
            ("settings", self.settings == other.settings),
            ("terrains", self.terrains == other.terrains),
            ("trials", self.trials == other.trials),
            ("seed", self.seed == other.seed),
            ("shard count", self.shard.count == other.shard.count),
        ];
        fields.into_iter().find(|(_, same)| !same).map(|(name, _)| name)
    }

    pub fn read(dir: &Path) -> Result<Manifest, ManifestError> {
        let path = dir.join(FILE);
        let text = std::fs::read_to_string(&path).map_err(|source| ManifestError::Read {
            path: path.display().to_string(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|source| ManifestError::Parse {
            path: path.display().to_string(),
            source,
        })
    }

    pub fn write(&self, dir: &Path) -> Result<(), ManifestError> {
        let path = dir.join(FILE);
        let fail = |source| ManifestError::Write {
            path: path.display().to_string(),
            source,
        };
        let text = serde_json::to_string_pretty(self).map_err(|e| fail(e.into()))?;
        crate::output::replace(&path, text + "\n").map_err(fail)
    }
}

/// FNV-1a, 64 bits, as hex: a fingerprint that is the same on every platform and version.
pub fn fnv64(text: &str) -> String {
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{hash:016x}")
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn manifest(shard: Shard) -> Manifest {
        Manifest {
            shovel: "0.1.0".into(),
            file: "a.dig".into(),
            source_fnv64: fnv64("routine a {}"),
            routine: "a".into(),
            baseline: "a".into(),
            controller: None,
            axes: vec![AxisRecord {
                key: "dive.curve".into(),
                values: vec!["0.5".into(), "1".into()],
            }],
            settings: vec!["baseline".into(), "0.5".into(), "1".into()],
            terrains: vec!["gravel".into(), "slate".into()],
            trials: 2,
            seed: 0,
            jobs: 12,
            shard,
            complete: true,
        }
    }

    #[test]
    fn shards_of_one_sweep_differ_in_nothing_but_the_shard() {
        let a = manifest(Shard { index: 1, count: 2 });
        let b = manifest(Shard { index: 2, count: 2 });
        assert_eq!(a.differs_from(&b), None);
        let other_seed = Manifest { seed: 1, ..b.clone() };
        assert_eq!(a.differs_from(&other_seed), Some("seed"));
        let edited = Manifest {
            source_fnv64: fnv64("routine a { }"),
            ..b
        };
        assert_eq!(a.differs_from(&edited), Some("script text"));
        assert_eq!(a.plan().len(), 12);
    }

    #[test]
    fn the_fingerprint_is_fnv1a_64() {
        // Reference values of FNV-1a 64.
        assert_eq!(fnv64(""), "cbf29ce484222325");
        assert_eq!(fnv64("a"), "af63dc4c8601ec8c");
    }
}
