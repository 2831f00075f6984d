//! The exact linearization of a converged state: the Cholesky factor of the exact tangent
//! `K_ff` on the free DOFs (not the modified tangents Newton may have stepped with) and the
//! full tangent `K`, whose block `K_cf` couples the prescribed DOFs to the free ones.
//!
//! A state `u` with prescribed values `u_c = b_c` solves `R_f(u; p) = 0`, so
//! `K_ff du_f = -dR_f/dp - K_fc db_c`, and for a functional `J(u)` the adjoint
//! `K_ff lambda = dJ/du_f` gives `dJ/dp = -lambda^T dR_f/dp` and
//! `dJ/db_c = dJ/du_c - (K_cf lambda)_c`.

use super::SensitivityError;
use crate::model::{Assembler, DofMap, Model};
use crate::solve::linear::{Factorization, TangentSolver};

/// Factorized exact tangent of one converged state.
pub struct Linearization {
    free: Assembler,
    solver: TangentSolver,
    full: Assembler,
    full_values: Vec<f64>,
}

impl Linearization {
    /// Linearizes `model` at `x` with the DOFs where `fixed` is true prescribed; `stage`
    /// names the state in errors. The tangent must be positive definite (a stable state).
    pub fn at(
        model: &Model,
        fixed: &[bool],
        x: &[f64],
        stage: &str,
    ) -> Result<Self, SensitivityError> {
        let free = Assembler::new(model, DofMap::from_fixed(fixed));
        let mut values = free.new_values();
        free.hessian(model, x, &mut values)?;
        let mut solver = TangentSolver::new(&free)?;
        if solver.factorize(&free, &values, 0.0)? != Factorization::PositiveDefinite {
            return Err(SensitivityError::Unstable { stage: stage.to_string() });
        }
        let full = Assembler::new(model, DofMap::all_free(model.dof_count()));
        let mut full_values = full.new_values();
        full.hessian(model, x, &mut full_values)?;
        Ok(Self { free, solver, full, full_values })
    }

    /// The DOF map (free and prescribed DOFs).
    pub fn dofs(&self) -> &DofMap {
        self.free.dofs()
    }

    /// `lambda` (full length, zero at prescribed DOFs) with `K_ff lambda_f = rhs_f`.
    pub fn solve(&mut self, rhs: &[f64]) -> Vec<f64> {
        let dofs = self.free.dofs();
        let mut f = dofs.restrict(rhs);
        let solved = self.solver.solve_in_place(&mut f);
        debug_assert!(solved, "factorized in `at`");
        let mut out = vec![0.0; rhs.len()];
        dofs.add_expanded(&mut out, &f, 1.0);
        out
    }

    /// `K v` with the full tangent (all DOFs).
    pub fn multiply(&self, v: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; v.len()];
        self.full.multiply(&self.full_values, v, &mut y);
        y
    }
}
