//! Escape from a saddle of the energy along a direction of negative curvature.
//!
//! Where the exact tangent `K` is indefinite, the descent Newton ([`super::newton`]) steps
//! with a modified, positive-definite tangent `M`. Near a saddle whose gradient `g` is
//! almost orthogonal to the unstable mode `v` (`v^T K v = mu_1 < 0`), that step moves along
//! `v` by `-(g.v)/(v^T M v)` and the gradient along `v` grows only by the factor
//! `1 + |mu_1| / (v^T M v)` per iteration: on the woven corner's snaps past a subcritical
//! bifurcation, `mu_1 = -4e-3 N/m` against `v^T M v` near 0.1 to 1 N/m, so the iterates crept
//! away from the saddle by 1e-7 m per iteration and 400 iterations did not leave it
//! (docs/robustness.md).
//!
//! The escape moves along `s v` itself, `s` the sign with `s g.v <= 0` so that the energy
//! falls at first and second order (Moré & Sorensen 1979, *Math. Programming* 16, "On the
//! use of directions of negative curvature in a modified Newton method"; Nocedal & Wright
//! 2006, *Numerical Optimization*, 3.4 and 4.3). The length `t` doubles from
//! `1e-5 x model size` while the energy keeps falling below the Armijo target of the
//! quadratic model, `Pi(x) - 1e-4 (t |g.v| + |mu_1| t^2 / 2)`; each trial whose own energy
//! misses the target gets the restoration of [`super::newton`] (stiff bars pulled back
//! to length along their current directions: `v` is inextensional only to first order).
//! The lowest state found is taken, and Newton goes on from it.

use super::bifurcation::lowest_mode;
use super::degenerate::crossing;
use super::newton::Newton;
use crate::model::assembly::EnergyParts;
use crate::model::{model_size, Model};

/// First trial length along the mode, times the model size.
const FIRST_LENGTH: f64 = 1e-5;

/// Most doublings of the trial length (to `1e-5 x 2^14`, about 0.16 of the model size).
const DOUBLINGS: usize = 14;

/// Armijo fraction of the quadratic model's decrease.
const ARMIJO: f64 = 1e-4;

/// The search along a mode of negative curvature `mu < 0` with the slope `g.v` there, for a
/// model of size `size`: `trial(t, decrease)` moves the length `t` (`1e-5 size`, doubling at
/// most [`DOUBLINGS`] times) and gives the trial's merit with what to keep, if the merit fell
/// by at least `decrease`, the Armijo fraction of the quadratic model's. The search stops at
/// the first trial after a success that fails or does not lower the merit, and returns the
/// lowest (used by the contact solver's jump too, `src/contact/saddle.rs`).
pub(crate) fn along_the_mode<T>(
    size: f64,
    slope: f64,
    mu: f64,
    mut trial: impl FnMut(f64, f64) -> Option<(f64, T)>,
) -> Option<(f64, T)> {
    let mut best: Option<(f64, T)> = None;
    let mut t = FIRST_LENGTH * size;
    for _ in 0..DOUBLINGS {
        let decrease = ARMIJO * (t * slope.abs() + 0.5 * mu.abs() * t * t);
        match (trial(t, decrease), &best) {
            (Some((m, _)), Some((b, _))) if m >= *b => break,
            (Some(found), _) => best = Some(found),
            (None, Some(_)) => break,
            (None, None) => {}
        }
        t *= 2.0;
    }
    best
}

impl Newton<'_> {
    /// Moves `x` along the tangent's direction of negative curvature to the lowest energy of
    /// the doubling trial lengths; `Some` with the new energy when a trial met its Armijo
    /// target, `None` (`x` unchanged) when the tangent at `x` is positive semi-definite or
    /// no trial lowers the energy. Overwrites the tangent values, the gradient and the
    /// factorization (the caller factorizes again).
    pub(super) fn escape_saddle(
        &mut self,
        model: &Model,
        x: &mut [f64],
        free: &[usize],
        e0: &EnergyParts,
        trial: &mut [f64],
    ) -> Option<EnergyParts> {
        self.asm.hessian(model, x, &mut self.values).ok()?;
        self.asm.gradient(model, x, &mut self.grad).ok()?;
        let (mu, v) = lowest_mode(&self.asm, &self.values, &mut self.lin)?;
        if !(mu < 0.0) {
            return None;
        }
        let gv: f64 = free.iter().zip(&v).map(|(&d, vi)| self.grad[d] * vi).sum();
        let sign = if gv > 0.0 { -1.0 } else { 1.0 };
        let (_, (e, y)) = along_the_mode(model_size(x), gv, mu, |t, decrease| {
            trial.copy_from_slice(x);
            for (&d, vi) in free.iter().zip(&v) {
                trial[d] += sign * t * vi;
            }
            let target = e0.total() - decrease;
            let energy = match self.asm.energy(model, trial) {
                Ok(e) if e.total().is_finite() && e.total() <= target => Some(e),
                _ => self.restoration(model, free, trial, target),
            };
            let e = energy.filter(|_| crossing(model, x, trial).is_none())?;
            Some((e.total(), (e, trial.to_vec())))
        })?;
        x.copy_from_slice(&y);
        self.escapes += 1;
        Some(e)
    }
}
