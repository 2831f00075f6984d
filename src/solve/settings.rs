//! Newton settings: every knob that trades speed for accuracy, with its default.

use serde::{Deserialize, Serialize};

/// Settings of the incremental Newton-Raphson solver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NewtonSettings {
    /// Converged when `max|r_free| <= relative_tolerance * force_scale + absolute_tolerance`,
    /// where `force_scale` is the larger of the largest external force and the largest
    /// element force component; the round-off floor `8 eps max|x| max_e k_e` is added
    /// (stiff bars set a residual floor: DESIGN.md section 3b).
    pub relative_tolerance: f64,
    /// Relative tolerance of the intermediate increments (lambda < 1): they only need to
    /// stay on the equilibrium path, the last increment converges to `relative_tolerance`.
    pub path_tolerance: f64,
    /// Absolute residual floor, N.
    pub absolute_tolerance: f64,
    /// Newton iterations allowed per increment.
    pub max_iterations: usize,
    /// Number of equal increments the ramp starts with (the first step is `1/increments`).
    pub increments: usize,
    /// Smallest load-step fraction before giving up.
    pub min_step: f64,
    /// Largest load-step fraction.
    pub max_step: f64,
    /// Grow the step by `growth` after an increment that took at most this many iterations.
    pub easy_iterations: usize,
    /// Step growth factor after easy increments (the step halves after a failure).
    pub growth: f64,
    /// Chord corrections (reusing the last factorization) after each Newton step, kept
    /// while they lower the energy; 0 disables them.
    pub chord_steps: usize,
    /// Backtracking line search on the energy (Armijo) with at most this many halvings.
    pub max_backtracks: usize,
    /// Reject equilibria whose tangent has an eigenvalue below
    /// `singular_ratio * max|K_ii|` (mechanisms, missing supports, unstable states).
    pub singular_ratio: f64,
    /// Check the tangent at every converged increment (`false`: only at the end).
    pub check_every_increment: bool,
    /// Continuation in the bar stiffness, `0 < s <= 1`: follow the ramp with every bar's
    /// stiffness times `s` first, then solve the true model from that shape (falls back to
    /// the plain ramp if either stage fails). 1 disables it. For paths that start from a
    /// flat, stress-free sheet (form-finding: `0.01`, docs/performance.md).
    pub bar_softening: f64,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        Self {
            relative_tolerance: 1e-9,
            path_tolerance: 1e-7,
            absolute_tolerance: 1e-12,
            max_iterations: 40,
            increments: 1,
            min_step: 1e-5,
            max_step: 1.0,
            easy_iterations: 5,
            growth: 1.5,
            max_backtracks: 40,
            chord_steps: 3,
            singular_ratio: 1e-12,
            check_every_increment: false,
            bar_softening: 1.0,
        }
    }
}

impl NewtonSettings {
    /// Checks ranges; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |v: f64, name: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("newton.{name} = {v} must be a positive number"))
            }
        };
        pos(self.relative_tolerance, "relative_tolerance")?;
        pos(self.path_tolerance, "path_tolerance")?;
        if !(self.absolute_tolerance.is_finite() && self.absolute_tolerance >= 0.0) {
            return Err(format!(
                "newton.absolute_tolerance = {} must be zero or positive",
                self.absolute_tolerance
            ));
        }
        pos(self.min_step, "min_step")?;
        pos(self.max_step, "max_step")?;
        pos(self.singular_ratio, "singular_ratio")?;
        if !(self.bar_softening > 0.0 && self.bar_softening <= 1.0) {
            return Err(format!(
                "newton.bar_softening = {} must satisfy 0 < bar_softening <= 1",
                self.bar_softening
            ));
        }
        if self.max_step > 1.0 || self.min_step > self.max_step {
            return Err(format!(
                "newton.min_step = {} and max_step = {} must satisfy 0 < min_step <= max_step <= 1",
                self.min_step, self.max_step
            ));
        }
        if !(self.growth.is_finite() && self.growth >= 1.0) {
            return Err(format!("newton.growth = {} must be at least 1", self.growth));
        }
        if self.max_iterations == 0 || self.increments == 0 {
            return Err("newton.max_iterations and newton.increments must be at least 1".into());
        }
        Ok(())
    }
}
