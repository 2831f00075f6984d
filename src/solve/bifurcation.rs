//! Bifurcations of a load ramp.
//!
//! A symmetric structure under a symmetric load (the woven corner with a mirrored SMA pair)
//! may lose stability without a limit point: at a bifurcation the tangent turns indefinite
//! while the load keeps rising, and a path follower stays on the symmetric, now unstable
//! branch (Riks 1979, IJSS 15; Wriggers 2008, *Nonlinear Finite Element Methods*, ch. 7.5).
//! The structure itself buckles sideways onto another branch. [`bifurcation`] names the
//! event with the critical mode `phi` (the tangent's lowest eigenvector at the first
//! unstable state of the path), found by shifted inverse iteration with the sparse
//! Cholesky. [`crate::solve::arc_length::follow_branch`] switches onto the branch along
//! `+phi` or `-phi` (with the load factor free; at fixed load the energy-descent Newton from
//! `x + a phi` stalled on every case of the corner, docs/robustness.md).
//!
//! Inverse iteration: with `tau` the smallest shift of the sequence `10^k 1e-10 max|K_ii|`
//! that makes `K + tau I` positive definite, refined by 10 bisections towards `-mu_1`,
//! `v <- (K + tau I)^-1 v / |.|` converges to the eigenvector of the lowest eigenvalue
//! `mu_1` of `K` at the rate `(mu_1 + tau) / (mu_2 + tau)` per iteration (Golub & Van Loan
//! 2013, 8.2.2), until the Rayleigh quotient settles.

use super::arc_length::LoadPath;
use super::equilibrium::{SolveError, StaticProblem};
use super::linear::{Factorization, TangentSolver};
use super::supports::Supports;
use crate::model::{Assembler, Model, ModelParameters};

/// Most inverse iterations for the critical mode (they stop when the Rayleigh quotient
/// settles to 1e-13 of the largest diagonal entry).
const ITERATIONS: usize = 200;

/// Bisections of the shift between the last indefinite and the first definite one.
const BISECTIONS: usize = 10;

/// The critical mode at a state.
#[derive(Debug, Clone)]
pub struct CriticalMode {
    /// The lowest eigenvector of the supported tangent, unit length, on all DOFs (zero on
    /// the fixed ones).
    pub mode: Vec<f64>,
    /// Its Rayleigh quotient `phi^T K phi`, N/m (negative past the bifurcation).
    pub eigenvalue: f64,
}

/// The lowest eigenvector of the tangent of `model` (parameters as set) at `x` on the DOFs
/// `supports` leaves free; `None` if the tangent cannot be assembled or factorized.
pub fn critical_mode(model: &Model, supports: &Supports, x: &[f64]) -> Option<CriticalMode> {
    let asm = Assembler::new(model, supports.dof_map(model));
    let mut values = asm.new_values();
    asm.hessian(model, x, &mut values).ok()?;
    let mut chol = TangentSolver::new(&asm).ok()?;
    let (eigenvalue, v) = lowest_mode(&asm, &values, &mut chol)?;
    let mut mode = vec![0.0; model.dof_count()];
    for (&d, &vi) in asm.dofs().free_dofs().iter().zip(&v) {
        mode[d] = vi;
    }
    Some(CriticalMode { mode, eigenvalue })
}

/// The lowest eigenpair `(mu_1, v)` of the tangent `values` on the free DOFs of `asm`
/// (`v` of unit length, on the free DOFs), by shifted inverse iteration with `chol` (whose
/// factorization it overwrites); `None` where no shift up to `max|K_ii|` makes the tangent
/// positive definite or a solve fails.
pub(crate) fn lowest_mode(
    asm: &Assembler,
    values: &[f64],
    chol: &mut TangentSolver,
) -> Option<(f64, Vec<f64>)> {
    let dmax = TangentSolver::max_diagonal(asm, values);
    let mut pd = |tau: f64| {
        chol.factorize(asm, values, tau).map(|f| matches!(f, Factorization::PositiveDefinite))
    };
    let mut tau = 1e-10 * dmax;
    while !pd(tau).ok()? {
        tau *= 10.0;
        if tau > dmax {
            return None;
        }
    }
    // bisect the shift towards -mu_1 (the last indefinite shift is tau / 10): the closer,
    // the faster the iteration converges
    let (mut lo, mut hi) = (tau / 10.0, tau);
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        match pd(mid).ok()? {
            true => hi = mid,
            false => lo = mid,
        }
    }
    pd(hi).ok()?.then_some(())?;
    let n = asm.dofs().free_count();
    // a fixed start with components along every mode (not symmetric about any plane)
    let mut v: Vec<f64> = (0..n).map(|i| (1.0 + 0.618_034 * i as f64).sin()).collect();
    let mut last = f64::INFINITY;
    for _ in 0..ITERATIONS {
        normalize(&mut v);
        if !chol.solve_in_place(&mut v) {
            return None;
        }
        normalize(&mut v);
        let mu = rayleigh(asm, values, &v);
        if (mu - last).abs() <= 1e-13 * dmax {
            break;
        }
        last = mu;
    }
    normalize(&mut v);
    let eigenvalue = rayleigh(asm, values, &v);
    (eigenvalue.is_finite() && v.iter().all(|a| a.is_finite())).then_some((eigenvalue, v))
}

/// The bifurcation of `path` (a path of `problem`): its first unstable point, if no limit
/// point comes before it, as [`SolveError::Bifurcation`] with the critical eigenvalue and
/// the state there (load factor on the path's scale; the bifurcation lies between the last
/// stable point and it, or before the path's start when that is unstable already); `None`
/// when every point is stable.
pub fn bifurcation(problem: &StaticProblem, path: &LoadPath) -> Option<SolveError> {
    let (i, critical) = first_unstable(problem, path)?;
    let (lambda, x) = (path.points[i].lambda, &path.states[i]);
    Some(SolveError::Bifurcation {
        lambda,
        eigenvalue: critical.eigenvalue,
        positions: x.clone(),
        switch: None,
    })
}

/// The index of the first unstable point of `path`, if no limit point comes before it, and
/// the critical mode there ([`CriticalMode::oriented`]).
pub fn first_unstable(problem: &StaticProblem, path: &LoadPath) -> Option<(usize, CriticalMode)> {
    let i = path.points.iter().position(|p| !p.stable)?;
    if path.limit_points.iter().any(|&l| l < i) {
        return None;
    }
    let mut at = problem.model.clone();
    let lambda = path.points[i].lambda;
    at.set_parameters(&ModelParameters::lerp(&problem.start, &problem.model.parameters(), lambda));
    let critical = critical_mode(&at, problem.supports, &path.states[i])?;
    Some((i, critical.oriented()))
}

impl CriticalMode {
    /// The mode signed so that its largest component (the first of equal ones) is positive:
    /// the convention that names the branches `+phi` and `-phi`.
    pub fn oriented(mut self) -> Self {
        let largest =
            self.mode.iter().copied().fold(0.0_f64, |m, v| if v.abs() > m.abs() { v } else { m });
        if largest < 0.0 {
            self.mode.iter_mut().for_each(|v| *v = -*v);
        }
        self
    }
}

fn normalize(v: &mut [f64]) {
    let n = v.iter().map(|a| a * a).sum::<f64>().sqrt();
    if n > 0.0 {
        v.iter_mut().for_each(|a| *a /= n);
    }
}

/// `v^T K v` with `K` the assembler's Hessian `values` on the free DOFs.
fn rayleigh(asm: &Assembler, values: &[f64], v: &[f64]) -> f64 {
    let mut kv = vec![0.0; v.len()];
    asm.multiply(values, v, &mut kv);
    kv.iter().zip(v).map(|(a, b)| a * b).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Side;
    use nalgebra::Vector3;

    #[test]
    fn critical_mode_is_the_lowest_eigenpair_of_an_indefinite_tangent() {
        // the von Mises truss (arc_length tests) with its apex free in x, y and z and held
        // in a general position between the limit points, where both bars are compressed:
        // the tangent is indefinite (no load is needed: the state is not an equilibrium)
        let (mut m, _) = crate::solve::arc_length::tests::truss(0.0);
        m.nodes[2] = Vector3::new(0.05, 0.02, 0.1);
        m.bars[1].stiffness *= 1.7;
        let x: Vec<f64> = m.nodes.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        let supports = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]);
        let critical = critical_mode(&m, &supports, &x).unwrap();
        let asm = Assembler::new(&m, supports.dof_map(&m));
        let mut values = asm.new_values();
        asm.hessian(&m, &x, &mut values).unwrap();
        let evd = asm.dense(&values).self_adjoint_eigen(Side::Lower).unwrap();
        let lowest = evd.S().column_vector()[0];
        assert!(lowest < 0.0, "{lowest}");
        assert!((critical.eigenvalue - lowest).abs() <= 1e-9 * lowest.abs(), "{critical:?}");
        let u = evd.U().col(0);
        let free = asm.dofs().free_dofs();
        let overlap: f64 = free.iter().enumerate().map(|(k, &d)| critical.mode[d] * u[k]).sum();
        assert!((overlap.abs() - 1.0).abs() <= 1e-9, "{overlap}");
    }
}
