//! The SQLite study store: one row per finished point, written at once (WAL journal, so
//! readers see a consistent snapshot while a study writes), queryable with any SQLite client.
//!
//! Tables: `meta(key, value)` with `schema`, `study_hash` (SHA-256 of the problem and the
//! `[study]` section), `study_name`, `shard` (`K/N`), `point_count` and `front` (the front's
//! objectives, JSON); `points` with the
//! point's index (primary key), its identity `key` (unique), group, inputs and outputs as
//! JSON, the main scalars as columns, status (`ok` or `failed`), error text, Newton counters
//! of the walk, wall time and when it finished. A point is inserted, never replaced: a
//! second computation of the same point is an error, not a silent overwrite.

use super::output::PointOutput;
use super::spec::{FrontSpec, PointSpec, Study};
use super::StudyError;
use rusqlite::{params, Connection, OptionalExtension};
use serde::Serialize;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Schema version written to `meta`.
pub const SCHEMA: &str = "activeweave-study-1";

const CREATE: &str = "
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS points (
    idx INTEGER PRIMARY KEY,
    key TEXT NOT NULL UNIQUE,
    grp TEXT NOT NULL,
    inputs TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
    error TEXT,
    outputs TEXT,
    step_m REAL,
    payload_multiple REAL,
    payload_n REAL,
    eigen_ratio REAL,
    max_wire_stress_pa REAL,
    newton_iterations INTEGER,
    newton_increments INTEGER,
    seconds REAL NOT NULL,
    finished_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);";

/// What a store holds: which study, which slice.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StoreMeta {
    /// SHA-256 of the study.
    pub study_hash: String,
    /// Its name.
    pub study_name: String,
    /// `K/N`.
    pub shard: String,
    /// Points in the whole study.
    pub point_count: usize,
    /// The study's front objectives (for the exports of `merge`).
    pub front: FrontSpec,
}

impl StoreMeta {
    /// What a store of shard `shard` (`K/N`) of `study` records about it.
    pub fn of(study: &Study, shard: &str) -> Self {
        Self {
            study_hash: study.hash.clone(),
            study_name: study.name(),
            shard: shard.to_string(),
            point_count: study.points.len(),
            front: study.section.front.clone(),
        }
    }

    fn describe(&self) -> String {
        format!(
            "study \"{}\" {}, shard {}",
            self.study_name,
            &self.study_hash[..self.study_hash.len().min(12)],
            self.shard
        )
    }
}

/// One stored point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointRow {
    /// The point.
    pub point: PointSpec,
    /// Its outputs, or the error that stopped it.
    pub result: Result<PointOutput, String>,
    /// Wall time of the point, s.
    pub seconds: f64,
}

/// An open study store.
#[derive(Debug)]
pub struct Store {
    conn: Connection,
    path: PathBuf,
}

impl Store {
    fn sql<T>(&self, r: rusqlite::Result<T>) -> Result<T, StudyError> {
        r.map_err(|source| StudyError::Sqlite { path: self.path.clone(), source })
    }

    fn connect(path: &Path) -> Result<Self, StudyError> {
        let sql = |source| StudyError::Sqlite { path: path.to_path_buf(), source };
        let conn = Connection::open(path).map_err(sql)?;
        conn.pragma_update(None, "journal_mode", "WAL").map_err(sql)?;
        conn.pragma_update(None, "synchronous", "NORMAL").map_err(sql)?;
        conn.busy_timeout(std::time::Duration::from_secs(30)).map_err(sql)?;
        Ok(Self { conn, path: path.to_path_buf() })
    }

    /// Opens an existing store (read and write) and checks that it is a study store.
    pub fn open(path: &Path) -> Result<Self, StudyError> {
        if !path.is_file() {
            return Err(StudyError::NotAStore {
                path: path.to_path_buf(),
                reason: "no such file".into(),
            });
        }
        let store = Self::connect(path)?;
        let schema = store.meta_value("schema").unwrap_or(None);
        if schema.as_deref() != Some(SCHEMA) {
            return Err(StudyError::NotAStore {
                path: path.to_path_buf(),
                reason: format!("no `{SCHEMA}` schema in its meta table"),
            });
        }
        Ok(store)
    }

    /// Creates a new store for `meta`; refuses an existing file.
    pub fn create(path: &Path, meta: &StoreMeta) -> Result<Self, StudyError> {
        if path.exists() {
            return Err(StudyError::StoreExists { path: path.to_path_buf() });
        }
        Self::connect(path)?.initialize(meta)
    }

    /// Writes the tables and `meta` in one transaction, so that a kill leaves either a
    /// complete store or a database without tables ([`Self::is_blank`]).
    fn initialize(self, meta: &StoreMeta) -> Result<Self, StudyError> {
        self.sql(self.conn.execute_batch("BEGIN"))?;
        self.sql(self.conn.execute_batch(CREATE))?;
        for (k, v) in [
            ("schema", SCHEMA.to_string()),
            ("study_hash", meta.study_hash.clone()),
            ("study_name", meta.study_name.clone()),
            ("shard", meta.shard.clone()),
            ("point_count", meta.point_count.to_string()),
            ("front", serde_json::to_string(&meta.front)?),
        ] {
            self.sql(
                self.conn.execute("INSERT INTO meta (key, value) VALUES (?1, ?2)", params![k, v]),
            )?;
        }
        self.sql(self.conn.execute_batch("COMMIT"))?;
        Ok(self)
    }

    /// Whether the database has no tables: a store whose creation was killed before it
    /// committed (an empty file, or one with only its header).
    fn is_blank(&self) -> Result<bool, StudyError> {
        let tables: i64 =
            self.sql(self.conn.query_row("SELECT count(*) FROM sqlite_master", [], |r| r.get(0)))?;
        Ok(tables == 0)
    }

    /// Creates the store, or with `resume` opens the existing one and checks that it holds
    /// the same study and shard. With `resume`, a store without tables (its creation was
    /// killed) is created anew in place.
    pub fn create_or_resume(
        path: &Path,
        meta: &StoreMeta,
        resume: bool,
    ) -> Result<Self, StudyError> {
        if !(resume && path.exists()) {
            return Self::create(path, meta);
        }
        if path.is_file() {
            let blank = Self::connect(path)?;
            if blank.is_blank()? {
                return blank.initialize(meta);
            }
        }
        let store = Self::open(path)?;
        let found = store.meta()?;
        if found.study_hash != meta.study_hash || found.shard != meta.shard {
            return Err(StudyError::OtherStudy {
                path: path.to_path_buf(),
                found: found.describe(),
                expected: meta.describe(),
            });
        }
        Ok(store)
    }

    /// The store's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn meta_value(&self, key: &str) -> Result<Option<String>, StudyError> {
        self.sql(
            self.conn
                .query_row("SELECT value FROM meta WHERE key = ?1", [key], |r| r.get(0))
                .optional(),
        )
    }

    /// The store's study and shard.
    pub fn meta(&self) -> Result<StoreMeta, StudyError> {
        let get = |k: &str| -> Result<String, StudyError> {
            self.meta_value(k)?.ok_or_else(|| StudyError::NotAStore {
                path: self.path.clone(),
                reason: format!("meta key `{k}` missing"),
            })
        };
        Ok(StoreMeta {
            study_hash: get("study_hash")?,
            study_name: get("study_name")?,
            shard: get("shard")?,
            point_count: get("point_count")?.parse().map_err(|_| StudyError::NotAStore {
                path: self.path.clone(),
                reason: "meta key `point_count` is not a number".into(),
            })?,
            front: serde_json::from_str(&get("front")?)?,
        })
    }

    /// Indices of the stored points (finished, ok or failed).
    pub fn finished(&self) -> Result<BTreeSet<usize>, StudyError> {
        let mut stmt = self.sql(self.conn.prepare("SELECT idx FROM points"))?;
        let rows = self.sql(stmt.query_map([], |r| r.get::<_, i64>(0)))?;
        rows.map(|r| self.sql(r).map(|i| i as usize)).collect()
    }

    /// Inserts one finished point (an error if it is already stored).
    pub fn insert(&self, row: &PointRow) -> Result<(), StudyError> {
        let p = &row.point;
        let inputs = serde_json::to_string(p)?;
        let (status, error, outputs, o) = match &row.result {
            Ok(o) => ("ok", None, Some(serde_json::to_string(o)?), Some(o)),
            Err(e) => ("failed", Some(e.as_str()), None, None),
        };
        let r = self.conn.execute(
            "INSERT INTO points (idx, key, grp, inputs, status, error, outputs, step_m, \
             payload_multiple, payload_n, eigen_ratio, max_wire_stress_pa, newton_iterations, \
             newton_increments, seconds) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, \
             ?12, ?13, ?14, ?15)",
            params![
                p.index as i64,
                p.key(),
                p.group,
                inputs,
                status,
                error,
                outputs,
                o.map(|o| o.step_m),
                o.map(|o| o.payload_multiple),
                o.map(|o| o.payload_n),
                o.and_then(|o| o.eigen_ratio),
                o.and_then(|o| o.max_wire_stress_pa),
                o.map(|o| o.newton_iterations as i64),
                o.map(|o| o.newton_increments as i64),
                row.seconds,
            ],
        );
        self.sql(r).map(|_| ())
    }

    /// Every stored point, by index.
    pub fn rows(&self) -> Result<Vec<PointRow>, StudyError> {
        let mut stmt = self
            .sql(self.conn.prepare(
                "SELECT inputs, status, error, outputs, seconds FROM points ORDER BY idx",
            ))?;
        let raw = self.sql(stmt.query_map([], |r| {
            Ok((
                r.get::<_, String>(0)?,
                r.get::<_, String>(1)?,
                r.get::<_, Option<String>>(2)?,
                r.get::<_, Option<String>>(3)?,
                r.get::<_, f64>(4)?,
            ))
        }))?;
        let mut out = Vec::new();
        for r in raw {
            let (inputs, status, error, outputs, seconds) = self.sql(r)?;
            let point: PointSpec = serde_json::from_str(&inputs)?;
            let result = match (status.as_str(), outputs) {
                ("ok", Some(o)) => Ok(serde_json::from_str(&o)?),
                _ => Err(error.unwrap_or_default()),
            };
            out.push(PointRow { point, result, seconds });
        }
        Ok(out)
    }

    /// Joins the stores `inputs` (shards of one study) into a new store at `out` (shard
    /// `1/1`: the whole study, which `--resume` completes). Refuses stores of different
    /// studies and a point stored in two of them, before `out` is created.
    pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<Self, StudyError> {
        let stores: Vec<Store> = inputs.iter().map(|p| Store::open(p)).collect::<Result<_, _>>()?;
        let Some(first) = stores.first() else {
            return Err(StudyError::NothingToMerge);
        };
        let meta = first.meta()?;
        let mut seen = std::collections::BTreeMap::new();
        for s in &stores {
            let m = s.meta()?;
            if m.study_hash != meta.study_hash {
                return Err(StudyError::OtherStudy {
                    path: s.path.clone(),
                    found: m.describe(),
                    expected: format!("{} (in {})", meta.describe(), first.path.display()),
                });
            }
            for index in s.finished()? {
                if let Some(other) = seen.insert(index, s.path.clone()) {
                    return Err(StudyError::DuplicatePoint {
                        index,
                        first: other,
                        second: s.path.clone(),
                    });
                }
            }
        }
        let merged = Store::create(out, &StoreMeta { shard: "1/1".into(), ..meta })?;
        merged.sql(merged.conn.execute_batch("BEGIN"))?;
        for s in &stores {
            for row in s.rows()? {
                merged.insert(&row)?;
            }
        }
        merged.sql(merged.conn.execute_batch("COMMIT"))?;
        Ok(merged)
    }
}
