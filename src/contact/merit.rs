//! The merit of the contact Newton and the decrease a step predicts for it (formulas in
//! [`super::newton`]).

use super::newton::{Attempt, ContactNewton};
use super::pairs::Mode;

impl ContactNewton<'_> {
    /// Merit `Pi(x) + Pi_t(t) + sum_j N_j D_j(slip_j(x))` over the pairs in friction mode.
    pub(super) fn merit(
        &self,
        at: &Attempt,
        lagged: &[f64],
        x: &[f64],
        t: &[f64; 3],
    ) -> Option<f64> {
        let tray = at.tray.map_or(0.0, |(tr, _)| tr.potential(at.lambda, t));
        let e = self.asm.energy(at.model, x).ok()?.total() + tray;
        let d: f64 = self
            .pairs
            .iter()
            .zip(at.modes)
            .zip(lagged)
            .filter(|((_, m), _)| **m == Mode::Friction)
            .map(|((p, _), n)| n * p.dissipation(p.slip(x, at.x_ref)))
            .sum();
        Some(e + d).filter(|v| v.is_finite())
    }

    /// The merit's predicted change along the step `(d, dt)` from `x` (first order in the
    /// potential, the exact change of the dissipation) and the sum of its terms' magnitudes;
    /// `trial` receives `x + d`.
    pub(super) fn predicted(
        &self,
        at: &Attempt,
        lagged: &[f64],
        x: &[f64],
        (d, dt): (&[f64], &[f64; 3]),
        trial: &mut [f64],
    ) -> (f64, f64) {
        let free = self.asm.dofs().free_dofs();
        let mut pred: f64 = free.iter().zip(d).map(|(&k, u)| self.grad[k] * u).sum();
        let mut scale: f64 = free.iter().zip(d).map(|(&k, u)| (self.grad[k] * u).abs()).sum();
        if let Some((tr, _)) = at.tray {
            let g = tr.load_gradient(at.lambda);
            (0..3).for_each(|k| {
                pred += g[k] * dt[k];
                scale += (g[k] * dt[k]).abs();
            });
        }
        trial.copy_from_slice(x);
        for (&k, u) in free.iter().zip(d) {
            trial[k] += u;
        }
        for ((p, m), n) in self.pairs.iter().zip(at.modes).zip(lagged) {
            if *m == Mode::Friction {
                let after = p.dissipation(p.slip(trial, at.x_ref));
                let before = p.dissipation(p.slip(x, at.x_ref));
                pred += n * (after - before);
                scale += n.abs() * (after + before);
            }
        }
        (pred, scale)
    }

    /// Whether the full step `(d, dt)` decreases the merit by the Armijo fraction of its
    /// predicted change (a step of the exact tangent, which need not be a descent direction
    /// away from a stable equilibrium, is only taken when it does).
    pub(super) fn full_step_descends(
        &self,
        at: &Attempt,
        lagged: &[f64],
        x: &[f64],
        t: &[f64; 3],
        (d, dt): (&[f64], &[f64; 3]),
    ) -> bool {
        let mut trial = x.to_vec();
        let (pred, _) = self.predicted(at, lagged, x, (d, dt), &mut trial);
        let after = [t[0] + dt[0], t[1] + dt[1], t[2] + dt[2]];
        match (self.merit(at, lagged, x, t), self.merit(at, lagged, &trial, &after)) {
            (Some(phi0), Some(phi)) => pred < 0.0 && phi <= phi0 + 1e-4 * pred,
            _ => false,
        }
    }
}
