//! Element kernels of the third derivative of the energy: closed form for axial springs (bars
//! and active bars), forward-mode hyper-hyper-dual numbers (num-dual) over a generic-scalar
//! fold angle for hinges.
//!
//! Axial spring `E = 1/2 k (L - L0)^2`, `d = x_j - x_i`, `L = |d|`, `e = d/L`. Its Hessian block
//! is `H = k I - k L0 (I - e e^T)/L`, so along a relative motion `w = v_j - v_i`
//!
//! ```text
//! dH[w] = (k L0 / L^2) ((e.w) I + w e^T + e w^T - 3 (e.w) e e^T)
//! a^T dH[w] b = (k L0 / L^2) ((e.w)(a.b) + (a.w)(e.b) + (e.a)(w.b) - 3 (e.a)(e.b)(e.w))
//! ```
//!
//! (symmetric in `a`, `b`, `w`: it is the third derivative `D^3 E[a, b, w]`). The element
//! matrix is `[[dH, -dH], [-dH, dH]]`.
//!
//! Hinge `E = 1/2 k (theta - theta0)^2`: the fold angle of `model::element::hinge` written for
//! any [`DualNum`] scalar. `atan2` is evaluated as `theta_0 + atan(y/x)` with the argument
//! rotated by the real angle `theta_0` (`y = s c0 - c s0`, `x = c c0 + s s0`, real part of `x`
//! is `s0^2 + c0^2 > 0` and of `y` exactly zero), so the derivatives stay exact at fold angles
//! of 90 degrees, where num-dual's own `atan2` divides by `cos theta = 0`. Seeding every
//! coordinate with `x + eps1 phi + eps2 psi + eps3 v` gives `D^3 E[phi, psi, v]` as the
//! `eps1 eps2 eps3` part of one energy evaluation.

use crate::model::element::ElementError;
use crate::model::{ActiveBar, Bar, Hinge};
use nalgebra::{Matrix3, SMatrix, Vector3};
use num_dual::{DualNum, HyperHyperDual64};
use std::f64::consts::PI;

/// A 3-vector of any scalar.
pub type Vec3<T> = [T; 3];

#[inline(always)]
fn sub<T: DualNum<Primitive = f64> + Copy>(a: Vec3<T>, b: Vec3<T>) -> Vec3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
fn dot<T: DualNum<Primitive = f64> + Copy>(a: Vec3<T>, b: Vec3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross<T: DualNum<Primitive = f64> + Copy>(a: Vec3<T>, b: Vec3<T>) -> Vec3<T> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// The fold angle `theta` in `[0, 2 pi)` (flat = pi) of the nodes `[x_i, x_j, x_k, x_l]` for any
/// scalar: `theta = mod(atan2(|r_kj| (m . r_kl), m . n), 2 pi)` as in
/// [`crate::model::element::fold_angle`], with `atan2` rotated by its real value (module
/// documentation). The caller checks for collapse (the `f64` kernel does).
pub fn fold_angle_generic<T: DualNum<Primitive = f64> + Copy>(p: &[Vec3<T>; 4]) -> T {
    let [xi, xj, xk, xl] = *p;
    let r_ij = sub(xi, xj);
    let r_kj = sub(xk, xj);
    let r_kl = sub(xk, xl);
    let m = cross(r_ij, r_kj);
    let n = cross(r_kj, r_kl);
    let s = dot(r_kj, r_kj).sqrt() * dot(m, r_kl);
    let c = dot(m, n);
    let (s0, c0) = (s.re(), c.re());
    let mut base = s0.atan2(c0);
    if base < 0.0 {
        base += 2.0 * PI;
    }
    let y = s * c0 - c * s0;
    let x = c * c0 + s * s0;
    (y / x).atan() + base
}

/// Hinge energy `1/2 k (theta - theta0)^2` for any scalar.
pub fn hinge_energy_generic<T: DualNum<Primitive = f64> + Copy>(
    p: &[Vec3<T>; 4],
    stiffness: f64,
    rest_angle: f64,
) -> T {
    let d = fold_angle_generic(p) - rest_angle;
    d * d * (0.5 * stiffness)
}

/// Local coordinates of a hinge's nodes, and the hinge's collapse check.
pub(super) fn hinge_local(h: &Hinge, x: &[f64]) -> Result<[Vector3<f64>; 4], ElementError> {
    h.angle(x)?;
    Ok(h.nodes.map(|n| node(x, n)))
}

/// `D^3 E[a, b, w]` of a hinge at local node positions `p` (checked), local directions by node.
pub(super) fn hinge_third(
    h: &Hinge,
    p: &[Vector3<f64>; 4],
    a: &[Vector3<f64>; 4],
    b: &[Vector3<f64>; 4],
    w: &[Vector3<f64>; 4],
) -> f64 {
    let q: [Vec3<HyperHyperDual64>; 4] = std::array::from_fn(|s| {
        std::array::from_fn(|c| {
            HyperHyperDual64::new(p[s][c], a[s][c], b[s][c], w[s][c], 0.0, 0.0, 0.0, 0.0)
        })
    });
    hinge_energy_generic(&q, h.stiffness, h.rest_angle).eps1eps2eps3
}

/// The 12 x 12 element matrix `dK_e[v] = d/dt K_e(x + t v)` of a hinge (node order i, j, k, l),
/// from 78 hyper-hyper-dual evaluations `D^3 E[e_r, e_c, v]`.
pub fn hinge_hessian_derivative(
    h: &Hinge,
    x: &[f64],
    v: &[f64],
) -> Result<SMatrix<f64, 12, 12>, ElementError> {
    let p = hinge_local(h, x)?;
    let w = h.nodes.map(|n| node(v, n));
    let unit = |r: usize| -> [Vector3<f64>; 4] {
        let mut u = [Vector3::zeros(); 4];
        u[r / 3][r % 3] = 1.0;
        u
    };
    let mut out = SMatrix::<f64, 12, 12>::zeros();
    for r in 0..12 {
        for c in r..12 {
            let t = hinge_third(h, &p, &unit(r), &unit(c), &w);
            out[(r, c)] = t;
            out[(c, r)] = t;
        }
    }
    Ok(out)
}

/// Geometry of an axial spring from `i` to `j`: `(e, L)`, or `None` for zero length.
#[inline]
pub(super) fn axial_frame(xi: Vector3<f64>, xj: Vector3<f64>) -> Option<(Vector3<f64>, f64)> {
    let d = xj - xi;
    let l = d.norm();
    (l > 0.0).then(|| (d / l, l))
}

/// `a^T dH[w] b` of an axial spring (module documentation), `a`, `b`, `w` relative motions
/// `u_j - u_i`.
#[inline]
pub(super) fn axial_third(
    e: &Vector3<f64>,
    l: f64,
    k: f64,
    l0: f64,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    w: &Vector3<f64>,
) -> f64 {
    let (ea, eb, ew) = (e.dot(a), e.dot(b), e.dot(w));
    k * l0 / (l * l) * (ew * a.dot(b) + a.dot(w) * eb + ea * w.dot(b) - 3.0 * ea * eb * ew)
}

/// The vector `g` with `g . w = a^T dH[w] b` (the gradient of the form over the relative motion).
#[inline]
pub(super) fn axial_third_gradient(
    e: &Vector3<f64>,
    l: f64,
    k: f64,
    l0: f64,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
) -> Vector3<f64> {
    let (ea, eb) = (e.dot(a), e.dot(b));
    (k * l0 / (l * l)) * ((a.dot(b) - 3.0 * ea * eb) * e + eb * a + ea * b)
}

/// The block `dH[w]` of an axial spring.
#[inline]
pub(super) fn axial_third_block(
    e: &Vector3<f64>,
    l: f64,
    k: f64,
    l0: f64,
    w: &Vector3<f64>,
) -> Matrix3<f64> {
    let ew = e.dot(w);
    (k * l0 / (l * l))
        * (ew * Matrix3::identity() + w * e.transpose() + e * w.transpose()
            - 3.0 * ew * e * e.transpose())
}

/// The 6 x 6 element matrix `[[dH, -dH], [-dH, dH]]` of an axial spring (`k`, `L0`) between
/// `xi` and `xj` moving along `(vi, vj)`; `None` for zero length.
pub fn axial_hessian_derivative(
    xi: Vector3<f64>,
    xj: Vector3<f64>,
    k: f64,
    rest_length: f64,
    vi: Vector3<f64>,
    vj: Vector3<f64>,
) -> Option<SMatrix<f64, 6, 6>> {
    let (e, l) = axial_frame(xi, xj)?;
    let h = axial_third_block(&e, l, k, rest_length, &(vj - vi));
    let mut m = SMatrix::<f64, 6, 6>::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&h);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&h);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-h));
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-h));
    Some(m)
}

/// [`axial_hessian_derivative`] of a bar in configuration `x` along `v` (full vectors).
pub fn bar_hessian_derivative(
    bar: &Bar,
    x: &[f64],
    v: &[f64],
) -> Result<SMatrix<f64, 6, 6>, ElementError> {
    axial_element("bar", bar.nodes, bar.stiffness, bar.rest_length, x, v)
}

/// [`axial_hessian_derivative`] of an active bar (rate `K`, current stress-free length) in
/// the coordinates of its two end points (`x` and `v` full vectors, interpolated).
pub fn active_bar_hessian_derivative(
    a: &ActiveBar,
    x: &[f64],
    v: &[f64],
) -> Result<SMatrix<f64, 6, 6>, ElementError> {
    let ([xa, xb], [va, vb]) = (a.end_positions(x), a.end_positions(v));
    axial_hessian_derivative(xa, xb, a.rate(), a.rest_length, va, vb).ok_or(
        ElementError::CollapsedBar { kind: "active bar", index: None, nodes: a.main_nodes() },
    )
}

fn axial_element(
    kind: &'static str,
    nodes: [usize; 2],
    k: f64,
    rest_length: f64,
    x: &[f64],
    v: &[f64],
) -> Result<SMatrix<f64, 6, 6>, ElementError> {
    let [i, j] = nodes;
    axial_hessian_derivative(node(x, i), node(x, j), k, rest_length, node(v, i), node(v, j))
        .ok_or(ElementError::CollapsedBar { kind, index: None, nodes })
}

/// Node `n` of a flattened vector.
#[inline(always)]
pub(super) fn node(v: &[f64], n: usize) -> Vector3<f64> {
    Vector3::new(v[3 * n], v[3 * n + 1], v[3 * n + 2])
}
