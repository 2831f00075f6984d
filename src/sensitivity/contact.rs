//! The exact linearization of one half cycle of the friction gait with its active set held,
//! and its adjoint (docs/theory.md, "Adjoint through contact and friction").
//!
//! A half solves, with one SMA-ramp increment from its start `x_ref` (the dissipation measured
//! from there, the normal forces at their fixed point), the conditions of
//! [`crate::contact`] on the ground `z >= 0`. With the active set held, per node:
//! * separated: `r_i(x) = 0` (`r = dPi/dx`);
//! * in contact, frictionless (not a foot) or sliding: `z_i = 0`, `N_i = r_zi(x)`;
//! * sticking: `x_i = (x_ref_i, y_ref_i, 0)`;
//! * sliding foot: `r_xy,i(x) + r_zi(x) w_i = 0`, `w_i = T^T g(s_i)`, `s_i = T (x_i - x_ref_i)`,
//!   `g = grad D = M^T M s / |M s|`, `M = diag(mu_f if s_f >= 0 else mu_b, mu_l)`,
//!
//! a smooth system `F(u; p, x_ref, psi) = 0` in the unknown DOFs `u` (the rest are
//! prescribed), `T` the tangent basis rotated by the heading `psi` of the cycle's start. Its
//! Jacobian is `J = A + sum_i a_i k_i^T` with the symmetric
//! `A = K_uu + sum_i N_i T^T H_i T` (`H = grad^2 D`, PSD) and one rank-one term per sliding
//! foot (`a_i = w_i` on its `x, y` rows, `k_i^T` the row `z_i` of `K`: the friction force
//! grows with the normal force). The adjoint `J^T lambda = dJ/du` is solved by elimination
//! (Woodbury): one sparse Cholesky factorization of `A` and a dense `m x m` system over the
//! `m` sliding feet. With `mu = S^T lambda` (`lambda` plus `w_i . lambda_xy,i` at `z_i`):
//!
//! ```text
//! dJ/dp     -= mu . dR/dp + sum_i N_i lambda_xy,i . dw_i/dp     (dw/dp: friction coefficients)
//! xbar_ref  += xbar_c - (K mu)_c   (sticking x, y)   + N_i T^T H_i T lambda_xy,i   (sliding)
//! psibar    -= sum_i N_i lambda_xy,i . dw_i/dpsi,   dw/dpsi = e_l g_f - e_f g_l + T^T H (s_l, -s_f)
//! ```
//!
//! Where the active set is degenerate within [`DEGENERACY`] (a node touching the ground with
//! no force, or separated by less than `DEGENERACY L`; a sticking foot at the friction limit;
//! a sliding foot with almost no slip, or with no forward slip where `mu_f != mu_b`) the
//! derivative does not exist: [`SensitivityError::DegenerateContact`].

use super::SensitivityError;
use crate::contact::{dissipation_derivatives, model_size, ContactSettings, ContactStatus};
use crate::gait::FrictionFoot;
use crate::model::{Assembler, DofMap, Model};
use crate::solve::linear::{Factorization, TangentSolver};
use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use serde::Serialize;

/// Relative margin of the active set: closer than this to a change, the active set is
/// degenerate (forces relative to the total normal force, lengths to the model size `L`,
/// the friction ratio to 1).
pub const DEGENERACY: f64 = 1e-6;

/// A sliding foot's law, relative to the friction force it balances: a larger mismatch
/// means the solver's classification is not the converged state's.
const LAW_MISMATCH: f64 = 1e-4;

/// A node on the ground at the converged state of a half.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroundNode {
    /// The node.
    pub node: usize,
    /// Index of its foot, if it is one.
    pub foot: Option<usize>,
    /// Sticking, sliding (frictionless contacts too: they slide freely) or separated.
    pub status: ContactStatus,
    /// Normal force `N = r_z(x)`, N.
    pub normal_force: f64,
}

struct Slider {
    node: usize,
    foot: usize,
    normal: f64,
    mu: [f64; 3],
    basis: [Vector2<f64>; 2],
    s: Vector2<f64>,
    g: Vector2<f64>,
    h: Matrix2<f64>,
    w: Vector2<f64>,
    free: [usize; 2],
}

impl Slider {
    /// `T^T H T` in the ground plane.
    fn plane_hessian(&self) -> Matrix2<f64> {
        let t = Matrix2::from_rows(&[self.basis[0].transpose(), self.basis[1].transpose()]);
        t.transpose() * self.h * t
    }

    /// `dw/dpsi` (the basis turning with the heading).
    fn heading_derivative(&self) -> Vector2<f64> {
        let [ef, el] = self.basis;
        let ds = Vector2::new(self.s[1], -self.s[0]);
        let hs = self.h * ds;
        el * self.g[0] - ef * self.g[1] + ef * hs[0] + el * hs[1]
    }

    /// `dw/dmu_c` for `c` = 0 forward, 1 backward, 2 lateral.
    fn coefficient_derivative(&self, c: usize) -> Vector2<f64> {
        let forward = self.s[0] >= 0.0;
        let m0 = if forward { self.mu[0] } else { self.mu[1] };
        let rho = Vector2::new(m0 * self.s[0], self.mu[2] * self.s[1]).norm();
        let dg = match c {
            0 | 1 if (c == 0) == forward => {
                Vector2::new(2.0 * m0 * self.s[0], 0.0) / rho
                    - self.g * (m0 * self.s[0] * self.s[0] / (rho * rho))
            }
            2 => {
                let ml = self.mu[2];
                Vector2::new(0.0, 2.0 * ml * self.s[1]) / rho
                    - self.g * (ml * self.s[1] * self.s[1] / (rho * rho))
            }
            _ => return Vector2::zeros(),
        };
        self.basis[0] * dg[0] + self.basis[1] * dg[1]
    }
}

/// The adjoint of one half.
#[derive(Debug, Clone)]
pub struct HalfAdjoint {
    /// `mu = S^T lambda` (full length): `dJ/dp -= mu . dR/dp`.
    pub multiplier: Vec<f64>,
    /// `dJ/dx_ref` through this half (full length).
    pub reference: Vec<f64>,
    /// `dJ/dpsi` through this half, per radian of the cycle's heading.
    pub heading: f64,
    /// `lambda` on the sliding feet's `x, y`, in their order.
    sliding: Vec<Vector2<f64>>,
}

/// Largest count of unknowns for the dense LU of `J^T` where `A` is not positive definite.
pub const DENSE_LIMIT: usize = 3000;

type Lu = nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>;

/// How `J^T lambda = b` is solved.
enum Solver {
    /// `A` positive definite: its sparse Cholesky factor, `A^-1 U` (columns: the sliding
    /// feet) and the LU of `I + V^T A^-1 U` (Woodbury).
    Woodbury { cholesky: Box<TangentSolver>, z: DMatrix<f64>, small: Lu },
    /// `A` indefinite (friction forces that turn the structure about a sticking foot make
    /// `K` indefinite along that rigid rotation, while `J` stays regular): dense LU of `J^T`.
    Dense(Lu),
}

/// The factorized linearization of a converged half with its active set held.
pub struct HalfLinearization {
    nodes: Vec<GroundNode>,
    fixed: Vec<bool>,
    free: Assembler,
    solver: Solver,
    full: Assembler,
    full_values: Vec<f64>,
    sliders: Vec<Slider>,
}

fn degenerate(stage: &str, node: usize, reason: String) -> SensitivityError {
    SensitivityError::DegenerateContact { stage: stage.to_string(), node, reason }
}

fn slot(asm: &Assembler, row: usize, col: usize) -> Option<usize> {
    let s = asm.symbolic();
    (s.col_ptr()[col]..s.col_ptr()[col + 1]).find(|&k| s.row_idx()[k] == row)
}

impl HalfLinearization {
    /// Classifies the ground contacts of `model` at the converged `x` of a half that started
    /// at `x_ref` (the solver's rule: in contact within `contact_distance L`, sticking when
    /// the slip is within it too), checks the active set is not degenerate, and factorizes.
    pub fn at(
        model: &Model,
        x: &[f64],
        x_ref: &[f64],
        feet: &[FrictionFoot],
        settings: &ContactSettings,
        stage: &str,
    ) -> Result<Self, SensitivityError> {
        let n = model.dof_count();
        let l = model_size(x_ref);
        let tol = settings.contact_distance * l;
        let full = Assembler::new(model, DofMap::all_free(n));
        let mut r = vec![0.0; n];
        full.gradient(model, x, &mut r)?;
        let total: f64 = (0..model.node_count())
            .filter(|&i| x[3 * i + 2] <= tol)
            .map(|i| r[3 * i + 2].max(0.0))
            .sum();
        let mut fixed = vec![false; n];
        let mut nodes = Vec::new();
        let mut sliders = Vec::new();
        for i in 0..model.node_count() {
            let gap = x[3 * i + 2];
            let foot = feet.iter().position(|f| f.foot.node == i);
            if gap > tol {
                if gap <= DEGENERACY * l {
                    let why = format!("separated by {gap:.3e} m, within {DEGENERACY:e} L");
                    return Err(degenerate(stage, i, why));
                }
                continue;
            }
            let normal = r[3 * i + 2];
            if !(normal > DEGENERACY * total) {
                let why = format!("in contact with a normal force {normal:.3e} N of {total:.3e}");
                return Err(degenerate(stage, i, why));
            }
            fixed[3 * i + 2] = true;
            let law = foot.and_then(|k| {
                let mu = feet[k].law.coefficients()?;
                let basis = plane_basis(&feet[k].law);
                Some((k, mu, basis))
            });
            let Some((k, mu, basis)) = law else {
                nodes.push(GroundNode {
                    node: i,
                    foot,
                    status: ContactStatus::Sliding,
                    normal_force: normal,
                });
                continue;
            };
            let u = Vector2::new(x[3 * i] - x_ref[3 * i], x[3 * i + 1] - x_ref[3 * i + 1]);
            let s = Vector2::new(basis[0].dot(&u), basis[1].dot(&u));
            let f = Vector2::new(r[3 * i], r[3 * i + 1]);
            let status = if s.norm() <= tol {
                let ratio = friction_ratio(mu, basis, f, normal);
                if !(ratio < 1.0 - DEGENERACY) {
                    let why = format!("sticking at {ratio:.9} of the friction limit");
                    return Err(degenerate(stage, i, why));
                }
                fixed[3 * i] = true;
                fixed[3 * i + 1] = true;
                ContactStatus::Sticking
            } else {
                if s.norm() <= DEGENERACY * l {
                    let why = format!("sliding by only {:.3e} m", s.norm());
                    return Err(degenerate(stage, i, why));
                }
                if mu[0] != mu[1] && s[0].abs() <= DEGENERACY * l {
                    let why = format!(
                        "sliding sideways with a forward slip {:.3e} m: mu_f and mu_b switch",
                        s[0]
                    );
                    return Err(degenerate(stage, i, why));
                }
                let Some((g, h)) = dissipation_derivatives(mu, [s[0], s[1]]) else {
                    return Err(degenerate(stage, i, "sliding without dissipation".into()));
                };
                let w = basis[0] * g[0] + basis[1] * g[1];
                let mismatch = (f + w * normal).norm();
                if mismatch > LAW_MISMATCH * (normal * w.norm()).max(f64::MIN_POSITIVE) {
                    return Err(SensitivityError::FrictionGait {
                        stage: stage.to_string(),
                        reason: format!(
                            "node {i} slides but its friction force misses the sliding law by \
                             {mismatch:.3e} N"
                        ),
                    });
                }
                sliders.push(Slider {
                    node: i,
                    foot: k,
                    normal,
                    mu,
                    basis,
                    s,
                    g,
                    h,
                    w,
                    free: [0; 2],
                });
                ContactStatus::Sliding
            };
            nodes.push(GroundNode { node: i, foot, status, normal_force: normal });
        }
        let free = Assembler::new(model, DofMap::from_fixed(&fixed));
        let mut values = free.new_values();
        free.hessian(model, x, &mut values)?;
        for sl in &mut sliders {
            let idx = |d: usize| free.dofs().free_index(d).expect("a sliding foot's x, y are free");
            sl.free = [idx(3 * sl.node), idx(3 * sl.node + 1)];
            let b = sl.plane_hessian() * sl.normal;
            for (a, &ra) in sl.free.iter().enumerate() {
                for (c, &rc) in sl.free.iter().enumerate() {
                    let k = slot(&free, ra, rc).expect("a node's own block is in the pattern");
                    values[k] += b[(a, c)];
                }
            }
        }
        let mut full_values = full.new_values();
        full.hessian(model, x, &mut full_values)?;
        let columns = z_columns(&full, &full_values, &free, &sliders);
        let mut cholesky = TangentSolver::new(&free)?;
        let solver = if cholesky.factorize(&free, &values, 0.0)? == Factorization::PositiveDefinite
        {
            woodbury(cholesky, columns, &sliders)
        } else {
            dense(&free, &values, columns, &sliders)
        };
        let unstable = || SensitivityError::Unstable { stage: stage.to_string() };
        let solver = solver.ok_or_else(unstable)?;
        Ok(Self { nodes, fixed, free, solver, full, full_values, sliders })
    }

    /// The ground nodes in contact (sticking, sliding) with their normal forces.
    pub fn nodes(&self) -> &[GroundNode] {
        &self.nodes
    }

    /// The prescribed DOFs of the held active set (contact `z`, sticking `x, y`).
    pub fn fixed(&self) -> &[bool] {
        &self.fixed
    }

    /// Solves `J^T lambda = xbar_u` and passes `xbar` (the adjoint of the half's state, full
    /// length) back to the half's parameters, start and heading.
    pub fn adjoint(&mut self, xbar: &[f64]) -> HalfAdjoint {
        let dofs = self.free.dofs();
        let mut y = dofs.restrict(xbar);
        match &mut self.solver {
            Solver::Woodbury { cholesky, z, small } => {
                let solved = cholesky.solve_in_place(&mut y);
                debug_assert!(solved, "factorized in `at`");
                if !self.sliders.is_empty() {
                    let vty = DVector::from_iterator(
                        self.sliders.len(),
                        self.sliders.iter().map(|s| s.w[0] * y[s.free[0]] + s.w[1] * y[s.free[1]]),
                    );
                    let t = small.solve(&vty).unwrap_or_else(|| DVector::zeros(vty.len()));
                    let zt = &*z * t;
                    y.iter_mut().zip(zt.iter()).for_each(|(a, b)| *a -= b);
                }
            }
            Solver::Dense(lu) => {
                let b = DVector::from_vec(y);
                y = lu.solve(&b).map_or_else(|| vec![0.0; b.len()], |v| v.as_slice().to_vec());
            }
        }
        let mut multiplier = vec![0.0; xbar.len()];
        dofs.add_expanded(&mut multiplier, &y, 1.0);
        let sliding: Vec<Vector2<f64>> =
            self.sliders.iter().map(|s| Vector2::new(y[s.free[0]], y[s.free[1]])).collect();
        for (s, l) in self.sliders.iter().zip(&sliding) {
            multiplier[3 * s.node + 2] += s.w.dot(l);
        }
        let mut k_mu = vec![0.0; xbar.len()];
        self.full.multiply(&self.full_values, &multiplier, &mut k_mu);
        let mut reference = vec![0.0; xbar.len()];
        for g in self.nodes.iter().filter(|g| g.status == ContactStatus::Sticking) {
            for d in [3 * g.node, 3 * g.node + 1] {
                reference[d] = xbar[d] - k_mu[d];
            }
        }
        let mut heading = 0.0;
        for (s, l) in self.sliders.iter().zip(&sliding) {
            let b = s.plane_hessian() * *l * s.normal;
            reference[3 * s.node] += b[0];
            reference[3 * s.node + 1] += b[1];
            heading -= s.normal * l.dot(&s.heading_derivative());
        }
        HalfAdjoint { multiplier, reference, heading, sliding }
    }

    /// `-lambda . dF/dmu_c` of the friction coefficient `c` (0 forward, 1 backward, 2
    /// lateral) of foot `foot` (index into the feet given to [`Self::at`]).
    pub fn coefficient_gradient(&self, adjoint: &HalfAdjoint, foot: usize, c: usize) -> f64 {
        let it = self.sliders.iter().zip(&adjoint.sliding).filter(|(s, _)| s.foot == foot);
        it.map(|(s, l)| -s.normal * l.dot(&s.coefficient_derivative(c))).sum()
    }
}

/// The columns `k_i` (row `z_i` of `K` on the unknowns) of the sliding feet.
fn z_columns(
    full: &Assembler,
    values: &[f64],
    free: &Assembler,
    sliders: &[Slider],
) -> Vec<Vec<f64>> {
    let n = full.dofs().dof_count();
    let (mut unit, mut kz) = (vec![0.0; n], vec![0.0; n]);
    sliders
        .iter()
        .map(|sl| {
            unit[3 * sl.node + 2] = 1.0;
            full.multiply(values, &unit, &mut kz);
            unit[3 * sl.node + 2] = 0.0;
            free.dofs().restrict(&kz)
        })
        .collect()
}

/// Woodbury on the Cholesky factor of `A`: `None` where `I + V^T A^-1 U` is singular.
fn woodbury(
    mut cholesky: TangentSolver,
    columns: Vec<Vec<f64>>,
    sliders: &[Slider],
) -> Option<Solver> {
    let m = sliders.len();
    let nf = columns.first().map_or(0, Vec::len);
    let mut z = DMatrix::zeros(nf, m);
    for (j, mut col) in columns.into_iter().enumerate() {
        cholesky.solve_in_place(&mut col);
        z.set_column(j, &DVector::from_vec(col));
    }
    let mut c = DMatrix::identity(m, m);
    for (i, sl) in sliders.iter().enumerate() {
        for j in 0..m {
            c[(i, j)] += sl.w[0] * z[(sl.free[0], j)] + sl.w[1] * z[(sl.free[1], j)];
        }
    }
    let small = c.lu();
    (m == 0 || small.is_invertible()).then_some(Solver::Woodbury {
        cholesky: Box::new(cholesky),
        z,
        small,
    })
}

/// Dense LU of `J^T = A + U V^T` (at most [`DENSE_LIMIT`] unknowns): `None` where it is
/// singular to working precision.
fn dense(
    free: &Assembler,
    values: &[f64],
    columns: Vec<Vec<f64>>,
    sliders: &[Slider],
) -> Option<Solver> {
    let nf = free.dofs().free_count();
    if nf > DENSE_LIMIT {
        return None;
    }
    let a = free.dense(values);
    let mut jt = DMatrix::from_fn(nf, nf, |i, j| a[(i, j)]);
    for (sl, k) in sliders.iter().zip(&columns) {
        for (r, kr) in k.iter().enumerate() {
            jt[(r, sl.free[0])] += kr * sl.w[0];
            jt[(r, sl.free[1])] += kr * sl.w[1];
        }
    }
    let scale = jt.amax();
    let lu = jt.lu();
    let u = lu.u();
    let smallest = u.diagonal().iter().fold(f64::INFINITY, |m, v| m.min(v.abs()));
    (smallest > 1e-13 * scale).then_some(Solver::Dense(lu))
}

/// The tangent basis `[e_f, e_l]` of a foot's law on the ground, in the plane.
fn plane_basis(law: &crate::contact::FrictionLaw) -> [Vector2<f64>; 2] {
    let f = match law {
        crate::contact::FrictionLaw::Directional { forward, .. } => {
            Vector2::new(forward.x, forward.y).normalize()
        }
        _ => Vector2::x(),
    };
    [f, Vector2::new(-f.y, f.x)]
}

/// `|M^-1 r| / N` of a sticking foot's resistance `r = -f` (1 at the friction limit).
fn friction_ratio(mu: [f64; 3], basis: [Vector2<f64>; 2], f: Vector2<f64>, n: f64) -> f64 {
    let (rf, rl) = (-basis[0].dot(&f), -basis[1].dot(&f));
    let mf = if rf >= 0.0 { mu[0] } else { mu[1] };
    let q = |r: f64, m: f64| if r == 0.0 { 0.0 } else { r / m };
    q(rf, mf).hypot(q(rl, mu[2])) / n
}
