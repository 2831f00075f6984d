//! The runner: the points of one shard not yet in the store, evaluated in parallel (rayon,
//! faer sequential inside each point), each written to the store as soon as it finishes by
//! the calling thread (the only one that touches SQLite). A point that fails, or panics, is
//! stored as failed with its message and the study goes on.

use super::output::PointOutput;
use super::spec::PointSpec;
use super::store::{PointRow, Store};
use super::StudyError;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Evaluates one point (a walk, an optimization, or a fake in tests).
pub trait Evaluator: Sync {
    /// The point's outputs, or why it failed.
    fn evaluate(&self, point: &PointSpec) -> Result<PointOutput, String>;
}

/// A slice `K/N` of a study: the points whose index `i` has `i mod N = K - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based slice number.
    pub k: usize,
    /// Number of slices.
    pub n: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { k: 1, n: 1 }
    }
}

impl std::str::FromStr for Shard {
    type Err = StudyError;
    fn from_str(s: &str) -> Result<Self, StudyError> {
        let bad = || StudyError::BadShard(s.to_string());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) =
            (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if k == 0 || k > n {
            return Err(bad());
        }
        Ok(Self { k, n })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl Shard {
    /// Whether point `index` belongs to this slice.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// The slice.
    pub shard: Shard,
    /// Worker threads (default: rayon's, one per core).
    pub threads: Option<usize>,
    /// Compute at most this many points in this run (the rest stays for `--resume`).
    pub limit: Option<usize>,
    /// Draw a progress bar on standard error (only on a terminal).
    pub progress: bool,
}

/// What a run did.
#[derive(Debug, Clone, Default, Serialize)]
pub struct RunSummary {
    /// Points of the shard.
    pub shard_points: usize,
    /// Already in the store when the run started.
    pub already_stored: usize,
    /// Computed in this run.
    pub computed: usize,
    /// Of those, failed.
    pub failed: usize,
    /// Points of the shard still missing.
    pub remaining: usize,
    /// Wall time of the run, s.
    pub seconds: f64,
    /// Sum of the points' times, s.
    pub point_seconds: f64,
    /// Time spent writing the store, s.
    pub store_seconds: f64,
}

/// The message of a panic payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs the shard's points that `store` lacks (at most `limit`), writing each at once.
pub fn run_study(
    points: &[PointSpec],
    evaluator: &dyn Evaluator,
    store: &Store,
    options: &RunOptions,
) -> Result<RunSummary, StudyError> {
    let clock = Instant::now();
    let done = store.finished()?;
    let shard: Vec<&PointSpec> =
        points.iter().filter(|p| options.shard.contains(p.index)).collect();
    let already = shard.iter().filter(|p| done.contains(&p.index)).count();
    let todo: Vec<&PointSpec> = shard
        .iter()
        .filter(|p| !done.contains(&p.index))
        .take(options.limit.unwrap_or(usize::MAX))
        .copied()
        .collect();
    let bar = if options.progress {
        indicatif::ProgressBar::new(todo.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:30} {pos}/{len} points, {elapsed} elapsed, ETA {eta} {msg}",
    ) {
        bar.set_style(style);
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = options.threads {
        builder = builder.num_threads(t);
    }
    let pool = builder.build().map_err(|e| StudyError::BadThreads(e.to_string()))?;
    let stop = AtomicBool::new(false);
    let (tx, rx) = std::sync::mpsc::channel::<PointRow>();
    let mut summary =
        RunSummary { shard_points: shard.len(), already_stored: already, ..Default::default() };
    let mut first_error = None;
    std::thread::scope(|scope| {
        let stop = &stop;
        let todo = &todo;
        scope.spawn(move || {
            pool.install(|| {
                faer::set_global_parallelism(faer::Par::Seq);
                todo.par_iter().for_each_with(tx, |tx, p| {
                    if stop.load(Ordering::Relaxed) {
                        return;
                    }
                    let t = Instant::now();
                    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        evaluator.evaluate(p)
                    }))
                    .unwrap_or_else(|e| Err(format!("panicked: {}", panic_message(&*e))));
                    let row = PointRow {
                        point: (*p).clone(),
                        result,
                        seconds: t.elapsed().as_secs_f64(),
                    };
                    if tx.send(row).is_err() {
                        stop.store(true, Ordering::Relaxed);
                    }
                });
            });
        });
        for row in rx {
            let t = Instant::now();
            if let Err(e) = store.insert(&row) {
                stop.store(true, Ordering::Relaxed);
                first_error.get_or_insert(e);
                continue;
            }
            summary.store_seconds += t.elapsed().as_secs_f64();
            summary.point_seconds += row.seconds;
            summary.computed += 1;
            summary.failed += usize::from(row.result.is_err());
            if let Err(e) = &row.result {
                bar.println(format!("point {} failed: {e}", row.point.index));
            }
            bar.inc(1);
        }
    });
    bar.finish_and_clear();
    if let Some(e) = first_error {
        return Err(e);
    }
    summary.remaining = summary.shard_points - summary.already_stored - summary.computed;
    summary.seconds = clock.elapsed().as_secs_f64();
    Ok(summary)
}
