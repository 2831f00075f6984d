//! The elastic QP subproblem of the trust-region SQP method, solved by clarabel.
//!
//! With the linearization at `x` (objective `f = -F` to minimize, gradient `g`, constraints
//! `c + J d >= 0`, cluster constraints `A_j(d) = (s_j + ds_j . d) I - (M_j + sum_k d_k M_jk)`)
//! the step `d` solves the l1-elastic QP (Nocedal & Wright, *Numerical Optimization*, 2nd
//! ed., §18.5, the Sl1QP subproblem (18.51))
//!
//! ```text
//! min_{d,t,u}  g.d + 1/2 d'Bd + rho (sum_i t_i + sum_j u_j)
//! s.t.         c_i + J_i d + t_i >= 0,   t_i >= 0,
//!              A_j(d) + u_j I ⪰ 0,        u_j >= 0,
//!              lo <= d <= hi             (variable bounds intersected with the trust region)
//! ```
//!
//! which is feasible for every `x` (take `d = 0` and the slacks at the violations). The 2 x 2
//! matrix inequality is exactly one second-order cone: a symmetric `[[a, b], [b, c]]` is
//! positive semidefinite iff both eigenvalues `(a + c)/2 ± sqrt(((a - c)/2)^2 + b^2)` are
//! non-negative, i.e. iff `a + c >= ||(a - c, 2b)||_2` ([`soc_form`]). Adding `u I` raises
//! `a + c` by `2u` and leaves `(a - c, 2b)` unchanged, so every cluster is one 3-dimensional
//! cone `(a + c + 2u, a - c, 2b)` affine in `(d, u)`.
//!
//! In clarabel's form `min 1/2 z'Pz + q'z, Az + s = b, s in K` the rows are, in order: the
//! linearized constraints, `t >= 0`, `u >= 0`, the upper and lower box rows (all in one
//! non-negative cone), then one `SecondOrderConeT(3)` per cluster.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT,
};

use super::problem::{ClusterConstraint, Sym2};

/// The second-order-cone coordinates `(a + c, a - c, 2b)` of `[[a, b], [b, c]]`: the matrix
/// is PSD iff `t >= ||(u, v)||_2`, and its smallest eigenvalue is `(t - ||(u, v)||)/2`.
pub fn soc_form(m: &Sym2) -> [f64; 3] {
    [m.a + m.c, m.a - m.c, 2.0 * m.b]
}

/// Whether the cone coordinates `[t, u, v]` lie in the second-order cone `t >= ||(u, v)||`.
pub fn in_second_order_cone(w: &[f64; 3]) -> bool {
    w[0] >= w[1].hypot(w[2])
}

/// The linearization of a problem at one point, in the variables the QP works in.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Linearization {
    /// Objective to minimize.
    pub f: f64,
    /// Its gradient.
    pub g: Vec<f64>,
    /// Inequality values `c_i >= 0`.
    pub c: Vec<f64>,
    /// Their gradients (rows).
    pub jac: Vec<Vec<f64>>,
    /// Cluster constraints `s I - M ⪰ 0`.
    pub clusters: Vec<ClusterConstraint>,
}

/// Affine cone coordinates of `A(d) = (s + ds.d) I - (M + sum d_k M_k)`: value `h` at
/// `d = 0` and rows `G` (`w(d) = h + G d`).
pub(crate) fn cluster_affine(cl: &ClusterConstraint) -> ([f64; 3], [Vec<f64>; 3]) {
    let at = |shift: f64, m: &Sym2| soc_form(&Sym2::new(shift - m.a, -m.b, shift - m.c));
    let h = at(cl.shift, &cl.matrix);
    let mut rows = [Vec::new(), Vec::new(), Vec::new()];
    for (ds, dm) in cl.shift_gradient.iter().zip(&cl.matrix_derivatives) {
        let w = at(*ds, dm);
        for (row, wi) in rows.iter_mut().zip(w) {
            row.push(wi);
        }
    }
    (h, rows)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Linearization {
    /// The l1 violation of the linearized constraints at step `d`:
    /// `sum max(0, -(c_i + J_i d)) + sum max(0, -lambda_min(A_j(d)))`.
    pub fn violation_at(&self, d: &[f64]) -> f64 {
        let linear: f64 =
            self.c.iter().zip(&self.jac).map(|(c, row)| (-(c + dot(row, d))).max(0.0)).sum();
        let cones: f64 = self
            .clusters
            .iter()
            .map(|cl| {
                let (h, g) = cluster_affine(cl);
                let w: Vec<f64> = (0..3).map(|r| h[r] + dot(&g[r], d)).collect();
                (-(0.5 * (w[0] - w[1].hypot(w[2])))).max(0.0)
            })
            .sum();
        linear + cones
    }

    /// The quadratic model's objective part `g.d + 1/2 d'Bd` (`b` row-major `n x n`).
    pub fn model_objective(&self, b: &[f64], d: &[f64]) -> f64 {
        let n = d.len();
        let quad: f64 = (0..n).map(|i| d[i] * dot(&b[i * n..(i + 1) * n], d)).sum();
        dot(&self.g, d) + 0.5 * quad
    }
}

/// What the QP is asked to minimize.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum QpMode {
    /// The Sl1QP: model objective plus `rho` times the slacks.
    Elastic {
        /// The penalty parameter `rho`.
        penalty: f64,
    },
    /// The feasibility LP: the slacks only (the least attainable linearized violation).
    Feasibility,
}

/// Solution of one QP.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct QpStep {
    /// The step.
    pub d: Vec<f64>,
    /// Multipliers of the linearized inequalities (`0 <= lambda_i <= rho`).
    pub lambda: Vec<f64>,
    /// Dual cone vectors of the clusters (`z_j` in the second-order cone).
    pub cluster_duals: Vec<[f64; 3]>,
    /// The elastic slacks `t` (one per inequality) then `u` (one per cluster).
    pub elastic: Vec<f64>,
}

/// The QP solver did not return a solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum QpError {
    /// clarabel rejected the data.
    #[error("QP setup failed: {0}")]
    Setup(String),
    /// clarabel stopped without a solution.
    #[error("QP solver stopped with status {0:?}")]
    Status(SolverStatus),
}

/// Solves the QP for the linearization `lin`, curvature `b` (row-major, PSD) and box
/// `lo <= d <= hi` (which must contain 0).
pub(crate) fn solve_qp(
    lin: &Linearization,
    b: &[f64],
    lo: &[f64],
    hi: &[f64],
    mode: QpMode,
) -> Result<QpStep, QpError> {
    let n = lin.g.len();
    let m = lin.c.len();
    let p = lin.clusters.len();
    let nv = n + m + p;
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    let mut q = vec![0.0; nv];
    let rho = match mode {
        QpMode::Elastic { penalty } => {
            for i in 0..n {
                for j in i..n {
                    let v = 0.5 * (b[i * n + j] + b[j * n + i]);
                    if v != 0.0 {
                        pi.push(i);
                        pj.push(j);
                        pv.push(v);
                    }
                }
            }
            q[..n].copy_from_slice(&lin.g);
            penalty
        }
        QpMode::Feasibility => 1.0,
    };
    q[n..].iter_mut().for_each(|v| *v = rho);

    let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
    let mut rhs = Vec::new();
    let mut push = |row: usize, col: usize, v: f64| {
        if v != 0.0 {
            ai.push(row);
            aj.push(col);
            av.push(v);
        }
    };
    // c_i + J_i d + t_i >= 0  <=>  -J_i d - t_i + s = c_i
    for (i, (ci, row)) in lin.c.iter().zip(&lin.jac).enumerate() {
        row.iter().enumerate().for_each(|(k, v)| push(i, k, -v));
        push(i, n + i, -1.0);
        rhs.push(*ci);
    }
    // t >= 0, u >= 0
    for r in 0..m + p {
        push(m + r, n + r, -1.0);
        rhs.push(0.0);
    }
    // d_k <= hi_k, -d_k <= -lo_k
    let box_row = 2 * m + p;
    for k in 0..n {
        push(box_row + 2 * k, k, 1.0);
        push(box_row + 2 * k + 1, k, -1.0);
        rhs.extend([hi[k], -lo[k]]);
    }
    // (h + G d + (2u, 0, 0)) in SOC(3)  <=>  -G d - (2u, 0, 0) + s = h
    let soc_row = box_row + 2 * n;
    for (j, cl) in lin.clusters.iter().enumerate() {
        let (h, g) = cluster_affine(cl);
        for (r, row) in g.iter().enumerate() {
            row.iter().enumerate().for_each(|(k, v)| push(soc_row + 3 * j + r, k, -v));
        }
        push(soc_row + 3 * j, n + m + j, -2.0);
        rhs.extend(h);
    }
    let rows = rhs.len();
    let p_mat = CscMatrix::new_from_triplets(nv, nv, pi, pj, pv);
    let a_mat = CscMatrix::new_from_triplets(rows, nv, ai, aj, av);
    let mut cones: Vec<SupportedConeT<f64>> = vec![NonnegativeConeT(soc_row)];
    cones.extend((0..p).map(|_| SecondOrderConeT(3)));

    let settings = DefaultSettings {
        verbose: false,
        max_iter: 200,
        tol_gap_abs: 1e-11,
        tol_gap_rel: 1e-11,
        tol_feas: 1e-11,
        tol_ktratio: 1e-9,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p_mat, &q, &a_mat, &rhs, &cones, settings)
        .map_err(|e| QpError::Setup(e.to_string()))?;
    solver.solve();
    let sol = &solver.solution;
    if !matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Err(QpError::Status(sol.status));
    }
    let d: Vec<f64> = (0..n).map(|k| sol.x[k].clamp(lo[k], hi[k])).collect();
    Ok(QpStep {
        d,
        lambda: sol.z[..m].to_vec(),
        cluster_duals: (0..p)
            .map(|j| {
                [sol.z[soc_row + 3 * j], sol.z[soc_row + 3 * j + 1], sol.z[soc_row + 3 * j + 2]]
            })
            .collect(),
        elastic: sol.x[n..].to_vec(),
    })
}

impl QpStep {
    /// Gradient of the constraint part of the Lagrangian, `J' lambda + sum_j G_j' z_j`, so that
    /// `grad L = g - lagrangian_constraint_gradient`.
    pub fn constraint_gradient(&self, lin: &Linearization) -> Vec<f64> {
        let n = lin.g.len();
        let mut out = vec![0.0; n];
        for (l, row) in self.lambda.iter().zip(&lin.jac) {
            out.iter_mut().zip(row).for_each(|(o, r)| *o += l * r);
        }
        for (z, cl) in self.cluster_duals.iter().zip(&lin.clusters) {
            let (_, g) = cluster_affine(cl);
            for (zr, gr) in z.iter().zip(&g) {
                out.iter_mut().zip(gr).for_each(|(o, r)| *o += zr * r);
            }
        }
        out
    }

    /// Multiplier of each cluster with respect to its shift `s`: `d(a + c)/ds = 2`, so `2 z_0`
    /// (the trace of the dual matrix).
    pub fn cluster_multipliers(&self) -> Vec<f64> {
        self.cluster_duals.iter().map(|z| 2.0 * z[0]).collect()
    }

    /// Complementarity `max(|lambda_i c_i|, |z_j . h_j|)`.
    pub fn complementarity(&self, lin: &Linearization) -> f64 {
        let lin_part = self.lambda.iter().zip(&lin.c).map(|(l, c)| (l * c).abs());
        let cone_part = self.cluster_duals.iter().zip(&lin.clusters).map(|(z, cl)| {
            let (h, _) = cluster_affine(cl);
            dot(z, &h).abs()
        });
        lin_part.chain(cone_part).fold(0.0, f64::max)
    }
}
