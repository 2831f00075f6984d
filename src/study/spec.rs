//! The study file and its points.
//!
//! A study file names a problem file (`problem = "../woven_corner.toml"`, relative to the
//! study file) and holds a `[study]` section; a problem file may instead carry the
//! `[study]` section itself. The section declares the points:
//!
//! - `payloads`: payload multiples (each point overrides `load.payload`);
//! - `grid`: key paths with a list of values each, combined as a cartesian product;
//! - `list`: explicit points, each a table of key paths and values;
//! - `fidelity`: knobs varied one at a time from the problem's values ([`FidelityAxis`]);
//! - `pareto`: an epsilon-constraint sweep ([`ParetoSpec`]), each point an optimization;
//! - `optimize = true`: every point runs the problem's `[optimize]` section.
//!
//! Points are `list x grid x payloads` (each factor one empty entry when absent, in this
//! order, grid keys in alphabetical order; left out when only `pareto` or `fidelity` points
//! are declared), then `list x grid x epsilons`, then the fidelity axes. Every override is checked against the problem before anything runs.

use super::overrides::{apply_or_insert, modal_overrides, MODES_PREFIX};
use super::StudyError;
use crate::scene::Problem;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::Value;

/// Which constraint the epsilon-constraint sweep moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EpsilonKind {
    /// Maximize the step at payload `>= epsilon` (self-weights): `[optimize] payloads =
    /// [epsilon]` (the step falls with the payload, so the bound is active).
    Payload,
    /// Maximize the step with the stiff/flexible eigenvalue ratio `>= epsilon`
    /// (`[optimize.constraints] eigen_gap`).
    EigenGap,
    /// Maximize the step with the hot wire stress `<= epsilon` Pa
    /// (`[optimize.constraints] max_wire_stress`).
    WireStress,
}

/// An epsilon-constraint sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParetoSpec {
    /// The constraint moved.
    pub constraint: EpsilonKind,
    /// Its bounds, one optimization each.
    pub epsilons: Vec<f64>,
}

/// A knob of the fidelity table: one key and its `values`, or named `settings` that set
/// several keys each (e.g. `gait.model` with its friction coefficients).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FidelityAxis {
    /// Key path, e.g. `robot.refinement` (with `settings`: the knob's name).
    pub key: String,
    /// Its values, coarsest first; the last is the finest (the reference of the errors).
    #[serde(default)]
    pub values: Vec<Value>,
    /// Instead of `values`: tables of key paths and values, coarsest first.
    #[serde(default)]
    pub settings: Vec<BTreeMap<String, Value>>,
}

impl FidelityAxis {
    /// The overrides of each setting, coarsest first.
    pub fn overrides(&self) -> Vec<Vec<(String, Value)>> {
        if self.settings.is_empty() {
            self.values.iter().map(|v| vec![(self.key.clone(), v.clone())]).collect()
        } else {
            self.settings
                .iter()
                .map(|t| t.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
                .collect()
        }
    }
}

/// The two objectives of the Pareto front (both maximized unless named in `minimize`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrontSpec {
    /// Horizontal objective (an output scalar, see [`super::PointOutput::scalar`]).
    pub x: String,
    /// Vertical objective.
    pub y: String,
    /// Objectives minimized rather than maximized.
    pub minimize: Vec<String>,
    /// Reference point of the hypervolume, in the objectives' units (must be dominated by
    /// every front point to count it fully).
    pub reference: [f64; 2],
}

impl Default for FrontSpec {
    fn default() -> Self {
        Self {
            x: "payload_multiple".into(),
            y: "step_mm".into(),
            minimize: Vec::new(),
            reference: [0.0, 0.0],
        }
    }
}

/// The `[study]` section.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySection {
    /// Name for reports.
    #[serde(default)]
    pub name: String,
    /// Payload multiples.
    #[serde(default)]
    pub payloads: Vec<f64>,
    /// Cartesian grid of overrides: key path -> values.
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<Value>>,
    /// Explicit points: key path -> value each.
    #[serde(default)]
    pub list: Vec<BTreeMap<String, Value>>,
    /// Fidelity knobs (one at a time).
    #[serde(default)]
    pub fidelity: Vec<FidelityAxis>,
    /// Epsilon-constraint sweep.
    #[serde(default)]
    pub pareto: Option<ParetoSpec>,
    /// Every point an optimization (`[optimize]` of the problem).
    #[serde(default)]
    pub optimize: bool,
    /// Also compute the rest-shape eigenmodes of each point (stiff/flexible ratio).
    #[serde(default)]
    pub modes: bool,
    /// The Pareto front's objectives and reference point.
    #[serde(default)]
    pub front: FrontSpec,
}

/// An epsilon bound of a point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Epsilon {
    /// Which constraint.
    pub kind: EpsilonKind,
    /// Its bound.
    pub value: f64,
}

/// One point of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointSpec {
    /// Position in the study (0-based; the store's primary key).
    pub index: usize,
    /// `sweep`, `pareto` or `fidelity:<key>`.
    pub group: String,
    /// Key paths and values applied to the problem, in order.
    pub overrides: Vec<(String, Value)>,
    /// Run the problem's `[optimize]` section.
    pub optimize: bool,
    /// The epsilon bound of a Pareto point.
    pub epsilon: Option<Epsilon>,
    /// Also compute the eigenmodes.
    pub modes: bool,
}

impl PointSpec {
    /// The point's identity in a store: its inputs without the index, as JSON.
    pub fn key(&self) -> String {
        serde_json::json!([self.group, self.overrides, self.optimize, self.epsilon, self.modes])
            .to_string()
    }
}

/// A study: the problem (as a full TOML tree), the section and its points.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study file.
    pub path: PathBuf,
    /// The problem with every defaulted key written out (JSON; unset optional keys `null`).
    pub base: serde_json::Value,
    /// The section.
    pub section: StudySection,
    /// The points.
    pub points: Vec<PointSpec>,
    /// SHA-256 of the problem tree and the section (hex): the study's identity in a store.
    pub hash: String,
}

impl Study {
    /// Reads a study file (or a problem file with a `[study]` section).
    pub fn read(path: &Path) -> Result<Self, StudyError> {
        let text = std::fs::read_to_string(path).map_err(|source| StudyError::Io {
            action: "read",
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses study text; `path` locates a named problem file and appears in messages.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, StudyError> {
        let toml_error = |message: String| StudyError::Toml { path: path.to_path_buf(), message };
        let mut table: toml::Table = toml::from_str(text).map_err(|e| toml_error(e.to_string()))?;
        let study_value = table.remove("study").unwrap_or(Value::Table(Default::default()));
        let section: StudySection = study_value
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| toml_error(format!("[study]: {}", e.message())))?;
        let problem = match table.remove("problem") {
            Some(Value::String(file)) => {
                if let Some(key) = table.keys().next() {
                    return Err(toml_error(format!(
                        "unknown key `{key}`: a study file that names a problem holds only \
                         `problem` and `[study]`"
                    )));
                }
                let file = path.parent().unwrap_or(Path::new("")).join(file);
                Problem::read(&file)?
            }
            Some(v) => {
                return Err(toml_error(format!(
                    "`problem` must be a file name (string), not a {}",
                    v.type_str()
                )))
            }
            None => {
                let rest = toml::to_string(&table).map_err(|e| toml_error(e.to_string()))?;
                Problem::from_toml(&rest, path)?
            }
        };
        let base = serde_json::to_value(&problem)?;
        let points = expand(&section, path, problem.optimize.is_some())?;
        let study = Self {
            path: path.to_path_buf(),
            hash: hash(&base, &study_value)?,
            base,
            section,
            points,
        };
        for p in &study.points {
            study.check_point(p)?;
        }
        Ok(study)
    }

    /// The study's name (the section's, else the file stem).
    pub fn name(&self) -> String {
        if self.section.name.is_empty() {
            self.path.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned())
        } else {
            self.section.name.clone()
        }
    }

    /// The problem tree with the point's overrides applied, and the errors to report for
    /// the keys it added (see [`apply_or_insert`]).
    fn tree_with_inserts(
        &self,
        point: &PointSpec,
    ) -> Result<(serde_json::Value, Vec<StudyError>), StudyError> {
        let mut tree = self.base.clone();
        let mut inserted = Vec::new();
        for (k, v) in point.overrides.iter().filter(|(k, _)| !k.starts_with(MODES_PREFIX)) {
            inserted.extend(apply_or_insert(&mut tree, k, v)?);
        }
        Ok((tree, inserted))
    }

    /// The problem tree with the point's overrides applied.
    pub fn tree_at(&self, point: &PointSpec) -> Result<serde_json::Value, StudyError> {
        Ok(self.tree_with_inserts(point)?.0)
    }

    /// Checks a point's overrides: every path names a key of the problem format.
    fn check_point(&self, point: &PointSpec) -> Result<(), StudyError> {
        let (tree, inserted) = self.tree_with_inserts(point)?;
        if let Some(first) = inserted.into_iter().next() {
            if let Err(e) = serde_json::from_value::<Problem>(tree) {
                if e.to_string().contains("unknown field") {
                    return Err(first);
                }
            }
        }
        modal_overrides(&point.overrides).map_err(|reason| StudyError::Invalid {
            path: self.path.clone(),
            key: "study".into(),
            reason,
        })?;
        Ok(())
    }

    /// The problem of a point (overrides applied, validated).
    pub fn problem_at(&self, point: &PointSpec) -> Result<Problem, StudyError> {
        let problem: Problem = serde_json::from_value(self.tree_at(point)?)
            .map_err(|e| StudyError::Toml { path: self.path.clone(), message: e.to_string() })?;
        problem.validate()?;
        Ok(problem)
    }
}

/// SHA-256 (hex) of the problem tree and the `[study]` table.
fn hash(base: &serde_json::Value, study: &Value) -> Result<String, StudyError> {
    let text = serde_json::to_string(&(base, study))?;
    Ok(Sha256::digest(text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect())
}

/// The cartesian product of the grid, keys in order (one empty combination if none).
fn grid_points(grid: &BTreeMap<String, Vec<Value>>) -> Vec<Vec<(String, Value)>> {
    let mut out: Vec<Vec<(String, Value)>> = vec![Vec::new()];
    for (key, values) in grid {
        out = out
            .iter()
            .flat_map(|c| {
                values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((key.clone(), v.clone()));
                    c
                })
            })
            .collect();
    }
    out
}

/// The points of a section (see the module notes for the order).
fn expand(s: &StudySection, path: &Path, has_optimize: bool) -> Result<Vec<PointSpec>, StudyError> {
    let invalid = |key: &str, reason: &str| StudyError::Invalid {
        path: path.to_path_buf(),
        key: key.into(),
        reason: reason.into(),
    };
    if let Some((k, _)) = s.grid.iter().find(|(_, v)| v.is_empty()) {
        return Err(invalid(&format!("study.grid.{k}"), "needs at least one value"));
    }
    if let Some(a) = s.fidelity.iter().find(|a| a.values.is_empty() == a.settings.is_empty()) {
        return Err(invalid(
            "study.fidelity",
            &format!("`{}` needs either values or settings (one of them, not empty)", a.key),
        ));
    }
    if (s.optimize || s.pareto.is_some()) && !has_optimize {
        let key = if s.optimize { "study.optimize" } else { "study.pareto" };
        return Err(invalid(key, "needs an [optimize] section in the problem"));
    }
    if s.pareto.as_ref().is_some_and(|p| p.epsilons.is_empty()) {
        return Err(invalid("study.pareto.epsilons", "needs at least one value"));
    }
    let lists: Vec<Vec<(String, Value)>> = if s.list.is_empty() {
        vec![Vec::new()]
    } else {
        s.list.iter().map(|t| t.iter().map(|(k, v)| (k.clone(), v.clone())).collect()).collect()
    };
    let grid = grid_points(&s.grid);
    let mut points = Vec::new();
    let mut push = |group: String, overrides: Vec<(String, Value)>, epsilon: Option<Epsilon>| {
        let optimize = s.optimize || epsilon.is_some();
        let index = points.len();
        points.push(PointSpec { index, group, overrides, optimize, epsilon, modes: s.modes });
    };
    let sweep_wanted = !s.payloads.is_empty() || (s.pareto.is_none() && s.fidelity.is_empty());
    for l in &lists {
        for g in &grid {
            let base: Vec<(String, Value)> = l.iter().chain(g).cloned().collect();
            if !sweep_wanted {
                break;
            }
            if s.payloads.is_empty() {
                push("sweep".into(), base.clone(), None);
            }
            for &p in &s.payloads {
                let mut o = base.clone();
                o.push(("load.payload".into(), Value::Float(p)));
                push("sweep".into(), o, None);
            }
        }
    }
    if let Some(pareto) = &s.pareto {
        for l in &lists {
            for g in &grid {
                for &value in &pareto.epsilons {
                    let o = l.iter().chain(g).cloned().collect();
                    push("pareto".into(), o, Some(Epsilon { kind: pareto.constraint, value }));
                }
            }
        }
    }
    for axis in &s.fidelity {
        for o in axis.overrides() {
            push(format!("fidelity:{}", axis.key), o, None);
        }
    }
    Ok(points)
}
