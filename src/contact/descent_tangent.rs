//! The positive-definite tangent of a contact Newton step: the exact one, else
//! tension-only, else convex, each with a relative regularization of `1e-12 max|K_ii|` that
//! admits the rigid motions the contacts hold; else the convex one shifted by `tau I`, as
//! [`crate::solve::newton`] does.

use super::newton::ContactNewton;
use crate::model::{Model, TangentKind};
use crate::solve::linear::{Factorization, TangentSolver};

impl ContactNewton<'_> {
    /// Leaves a positive-definite tangent in `values`; returns the diagonal shift to add and
    /// whether the tangent is a modified one.
    pub(super) fn descent_tangent(
        &mut self,
        model: &Model,
        x: &[f64],
    ) -> Result<(f64, bool), String> {
        let dmax = TangentSolver::max_diagonal(&self.asm, &self.values).max(f64::MIN_POSITIVE);
        let reg = 1e-12 * dmax;
        for kind in [TangentKind::Exact, TangentKind::TensionOnly, TangentKind::Convex] {
            if kind == TangentKind::TensionOnly {
                self.exact.copy_from_slice(&self.values);
            }
            if kind != TangentKind::Exact {
                self.asm
                    .modified_hessian(model, x, kind, &mut self.values)
                    .map_err(|e| e.to_string())?;
            }
            if self.positive(reg)? {
                return Ok((reg, kind != TangentKind::Exact));
            }
        }
        let mut rel = 1e-10;
        while rel <= 1e4 {
            if self.positive(rel * dmax)? {
                return Ok((rel * dmax, true));
            }
            rel *= 10.0;
        }
        Err("no positive-definite shift of the tangent found".into())
    }

    fn positive(&mut self, shift: f64) -> Result<bool, String> {
        match self.lin.factorize(&self.asm, &self.values, shift) {
            Ok(Factorization::PositiveDefinite) => Ok(true),
            Ok(Factorization::NotPositiveDefinite { .. }) => Ok(false),
            Err(e) => Err(e.to_string()),
        }
    }
}
