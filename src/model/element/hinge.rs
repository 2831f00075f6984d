//! Four-node rotational spring (bending/twisting of a ribbon across a bar).
//!
//! Axis nodes `j`, `k`; wing nodes `i`, `l`. With `r_ij = x_i - x_j`, `r_kj = x_k - x_j`,
//! `r_kl = x_k - x_l`, `m = r_ij x r_kj`, `n = r_kj x r_kl`:
//!
//! ```text
//! theta = mod(atan2(((m x n) . r_kj)/|r_kj|, m . n), 2 pi)      (flat = pi)
//! dtheta/dx_i =  |r_kj| m / |m|^2          dtheta/dx_l = -|r_kj| n / |n|^2
//! dtheta/dx_j = (A - 1) dtheta/dx_i - B dtheta/dx_l
//! dtheta/dx_k = (B - 1) dtheta/dx_l - A dtheta/dx_i
//! A = (r_ij . r_kj)/|r_kj|^2,  B = (r_kl . r_kj)/|r_kj|^2
//! ```
//!
//! `atan2` keeps full precision near flat, where `acos` loses about 1e-8 rad. The closed-form
//! Hessian follows Liu & Paulino (2017), "Nonlinear mechanics of non-rigid origami: an
//! efficient computational approach", Proc. R. Soc. A 473: 20170348, eqs. (A.1)-(A.10).
//! Energy `E = 1/2 k (theta - theta0)^2`; gradient `k (theta - theta0) grad theta`;
//! Hessian `k grad theta grad theta^T + k (theta - theta0) Hess theta`.

use super::{Derivatives, ElementError};
use crate::model::node_position;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Relative threshold below which a wing is considered collapsed onto the axis:
/// `|m| <= COLLAPSE_SINE * |r_ij| |r_kj|` (the sine of the wing-axis angle).
pub const COLLAPSE_SINE: f64 = 1e-9;

/// What a hinge stands for in the weave.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum HingeKind {
    /// Across a ribbon (axis on a grid-square side): ribbon bending, `K_B,I`.
    Bending,
    /// Along a square diagonal: ribbon twisting, `K_B,II`.
    Twisting,
    /// Imported or otherwise unspecified.
    #[default]
    Generic,
}

/// The moment law of a hinge: linear, or linear between `theta1` and `theta2 = 2 pi - theta1`
/// and stiffening without bound as the fold closes (`theta -> 0` or `2 pi`).
///
/// The "enhanced linear" law of Liu & Paulino (2017), Proc. R. Soc. A 473: 20170348, eq. (8)
/// (MERLIN2), with `a = pi / (2 theta1)`:
///
/// ```text
/// theta < theta1:  M = k (theta1 - theta0) + (2 k theta1 / pi) tan(a (theta - theta1))
/// theta > theta2:  M = k (theta2 - theta0) + (2 k theta1 / pi) tan(a (theta - theta2))
/// dM/dtheta = k / cos^2(a (theta - theta_b)),      theta_b = theta1 or theta2
/// E = 1/2 k (theta_b - theta0)^2 + k (theta_b - theta0) (theta - theta_b)
///     - (4 k theta1^2 / pi^2) ln cos(a (theta - theta_b))
/// ```
///
/// `E`, `M` and `dM/dtheta` are continuous at `theta1`, `theta2` (so the tangent is too).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HingeLaw {
    /// `M = k (theta - theta0)`.
    #[default]
    Linear,
    /// The enhanced linear law with the band `[theta1, 2 pi - theta1]`, `0 < theta1 < pi`.
    NearFlat {
        /// `theta1`, rad.
        theta1: f64,
    },
}

impl HingeLaw {
    /// `(E, M, dM/dtheta)` of a hinge of stiffness `k` and rest angle `theta0` at `theta`.
    #[inline(always)]
    pub fn evaluate(self, k: f64, theta0: f64, theta: f64) -> (f64, f64, f64) {
        let linear = |dt: f64| (0.5 * k * dt * dt, k * dt, k);
        let HingeLaw::NearFlat { theta1 } = self else {
            return linear(theta - theta0);
        };
        let theta2 = 2.0 * PI - theta1;
        let tb = if theta < theta1 {
            theta1
        } else if theta > theta2 {
            theta2
        } else {
            return linear(theta - theta0);
        };
        let a = PI / (2.0 * theta1);
        let u = a * (theta - tb);
        let (sin, cos) = u.sin_cos();
        let db = tb - theta0;
        let c = 2.0 * k * theta1 / PI;
        let energy = 0.5 * k * db * db + k * db * (theta - tb) - c * cos.ln() / a;
        (energy, k * db + c * sin / cos, k / (cos * cos))
    }
}

/// A rotational spring on the dihedral angle between the triangles `(i, j, k)` and `(j, k, l)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Hinge {
    /// Nodes `[i, j, k, l]`; the axis is `j`-`k`.
    pub nodes: [usize; 4],
    /// Rotational stiffness `k`, N m / rad.
    pub stiffness: f64,
    /// Stress-free angle `theta0`, rad (pi = flat).
    pub rest_angle: f64,
    /// What the hinge models.
    pub kind: HingeKind,
    /// Its moment law (linear unless `[model] hinge_law = "near_flat"`).
    pub law: HingeLaw,
}

/// The fold angle and its first (and optionally second) derivatives.
#[derive(Debug, Clone)]
pub struct FoldAngle {
    /// Angle in `[0, 2 pi)`, flat = pi.
    pub theta: f64,
    /// `d theta / d [x_i, x_j, x_k, x_l]`.
    pub gradient: SVector<f64, 12>,
    /// `d^2 theta / d x^2` when requested.
    pub hessian: Option<SMatrix<f64, 12, 12>>,
}

/// Why the fold angle is undefined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Collapse {
    /// `|r_kj| = 0`.
    Axis,
    /// Wing `i` on the axis line.
    WingI,
    /// Wing `l` on the axis line.
    WingL,
}

impl Collapse {
    fn describe(self) -> &'static str {
        match self {
            Collapse::Axis => "axis nodes j and k coincide",
            Collapse::WingI => "wing node i lies on the axis line",
            Collapse::WingL => "wing node l lies on the axis line",
        }
    }
}

struct Frame {
    r_ij: Vector3<f64>,
    r_kj: Vector3<f64>,
    r_kl: Vector3<f64>,
    m: Vector3<f64>,
    n: Vector3<f64>,
    /// `|r_kj|`.
    c: f64,
    /// `|r_kj|^2`.
    c2: f64,
    /// `|m|^2`.
    mm: f64,
    /// `|n|^2`.
    nn: f64,
}

/// The hinge frame, with the collapse tests on squared norms (one square root, `|r_kj|`):
/// `|m| > s |r_ij| |r_kj|` is tested as `|m|^2 > s^2 |r_ij|^2 |r_kj|^2` (same NaN rejection).
#[inline(always)]
fn frame(p: &[Vector3<f64>; 4]) -> Result<Frame, Collapse> {
    let [xi, xj, xk, xl] = *p;
    let r_ij = xi - xj;
    let r_kj = xk - xj;
    let r_kl = xk - xl;
    let c2 = r_kj.norm_squared();
    let c = c2.sqrt();
    if !(c > 0.0) {
        return Err(Collapse::Axis);
    }
    let m = r_ij.cross(&r_kj);
    let n = r_kj.cross(&r_kl);
    let mm = m.norm_squared();
    let nn = n.norm_squared();
    const S2: f64 = COLLAPSE_SINE * COLLAPSE_SINE;
    if !(mm > S2 * r_ij.norm_squared() * c2) {
        return Err(Collapse::WingI);
    }
    if !(nn > S2 * r_kl.norm_squared() * c2) {
        return Err(Collapse::WingL);
    }
    Ok(Frame { r_ij, r_kj, r_kl, m, n, c, c2, mm, nn })
}

/// `theta = mod(atan2(((m x n) . r_kj)/|r_kj|, m . n), 2 pi)`, with the sine argument
/// evaluated as `|r_kj| (m . r_kl)`: `m x n = m x (r_kj x r_kl) = r_kj (m . r_kl) - r_kl (m . r_kj)`
/// and `m . r_kj = 0`, so `((m x n) . r_kj)/|r_kj| = |r_kj| (m . r_kl)` (no cross product, no
/// division; equal up to round-off).
#[inline(always)]
fn angle_of(f: &Frame) -> f64 {
    let t = (f.c * f.m.dot(&f.r_kl)).atan2(f.m.dot(&f.n));
    if t < 0.0 {
        t + 2.0 * PI
    } else {
        t
    }
}

/// Fold angle in `[0, 2 pi)` of the nodes `[x_i, x_j, x_k, x_l]`.
#[inline]
pub fn fold_angle(p: &[Vector3<f64>; 4]) -> Result<f64, Collapse> {
    frame(p).map(|f| angle_of(&f))
}

#[inline(always)]
fn sym(u: &Vector3<f64>, v: &Vector3<f64>) -> Matrix3<f64> {
    u * v.transpose() + v * u.transpose()
}

/// `(m + m^T) / 2`: exactly symmetric (the diagonal is unchanged).
#[inline(always)]
fn symmetric_part(m: &Matrix3<f64>) -> Matrix3<f64> {
    (m + m.transpose()) * 0.5
}

/// The node blocks `H_ab = d2 theta / dx_a dx_b` of the Hessian of the fold angle on and
/// above the block diagonal (node order i, j, k, l; `H_il = 0`, `H_ba = H_ab^T`). The diagonal
/// blocks are exactly symmetric.
#[derive(Debug, Clone, Copy)]
struct AngleHessian {
    ii: Matrix3<f64>,
    ij: Matrix3<f64>,
    ik: Matrix3<f64>,
    jj: Matrix3<f64>,
    jk: Matrix3<f64>,
    jl: Matrix3<f64>,
    kk: Matrix3<f64>,
    kl: Matrix3<f64>,
    ll: Matrix3<f64>,
}

impl AngleHessian {
    /// Block `(a, b)`, `a <= b` (node slots 0..4 = i, j, k, l).
    #[inline(always)]
    fn upper(&self, a: usize, b: usize) -> Matrix3<f64> {
        match (a, b) {
            (0, 0) => self.ii,
            (0, 1) => self.ij,
            (0, 2) => self.ik,
            (1, 1) => self.jj,
            (1, 2) => self.jk,
            (1, 3) => self.jl,
            (2, 2) => self.kk,
            (2, 3) => self.kl,
            (3, 3) => self.ll,
            _ => Matrix3::zeros(),
        }
    }

    /// The full 12 x 12 matrix.
    fn full(&self) -> SMatrix<f64, 12, 12> {
        let mut h = SMatrix::<f64, 12, 12>::zeros();
        for a in 0..4 {
            for b in a..4 {
                let blk = self.upper(a, b);
                h.fixed_view_mut::<3, 3>(3 * a, 3 * b).copy_from(&blk);
                if a != b {
                    h.fixed_view_mut::<3, 3>(3 * b, 3 * a).copy_from(&blk.transpose());
                }
            }
        }
        h
    }
}

/// Fold angle, gradient by node and (optionally) the Hessian blocks.
type AngleDerivatives = (f64, [Vector3<f64>; 4], Option<AngleHessian>);

/// Fold angle, its gradient by node `[g_i, g_j, g_k, g_l]` and (when `with_hessian`) the
/// closed-form Hessian blocks (Liu & Paulino 2017; formulas in the module documentation).
///
/// Cost-saving rearrangements, exact in exact arithmetic: the blocks `H_ii`, `H_ik`, `H_ll`,
/// `H_lj` and `H_jj` follow the closed form; the others follow from translation invariance
/// (theta does not change when all four nodes move together, so every block row of the
/// Hessian sums to zero):
///
/// ```text
/// H_ij = -(H_ii + H_ik)                      (row i, H_il = 0)
/// H_lk = -(H_ll + H_lj)                      (row l, H_li = 0)
/// H_jk = -(H_ij^T + H_jj + H_lj^T)           (row j)
/// H_kk = -(H_ik^T + H_jk^T + H_lk^T)         (row k)
/// ```
///
/// The test `optimized_hessian_equals_the_closed_form` compares this with the closed form
/// block by block.
#[inline(always)]
fn angle_derivatives(
    p: &[Vector3<f64>; 4],
    with_hessian: bool,
) -> Result<AngleDerivatives, Collapse> {
    let f = frame(p)?;
    let theta = angle_of(&f);
    let Frame { r_ij, r_kj, r_kl, m, n, c, c2, mm, nn } = f;
    let gi = (c / mm) * m;
    let gl = (-c / nn) * n;
    let a = r_ij.dot(&r_kj) / c2;
    let b = r_kl.dot(&r_kj) / c2;
    let gj = (a - 1.0) * gi - b * gl;
    let gk = (b - 1.0) * gl - a * gi;
    let hessian = if with_hessian {
        // three divisions instead of one per component
        let (inv_mm, inv_nn, inv_c2) = (1.0 / mm, 1.0 / nn, 1.0 / c2);
        let inv_c = c * inv_c2;
        let sm = c * inv_mm * inv_mm;
        let sn = c * inv_nn * inv_nn;
        let ii = -sm * sym(&m, &r_kj.cross(&m));
        let ll = sn * sym(&n, &r_kj.cross(&n));
        let ik = m * (r_kj * (inv_mm * inv_c)).transpose() + sm * sym(&m, &r_ij.cross(&m));
        let lj = n * (r_kj * (inv_nn * inv_c)).transpose() - sn * sym(&n, &r_kl.cross(&n));
        let ij = -(ii + ik);
        let lk = -(ll + lj);
        let da_j = ((2.0 * a - 1.0) * r_kj - r_ij) * inv_c2;
        let db_j = (2.0 * b * r_kj - r_kl) * inv_c2;
        let jj = gi * da_j.transpose() + (a - 1.0) * ij - gl * db_j.transpose() - b * lj;
        let jl = lj.transpose();
        let kl = lk.transpose();
        let jk = -(ij.transpose() + jj + jl);
        let kk = -(ik.transpose() + jk.transpose() + kl);
        Some(AngleHessian {
            ii,
            ij,
            ik,
            jj: symmetric_part(&jj),
            jk,
            jl,
            kk: symmetric_part(&kk),
            kl,
            ll,
        })
    } else {
        None
    };
    Ok((theta, [gi, gj, gk, gl], hessian))
}

/// Fold angle with its gradient and, when `with_hessian`, its closed-form Hessian.
pub fn fold_angle_derivatives(
    p: &[Vector3<f64>; 4],
    with_hessian: bool,
) -> Result<FoldAngle, Collapse> {
    let (theta, g, h) = angle_derivatives(p, with_hessian)?;
    let mut gradient = SVector::<f64, 12>::zeros();
    for (s, gs) in g.iter().enumerate() {
        gradient.fixed_rows_mut::<3>(3 * s).copy_from(gs);
    }
    Ok(FoldAngle { theta, gradient, hessian: h.map(|h| h.full()) })
}

impl Hinge {
    #[inline(always)]
    fn positions(&self, x: &[f64]) -> [Vector3<f64>; 4] {
        let [i, j, k, l] = self.nodes;
        [node_position(x, i), node_position(x, j), node_position(x, k), node_position(x, l)]
    }

    #[cold]
    fn collapsed(&self, c: Collapse) -> ElementError {
        ElementError::CollapsedHinge { index: None, nodes: self.nodes, what: c.describe() }
    }

    /// The smaller sine of the two wing-axis angles, `min(|m| / (|r_ij| |r_kj|), |n| / (|r_kl|
    /// |r_kj|))` (0 where the axis or a wing has zero length): how near the hinge is to the
    /// collapse [`COLLAPSE_SINE`] rejects. The angle's gradient grows as its inverse.
    pub fn wing_sine(&self, x: &[f64]) -> f64 {
        let [xi, xj, xk, xl] = self.positions(x);
        let (r_ij, r_kj, r_kl) = (xi - xj, xk - xj, xk - xl);
        let sine = |a: Vector3<f64>| {
            let d = a.norm() * r_kj.norm();
            if d > 0.0 {
                a.cross(&r_kj).norm() / d
            } else {
                0.0
            }
        };
        sine(r_ij).min(sine(r_kl))
    }

    /// Current fold angle in `[0, 2 pi)`, rad.
    #[inline]
    pub fn angle(&self, x: &[f64]) -> Result<f64, ElementError> {
        fold_angle(&self.positions(x)).map_err(|c| self.collapsed(c))
    }

    /// Moment `k (theta - theta0)` (or the law's), N m.
    pub fn moment(&self, x: &[f64]) -> Result<f64, ElementError> {
        Ok(self.values(self.angle(x)?).1)
    }

    /// `(E, M, dM/dtheta)` of its law at the angle `theta`.
    #[inline(always)]
    pub fn values(&self, theta: f64) -> (f64, f64, f64) {
        self.law.evaluate(self.stiffness, self.rest_angle, theta)
    }

    /// Energy, gradient and (optionally) Hessian with respect to the 12 node coordinates.
    pub fn derivatives(
        &self,
        x: &[f64],
        with_hessian: bool,
    ) -> Result<Derivatives<12>, ElementError> {
        let mut hess = None;
        let (energy, g) = if with_hessian {
            let mut blocks = [[Matrix3::zeros(); 4]; 4];
            let eg = self.tangent_blocks(x, &mut blocks)?;
            let h = hess.insert(SMatrix::<f64, 12, 12>::zeros());
            for (a, row) in blocks.iter().enumerate() {
                for (b, blk) in row.iter().enumerate() {
                    h.fixed_view_mut::<3, 3>(3 * a, 3 * b).copy_from(blk);
                }
            }
            eg
        } else {
            self.energy_gradient(x)?
        };
        let mut grad = SVector::<f64, 12>::zeros();
        for (s, gs) in g.iter().enumerate() {
            grad.fixed_rows_mut::<3>(3 * s).copy_from(gs);
        }
        Ok((energy, grad, hess))
    }

    /// Energy `1/2 k (theta - theta0)^2` and its gradient `k (theta - theta0) grad theta`,
    /// by node `[i, j, k, l]` (the 12-vector of [`Hinge::derivatives`] in blocks of 3).
    #[inline]
    pub fn energy_gradient(&self, x: &[f64]) -> Result<(f64, [Vector3<f64>; 4]), ElementError> {
        let (theta, g, _) =
            angle_derivatives(&self.positions(x), false).map_err(|c| self.collapsed(c))?;
        let (energy, moment, _) = self.values(theta);
        Ok((energy, g.map(|v| moment * v)))
    }

    /// Energy and gradient as [`Hinge::energy_gradient`], and the element stiffness
    /// `K = k grad theta grad theta^T + k (theta - theta0) Hess theta` by node blocks, without
    /// forming the 12 x 12 matrix: `blocks[a][b] = K_ab` for the node slots 0..4 = i, j, k, l.
    ///
    /// Every block is computed as `(k g_a) g_b^T + k (theta - theta0) H_ab` entry by entry, the
    /// rounding of the 12 x 12 product `(k g) g^T`, so `K_ba = K_ab^T` up to round-off (the
    /// `g g^T` part of a block and of its mirror round differently); `Hess theta` itself is
    /// exactly symmetric.
    #[inline]
    pub fn tangent_blocks(
        &self,
        x: &[f64],
        blocks: &mut [[Matrix3<f64>; 4]; 4],
    ) -> Result<(f64, [Vector3<f64>; 4]), ElementError> {
        let (theta, g, h) =
            angle_derivatives(&self.positions(x), true).map_err(|c| self.collapsed(c))?;
        let Some(h) = h else { unreachable!("the Hessian was asked for") };
        let (energy, kdt, k) = self.values(theta);
        let kg = g.map(|v| k * v);
        let mut pair = |a: usize, b: usize, hab: &Matrix3<f64>| {
            blocks[a][b] = kg[a] * g[b].transpose() + kdt * hab;
            if a != b {
                blocks[b][a] = kg[b] * g[a].transpose() + kdt * hab.transpose();
            }
        };
        pair(0, 0, &h.ii);
        pair(0, 1, &h.ij);
        pair(0, 2, &h.ik);
        pair(0, 3, &Matrix3::zeros());
        pair(1, 1, &h.jj);
        pair(1, 2, &h.jk);
        pair(1, 3, &h.jl);
        pair(2, 2, &h.kk);
        pair(2, 3, &h.kl);
        pair(3, 3, &h.ll);
        Ok((energy, g.map(|v| kdt * v)))
    }

    /// The Gauss-Newton part of [`Hinge::tangent_blocks`]: `K_ab = k g_a g_b^T` (`g = grad
    /// theta`), without the curvature term `k (theta - theta0) Hess theta`. Positive
    /// semi-definite; the convexified tangent of Newton's fall-back uses it.
    #[inline]
    pub fn gauss_newton_blocks(
        &self,
        x: &[f64],
        blocks: &mut [[Matrix3<f64>; 4]; 4],
    ) -> Result<(f64, [Vector3<f64>; 4]), ElementError> {
        let (theta, g, _) =
            angle_derivatives(&self.positions(x), false).map_err(|c| self.collapsed(c))?;
        let (energy, kdt, k) = self.values(theta);
        for (a, row) in blocks.iter_mut().enumerate() {
            for (b, blk) in row.iter_mut().enumerate() {
                *blk = (k * g[a]) * g[b].transpose();
            }
        }
        Ok((energy, g.map(|v| kdt * v)))
    }
}

#[cfg(test)]
#[path = "hinge_tests.rs"]
mod tests;
