//! Discrete designs (hole pairs): exhaustive enumeration and rounding plus local search.
//!
//! Candidates are ranked by a strict order: a feasible candidate beats an infeasible one;
//! two feasible ones compare by objective (larger wins); two infeasible ones by violation
//! (smaller wins); a failed evaluation loses to everything. Ties go to the lower candidate
//! index, so the results do not depend on the number of threads.
//!
//! The local search is steepest ascent on the caller's neighbour graph: from the candidate
//! nearest to the continuous optimum, move to the best neighbour while it is strictly
//! better, and stop at a discrete local optimum (no neighbour better). Every candidate is
//! evaluated at most once.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::problem::{EvalFailure, Values};

/// What the caller reports for one candidate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiscreteValue {
    /// Objective, maximized.
    pub objective: f64,
    /// Total constraint violation (0 when feasible).
    pub violation: f64,
    /// Whether it honours every constraint.
    pub feasible: bool,
    /// Equilibrium solves the evaluation cost.
    pub solves: usize,
}

impl DiscreteValue {
    /// From problem values: feasible iff the worst violation is at most `tolerance`.
    pub fn from_values(values: &Values, tolerance: f64) -> Self {
        Self {
            objective: values.objective,
            violation: values.violation(),
            feasible: values.worst_violation() <= tolerance,
            solves: values.solves,
        }
    }

    /// Whether `self` ranks strictly above `other` (see the module doc).
    pub fn better_than(&self, other: &Self) -> bool {
        match (self.feasible, other.feasible) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => self.objective > other.objective,
            (false, false) => self.violation < other.violation,
        }
    }
}

type Outcome = Result<DiscreteValue, EvalFailure>;

/// Whether outcome `a` ranks strictly above `b` (a failure ranks below everything).
fn outcome_better(a: &Outcome, b: &Outcome) -> bool {
    match (a, b) {
        (Ok(a), Ok(b)) => a.better_than(b),
        (Ok(_), Err(_)) => true,
        (Err(_), _) => false,
    }
}

/// The index of the best outcome among `indices` (ties to the first), if any.
fn best_of(
    indices: impl Iterator<Item = usize>,
    outcome: impl Fn(usize) -> Outcome,
) -> Option<usize> {
    indices.fold(None, |best, i| match best {
        Some(b) if !outcome_better(&outcome(i), &outcome(b)) => Some(b),
        _ => Some(i),
    })
}

/// Every candidate's outcome, in candidate order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Enumeration {
    /// One outcome per candidate.
    pub values: Vec<Result<DiscreteValue, EvalFailure>>,
    /// The best feasible candidate.
    pub best: Option<usize>,
    /// Evaluations done (= number of candidates).
    pub evaluations: usize,
    /// Equilibrium solves spent (including failed evaluations).
    pub solves: usize,
}

fn solves_of(outcome: &Outcome) -> usize {
    match outcome {
        Ok(v) => v.solves,
        Err(f) => f.solves,
    }
}

/// Evaluates every candidate in parallel on the current rayon pool.
pub fn enumerate<C, F>(candidates: &[C], evaluate: F) -> Enumeration
where
    C: Sync,
    F: Fn(&C) -> Outcome + Sync,
{
    let values: Vec<Outcome> = candidates.par_iter().map(&evaluate).collect();
    let best = best_of(0..values.len(), |i| values[i].clone())
        .filter(|&i| values[i].as_ref().is_ok_and(|v| v.feasible));
    let solves = values.iter().map(solves_of).sum();
    Enumeration { evaluations: values.len(), values, best, solves }
}

/// Why rounding and local search could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DiscreteError {
    /// The candidate list is empty.
    #[error("no candidates")]
    NoCandidates,
    /// A candidate point, the continuous point and the scale disagree in dimension.
    #[error("candidate {index} has {got} coordinates, expected {expected}")]
    Dimension {
        /// The candidate (or `usize::MAX` for the scale).
        index: usize,
        /// Its length.
        got: usize,
        /// The continuous point's length.
        expected: usize,
    },
    /// The neighbour relation named a candidate that does not exist.
    #[error("neighbour {neighbour} of candidate {of} is out of range")]
    NeighbourOutOfRange {
        /// The candidate whose neighbours were asked for.
        of: usize,
        /// The bad index.
        neighbour: usize,
    },
    /// Every visited candidate failed to evaluate.
    #[error("every visited candidate failed to evaluate (last: {0})")]
    AllFailed(EvalFailure),
}

/// Result of rounding and local search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalSearch {
    /// The candidate nearest to the continuous point.
    pub rounded: usize,
    /// The discrete local optimum reached.
    pub best: usize,
    /// Its value.
    pub value: DiscreteValue,
    /// The candidates moved through, from `rounded` to `best`.
    pub path: Vec<usize>,
    /// Distinct candidates evaluated.
    pub evaluations: usize,
    /// Equilibrium solves spent.
    pub solves: usize,
}

/// Index of the candidate nearest to `x` in the scaled distance `sum ((p_k - x_k)/w_k)^2`
/// (`scale = None`: `w = 1`), ties to the lower index.
pub fn nearest(
    points: &[Vec<f64>],
    x: &[f64],
    scale: Option<&[f64]>,
) -> Result<usize, DiscreteError> {
    if points.is_empty() {
        return Err(DiscreteError::NoCandidates);
    }
    if let Some(w) = scale.filter(|w| w.len() != x.len()) {
        return Err(DiscreteError::Dimension {
            index: usize::MAX,
            got: w.len(),
            expected: x.len(),
        });
    }
    if let Some(index) = points.iter().position(|p| p.len() != x.len()) {
        let got = points[index].len();
        return Err(DiscreteError::Dimension { index, got, expected: x.len() });
    }
    let distance = |p: &[f64]| -> f64 {
        (0..x.len()).map(|k| ((p[k] - x[k]) / scale.map_or(1.0, |w| w[k])).powi(2)).sum()
    };
    let d: Vec<f64> = points.iter().map(|p| distance(p)).collect();
    Ok((0..d.len()).fold(0, |b, i| if d[i] < d[b] { i } else { b }))
}

/// Rounds the continuous point `x` to the nearest candidate and climbs the `neighbours`
/// graph (steepest ascent, neighbours evaluated in parallel) to a discrete local optimum.
pub fn round_and_search<N, F>(
    points: &[Vec<f64>],
    x: &[f64],
    scale: Option<&[f64]>,
    neighbours: N,
    evaluate: F,
) -> Result<LocalSearch, DiscreteError>
where
    N: Fn(usize) -> Vec<usize>,
    F: Fn(&[f64]) -> Outcome + Sync,
{
    let rounded = nearest(points, x, scale)?;
    let mut cache: BTreeMap<usize, Outcome> = BTreeMap::new();
    cache.insert(rounded, evaluate(&points[rounded]));
    let mut path = vec![rounded];
    let mut current = rounded;
    loop {
        let mut near = neighbours(current);
        if let Some(&bad) = near.iter().find(|&&j| j >= points.len()) {
            return Err(DiscreteError::NeighbourOutOfRange { of: current, neighbour: bad });
        }
        near.sort_unstable();
        near.dedup();
        let fresh: Vec<usize> = near.iter().copied().filter(|j| !cache.contains_key(j)).collect();
        let outcomes: Vec<Outcome> = fresh.par_iter().map(|&j| evaluate(&points[j])).collect();
        cache.extend(fresh.into_iter().zip(outcomes));
        let step = best_of(near.into_iter(), |j| cache[&j].clone())
            .filter(|&j| outcome_better(&cache[&j], &cache[&current]));
        match step {
            Some(j) => {
                current = j;
                path.push(j);
            }
            None => break,
        }
    }
    let solves = cache.values().map(solves_of).sum();
    match &cache[&current] {
        Ok(value) => Ok(LocalSearch {
            rounded,
            best: current,
            value: *value,
            path,
            evaluations: cache.len(),
            solves,
        }),
        Err(fail) => Err(DiscreteError::AllFailed(fail.clone())),
    }
}
