//! The Newton step under equality constraints that each involve one node:
//! `min 1/2 d^T M d + rho^T d  s.t.  C_a d_a = e_a` for the constrained nodes `a`.
//!
//! Per node, the constraint rows (restricted to the node's free components) are
//! orthonormalized, `C_a^T = Q_a U_a` (Gram-Schmidt), and completed to an orthonormal basis
//! `R_a = [Q_a, Q_a^perp]`. In the rotated coordinates `d = R d'` the constraints prescribe
//! the first `k_a` coordinates, `d'_Q = U_a^{-T} e_a`; they are eliminated in place (their
//! rows and columns of `M' = R^T M R` set to the identity times `max|M_ii|`, their coupling
//! moved to the right-hand side), which keeps the sparsity pattern and the sparse Cholesky,
//! and stays well conditioned where `M` alone is singular in the directions the constraints
//! hold (a foot on the ground has no stiffness of its own along z). The multipliers are the
//! residuals of the eliminated rows, `nu' = (M' d' + rho')_Q`, and `nu_a = U_a^{-1} nu'_a`.

use crate::model::Assembler;
use crate::solve::linear::{Factorization, TangentSolver};

/// The constraints of one node.
pub(super) struct NodeConstraints {
    /// Free-DOF indices of the node's free components, in component order.
    pub free: Vec<usize>,
    /// Rows over those components and their right-hand sides.
    pub rows: Vec<(Vec<f64>, f64)>,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Orthonormal `Q` (k columns), the rest of the basis, and upper-triangular `U` with
/// `C^T = Q U`; `None` when the rows are dependent.
/// Column vectors of `Q` (then its completion) and the rows of `U`.
type Basis = (Vec<Vec<f64>>, Vec<Vec<f64>>);

fn basis(rows: &[(Vec<f64>, f64)], m: usize) -> Option<Basis> {
    let k = rows.len();
    if k > m {
        return None;
    }
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(m);
    let mut u = vec![vec![0.0; k]; k];
    for (j, (c, _)) in rows.iter().enumerate() {
        let mut v = c.clone();
        for (i, qi) in q.iter().enumerate() {
            u[i][j] = dot(qi, c);
            v.iter_mut().zip(qi).for_each(|(a, b)| *a -= u[i][j] * b);
        }
        let n = dot(&v, &v).sqrt();
        if !(n > 1e-10 * dot(c, c).sqrt()) {
            return None;
        }
        u[j][j] = n;
        q.push(v.iter().map(|a| a / n).collect());
    }
    for e in 0..m {
        if q.len() == m {
            break;
        }
        let mut v = vec![0.0; m];
        v[e] = 1.0;
        for qi in &q {
            let c = dot(qi, &v);
            v.iter_mut().zip(qi).for_each(|(a, b)| *a -= c * b);
        }
        let n = dot(&v, &v).sqrt();
        if n > 1e-6 {
            q.push(v.iter().map(|a| a / n).collect());
        }
    }
    Some((q, u))
}

/// Solves the constrained step. `values` (the assembler's pattern) hold `M` without the
/// diagonal `shift`. Returns the step on the free DOFs and the multipliers of every node's
/// rows, or `None` when the constraints are dependent or the reduced matrix is not
/// positive definite.
pub(super) fn solve_constrained(
    asm: &Assembler,
    lin: &mut TangentSolver,
    values: &[f64],
    shift: f64,
    rho: &[f64],
    nodes: &[NodeConstraints],
) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
    let nf = rho.len();
    let s = asm.symbolic();
    let (cp, ri) = (s.col_ptr(), s.row_idx());
    let mut m = values.to_vec();
    for &k in asm.diagonal_slots() {
        m[k] += shift;
    }
    // per free DOF: (constrained node index, position in its free list)
    let mut owner = vec![None; nf];
    let mut bases = Vec::with_capacity(nodes.len());
    for (a, nc) in nodes.iter().enumerate() {
        let (q, u) = basis(&nc.rows, nc.free.len())?;
        for (i, &f) in nc.free.iter().enumerate() {
            owner[f] = Some((a, i));
        }
        bases.push((q, u));
    }
    // M' = R^T M R: columns (right factor), then rows (left factor)
    for (nc, (q, _)) in nodes.iter().zip(&bases) {
        let cols = &nc.free;
        let len = cp[cols[0] + 1] - cp[cols[0]];
        let mut buf = vec![0.0; cols.len()];
        for o in 0..len {
            for (c, b) in cols.iter().zip(buf.iter_mut()) {
                *b = m[cp[*c] + o];
            }
            for (j, c) in cols.iter().enumerate() {
                m[cp[*c] + o] = (0..cols.len()).map(|i| buf[i] * q[j][i]).sum();
            }
        }
    }
    for col in 0..nf {
        let mut k = cp[col];
        while k < cp[col + 1] {
            if let Some((a, 0)) = owner[ri[k]] {
                let (q, _) = &bases[a];
                let len = nodes[a].free.len();
                let buf: Vec<f64> = m[k..k + len].to_vec();
                for j in 0..len {
                    m[k + j] = (0..len).map(|i| q[j][i] * buf[i]).sum();
                }
                k += len;
            } else {
                k += 1;
            }
        }
    }
    let mut rho_r = rho.to_vec();
    let mut fixed = vec![None; nf];
    for (nc, (q, u)) in nodes.iter().zip(&bases) {
        let r: Vec<f64> = nc.free.iter().map(|&f| rho[f]).collect();
        for (j, &f) in nc.free.iter().enumerate() {
            rho_r[f] = dot(&q[j], &r);
        }
        // d'_Q = U^{-T} e (forward substitution)
        let k = nc.rows.len();
        let mut e = vec![0.0; k];
        for j in 0..k {
            let sum: f64 = (0..j).map(|i| u[i][j] * e[i]).sum();
            e[j] = (nc.rows[j].1 - sum) / u[j][j];
        }
        for j in 0..k {
            fixed[nc.free[j]] = Some(e[j]);
        }
    }
    let rotated = m.clone();
    let dmax = TangentSolver::max_diagonal(asm, &m).max(f64::MIN_POSITIVE);
    let mut rhs: Vec<f64> = rho_r.iter().map(|v| -v).collect();
    for c in 0..nf {
        let Some(ec) = fixed[c] else { continue };
        for k in cp[c]..cp[c + 1] {
            let r = ri[k];
            if fixed[r].is_none() {
                rhs[r] -= m[k] * ec;
            }
        }
    }
    for c in 0..nf {
        for k in cp[c]..cp[c + 1] {
            let r = ri[k];
            if fixed[c].is_some() || fixed[r].is_some() {
                m[k] = if r == c { dmax } else { 0.0 };
            }
        }
        if let Some(ec) = fixed[c] {
            rhs[c] = dmax * ec;
        }
    }
    if !matches!(lin.factorize(asm, &m, 0.0), Ok(Factorization::PositiveDefinite)) {
        return None;
    }
    if !lin.solve_in_place(&mut rhs) {
        return None;
    }
    let mut d_r = rhs;
    for c in 0..nf {
        if let Some(ec) = fixed[c] {
            d_r[c] = ec;
        }
    }
    let mut nus = Vec::with_capacity(nodes.len());
    let mut d = d_r.clone();
    for (nc, (q, u)) in nodes.iter().zip(&bases) {
        let k = nc.rows.len();
        // nu' = (M' d' + rho')_Q over the node's first k rotated rows (symmetric columns)
        let nu_r: Vec<f64> = (0..k)
            .map(|j| {
                let c = nc.free[j];
                (cp[c]..cp[c + 1]).map(|p| rotated[p] * d_r[ri[p]]).sum::<f64>() + rho_r[c]
            })
            .collect();
        // nu = U^{-1} nu' (back substitution)
        let mut nu = vec![0.0; k];
        for j in (0..k).rev() {
            let sum: f64 = (j + 1..k).map(|i| u[j][i] * nu[i]).sum();
            nu[j] = (nu_r[j] - sum) / u[j][j];
        }
        nus.push(nu);
        for (i, &f) in nc.free.iter().enumerate() {
            d[f] = (0..nc.free.len()).map(|j| q[j][i] * d_r[nc.free[j]]).sum();
        }
    }
    Some((d, nus))
}
