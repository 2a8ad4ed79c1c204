//! `shovel sweep merge`: shards back into one sweep. Refuses unless every part describes the
//! same sweep ([`Manifest::differs_from`]), the shards are 1..N each exactly once, the CSV
//! headers agree, every row belongs to its shard, and every job of the plan appears exactly once.
//! The merged rows are in job order, as an unsharded run writes them.

use super::jobs::Shard;
use super::manifest::Manifest;
use super::results::{ResultsError, Table};
use std::path::PathBuf;
use thiserror::Error;

/// One shard's directory, read.
#[derive(Debug, Clone)]
pub struct Part {
    pub dir: PathBuf,
    pub manifest: Manifest,
    pub table: Table,
}

#[derive(Debug, Error)]
pub enum MergeError {
    #[error("nothing to merge")]
    Nothing,
    #[error("`{dir}` is a different sweep from `{first}`: the {field} differs")]
    Mismatch {
        dir: String,
        first: String,
        field: &'static str,
    },
    #[error("shard {shard} is given twice (`{first}` and `{second}`)")]
    DuplicateShard {
        shard: Shard,
        first: String,
        second: String,
    },
    #[error("the sweep has {count} shards, and {} missing", list_shards(.missing))]
    MissingShards { count: u32, missing: Vec<u32> },
    #[error("`{dir}`'s results have other columns than `{first}`'s")]
    Header { dir: String, first: String },
    #[error("`{dir}` (shard {shard}) has a row for job {job}, which belongs to another shard")]
    ForeignJob { dir: String, shard: Shard, job: usize },
    #[error("job {job} appears twice (in `{dir}`)")]
    DuplicateJob { job: usize, dir: String },
    #[error("{count} of {total} jobs are missing (the first: {}){}", list(.first), interrupted_note(.interrupted))]
    MissingJobs {
        count: usize,
        total: usize,
        first: Vec<usize>,
        interrupted: Vec<String>,
    },
    #[error(transparent)]
    Results(#[from] ResultsError),
}

fn list(jobs: &[usize]) -> String {
    jobs.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
}

fn list_shards(missing: &[u32]) -> String {
    let names: Vec<String> = missing.iter().map(|k| k.to_string()).collect();
    match names.as_slice() {
        [one] => format!("shard {one} is"),
        _ => format!("shards {} are", names.join(", ")),
    }
}

fn interrupted_note(dirs: &[String]) -> String {
    if dirs.is_empty() {
        String::new()
    } else {
        format!(
            "; interrupted: {}",
            dirs.iter()
                .map(|d| format!("`{d}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }
}

/// The merged sweep: its manifest (as one whole, complete shard) and its rows in job order.
pub fn merge(parts: &[Part]) -> Result<(Manifest, Table), MergeError> {
    let first = parts.first().ok_or(MergeError::Nothing)?;
    let name = |p: &Part| p.dir.display().to_string();
    let count = first.manifest.shard.count;
    let mut owner: Vec<Option<&Part>> = vec![None; count as usize];
    for part in parts {
        if let Some(field) = first.manifest.differs_from(&part.manifest) {
            return Err(MergeError::Mismatch {
                dir: name(part),
                first: name(first),
                field,
            });
        }
        let slot = &mut owner[(part.manifest.shard.index - 1) as usize];
        if let Some(earlier) = slot {
            return Err(MergeError::DuplicateShard {
                shard: part.manifest.shard,
                first: name(earlier),
                second: name(part),
            });
        }
        *slot = Some(part);
        if part.table.header != first.table.header {
            return Err(MergeError::Header {
                dir: name(part),
                first: name(first),
            });
        }
    }
    let missing: Vec<u32> = (1..=count)
        .filter(|k| owner[(k - 1) as usize].is_none())
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::MissingShards { count, missing });
    }
    let total = first.manifest.jobs;
    let mut rows: Vec<Option<&Vec<String>>> = vec![None; total];
    for part in parts {
        let jobs = part.table.jobs(&part.dir)?;
        for (job, row) in jobs.into_iter().zip(&part.table.rows) {
            if job >= total || !part.manifest.shard.holds(job) {
                return Err(MergeError::ForeignJob {
                    dir: name(part),
                    shard: part.manifest.shard,
                    job,
                });
            }
            if rows[job].replace(row).is_some() {
                return Err(MergeError::DuplicateJob { job, dir: name(part) });
            }
        }
    }
    let absent: Vec<usize> = (0..total).filter(|&j| rows[j].is_none()).collect();
    if !absent.is_empty() {
        return Err(MergeError::MissingJobs {
            count: absent.len(),
            total,
            first: absent.iter().copied().take(5).collect(),
            interrupted: parts.iter().filter(|p| !p.manifest.complete).map(name).collect(),
        });
    }
    let manifest = Manifest {
        shard: Shard::WHOLE,
        complete: true,
        ..first.manifest.clone()
    };
    let table = Table {
        header: first.table.header.clone(),
        rows: rows.into_iter().flatten().cloned().collect(),
    };
    Ok((manifest, table))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::manifest::tests::manifest;

    /// Shard k of n of the 12-job test sweep, with a row per job it holds.
    fn part(index: u32, count: u32) -> Part {
        let shard = Shard { index, count };
        let rows = (0..12)
            .filter(|&j| shard.holds(j))
            .map(|j| vec![j.to_string(), format!("row {j}")])
            .collect();
        Part {
            dir: PathBuf::from(format!("shard-{index}")),
            manifest: manifest(shard),
            table: Table {
                header: vec!["job".into(), "setting".into()],
                rows,
            },
        }
    }

    #[test]
    fn shards_merge_into_every_job_in_order() {
        let (manifest, table) = merge(&[part(3, 3), part(1, 3), part(2, 3)]).expect("merges");
        assert_eq!(manifest.shard, Shard::WHOLE);
        let jobs: Vec<&str> = table.rows.iter().map(|r| r[0].as_str()).collect();
        assert_eq!(jobs, (0..12).map(|j| j.to_string()).collect::<Vec<_>>());
    }

    #[test]
    fn a_missing_or_duplicated_shard_is_refused() {
        assert!(matches!(
            merge(&[part(1, 3), part(3, 3)]),
            Err(MergeError::MissingShards { missing, .. }) if missing == [2]
        ));
        assert!(matches!(
            merge(&[part(1, 2), part(2, 2), part(1, 2)]),
            Err(MergeError::DuplicateShard { .. })
        ));
        assert!(matches!(merge(&[]), Err(MergeError::Nothing)));
    }

    #[test]
    fn shards_of_different_sweeps_are_refused() {
        let mut other = part(2, 2);
        other.manifest.seed = 7;
        assert!(matches!(
            merge(&[part(1, 2), other]),
            Err(MergeError::Mismatch { field: "seed", .. })
        ));
        // A shard of a 2-way split with one of a 3-way split.
        assert!(matches!(
            merge(&[part(1, 2), part(2, 3)]),
            Err(MergeError::Mismatch {
                field: "shard count",
                ..
            })
        ));
    }

    #[test]
    fn missing_duplicate_and_foreign_rows_are_refused() {
        let mut short = part(2, 2);
        short.table.rows.pop();
        short.manifest.complete = false;
        let err = merge(&[part(1, 2), short]).expect_err("a job is missing");
        assert!(matches!(&err, MergeError::MissingJobs { count: 1, first, .. } if first == &[11]));
        assert!(err.to_string().contains("interrupted: `shard-2`"), "{err}");

        let mut doubled = part(2, 2);
        let again = doubled.table.rows[0].clone();
        doubled.table.rows.push(again);
        assert!(matches!(
            merge(&[part(1, 2), doubled]),
            Err(MergeError::DuplicateJob { job: 1, .. })
        ));

        let mut foreign = part(2, 2);
        foreign.table.rows.push(vec!["0".into(), "row 0".into()]);
        assert!(matches!(
            merge(&[part(1, 2), foreign]),
            Err(MergeError::ForeignJob { job: 0, .. })
        ));
    }
}
