//! Derivative-free baseline: argmin's Nelder-Mead simplex method on an l1-penalized
//! objective, for the benchmark against SQP and enumeration.
//!
//! Nelder & Mead (1965), "A simplex method for function minimization", Comput. J. 7. The
//! minimized function at a point `x` (clamped into the bounds) is
//!
//! ```text
//! phi(x) = -F(x) + penalty (sum_i max(0, -c_i) + sum_j max(0, -margin_j) + ||x - clamp(x)||_1 / w)
//! ```
//!
//! and `failure_cost` where the evaluation fails. Only values are used
//! ([`SmoothProblem::evaluate_values`]); evaluations and solves are counted.

use std::cell::Cell;

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use serde::{Deserialize, Serialize};

use super::problem::{SmoothProblem, Values};
use super::scaling::Scaling;

/// Settings of the Nelder-Mead baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NelderMeadSettings {
    /// Maximum number of simplex iterations. Default 2000.
    pub max_iterations: u64,
    /// Initial simplex edge as a fraction of each variable's box width (1 when unbounded).
    /// Default 0.1.
    pub initial_step: f64,
    /// Stop when the standard deviation of the simplex costs is below this. Default 1e-12.
    pub sd_tolerance: f64,
    /// Penalty weight on the constraint violation. Default 1e3.
    pub penalty: f64,
    /// Cost assigned to a failed evaluation. Default 1e30.
    pub failure_cost: f64,
    /// Feasibility tolerance on the worst violation of the result. Default 1e-8.
    pub feasibility_tolerance: f64,
}

impl Default for NelderMeadSettings {
    fn default() -> Self {
        Self {
            max_iterations: 2000,
            initial_step: 0.1,
            sd_tolerance: 1e-12,
            penalty: 1e3,
            failure_cost: 1e30,
            feasibility_tolerance: 1e-8,
        }
    }
}

/// Why the baseline could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NelderMeadError {
    /// A setting out of range.
    #[error("{name} must be positive and finite, got {value}")]
    Setting {
        /// The field.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The start or the bounds have the wrong length.
    #[error("{what} has {got} entries, expected {expected}")]
    Dimension {
        /// Which vector.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of variables.
        expected: usize,
    },
    /// The problem has no variables.
    #[error("the problem has no variables")]
    NoVariables,
    /// argmin reported an error.
    #[error("Nelder-Mead failed: {0}")]
    Argmin(String),
}

impl NelderMeadSettings {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), NelderMeadError> {
        for (name, value) in [
            ("initial_step", self.initial_step),
            ("sd_tolerance", self.sd_tolerance),
            ("penalty", self.penalty),
            ("failure_cost", self.failure_cost),
            ("feasibility_tolerance", self.feasibility_tolerance),
            ("max_iterations", self.max_iterations as f64),
        ] {
            if !(value > 0.0) || !value.is_finite() {
                return Err(NelderMeadError::Setting { name, value });
            }
        }
        Ok(())
    }
}

/// Result of the baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NelderMeadResult {
    /// Best point found (inside the bounds).
    pub x: Vec<f64>,
    /// Its objective `F` (maximized), NaN if it could not be evaluated.
    pub objective: f64,
    /// Its worst constraint violation.
    pub worst_violation: f64,
    /// Whether it is feasible.
    pub feasible: bool,
    /// Simplex iterations.
    pub iterations: u64,
    /// Problem evaluations (including failed ones).
    pub evaluations: usize,
    /// Equilibrium solves spent.
    pub solves: usize,
    /// argmin's termination reason.
    pub termination: String,
}

struct Penalized<'a, P: ?Sized> {
    problem: &'a P,
    scaling: &'a Scaling,
    settings: &'a NelderMeadSettings,
    evaluations: &'a Cell<usize>,
    solves: &'a Cell<usize>,
}

impl<P: SmoothProblem + ?Sized> Penalized<'_, P> {
    fn values(&self, x: &[f64]) -> Option<Values> {
        self.evaluations.set(self.evaluations.get() + 1);
        match self.problem.evaluate_values(x) {
            Ok(v) => {
                self.solves.set(self.solves.get() + v.solves);
                Some(v).filter(|v| v.objective.is_finite() && v.violation().is_finite())
            }
            Err(f) => {
                self.solves.set(self.solves.get() + f.solves);
                None
            }
        }
    }
}

impl<P: SmoothProblem + ?Sized> CostFunction for Penalized<'_, P> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, ArgminError> {
        let inside = self.scaling.clamp(x);
        let outside: f64 =
            (0..x.len()).map(|k| (x[k] - inside[k]).abs() / self.scaling.width[k]).sum();
        let cost = match self.values(&inside) {
            Some(v) => -v.objective + self.settings.penalty * (v.violation() + outside),
            None => self.settings.failure_cost,
        };
        Ok(cost)
    }
}

/// Runs Nelder-Mead from `x0` on the penalized objective of `problem`.
pub fn nelder_mead<P: SmoothProblem + ?Sized>(
    problem: &P,
    x0: &[f64],
    settings: &NelderMeadSettings,
) -> Result<NelderMeadResult, NelderMeadError> {
    settings.validate()?;
    let n = problem.num_variables();
    if n == 0 {
        return Err(NelderMeadError::NoVariables);
    }
    let (lower, upper) = (problem.lower_bounds(), problem.upper_bounds());
    for (what, got) in
        [("x0", x0.len()), ("lower_bounds", lower.len()), ("upper_bounds", upper.len())]
    {
        if got != n {
            return Err(NelderMeadError::Dimension { what, got, expected: n });
        }
    }
    let scaling = Scaling::new(lower, upper);
    let (evaluations, solves) = (Cell::new(0), Cell::new(0));
    let make = || Penalized {
        problem,
        scaling: &scaling,
        settings,
        evaluations: &evaluations,
        solves: &solves,
    };
    let cost = make();
    let start = scaling.clamp(x0);
    let mut simplex = vec![start.clone()];
    for k in 0..n {
        let mut vertex = start.clone();
        let h = settings.initial_step * scaling.width[k];
        vertex[k] += if vertex[k] + h <= scaling.upper[k] { h } else { -h };
        simplex.push(vertex);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(settings.sd_tolerance)
        .map_err(|e| NelderMeadError::Argmin(e.to_string()))?;
    let result = Executor::new(cost, solver)
        .configure(|state| state.max_iters(settings.max_iterations))
        .run()
        .map_err(|e| NelderMeadError::Argmin(e.to_string()))?;
    let state = result.state();
    let best = state.get_best_param().cloned().unwrap_or(start);
    let termination =
        state.get_termination_reason().map_or("unknown".to_string(), |r| r.text().to_string());
    let iterations = state.get_iter();
    let x = scaling.clamp(&best);
    let values = make().values(&x);
    let (objective, worst) =
        values.map_or((f64::NAN, f64::NAN), |v| (v.objective, v.worst_violation()));
    Ok(NelderMeadResult {
        x,
        objective,
        worst_violation: worst,
        feasible: worst <= settings.feasibility_tolerance,
        iterations,
        evaluations: evaluations.get(),
        solves: solves.get(),
        termination,
    })
}
