//! The merit of the contact Newton and the decrease a step predicts for it (formulas in
//! [`super::newton`]).

use super::newton::{Attempt, ContactNewton};
use super::pairs::Mode;
use super::tray::Pose;

/// Halvings of an exact-tangent step tried before the modified tangent's step is taken
/// ([`ContactNewton::descent_fraction`]).
const EXACT_HALVINGS: i32 = 4;

impl ContactNewton<'_> {
    /// Merit `Pi(x) + Pi_t(t) + sum_j N_j D_j(slip_j(x))` over the pairs in friction mode
    /// (the tray pairs' included).
    pub(super) fn merit(&self, at: &Attempt, lagged: &[f64], x: &[f64], t: &Pose) -> Option<f64> {
        let tray = at.tray.map_or(0.0, |(tr, t0)| {
            tr.potential(at.lambda, t) + self.tray_dissipation(at, lagged, x, t, &t0)
        });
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

    /// The tray pairs' dissipation `sum_k N_k mu |s_k|` (zero unless they are in friction
    /// mode).
    fn tray_dissipation(&self, at: &Attempt, lag: &[f64], x: &[f64], t: &Pose, t0: &Pose) -> f64 {
        let np = self.pairs.len();
        match at.tray {
            Some((tr, _)) if at.modes.get(np) == Some(&Mode::Friction) => {
                tr.dissipation(&lag[np..], x, at.x_ref, t, t0)
            }
            _ => 0.0,
        }
    }

    /// The merit's predicted change along the step `(d, dt)` from `(x, t)` (first order in
    /// the potential, the exact change of the dissipation) and the sum of its terms'
    /// magnitudes; `trial` receives `x + d`.
    pub(super) fn predicted(
        &self,
        at: &Attempt,
        lagged: &[f64],
        (x, t): (&[f64], &Pose),
        (d, dt): (&[f64], &Pose),
        trial: &mut [f64],
    ) -> (f64, f64) {
        let free = self.asm.dofs().free_dofs();
        let mut pred: f64 = free.iter().zip(d).map(|(&k, u)| self.grad[k] * u).sum();
        let mut scale: f64 = free.iter().zip(d).map(|(&k, u)| (self.grad[k] * u).abs()).sum();
        if let Some((tr, _)) = at.tray {
            let g = tr.load_gradient(at.lambda);
            (0..6).for_each(|k| {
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
        if let Some((_, t0)) = at.tray {
            let full: Pose = std::array::from_fn(|k| t[k] + dt[k]);
            let after = self.tray_dissipation(at, lagged, trial, &full, &t0);
            let before = self.tray_dissipation(at, lagged, x, t, &t0);
            pred += after - before;
            scale += after + before;
        }
        (pred, scale)
    }

    /// The largest of `1, 1/2, .., 2^-EXACT_HALVINGS` at which the step `(d, dt)` decreases
    /// the merit by the Armijo fraction of its predicted change, `None` if none does or
    /// the step does not descend to first order (a step of the exact tangent, which need
    /// not be a descent direction away from a stable equilibrium, is only taken when it
    /// does). Near a snap the exact step along a soft mode overshoots (its quadratic model
    /// is poor over millimetres) where a fraction of it still descends far more than the
    /// modified tangent's step: damped Newton, not a linearly convergent modified one.
    pub(super) fn descent_fraction(
        &self,
        at: &Attempt,
        lagged: &[f64],
        (x, t): (&[f64], &Pose),
        (d, dt): (&[f64], &Pose),
    ) -> Option<f64> {
        let mut trial = x.to_vec();
        let (pred, _) = self.predicted(at, lagged, (x, t), (d, dt), &mut trial);
        let phi0 = self.merit(at, lagged, x, t)?;
        if !(pred < 0.0) {
            return None;
        }
        let free = self.asm.dofs().free_dofs();
        (0..=EXACT_HALVINGS).map(|k| 0.5_f64.powi(k)).find(|&alpha| {
            trial.copy_from_slice(x);
            for (&k, u) in free.iter().zip(d) {
                trial[k] += alpha * u;
            }
            let after: Pose = std::array::from_fn(|k| t[k] + alpha * dt[k]);
            self.merit(at, lagged, &trial, &after)
                .is_some_and(|phi| phi <= phi0 + 1e-4 * alpha * pred)
        })
    }
}
