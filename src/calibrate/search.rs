//! The search loop: the start, then generation after generation the optimiser is replayed
//! ([`optimise::replay`]) with what is known — this run's evaluations and the journal's — and
//! the candidates it asks for that are not known yet run in one parallel batch, each journalled
//! as its batch finishes. It ends when the optimiser stops or on an interrupt, with every
//! evaluation in the optimiser's order.

use super::Progress;
use super::error::CalibrateError;
use super::evaluate::{self, Batch, CellOutcome, Prepared};
use super::journal::{self, CellEntry, Entry, Journal};
use super::optimise::{self, Finish};
use crate::check::calibration::params;
use crate::check::calibration::spec::Calibration;
use std::collections::{HashMap, HashSet};
use std::sync::atomic::{AtomicBool, Ordering};

/// Runs the cells of a calibration for candidates.
pub(super) struct Evaluator<'a> {
    pub calibration: &'a Calibration,
    pub prepared: &'a [Prepared],
    pub routine_of: &'a [usize],
    /// The fitted cells (indices into the calibration's cells).
    pub fitted: Vec<usize>,
    pub interrupt: &'a AtomicBool,
    pub progress: &'a dyn Progress,
}

impl Evaluator<'_> {
    /// `cells` for each candidate's values (SI): per candidate its outcomes, `None` when
    /// interrupted.
    pub(super) fn outcomes(&self, cells: &[usize], candidates: &[Vec<f64>]) -> Vec<Option<Vec<CellOutcome>>> {
        let c = self.calibration;
        let terrains: Vec<Vec<_>> = candidates
            .iter()
            .map(|values| {
                cells
                    .iter()
                    .map(|&i| params::terrain(&c.cells[i].terrain, &c.free, values))
                    .collect()
            })
            .collect();
        let on_trial = || self.progress.advance(1);
        evaluate::run(&Batch {
            prepared: self.prepared,
            routine_of: self.routine_of,
            cells,
            terrains: &terrains,
            trials: c.trials,
            seed: c.seed,
            pstop_volume: c.objective.pstop_volume,
            interrupt: self.interrupt,
            on_trial: &on_trial,
        })
    }

    /// Journal entries for `(generation, index, point)` candidates (`None`: interrupted). Each is
    /// simulated at its values as `fitted.dig` would print them, so the best candidate's
    /// objective is the fitted file's: a trial's outcome can turn on the fifth digit.
    fn entries(&self, points: &[(u32, u32, Vec<f64>)]) -> Vec<Option<Entry>> {
        let c = self.calibration;
        let values: Vec<Vec<f64>> = points
            .iter()
            .map(|(_, _, u)| {
                c.free
                    .iter()
                    .zip(u)
                    .map(|(p, &x)| params::rounded(p, params::value(p, x)))
                    .collect()
            })
            .collect();
        let outcomes = self.outcomes(&self.fitted, &values);
        points
            .iter()
            .zip(values)
            .zip(outcomes)
            .map(|(((generation, index, point), values), outcomes)| {
                let cells: Vec<CellEntry> = self
                    .fitted
                    .iter()
                    .zip(outcomes?)
                    .map(|(&i, outcome)| CellEntry {
                        cell: c.cells[i].name.clone(),
                        cost: evaluate::cost(c.cells[i].measured.as_ref(), &outcome, &c.objective)
                            .unwrap_or(0.0),
                        outcome,
                    })
                    .collect();
                let objective: f64 = cells.iter().map(|e| e.cost).sum();
                Some(Entry {
                    generation: *generation,
                    index: *index,
                    key: journal::key_text(point),
                    point: point.clone(),
                    values: values_of(c, &values),
                    objective,
                    objective_bits: format!("{:016x}", objective.to_bits()),
                    cells,
                })
            })
            .collect()
    }
}

pub(super) fn values_of(c: &Calibration, values: &[f64]) -> Vec<journal::Value> {
    c.free
        .iter()
        .zip(values)
        .map(|(p, &v)| journal::Value {
            key: p.key.clone(),
            si: v,
            text: params::format_value(p, v),
        })
        .collect()
}

/// What a search did.
pub(super) struct Searched {
    /// Every evaluated candidate in the optimiser's order, the start first.
    pub evaluated: Vec<Entry>,
    /// Journal entries of an earlier, longer run that this one did not reach.
    pub leftover: Vec<Entry>,
    pub finish: Option<Finish>,
    /// Generations whose every candidate was evaluated.
    pub generations: usize,
    /// Candidates taken from the journal instead of simulated.
    pub replayed: usize,
    pub interrupted: bool,
}

/// Runs the search from `start` (search coordinates), taking `previous` journal entries as
/// known and appending new ones to `writer`.
pub(super) fn search(
    evaluator: &Evaluator<'_>,
    start: &[f64],
    previous: &[Entry],
    writer: &mut Journal,
) -> Result<Searched, CalibrateError> {
    let calibration = evaluator.calibration;
    let search = calibration.search;
    let progress = evaluator.progress;
    let per_candidate = (evaluator.fitted.len() as u64) * u64::from(calibration.trials);
    let mut most = 1 + u64::from(search.generations) * u64::from(search.population);
    if let Some(max) = search.max_evaluations {
        most = most.min(1 + max + u64::from(search.population));
    }
    progress.total(per_candidate * most + calibration.cells.len() as u64 * u64::from(calibration.trials));

    let mut cache: HashMap<Vec<u64>, Entry> = HashMap::new();
    for entry in previous {
        if let Some(bits) = entry.key_bits() {
            cache.entry(bits).or_insert_with(|| entry.clone());
        }
    }
    let mut counted: HashSet<Vec<u64>> = HashSet::new();
    let mut replayed = 0;
    let mut interrupted = false;
    let mut take = |points: Vec<(u32, u32, Vec<f64>)>,
                    cache: &mut HashMap<Vec<u64>, Entry>,
                    counted: &mut HashSet<Vec<u64>>|
     -> Result<bool, CalibrateError> {
        let entries = evaluator.entries(&points);
        let complete = entries.iter().all(Option::is_some);
        let done: Vec<Entry> = entries.into_iter().flatten().collect();
        writer.append(&done)?;
        for entry in done {
            let bits = optimise::key(&entry.point);
            counted.insert(bits.clone());
            cache.insert(bits, entry);
        }
        Ok(complete && !evaluator.interrupt.load(Ordering::Relaxed))
    };
    let start_key = optimise::key(start);
    if cache.contains_key(&start_key) {
        counted.insert(start_key.clone());
        replayed += 1;
        progress.advance(per_candidate);
    } else {
        interrupted = !take(vec![(0, 0, start.to_vec())], &mut cache, &mut counted)?;
    }
    let mut last: Option<optimise::Replay> = None;
    let mut finish = None;
    while !interrupted {
        let replay = optimise::replay(start, &search, &|p| {
            cache.get(&optimise::key(p)).and_then(Entry::objective_exact)
        })?;
        for point in replay.generations.iter().flatten() {
            let bits = optimise::key(point);
            if cache.contains_key(&bits) && counted.insert(bits) {
                replayed += 1;
                progress.advance(per_candidate);
            }
        }
        if let Some(f) = &replay.finished {
            finish = Some(f.clone());
            last = Some(replay);
            break;
        }
        let generation = replay.generations.len() as u32;
        let mut pending: Vec<(u32, u32, Vec<f64>)> = Vec::new();
        let mut queued = HashSet::new();
        for (index, point) in replay.generations.last().into_iter().flatten().enumerate() {
            let bits = optimise::key(point);
            if !cache.contains_key(&bits) && queued.insert(bits) {
                pending.push((generation, index as u32, point.clone()));
            }
        }
        interrupted = !take(pending, &mut cache, &mut counted)?;
        last = Some(replay);
    }

    // The journal in the optimiser's order; entries of a longer earlier run after them.
    let mut order = vec![start_key.clone()];
    order.extend(
        last.iter()
            .flat_map(|r| r.generations.iter().flatten().map(|p| optimise::key(p))),
    );
    let mut placed = HashSet::new();
    let mut canonical: Vec<Entry> = Vec::new();
    for bits in &order {
        if let Some(entry) = cache.get(bits)
            && placed.insert(bits.clone())
        {
            canonical.push(entry.clone());
        }
    }
    let evaluated = canonical.len();
    for entry in previous {
        if let Some(bits) = entry.key_bits()
            && placed.insert(bits)
        {
            canonical.push(entry.clone());
        }
    }
    let leftover = canonical.split_off(evaluated);
    let generations = last.as_ref().map_or(0, |r| {
        r.generations
            .iter()
            .filter(|g| g.iter().all(|p| cache.contains_key(&optimise::key(p))))
            .count()
    });
    Ok(Searched {
        evaluated: canonical,
        leftover,
        finish,
        generations,
        replayed,
        interrupted,
    })
}
