//! The job plan: settings × terrains × trials in one fixed order, so a job's index alone says
//! what it runs, and shards are plain arithmetic on indices. Trial k of every setting and
//! terrain uses seed S + k (common random numbers: levels are compared on the same terrains).

use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// The sweep's size; job `index` is `(setting · terrains + terrain) · trials + trial`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Plan {
    pub settings: usize,
    pub terrains: usize,
    pub trials: u32,
}

/// One trial of one setting on one terrain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Job {
    pub index: usize,
    pub setting: usize,
    pub terrain: usize,
    pub trial: u32,
}

impl Job {
    /// Trial k runs with seed S + k, whatever the setting and terrain.
    pub fn seed(&self, first: u64) -> u64 {
        first.wrapping_add(u64::from(self.trial))
    }
}

impl Plan {
    pub fn len(&self) -> usize {
        self.settings * self.terrains * self.trials as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The job at `index` (`index < len()`).
    pub fn job(&self, index: usize) -> Job {
        let trials = self.trials as usize;
        Job {
            index,
            setting: index / (trials * self.terrains),
            terrain: (index / trials) % self.terrains,
            trial: (index % trials) as u32,
        }
    }

    /// The jobs of one shard, in index order.
    pub fn jobs(&self, shard: Shard) -> impl Iterator<Item = Job> + '_ {
        (0..self.len())
            .filter(move |&i| shard.holds(i))
            .map(|i| self.job(i))
    }
}

/// `--shard K/N`: the K-th of N deterministic slices (1-based), job index mod N = K − 1. Mod,
/// not a contiguous range, so every shard gets a share of every setting and terrain and the
/// shards take about equally long.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// The whole sweep as one shard.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    pub fn holds(&self, job_index: usize) -> bool {
        job_index % self.count as usize == (self.index - 1) as usize
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("`--shard {0}` needs K/N with 1 ≤ K ≤ N (e.g. `--shard 2/4`)")]
pub struct ShardError(String);

impl FromStr for Shard {
    type Err = ShardError;

    fn from_str(text: &str) -> Result<Shard, ShardError> {
        let error = || ShardError(text.to_owned());
        let (k, n) = text.split_once('/').ok_or_else(error)?;
        let index: u32 = k.trim().parse().map_err(|_| error())?;
        let count: u32 = n.trim().parse().map_err(|_| error())?;
        if index == 0 || index > count {
            return Err(error());
        }
        Ok(Shard { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLAN: Plan = Plan {
        settings: 4,
        terrains: 3,
        trials: 5,
    };

    #[test]
    fn job_indices_walk_settings_then_terrains_then_trials() {
        assert_eq!(PLAN.len(), 60);
        let jobs: Vec<Job> = PLAN.jobs(Shard::WHOLE).collect();
        assert_eq!(jobs.len(), 60);
        assert_eq!(
            jobs[0],
            Job {
                index: 0,
                setting: 0,
                terrain: 0,
                trial: 0
            }
        );
        assert_eq!((jobs[5].setting, jobs[5].terrain, jobs[5].trial), (0, 1, 0));
        assert_eq!((jobs[59].setting, jobs[59].terrain, jobs[59].trial), (3, 2, 4));
        // Every (setting, terrain, trial) exactly once.
        let mut seen: Vec<(usize, usize, u32)> =
            jobs.iter().map(|j| (j.setting, j.terrain, j.trial)).collect();
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), 60);
    }

    #[test]
    fn trial_k_has_seed_s_plus_k_for_every_setting_and_terrain() {
        for job in PLAN.jobs(Shard::WHOLE) {
            assert_eq!(job.seed(100), 100 + u64::from(job.trial));
        }
    }

    #[test]
    fn shards_partition_the_jobs() {
        for count in 1..=7 {
            let mut all: Vec<usize> = (1..=count)
                .flat_map(|index| PLAN.jobs(Shard { index, count }).map(|j| j.index))
                .collect();
            all.sort();
            assert_eq!(all, (0..PLAN.len()).collect::<Vec<_>>(), "{count} shards");
        }
        // Balanced: shard sizes differ by at most one job.
        let sizes: Vec<usize> = (1..=7)
            .map(|index| PLAN.jobs(Shard { index, count: 7 }).count())
            .collect();
        assert!(
            sizes
                .iter()
                .max()
                .zip(sizes.iter().min())
                .is_some_and(|(a, b)| a - b <= 1)
        );
    }

    #[test]
    fn shard_flags_are_one_based() {
        assert_eq!("2/4".parse(), Ok(Shard { index: 2, count: 4 }));
        assert!("0/4".parse::<Shard>().is_err());
        assert!("5/4".parse::<Shard>().is_err());
        assert!("2".parse::<Shard>().is_err());
        assert!("a/b".parse::<Shard>().is_err());
        assert_eq!(Shard { index: 3, count: 8 }.to_string(), "3/8");
    }
}
