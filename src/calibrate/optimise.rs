//! The optimiser: CMA-ES (the `cmaes` crate) over the free parameters' search coordinates
//! ([`crate::check::calibration::params`]), started at the items' own values with step σ0 = `step` (a share of each
//! range) and seeded, so the same settings sample the same candidates on every run.
//!
//! The crate evaluates a generation inside one call, one point after another; calibration
//! evaluates outside it instead — every candidate × cell × trial of a generation in parallel,
//! the results in a fixed order — by **replaying**: [`replay`] builds the optimiser afresh and
//! advances it through every generation whose candidates are all known (from this run or from
//! the journal of an interrupted one), answering with the known objective values, until it
//! meets a generation with unknown candidates: those are returned to be evaluated, and the
//! next replay goes one generation further. The optimiser is deterministic for its seed and its
//! answers, so a replay samples exactly the candidates the first pass did, bit for bit; a
//! generation's update costs microseconds, so replaying from the start each time is cheap.

use super::error::CalibrateError;
use crate::check::calibration::spec::Search;
use cmaes::{CMAESOptions, DVector};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// The bits of a candidate's coordinates: what identifies it exactly across a replay.
pub fn key(point: &[f64]) -> Vec<u64> {
    point.iter().map(|x| x.to_bits()).collect()
}

/// How far a replay got.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// Every generation's candidates in the order the optimiser sampled them. When
    /// [`Replay::finished`] is `None`, the last generation has candidates still to evaluate.
    pub generations: Vec<Vec<Vec<f64>>>,
    pub finished: Option<Finish>,
}

/// Why and when the optimiser stopped.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Finish {
    pub generations: u32,
    /// The crate's termination reasons (`MaxGenerations`, `TolFun`, …).
    pub reason: String,
}

/// Replays the optimiser from `start` with the known objective values (`known` answers `None`
/// for a candidate not evaluated yet).
pub fn replay(
    start: &[f64],
    search: &Search,
    known: &dyn Fn(&[f64]) -> Option<f64>,
) -> Result<Replay, CalibrateError> {
    // Every point the optimiser asks about in the current generation, and whether it was known.
    let asked: RefCell<Vec<(Vec<f64>, bool)>> = RefCell::new(Vec::new());
    let objective = |x: &DVector<f64>| -> f64 {
        let point: Vec<f64> = x.iter().copied().collect();
        let value = known(&point);
        asked.borrow_mut().push((point, value.is_some()));
        // An unknown candidate's answer is never used: this replay stops after its generation.
        value.unwrap_or(0.0)
    };
    let mut options = CMAESOptions::new(start.to_vec(), search.step)
        .population_size(search.population as usize)
        .seed(search.seed)
        .max_generations(search.generations as usize);
    if let Some(max) = search.max_evaluations {
        options = options.max_function_evals(usize::try_from(max).unwrap_or(usize::MAX));
    }
    let mut cmaes = options
        .build(objective)
        .map_err(|e| CalibrateError::Optimiser(format!("{e:?}")))?;
    let mut generations = Vec::new();
    loop {
        asked.borrow_mut().clear();
        let stopped = cmaes.next();
        let points = std::mem::take(&mut *asked.borrow_mut());
        let complete = points.iter().all(|(_, known)| *known);
        generations.push(points.into_iter().map(|(p, _)| p).collect());
        if !complete {
            return Ok(Replay {
                generations,
                finished: None,
            });
        }
        if let Some(data) = stopped {
            let reason = data
                .reasons
                .iter()
                .map(|r| format!("{r:?}"))
                .collect::<Vec<_>>()
                .join(", ");
            return Ok(Replay {
                finished: Some(Finish {
                    generations: generations.len() as u32,
                    reason,
                }),
                generations,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn search(generations: u32) -> Search {
        Search {
            generations,
            population: 6,
            seed: 3,
            step: 0.25,
            max_evaluations: None,
        }
    }

    /// Runs the replay loop to the end on `f`, evaluating each pending generation.
    fn run(f: impl Fn(&[f64]) -> f64, search: &Search, cache: &mut HashMap<Vec<u64>, f64>) -> Replay {
        loop {
            let replay = replay(&[0.8, 0.2], search, &|p| cache.get(&key(p)).copied()).expect("replays");
            if replay.finished.is_some() {
                return replay;
            }
            for p in replay.generations.last().into_iter().flatten() {
                cache.insert(key(p), f(p));
            }
        }
    }

    fn sphere(p: &[f64]) -> f64 {
        (p[0] - 0.3).powi(2) + (p[1] - 0.6).powi(2)
    }

    #[test]
    fn replaying_with_known_answers_samples_the_same_candidates_and_converges() {
        let mut cache = HashMap::new();
        let done = run(sphere, &search(30), &mut cache);
        assert_eq!(done.generations.len(), 30);
        assert_eq!(cache.len(), 30 * 6);
        let best = cache.values().copied().fold(f64::INFINITY, f64::min);
        assert!(best < 1e-4, "{best}");
        // A second run from scratch samples exactly the same points.
        let mut again = HashMap::new();
        assert_eq!(run(sphere, &search(30), &mut again).generations, done.generations);
        // A longer budget continues the same run: its first 30 generations are these.
        let longer = run(sphere, &search(35), &mut cache);
        assert_eq!(&longer.generations[..30], &done.generations[..]);
        assert_eq!(longer.finished.map(|f| f.generations), Some(35));
    }

    #[test]
    fn an_unknown_candidate_stops_the_replay_at_its_generation() {
        let mut cache = HashMap::new();
        let first = replay(&[0.5, 0.5], &search(10), &|p| cache.get(&key(p)).copied()).expect("replays");
        assert_eq!(first.generations.len(), 1);
        assert_eq!(first.generations[0].len(), 6);
        assert_eq!(first.finished, None);
        for p in &first.generations[0][..3] {
            cache.insert(key(p), sphere(p));
        }
        // Half known: still the first generation, the same points in the same order.
        let again = replay(&[0.5, 0.5], &search(10), &|p| cache.get(&key(p)).copied()).expect("replays");
        assert_eq!(again.generations, first.generations);
    }
}
