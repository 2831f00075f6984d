//! Escape from a saddle in the jump of a frictionless contact solve (a weave that snaps
//! under the compression plate), as [`crate::solve`]'s descent does it: where the exact
//! tangent stays indefinite, the contact Newton's steps (modified tangents, then the
//! exact-tangent polish on the active set) creep near a saddle, and a snap at m = 4 took
//! 280 iterations (49 min, docs/robustness.md). The escape moves along `s v`, `v` the lowest
//! eigenvector of the exact tangent, `s` the sign with `s r.v <= 0` (`r = grad - f_c`, the
//! residual with the contact forces of the last step), with trial lengths doubling from
//! `1e-5 x model size` while the merit falls below the Armijo target of the quadratic model
//! `Phi(x) - 1e-4 (t |r.v| + |mu_1| t^2 / 2)`. The mode is that of the tangent with the
//! normals of the pairs in contact stiffened by a penalty (`1e3 max|K_ii|`): the lowest mode
//! of the tangent alone presses into the plate, and the projection onto the obstacles undid
//! it. Each trial is projected onto the obstacles, and no trial may degenerate an element.
//! The lowest merit found is taken. Unlike the plain descent's, the trials are not restored:
//! a restoration that holds the last step's contact forces raised the merit by 2.4e-3 J at
//! the smallest trial on the corner under the plate, where the bare move lowers it as
//! `|mu_1| t^2 / 2` predicts. With friction the merit's dissipation is that of the trial's
//! slips. Not with a tray (its merit terms need the tray pose of a step).

use super::newton::{Attempt, ContactNewton};
use super::pairs::{project, Mode};
use crate::model::model_size;
use crate::solve::bifurcation::lowest_mode;
use crate::solve::degenerate::crossing;
use crate::solve::linear::TangentSolver;
use crate::solve::negative_curvature::along_the_mode;

/// Stiffness of the contact normals in the mode's eigenproblem, times `max|K_ii|`.
const PENALTY: f64 = 1e3;

impl ContactNewton<'_> {
    /// Moves `x` along the exact tangent's direction of negative curvature (`self.exact`
    /// must hold it) to the lowest merit of the doubling trials; `true` if it moved. Leaves
    /// the tangent values, the gradient and the factorization overwritten.
    pub(super) fn escape_saddle(
        &mut self,
        at: &Attempt,
        x: &mut [f64],
        free: &[usize],
        lagged: &[f64],
    ) -> bool {
        if at.tray.is_some() {
            return false;
        }
        // the lowest mode on the tangent space of the pairs in contact: their normals
        // stiffened by a penalty far above the structure's stiffness (an unconstrained mode
        // presses into the plate, and the projection undoes it), and a frictional pair's
        // tangential directions too (its slip costs dissipation to first order)
        let mut held = self.exact.clone();
        let rho = PENALTY * TangentSolver::max_diagonal(&self.asm, &self.exact);
        let touch = self.settings.contact_distance * self.length_scale;
        for ((p, slots), mode) in self.pairs.iter().zip(&self.slots).zip(at.modes) {
            if p.gap(at.obstacles, x, at.lambda) <= touch {
                let rubs = *mode != Mode::Frictionless;
                for (a, row) in slots.iter().enumerate() {
                    for (b, slot) in row.iter().enumerate() {
                        if let Some(k) = *slot {
                            let tangential = if rubs && a == b { 1.0 } else { 0.0 };
                            held[k] += rho * (p.normal[a] * p.normal[b] + tangential);
                        }
                    }
                }
            }
        }
        let Some((mu, v)) = lowest_mode(&self.asm, &held, &mut self.lin) else {
            return false;
        };
        let pose = [0.0; 6];
        let phi0 = match self.merit(at, lagged, x, &pose) {
            Some(p) if mu < 0.0 => p,
            _ => return false,
        };
        let contact: Vec<f64> = free.iter().map(|&d| self.force[d]).collect();
        let rv: f64 =
            free.iter().zip(&v).zip(&contact).map(|((&d, vi), f)| (self.grad[d] - f) * vi).sum();
        let sign = if rv > 0.0 { -1.0 } else { 1.0 };
        let found = along_the_mode(model_size(x), rv, mu, |t, decrease| {
            let mut trial = x.to_vec();
            for (&d, vi) in free.iter().zip(&v) {
                trial[d] += sign * t * vi;
            }
            project(&self.pairs, at.obstacles, &mut trial, at.lambda);
            let phi = self.merit(at, lagged, &trial, &pose)?;
            (phi <= phi0 - decrease && crossing(at.model, x, &trial).is_none())
                .then_some((phi, trial))
        });
        match found {
            Some((_, y)) => {
                x.copy_from_slice(&y);
                true
            }
            None => false,
        }
    }
}
