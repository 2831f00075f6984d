//! The lowest eigenpairs of the supported tangent of a large model: shift-invert block
//! subspace iteration with Rayleigh-Ritz (Bathe, *Finite Element Procedures*, 1996, sec. 11.6)
//! on the sparse Cholesky factor of `K - sigma I` ([`TangentSolver`]):
//!
//! ```text
//! Y = (K - sigma I)^-1 X,  Y orthonormal,  Y^T K Y = Q Theta Q^T,  X = Y Q
//! ```
//!
//! converged when `|K x_i - theta_i x_i| <= tolerance max|K_ii|` for the wanted pairs. The
//! shift starts at `-1e-8 max|K_ii|` and is lowered tenfold while `K - sigma I` is not positive
//! definite (a tangent past a limit point has a negative margin); the Ritz values are those of
//! `K` itself. Each pair converges at the rate `(lambda_i - sigma)/(lambda_{b+1} - sigma)` per
//! iteration, `b` the block size (wanted + guard vectors).

use super::{symmetric_eigen, DerivativeError};
use crate::model::{Assembler, DofMap, Model};
use crate::solve::linear::{Factorization, TangentSolver};
use faer::Mat;

/// Settings of [`lowest_eigenpairs`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowestSettings {
    /// Wanted eigenpairs (the lowest ones).
    pub count: usize,
    /// Extra vectors in the block (speed up convergence of the wanted ones).
    pub guard: usize,
    /// Residual tolerance relative to `max|K_ii|`.
    pub tolerance: f64,
    /// Iterations allowed.
    pub max_iterations: usize,
}

impl Default for LowestSettings {
    fn default() -> Self {
        Self { count: 2, guard: 6, tolerance: 1e-10, max_iterations: 1000 }
    }
}

/// Deterministic start vectors (a fixed hash of the index): no hidden randomness.
fn start(n: usize, j: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let h = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
                ^ (j as u64 + 7).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
            let h = h ^ (h >> 31);
            (h % 20001) as f64 / 10000.0 - 1.0
        })
        .collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// Orthonormalizes the columns in place (modified Gram-Schmidt, twice); a column that loses
/// its norm is replaced by a fresh start vector.
fn orthonormalize(cols: &mut [Vec<f64>]) {
    for j in 0..cols.len() {
        for attempt in 0..3 {
            let norm0 = dot(&cols[j], &cols[j]).sqrt();
            for _ in 0..2 {
                for i in 0..j {
                    let d = dot(&cols[i], &cols[j]);
                    let (head, tail) = cols.split_at_mut(j);
                    tail[0].iter_mut().zip(&head[i]).for_each(|(a, q)| *a -= d * q);
                }
            }
            let norm = dot(&cols[j], &cols[j]).sqrt();
            if norm > 1e-8 * norm0 && norm > 0.0 {
                cols[j].iter_mut().for_each(|a| *a /= norm);
                break;
            }
            cols[j] = start(cols[j].len(), 1000 * (attempt + 1) + j);
        }
    }
}

/// The `settings.count` lowest eigenpairs of the tangent on the free DOFs of `dofs` at `x`
/// (eigenvalues ascending, N/m; unit eigenvectors expanded to `3 n` rows, zero on prescribed
/// DOFs), by shift-invert block subspace iteration (module documentation).
pub fn lowest_eigenpairs(
    model: &Model,
    x: &[f64],
    dofs: &DofMap,
    settings: &LowestSettings,
) -> Result<(Vec<f64>, Mat<f64>), DerivativeError> {
    let n = model.dof_count();
    for (what, found) in [("configuration x", x.len()), ("DOF map", dofs.dof_count())] {
        if found != n {
            return Err(DerivativeError::Length { what, found, expected: n });
        }
    }
    let nf = dofs.free_count();
    let want = settings.count.min(nf);
    let b = (want + settings.guard).min(nf);
    if want == 0 {
        return Err(DerivativeError::Eigen("no eigenpair wanted or no free DOF".to_string()));
    }
    let asm = Assembler::new(model, dofs.clone());
    let mut values = asm.new_values();
    asm.hessian(model, x, &mut values)?;
    let dmax = TangentSolver::max_diagonal(&asm, &values);
    let fail = |e: String| DerivativeError::Eigen(e);
    let mut solver = TangentSolver::new(&asm).map_err(|e| fail(e.to_string()))?;
    let mut sigma = -1e-8 * dmax;
    loop {
        match solver.factorize(&asm, &values, -sigma).map_err(|e| fail(e.to_string()))? {
            Factorization::PositiveDefinite => break,
            Factorization::NotPositiveDefinite { .. } if sigma > -dmax => sigma *= 10.0,
            Factorization::NotPositiveDefinite { .. } => {
                return Err(fail(format!(
                    "K - sigma I is not positive definite down to sigma = {sigma:e} N/m"
                )))
            }
        }
    }
    let mut x_cols: Vec<Vec<f64>> = (0..b).map(|j| start(nf, j)).collect();
    let mut ky = vec![0.0; nf];
    for _ in 0..settings.max_iterations {
        for c in &mut x_cols {
            if !solver.solve_in_place(c) {
                return Err(fail("no factorization to solve with".to_string()));
            }
        }
        orthonormalize(&mut x_cols);
        // Rayleigh-Ritz with K
        let k_cols: Vec<Vec<f64>> = x_cols
            .iter()
            .map(|c| {
                asm.multiply(&values, c, &mut ky);
                ky.clone()
            })
            .collect();
        let t = Mat::from_fn(b, b, |i, j| dot(&x_cols[i], &k_cols[j]));
        let (theta, q) = symmetric_eigen(t.as_ref())?;
        let rotate = |cols: &[Vec<f64>]| -> Vec<Vec<f64>> {
            (0..b)
                .map(|j| {
                    let mut v = vec![0.0; nf];
                    for (i, c) in cols.iter().enumerate() {
                        v.iter_mut().zip(c).for_each(|(a, p)| *a += q[(i, j)] * p);
                    }
                    v
                })
                .collect()
        };
        x_cols = rotate(&x_cols);
        let kx = rotate(&k_cols);
        let converged = (0..want).all(|j| {
            let r2: f64 =
                kx[j].iter().zip(&x_cols[j]).map(|(k, p)| (k - theta[j] * p).powi(2)).sum();
            r2.sqrt() <= settings.tolerance * dmax
        });
        if converged {
            let mut full = Mat::zeros(model.dof_count(), want);
            for (i, &d) in dofs.free_dofs().iter().enumerate() {
                for j in 0..want {
                    full[(d, j)] = x_cols[j][i];
                }
            }
            return Ok((theta[..want].to_vec(), full));
        }
    }
    Err(fail(format!(
        "subspace iteration did not converge in {} iterations (block {b}, shift {sigma:e} N/m)",
        settings.max_iterations
    )))
}
