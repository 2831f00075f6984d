//! Scripted studies: many points of one problem (payload multiples, design overrides by key
//! path as a grid or a list, fidelity settings, epsilon-constraint Pareto sweeps, each point
//! optionally an optimization), run in parallel into a SQLite store that resumes and shards,
//! with CSV/JSON/plot exports and Pareto fronts.
//!
//! - [`spec`]: the study file and its expansion into [`PointSpec`]s;
//! - [`overrides`]: key-path overrides on the problem's TOML tree;
//! - [`store`]: the SQLite study store (one row per point, WAL);
//! - [`output`]: what a point computes ([`PointOutput`]);
//! - [`runner`]: the parallel runner over an [`Evaluator`];
//! - [`evaluate`]: the robot evaluator (walks and optimizations);
//! - [`pareto`]: non-dominated filter and 2-D hypervolume;
//! - [`export`]: CSV, JSON and plots of a finished store;
//! - [`designs`]: the picture of a front's extreme designs;
//! - [`fidelity`]: the speed/accuracy table of the fidelity axes.
//!
//! Above `robot`, `design` and `scene`; below `cli`.

pub mod designs;
pub mod evaluate;
pub mod export;
pub mod fidelity;
pub mod output;
pub mod overrides;
pub mod pareto;
pub mod runner;
pub mod spec;
pub mod store;

pub use evaluate::RobotEvaluator;
pub use output::{PointDesign, PointOutput};
pub use runner::{run_study, Evaluator, RunOptions, RunSummary, Shard};
pub use spec::{PointSpec, Study};
pub use store::{PointRow, Store, StoreMeta};

use std::path::PathBuf;
use thiserror::Error;

/// Why a study cannot be read, run, stored or exported.
#[derive(Debug, Error)]
pub enum StudyError {
    /// A malformed key path.
    #[error("override `{path}`: malformed key path: {reason}")]
    BadPath {
        /// The path.
        path: String,
        /// Why.
        reason: String,
    },
    /// A key path that names no key of the problem.
    #[error("override `{path}`: no key `{key}` {at} (keys there: {known})")]
    UnknownKey {
        /// The path.
        path: String,
        /// The missing key.
        key: String,
        /// Where it was looked up.
        at: String,
        /// The keys that exist there.
        known: String,
    },
    /// An array index past the end.
    #[error("override `{path}`: index {index} out of range {at} (length {len})")]
    IndexOutOfRange {
        /// The path.
        path: String,
        /// The index.
        index: usize,
        /// The array.
        at: String,
        /// Its length.
        len: usize,
    },
    /// A path that goes into a value that is not a table or array.
    #[error("override `{path}`: `{at}` is {found}, not {wanted}")]
    NotContainer {
        /// The path.
        path: String,
        /// The value's path.
        at: String,
        /// Its type.
        found: &'static str,
        /// The type the path needs.
        wanted: &'static str,
    },
    /// A value of another type than the key holds.
    #[error("override `{path}`: {found} cannot replace {wanted}")]
    WrongType {
        /// The path.
        path: String,
        /// The new value's type.
        found: &'static str,
        /// The old value's type.
        wanted: &'static str,
    },
    /// A file that cannot be read or written.
    #[error("cannot {action} {path}: {source}")]
    Io {
        /// `read`, `write`, `create`.
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Malformed study file.
    #[error("{path}: invalid study file: {message}")]
    Toml {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// A bad entry of the `[study]` section.
    #[error("{path}: {key}: {reason}")]
    Invalid {
        /// The study file.
        path: PathBuf,
        /// The key, e.g. `study.grid`.
        key: String,
        /// Why.
        reason: String,
    },
    /// The problem the study names is invalid.
    #[error("{0}")]
    Problem(#[from] crate::scene::SceneError),
    /// The store cannot be opened or written.
    #[error("study store {path}: {source}")]
    Sqlite {
        /// The store.
        path: PathBuf,
        /// SQLite's error.
        source: rusqlite::Error,
    },
    /// A store that exists where a new study would start.
    #[error(
        "{path} already exists: pass --resume to continue that study, or choose another --out"
    )]
    StoreExists {
        /// The store.
        path: PathBuf,
    },
    /// A store of another study (or another shard of it).
    #[error("{path} holds another study ({found}); this one is {expected}: refusing to mix them")]
    OtherStudy {
        /// The store.
        path: PathBuf,
        /// What the store holds.
        found: String,
        /// What this study is.
        expected: String,
    },
    /// A store that is not a study store or is damaged.
    #[error("{path}: not a study store: {reason}")]
    NotAStore {
        /// The store.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// `merge` without stores.
    #[error("no stores to merge")]
    NothingToMerge,
    /// A point in two stores being merged.
    #[error("point {index} is stored in both {first} and {second}: merge each shard once")]
    DuplicatePoint {
        /// The point's index.
        index: usize,
        /// One store.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// A bad `--shard`.
    #[error("--shard {0}: expected K/N with 1 <= K <= N, e.g. 2/8")]
    BadShard(String),
    /// The worker pool cannot be built.
    #[error("--threads: {0}")]
    BadThreads(String),
    /// Plot output.
    #[error(transparent)]
    Plot(#[from] crate::io::IoError),
    /// JSON (de)serialization of a row.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
}
