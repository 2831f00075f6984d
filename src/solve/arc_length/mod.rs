//! Path following through limit points: the equilibrium curve `r(x, lambda) = 0` of a
//! [`StaticProblem`] traced with the load factor `lambda` as an unknown, so the load may
//! decrease past a limit point (snap-through) and grow again on the far branch.
//!
//! The parameters are those of the load path of [`super::solve_static`]: `p(lambda) =
//! (1 - lambda) p_start + lambda p_model` (forces, rest lengths and angles), now with
//! `lambda` free of `[0, 1]`. The reference load is `q = -dr/dlambda` (exactly `f_model -
//! f_start` for a pure load ramp). Each step solves `K du_hat = q` and `K du_bar = -r` with a
//! sparse LU (the tangent is indefinite beyond a limit point) and updates
//! `dx = dlambda du_hat + du_bar` with `dlambda` from the constraint of the [`PathControl`]:
//!
//! * [`PathControl::GeneralizedDisplacement`] (MGDCM; Yang & Shieh 1990, AIAA J. 28;
//!   Leon, Paulino, Pereira, Menezes & Lages 2011, Appl. Mech. Rev. 64, eqs. 30-34; as
//!   MERLIN2 uses): predictor `dlambda_1^k = +- dlambda_1^1 sqrt|GSP|` with the generalized
//!   stiffness parameter `GSP = (du_hat_1^1 . du_hat_1^1) / (du_hat_1^(k-1) . du_hat_1^k)`,
//!   whose sign turns negative past a limit point and flips the load direction (the branch
//!   check); corrector `dlambda_j = -(du_hat_1^(k-1) . du_bar_j) / (du_hat_1^(k-1) .
//!   du_hat_j)`;
//! * [`PathControl::Displacement`] (Batoz & Dhatt 1979): one free DOF `c` moves by a given
//!   increment per step, `dlambda_1 = du_c / du_hat_c`, `dlambda_j = -du_bar_c / du_hat_c`.
//!
//! Adaptive steps: a step that fails to converge is retried at half the size, an easy step
//! (at most `easy_iterations`) lets the next grow by `growth`. The path stops when `lambda`
//! reaches `lambda_end` (the last point is then solved at exactly `lambda_end`), after
//! `max_steps` points, or when the monitored displacement passes `control_limit`.
//!
//! [`follow_branch`] switches at a bifurcation onto the branch along a chosen sign of the
//! critical mode and follows it (`branch.rs`).

mod branch;
mod follow;

pub use branch::{follow_branch, switch_branch, Switched, SWITCH_AMPLITUDE};
pub use follow::follow_path;

use super::equilibrium::SolveError;
use serde::Serialize;
use thiserror::Error;

/// Constraint that fixes the load-factor increment of each step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum PathControl {
    /// Generalized displacement control (MGDCM): `step` is the first load-factor increment
    /// `dlambda_1^1` (later predictors scale with `sqrt|GSP|`).
    GeneralizedDisplacement,
    /// Displacement control of DOF `dof` (`3 node + axis`, free): `step` is its increment per
    /// step, m (its sign is the direction).
    Displacement {
        /// Controlled DOF.
        dof: usize,
    },
}

/// Settings of [`follow_path`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathSettings {
    /// The constraint.
    pub control: PathControl,
    /// First step: load-factor increment (generalized displacement) or displacement of the
    /// controlled DOF, m.
    pub step: f64,
    /// DOF whose displacement is recorded with each point (`3 node + axis`).
    pub monitor: usize,
    /// Stop when `lambda` reaches this value (from below), solving the last point there.
    pub lambda_end: f64,
    /// Stop when the monitored displacement leaves `[-control_limit, control_limit]`, m.
    pub control_limit: f64,
    /// Stop after this many converged points.
    pub max_steps: usize,
    /// Newton iterations per step.
    pub max_iterations: usize,
    /// Converged when `max|r_free| <= relative_tolerance * force_scale + absolute_tolerance
    /// + round-off floor` (as [`super::NewtonSettings`]).
    pub relative_tolerance: f64,
    /// Absolute residual floor, N.
    pub absolute_tolerance: f64,
    /// Smallest step as a fraction of `step` before giving up.
    pub min_step_ratio: f64,
    /// Largest step as a multiple of `step`.
    pub max_step_ratio: f64,
    /// Grow the step by `growth` after a step of at most this many iterations.
    pub easy_iterations: usize,
    /// Growth factor of the step after an easy step.
    pub growth: f64,
    /// A point is stable when `K - singular_ratio max|K_ii| I` is positive definite.
    pub singular_ratio: f64,
}

impl PathSettings {
    /// Generalized displacement control with first increment `step`, monitoring `monitor`,
    /// up to `lambda = 1`; displacements unbounded but by `1e3` m.
    pub fn generalized(step: f64, monitor: usize) -> Self {
        Self {
            control: PathControl::GeneralizedDisplacement,
            step,
            monitor,
            lambda_end: 1.0,
            control_limit: 1e3,
            max_steps: 2000,
            max_iterations: 25,
            relative_tolerance: 1e-9,
            absolute_tolerance: 1e-12,
            min_step_ratio: 1e-6,
            max_step_ratio: 2.0,
            easy_iterations: 4,
            growth: 1.5,
            singular_ratio: 1e-12,
        }
    }

    /// Displacement control of `dof` by `step` m per step (also monitored).
    pub fn displacement(dof: usize, step: f64) -> Self {
        Self {
            control: PathControl::Displacement { dof },
            max_step_ratio: 1.0,
            ..Self::generalized(step, dof)
        }
    }

    /// Checks the ranges; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        use crate::check::{count_in, Range};
        let positive = |name: &str, v: f64| Range::POSITIVE.check(&format!("path.{name}"), v);
        if !(self.step.is_finite() && self.step != 0.0) {
            return Err(format!(
                "path.step = {} must be finite and non-zero",
                crate::check::short(self.step)
            ));
        }
        positive("control_limit", self.control_limit)?;
        Range::positive_up_to(1e-3).check("path.relative_tolerance", self.relative_tolerance)?;
        Range::closed(0.0, 1e-3).check("path.absolute_tolerance", self.absolute_tolerance)?;
        Range::closed(1e-12, 1.0).check("path.min_step_ratio", self.min_step_ratio)?;
        Range::closed(1.0, 1e6).check("path.max_step_ratio", self.max_step_ratio)?;
        Range::closed(1.0, 10.0).check("path.growth", self.growth)?;
        Range::positive_up_to(1e-2).check("path.singular_ratio", self.singular_ratio)?;
        if !self.lambda_end.is_finite() {
            return Err("path.lambda_end must be finite".into());
        }
        count_in("path.max_steps", self.max_steps, 1, 10_000_000)?;
        count_in("path.max_iterations", self.max_iterations, 1, 1000)?;
        Ok(())
    }
}

/// One converged point of the path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathPoint {
    /// Load factor.
    pub lambda: f64,
    /// Displacement of the monitored DOF from the start, m.
    pub displacement: f64,
    /// Newton iterations of the step.
    pub iterations: usize,
    /// The tangent is positive definite (a stable equilibrium).
    pub stable: bool,
    /// Generalized stiffness parameter of the step's predictor (1 at the first step).
    pub gsp: f64,
}

/// Why the path stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PathStop {
    /// `lambda` reached `lambda_end`; the last point is the equilibrium there.
    LambdaEnd,
    /// The monitored displacement passed `control_limit`.
    ControlLimit,
    /// `max_steps` points were computed.
    MaxSteps,
}

/// A traced equilibrium path.
#[derive(Debug, Clone, Serialize)]
pub struct LoadPath {
    /// The points, the start (`lambda = 0`) first.
    pub points: Vec<PathPoint>,
    /// Node positions of every point, flattened.
    pub states: Vec<Vec<f64>>,
    /// Indices of the points after which `lambda` turned back (load limit points).
    pub limit_points: Vec<usize>,
    /// Why the path ended.
    pub stop: PathStop,
}

impl LoadPath {
    /// Column names of [`LoadPath::rows`].
    pub const COLUMNS: [&'static str; 5] =
        ["lambda", "displacement_m", "iterations", "stable", "gsp"];

    /// The load factor at the first limit point, if any.
    pub fn first_limit_lambda(&self) -> Option<f64> {
        self.limit_points.first().map(|&i| self.points[i].lambda)
    }

    /// One row per point, columns [`LoadPath::COLUMNS`] (`stable` as 1 or 0).
    pub fn rows(&self) -> Vec<Vec<f64>> {
        self.points
            .iter()
            .map(|p| {
                vec![p.lambda, p.displacement, p.iterations as f64, f64::from(p.stable), p.gsp]
            })
            .collect()
    }
}

/// Where and why path following failed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathDiagnostics {
    /// Load factor of the last converged point.
    pub lambda: f64,
    /// Monitored displacement there, m.
    pub displacement: f64,
    /// Converged points so far.
    pub points: usize,
    /// Smallest step tried.
    pub step: f64,
    /// Why the last attempt stopped.
    pub reason: String,
    /// `max|r|` per iteration of the last attempt, N.
    pub residuals: Vec<f64>,
}

/// Why the path could not be followed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PathError {
    /// The problem or the solver settings are invalid (or the start is no equilibrium).
    #[error(transparent)]
    Problem(#[from] SolveError),
    /// Path settings out of range.
    #[error("invalid path settings: {0}")]
    Settings(String),
    /// A controlled or monitored DOF is not a free DOF of the model.
    #[error("path.{what}: DOF {dof} (node {}, axis {}) is not a free DOF of the model", .dof / 3, ["x", "y", "z"][.dof % 3])]
    Dof {
        /// `control` or `monitor`.
        what: &'static str,
        /// The DOF.
        dof: usize,
    },
    /// The problem has no load path: start and end parameters are equal.
    #[error("the start and end parameters are equal: there is no load path to follow")]
    NoLoad,
    /// No step converged, down to the smallest step.
    #[error(
        "path following stopped at lambda = {:.6} (displacement {:.6e} m, {} points): {} at step \
         {:.2e}, last residual {:.3e} N",
        .0.lambda, .0.displacement, .0.points, .0.reason, .0.step,
        .0.residuals.last().copied().unwrap_or(f64::NAN)
    )]
    NotConverged(Box<PathDiagnostics>),
    /// An element passed through a degenerate state on every step size.
    #[error("the path crushes the structure at lambda = {lambda:.6}: {what}")]
    Crushed {
        /// Load factor of the last admissible point.
        lambda: f64,
        /// Which element and how.
        what: String,
    },
}

#[cfg(test)]
pub(crate) mod column;
#[cfg(test)]
pub(crate) mod tests;
