//! Branch switching at a bifurcation: onto the branch that leaves along a chosen sign of the
//! critical mode, then path following along it.
//!
//! At a symmetric bifurcation the tangent `K` is singular with the critical mode `phi` as
//! its null vector, and the path follower stays on the fundamental (symmetric) branch past
//! it. The switch solves the bordered system of the equilibrium and a mode-amplitude
//! constraint (Wriggers 2008, *Nonlinear Finite Element Methods*, ch. 7.5.2; Riks 1979,
//! IJSS 15), with `lambda` free:
//!
//! ```text
//! r(y, l) = 0,      phi . (y - x_b) = xi
//! ```
//!
//! from the predictor `y = x_b + xi phi`, `l = lambda_b` (`(x_b, lambda_b)` a point of the
//! fundamental branch next to the bifurcation). Each Newton iteration solves `K du_hat = q`,
//! `K du_bar = -r` as the follower does and takes `dl = (xi - phi . (y - x_b) - phi .
//! du_bar) / (phi . du_hat)`, `dy = dl du_hat + du_bar`, which meets the (linear) constraint
//! exactly: the fundamental branch, whose amplitude along the antisymmetric `phi` stays
//! zero, cannot be the answer for `xi != 0`. Where the buckled branch is nearly neutral
//! the state moves far for a tiny change of the forces, which is what stalled the earlier
//! switch at fixed load (the energy-descent Newton from `x_b + xi phi`); with `lambda` free
//! the constrained system stays regular. The path then goes on from the switched point in
//! the direction in which the amplitude grows (away from the bifurcation).

use super::follow::{dot, Failure, Tracer};
use super::{LoadPath, PathError, PathSettings};
use crate::model::{model_size, ModelParameters};
use crate::solve::bifurcation::critical_mode;
use crate::solve::equilibrium::StaticProblem;
use crate::solve::path::validate_problem;

/// A switch onto a branch: the switched equilibrium and the path from it.
#[derive(Debug, Clone)]
pub struct Switched {
    /// Load factor of the switched state.
    pub lambda: f64,
    /// The switched state (the first point of `path`).
    pub state: Vec<f64>,
    /// Whether it is stable (a supercritical branch; unstable: the structure snaps there).
    pub stable: bool,
    /// The branch followed from it.
    pub path: Result<LoadPath, PathError>,
}

/// The switch onto the equilibrium path of `problem` that leaves the bifurcation next to the point
/// `(x, lambda)` of the fundamental branch along `amplitude * mode` (`mode` on all DOFs, as
/// [`crate::solve::bifurcation::critical_mode`] gives it; the sign of `amplitude` chooses
/// the branch, its size, m, how far from `x` the first point lies along the unit mode), and
/// that path (its first point is the switched state), followed as [`super::follow_path`]
/// follows (displacements from `problem.x0`), first in the direction in which the mode's
/// amplitude grows.
pub fn follow_branch(
    problem: &StaticProblem,
    settings: &PathSettings,
    x: &[f64],
    lambda: f64,
    mode: &[f64],
    amplitude: f64,
) -> Result<Switched, PathError> {
    validate_problem(problem)?;
    settings.validate().map_err(PathError::Settings)?;
    let n = problem.model.dof_count();
    if x.len() != n || mode.len() != n {
        return Err(PathError::Settings(format!(
            "branch switch: the state has {} and the mode {} entries, the model {n} DOFs",
            x.len(),
            mode.len()
        )));
    }
    if !(amplitude.is_finite() && amplitude != 0.0) {
        return Err(PathError::Settings(format!(
            "branch switch: the amplitude {amplitude} must be finite and non-zero"
        )));
    }
    let mut t = Tracer::new(problem, settings)?;
    let phi: Vec<f64> = t.free.iter().map(|&d| mode[d]).collect();
    let norm = dot(&phi, &phi).sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(PathError::Settings(
            "branch switch: the mode has no finite component on the free DOFs".into(),
        ));
    }
    let phi: Vec<f64> = phi.iter().map(|p| p / norm).collect();
    let (y, l, iterations, grows) = t.switch(x, lambda, &phi, amplitude).map_err(|f| {
        t.failure(f, lambda, x[settings.monitor] - problem.x0[settings.monitor], 0, amplitude)
    })?;
    // the first load increment takes the sign that makes the amplitude grow
    let direction = if grows * amplitude >= 0.0 { 1.0 } else { -1.0 };
    let stable = t.stable(&y, l);
    let path = t.trace(y.clone(), l, iterations, direction);
    Ok(Switched { lambda: l, state: y, stable, path })
}

/// Bisections of the load factor between the last stable and the first unstable state of
/// the fundamental branch (the bracket shrinks to `2^-BISECTIONS` of its width).
const BISECTIONS: usize = 24;

/// Tries of a step back along the fundamental branch (from `BACK_STEP`, doubled after a
/// converged state, halved after a failed one) to find a stable state where the path starts
/// unstable already.
const BACK_STEPS: usize = 30;
const BACK_STEP: f64 = 0.02;

/// The switch's first point lies this fraction of the model size along the mode.
pub const SWITCH_AMPLITUDE: f64 = 1e-3;

/// The branch of `path` (a path of `problem` on the fundamental, symmetric branch) that
/// leaves its bifurcation along `sign` x the critical mode, followed to `lambda_end`: the
/// bifurcation is bracketed between the last stable and the first unstable point (stepping
/// back along the fundamental branch, at most to `lambda_start`, where the path starts
/// unstable), located by bisection
/// of `lambda` (Newton at fixed `lambda` on the fundamental branch and the stability check),
/// and the switch ([`follow_branch`]) starts at the first unstable state of the bracket,
/// with its critical mode ([`crate::solve::bifurcation::CriticalMode::oriented`], so
/// `sign = +1` follows the branch along the mode's largest component) and
/// `SWITCH_AMPLITUDE` x the model size. `None` where the path has no unstable point before
/// a limit point.
pub fn switch_branch(
    problem: &StaticProblem,
    settings: &PathSettings,
    path: &LoadPath,
    sign: f64,
    lambda_start: f64,
) -> Option<Result<Switched, PathError>> {
    let i = path.points.iter().position(|p| !p.stable)?;
    if path.limit_points.iter().any(|&l| l < i) {
        return None;
    }
    let unstable = (path.states[i].clone(), path.points[i].lambda);
    let mut t = match Tracer::new(problem, settings) {
        Ok(t) => t,
        Err(e) => return Some(Err(e)),
    };
    let stable = match i {
        0 => match t.stable_before(&unstable.0, unstable.1, lambda_start) {
            Some(s) => Some(s),
            None => {
                let reason = format!(
                    "the fundamental branch is unstable back to the start of the ramp (lambda = \
                     {lambda_start:.6}): no bifurcation on it to switch at"
                );
                return Some(Err(t.failure(Failure::new(reason, &[]), unstable.1, 0.0, 0, 0.0)));
            }
        },
        _ => Some((path.states[i - 1].clone(), path.points[i - 1].lambda)),
    };
    let (x, lambda) = match stable {
        Some(s) => t.bisect(s, unstable),
        None => unstable,
    };
    let mut at = problem.model.clone();
    at.set_parameters(&ModelParameters::lerp(&problem.start, &problem.model.parameters(), lambda));
    let Some(critical) = critical_mode(&at, problem.supports, &x) else {
        let reason = "the critical mode at the bifurcation could not be computed";
        return Some(Err(t.failure(Failure::new(reason, &[]), lambda, 0.0, 0, 0.0)));
    };
    let amplitude = sign * SWITCH_AMPLITUDE * model_size(&x);
    Some(follow_branch(problem, settings, &x, lambda, &critical.oriented().mode, amplitude))
}

impl Tracer<'_> {
    /// A stable state of the fundamental branch before the unstable `(x, lambda)`: Newton at
    /// fixed load factors stepping back from `lambda` to at most `start`, each from the last,
    /// the step doubling after a converged state and halving after a failed one
    /// (`BACK_STEPS` tries).
    fn stable_before(&mut self, x: &[f64], lambda: f64, start: f64) -> Option<(Vec<f64>, f64)> {
        let (mut y, mut l) = (x.to_vec(), lambda);
        let mut step = BACK_STEP;
        for _ in 0..BACK_STEPS {
            let next = (l - step).max(start);
            let mut z = y.clone();
            if self.correct_fixed(&mut z, next).is_err() {
                step *= 0.5;
                continue;
            }
            (y, l) = (z, next);
            if self.stable(&y, l) {
                return Some((y, l));
            }
            if l <= start {
                return None;
            }
            step *= 2.0;
        }
        None
    }

    /// The first unstable state of the bracket `[stable, unstable]` of the fundamental
    /// branch after `BISECTIONS` halvings (a state that does not converge ends them).
    fn bisect(&mut self, stable: (Vec<f64>, f64), unstable: (Vec<f64>, f64)) -> (Vec<f64>, f64) {
        let (mut lo, mut hi) = (stable, unstable);
        for _ in 0..BISECTIONS {
            let l = 0.5 * (lo.1 + hi.1);
            let mut y: Vec<f64> = lo.0.iter().zip(&hi.0).map(|(a, b)| 0.5 * (a + b)).collect();
            if self.correct_fixed(&mut y, l).is_err() {
                break;
            }
            if self.stable(&y, l) {
                lo = (y, l);
            } else {
                hi = (y, l);
            }
        }
        hi
    }

    /// Newton on `r(y, l) = 0`, `phi . (y - x) = xi` from `(x + xi phi, lambda)`; the
    /// state, its load factor, the iterations and `phi . du_hat` there (the amplitude's rate
    /// per unit load factor along the branch).
    fn switch(
        &mut self,
        x: &[f64],
        lambda: f64,
        phi: &[f64],
        xi: f64,
    ) -> Result<(Vec<f64>, f64, usize, f64), Failure> {
        let mut y = x.to_vec();
        self.add(&mut y, xi, phi, &vec![0.0; phi.len()]);
        let mut l = lambda;
        let mut residuals = Vec::new();
        let amplitude = |t: &Self, y: &[f64]| -> f64 {
            t.free.iter().zip(phi).map(|(&d, p)| p * (y[d] - x[d])).sum()
        };
        for it in 0..=self.settings.max_iterations {
            let (r, res, tol) = self.residual(&y, l).map_err(|e| Failure::new(e, &residuals))?;
            residuals.push(res);
            if !res.is_finite() {
                return Err(Failure::new("the residual is not finite", &residuals));
            }
            let q = self.reference_load(&y, l).map_err(|e| Failure::new(e, &residuals))?;
            let (hat, bar) = self.solve_pair(&q, &r).map_err(|e| Failure::new(e, &residuals))?;
            if res <= tol {
                return Ok((y, l, it, dot(phi, &hat)));
            }
            let gap = xi - amplitude(self, &y);
            let dl = (gap - dot(phi, &bar)) / dot(phi, &hat);
            if !dl.is_finite() {
                return Err(Failure::new(
                    "the switch's load increment is not finite (the mode is orthogonal to the \
                     tangent displacement)",
                    &residuals,
                ));
            }
            self.add(&mut y, dl, &hat, &bar);
            l += dl;
        }
        let n = self.settings.max_iterations;
        Err(Failure::new(
            format!("the branch switch did not converge in {n} iterations"),
            &residuals,
        ))
    }
}

#[cfg(test)]
#[path = "branch_tests.rs"]
mod tests;
