//! Exact derivatives of the assembled tangent `K(x, p) = d^2 Pi / dx^2`.
//!
//! * Along a motion `v` of the configuration (the third derivative of the energy contracted
//!   with `v`; the load term of `Pi` is linear in `x` and drops out):
//!
//!   ```text
//!   dK[v] = d/dt K(x + t v) |_{t=0},      phi^T dK[v] psi = D^3 Pi(x)[phi, psi, v]
//!   ```
//!
//!   Bars and active bars in closed form, hinges by forward-mode hyper-hyper-dual numbers over a
//!   generic-scalar fold angle ([`kernels`]). Exact to round-off, no step size.
//! * With respect to an element parameter ([`Parameter`]), at fixed `x`:
//!   `dK_e/dk = K_e/k` for a bar (written without dividing by `k`:
//!   `e e^T + (1 - L0/L)(I - e e^T)`), a hinge (`g g^T + (theta - theta0) Hess theta`) and an active
//!   bar's rate; `dH/dL0 = -(k/L)(I - e e^T)` for a bar's or active bar's stress-free length;
//!   `dK_e/dtheta0 = -k Hess theta` for a hinge's rest angle.
//!
//! Every function works element by element on full-length vectors (`3 n`, flattened like `x`),
//! without assembling: the scalar `phi^T dK psi`, the small matrix `Phi^T dK Phi` of a block of
//! vectors (what eigenvalue-cluster derivatives need), the gradient `w` of `phi^T K(x) psi` over
//! `x` (so that `phi^T dK[v] psi = w . v` for any number of directions `v`: one adjoint solve
//! instead of one state derivative per parameter), and the sparse matrix on the free DOFs of a
//! [`DofMap`]. For a supported tangent pass vectors that are zero on the prescribed DOFs.

mod end_weight;
pub mod kernels;

use crate::model::element::{fold_angle_derivatives, Attachment, ElementError};
use crate::model::{ActuatorState, DofMap, Model};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, MatRef};
use kernels::{
    axial_frame, axial_third, axial_third_block, axial_third_gradient, hinge_third, node,
};
use nalgebra::{Matrix3, SMatrix, Vector3};
use thiserror::Error;

pub use kernels::{
    active_bar_hessian_derivative, axial_hessian_derivative, bar_hessian_derivative,
    fold_angle_generic, hinge_energy_generic, hinge_hessian_derivative,
};

/// Why a tangent derivative cannot be computed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DerivativeError {
    /// An element is collapsed in the configuration.
    #[error(transparent)]
    Element(#[from] ElementError),
    /// A vector of the wrong length.
    #[error("{what} has length {found}, expected {expected}")]
    Length {
        /// Which vector.
        what: &'static str,
        /// Its length.
        found: usize,
        /// The expected length.
        expected: usize,
    },
    /// A parameter that names an element the model does not have.
    #[error("parameter {parameter:?} is out of range: the model has {count} such elements")]
    Parameter {
        /// The parameter.
        parameter: Parameter,
        /// Number of elements of that kind.
        count: usize,
    },
    /// An eigen solve failed.
    #[error("eigen solve failed: {0}")]
    Eigen(String),
    /// The sparse matrix could not be built.
    #[error("sparse assembly failed: {0}")]
    Sparse(String),
}

/// An element parameter the tangent depends on explicitly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Parameter {
    /// Axial stiffness `k` of bar `i`, N/m.
    BarStiffness(usize),
    /// Stress-free length `L0` of bar `i`, m.
    BarRestLength(usize),
    /// Spring rate `K` of active bar `i`, N/m (chain with `CoilSpring::rate` for coil data).
    ActuatorRate(usize),
    /// Current stress-free length of active bar `i`, m.
    ActuatorRestLength(usize),
    /// Rotational stiffness `k` of hinge `i`, N m/rad.
    HingeStiffness(usize),
    /// Rest angle `theta0` of hinge `i`, rad.
    HingeRestAngle(usize),
    /// Interpolation weight `node` (0..4) of end `end` (0, 1) of active bar `actuator`: its
    /// end moves along the mesh ([`end_weight`]).
    ActuatorEndWeight {
        /// Active bar index.
        actuator: usize,
        /// 0 for the first end, 1 for the second.
        end: usize,
        /// Slot of the weight in the end's attachment (0..4).
        node: usize,
    },
}

/// The ends of an axial spring: a bar's two nodes, or an active bar's attachments (borrowed:
/// an attachment is a fixed-capacity array, too large to copy per bar).
#[derive(Clone, Copy)]
enum Ends<'m> {
    Nodes([usize; 2]),
    Attached(&'m [Attachment; 2]),
}

impl Ends<'_> {
    /// Relative motion `u_b - u_a` of the ends.
    #[inline]
    fn relative(&self, u: &[f64]) -> Vector3<f64> {
        match self {
            Ends::Nodes([i, j]) => node(u, *j) - node(u, *i),
            Ends::Attached(a) => relative(u, a),
        }
    }

    /// Adds `+g` on the second end and `-g` on the first (spread by the weights).
    #[inline]
    fn spread(&self, g: &Vector3<f64>, out: &mut [f64]) {
        match self {
            Ends::Nodes([i, j]) => {
                for c in 0..3 {
                    out[3 * j + c] += g[c];
                    out[3 * i + c] += -g[c];
                }
            }
            Ends::Attached(a) => {
                a[1].spread(g, out);
                a[0].spread(&-g, out);
            }
        }
    }

    /// Every weighted node with its signed weight (`-w` first end, `+w` second).
    fn signed(&self) -> Vec<(usize, f64)> {
        match self {
            Ends::Nodes([i, j]) => vec![(*i, -1.0), (*j, 1.0)],
            Ends::Attached(a) => signed(a),
        }
    }
}

/// An axial spring (bar or active bar) at the configuration.
struct Axial<'m> {
    ends: Ends<'m>,
    e: Vector3<f64>,
    l: f64,
    k: f64,
    l0: f64,
}

/// The elements of a model at a configuration, checked once.
struct Prepared<'m> {
    model: &'m Model,
    axial: Vec<Axial<'m>>,
    hinges: Vec<[Vector3<f64>; 4]>,
}

fn check_length(what: &'static str, v: &[f64], n: usize) -> Result<(), DerivativeError> {
    check_count(what, v.len(), n)
}

fn check_count(what: &'static str, found: usize, n: usize) -> Result<(), DerivativeError> {
    if found == n {
        Ok(())
    } else {
        Err(DerivativeError::Length { what, found, expected: n })
    }
}

impl<'m> Prepared<'m> {
    fn new(model: &'m Model, x: &[f64]) -> Result<Self, DerivativeError> {
        check_length("configuration x", x, model.dof_count())?;
        let mut axial = Vec::with_capacity(model.bars.len() + model.actuators.len());
        for (i, b) in model.bars.iter().enumerate() {
            let (e, l) = axial_frame(node(x, b.nodes[0]), node(x, b.nodes[1])).ok_or(
                ElementError::CollapsedBar { kind: "bar", index: Some(i), nodes: b.nodes },
            )?;
            let ends = Ends::Nodes(b.nodes);
            axial.push(Axial { ends, e, l, k: b.stiffness, l0: b.rest_length });
        }
        for (i, a) in model.actuators.iter().enumerate() {
            let [xa, xb] = a.end_positions(x);
            let (e, l) = axial_frame(xa, xb).ok_or(ElementError::CollapsedBar {
                kind: "active bar",
                index: Some(i),
                nodes: a.main_nodes(),
            })?;
            let ends = Ends::Attached(&a.ends);
            axial.push(Axial { ends, e, l, k: a.rate(), l0: a.rest_length });
        }
        let hinges = model
            .hinges
            .iter()
            .enumerate()
            .map(|(i, h)| kernels::hinge_local(h, x).map_err(|e| e.at(i)))
            .collect::<Result<_, _>>()?;
        Ok(Self { model, axial, hinges })
    }
}

/// Relative motion `u_b - u_a` of the ends of an axial spring.
#[inline]
fn relative(u: &[f64], ends: &[Attachment; 2]) -> Vector3<f64> {
    ends[1].position(u) - ends[0].position(u)
}

/// The columns of a `3 n x r` matrix as vectors.
fn columns(modes: MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..modes.ncols()).map(|j| (0..modes.nrows()).map(|i| modes[(i, j)]).collect()).collect()
}

/// `phi^T dK[v] psi = D^3 Pi(x)[phi, psi, v]` (all vectors of length `3 n`), N/m per m of `v`.
pub fn directional_form(
    model: &Model,
    x: &[f64],
    v: &[f64],
    phi: &[f64],
    psi: &[f64],
) -> Result<f64, DerivativeError> {
    let n = model.dof_count();
    check_length("direction v", v, n)?;
    check_length("phi", phi, n)?;
    check_length("psi", psi, n)?;
    let p = Prepared::new(model, x)?;
    Ok(form(&p, v, phi, psi))
}

fn form(p: &Prepared, v: &[f64], phi: &[f64], psi: &[f64]) -> f64 {
    let mut sum = 0.0;
    for s in &p.axial {
        let (a, b, w) = (s.ends.relative(phi), s.ends.relative(psi), s.ends.relative(v));
        sum += axial_third(&s.e, s.l, s.k, s.l0, &a, &b, &w);
    }
    for (h, q) in p.model.hinges.iter().zip(&p.hinges) {
        let [a, b, w] = [phi, psi, v].map(|u| h.nodes.map(|m| node(u, m)));
        sum += hinge_third(h, q, &a, &b, &w);
    }
    sum
}

/// The symmetric `r x r` matrix `Phi^T dK[v] Phi` of the columns of `modes` (`3 n x r`).
pub fn directional_block(
    model: &Model,
    x: &[f64],
    v: &[f64],
    modes: MatRef<'_, f64>,
) -> Result<Mat<f64>, DerivativeError> {
    let n = model.dof_count();
    check_length("direction v", v, n)?;
    check_count("mode block rows", modes.nrows(), n)?;
    let p = Prepared::new(model, x)?;
    let cols = columns(modes);
    let r = cols.len();
    let mut out = Mat::zeros(r, r);
    for s in &p.axial {
        let w = s.ends.relative(v);
        let a: Vec<_> = cols.iter().map(|c| s.ends.relative(c)).collect();
        for i in 0..r {
            for j in i..r {
                out[(i, j)] += axial_third(&s.e, s.l, s.k, s.l0, &a[i], &a[j], &w);
            }
        }
    }
    for (h, q) in p.model.hinges.iter().zip(&p.hinges) {
        let w = h.nodes.map(|m| node(v, m));
        let a: Vec<_> = cols.iter().map(|c| h.nodes.map(|m| node(c, m))).collect();
        for i in 0..r {
            for j in i..r {
                out[(i, j)] += hinge_third(h, q, &a[i], &a[j], &w);
            }
        }
    }
    for i in 0..r {
        for j in 0..i {
            out[(i, j)] = out[(j, i)];
        }
    }
    Ok(out)
}

/// The gradient `w = d/dx (phi^T K(x) psi)` (length `3 n`): `phi^T dK[v] psi = w . v` for
/// every `v`. Hinges: 12 hyper-hyper-dual evaluations each.
pub fn form_gradient(
    model: &Model,
    x: &[f64],
    phi: &[f64],
    psi: &[f64],
) -> Result<Vec<f64>, DerivativeError> {
    let n = model.dof_count();
    check_length("phi", phi, n)?;
    check_length("psi", psi, n)?;
    let p = Prepared::new(model, x)?;
    let mut out = vec![0.0; n];
    for s in &p.axial {
        let (a, b) = (s.ends.relative(phi), s.ends.relative(psi));
        let g = axial_third_gradient(&s.e, s.l, s.k, s.l0, &a, &b);
        s.ends.spread(&g, &mut out);
    }
    for (h, q) in p.model.hinges.iter().zip(&p.hinges) {
        let [a, b] = [phi, psi].map(|u| h.nodes.map(|m| node(u, m)));
        for r in 0..12 {
            let mut w = [Vector3::zeros(); 4];
            w[r / 3][r % 3] = 1.0;
            out[3 * h.nodes[r / 3] + r % 3] += hinge_third(h, q, &a, &b, &w);
        }
    }
    Ok(out)
}

/// Adds a local element matrix over `nodes` (3 DOFs each) to triplets on the free DOFs.
fn push_local(
    t: &mut Vec<Triplet<usize, usize, f64>>,
    dofs: &DofMap,
    nodes: &[usize],
    local: impl Fn(usize, usize) -> f64,
) {
    for (a, &na) in nodes.iter().enumerate() {
        for (b, &nb) in nodes.iter().enumerate() {
            for r in 0..3 {
                let Some(fr) = dofs.free_index(3 * na + r) else { continue };
                for c in 0..3 {
                    let Some(fc) = dofs.free_index(3 * nb + c) else { continue };
                    t.push(Triplet::new(fr, fc, local(3 * a + r, 3 * b + c)));
                }
            }
        }
    }
}

/// Adds the axial element matrix `W^T [[H, -H], [-H, H]] W` over the nodes of its two
/// ends (interpolation weights `W`) to triplets on the free DOFs.
fn push_axial(
    t: &mut Vec<Triplet<usize, usize, f64>>,
    dofs: &DofMap,
    signed: &[(usize, f64)],
    h: &Matrix3<f64>,
) {
    let nodes: Vec<usize> = signed.iter().map(|s| s.0).collect();
    push_local(t, dofs, &nodes, |r, c| signed[r / 3].1 * signed[c / 3].1 * h[(r % 3, c % 3)]);
}

/// Every weighted node slot of the two ends with its signed weight, `-w` (first end) or `+w`
/// (second).
fn signed(ends: &[Attachment; 2]) -> Vec<(usize, f64)> {
    (0..2)
        .flat_map(|e| {
            let sign = if e == 0 { -1.0 } else { 1.0 };
            ends[e].nodes().iter().zip(ends[e].weights()).map(move |(&n, &w)| (n, sign * w))
        })
        .filter(|(_, w)| *w != 0.0)
        .collect()
}

fn sparse(
    dofs: &DofMap,
    t: &[Triplet<usize, usize, f64>],
) -> Result<SparseColMat<usize, f64>, DerivativeError> {
    let nf = dofs.free_count();
    SparseColMat::try_new_from_triplets(nf, nf, t)
        .map_err(|e| DerivativeError::Sparse(format!("{e:?}")))
}

/// `dK[v]` on the free DOFs of `dofs` (full symmetric CSC, duplicates summed).
pub fn hessian_derivative(
    model: &Model,
    x: &[f64],
    v: &[f64],
    dofs: &DofMap,
) -> Result<SparseColMat<usize, f64>, DerivativeError> {
    check_length("direction v", v, model.dof_count())?;
    check_count("DOF map", dofs.dof_count(), model.dof_count())?;
    let p = Prepared::new(model, x)?;
    let mut t = Vec::new();
    for s in &p.axial {
        let h = axial_third_block(&s.e, s.l, s.k, s.l0, &s.ends.relative(v));
        push_axial(&mut t, dofs, &s.ends.signed(), &h);
    }
    for h in &model.hinges {
        let k = hinge_hessian_derivative(h, x, v)?;
        push_local(&mut t, dofs, &h.nodes, |r, c| k[(r, c)]);
    }
    sparse(dofs, &t)
}

/// The local matrix `dK_e/dp` of the element that `p` names.
enum Local {
    /// Ends and block `H'` of `[[H', -H'], [-H', H']]`.
    Axial(Box<[Attachment; 2]>, Matrix3<f64>),
    /// Nodes and the 12 x 12 matrix.
    Hinge([usize; 4], Box<SMatrix<f64, 12, 12>>),
    /// An active bar's change with one end weight.
    EndWeight(Box<end_weight::EndWeight>),
}

fn parameter_local(model: &Model, x: &[f64], p: Parameter) -> Result<Local, DerivativeError> {
    check_length("configuration x", x, model.dof_count())?;
    let out_of_range = |count| DerivativeError::Parameter { parameter: p, count };
    let axial = |ends: [Attachment; 2], k: f64, l0: f64, kind: &'static str, index: usize| {
        let (e, l) = axial_frame(ends[0].position(x), ends[1].position(x)).ok_or(
            ElementError::CollapsedBar {
                kind,
                index: Some(index),
                nodes: ends.map(|a| a.main_node()),
            },
        )?;
        let eet = e * e.transpose();
        let q = Matrix3::identity() - eet;
        let h = match p {
            Parameter::BarStiffness(_) | Parameter::ActuatorRate(_) => eet + (1.0 - l0 / l) * q,
            _ => -(k / l) * q,
        };
        Ok::<_, DerivativeError>(Local::Axial(Box::new(ends), h))
    };
    match p {
        Parameter::BarStiffness(i) | Parameter::BarRestLength(i) => {
            let b = model.bars.get(i).ok_or_else(|| out_of_range(model.bars.len()))?;
            axial(b.nodes.map(Attachment::node), b.stiffness, b.rest_length, "bar", i)
        }
        Parameter::ActuatorRate(i) | Parameter::ActuatorRestLength(i) => {
            let a = model.actuators.get(i).ok_or_else(|| out_of_range(model.actuators.len()))?;
            axial(a.ends, a.rate(), a.rest_length, "active bar", i)
        }
        Parameter::HingeStiffness(i) | Parameter::HingeRestAngle(i) => {
            let h = model.hinges.get(i).ok_or_else(|| out_of_range(model.hinges.len()))?;
            let pos = kernels::hinge_local(h, x).map_err(|e| e.at(i))?;
            let f = fold_angle_derivatives(&pos, true).map_err(|_| {
                ElementError::CollapsedHinge { index: Some(i), nodes: h.nodes, what: "collapsed" }
            })?;
            let Some(hess) = f.hessian else { unreachable!("the Hessian was asked for") };
            let m = match p {
                Parameter::HingeStiffness(_) => {
                    f.gradient * f.gradient.transpose() + (f.theta - h.rest_angle) * hess
                }
                _ => -h.stiffness * hess,
            };
            Ok(Local::Hinge(h.nodes, Box::new(m)))
        }
        Parameter::ActuatorEndWeight { actuator, end, node } => {
            let a =
                model.actuators.get(actuator).ok_or_else(|| out_of_range(model.actuators.len()))?;
            if end > 1 || node >= a.ends[end].len() {
                return Err(out_of_range(model.actuators.len()));
            }
            Ok(Local::EndWeight(Box::new(end_weight::EndWeight::new(a, actuator, x, end, node)?)))
        }
    }
}

impl Local {
    fn form(&self, phi: &[f64], psi: &[f64]) -> f64 {
        match self {
            Local::Axial(ends, h) => relative(phi, ends).dot(&(h * relative(psi, ends))),
            Local::EndWeight(w) => w.form(phi, psi),
            Local::Hinge(nodes, m) => {
                let gather =
                    |u: &[f64]| SMatrix::<f64, 12, 1>::from_fn(|r, _| u[3 * nodes[r / 3] + r % 3]);
                gather(phi).dot(&(**m * gather(psi)))
            }
        }
    }
}

/// `phi^T (dK/dp) psi` at fixed `x` for one element parameter.
pub fn parameter_form(
    model: &Model,
    x: &[f64],
    p: Parameter,
    phi: &[f64],
    psi: &[f64],
) -> Result<f64, DerivativeError> {
    check_length("phi", phi, model.dof_count())?;
    check_length("psi", psi, model.dof_count())?;
    Ok(parameter_local(model, x, p)?.form(phi, psi))
}

/// The symmetric `r x r` matrix `Phi^T (dK/dp) Phi` of the columns of `modes` (`3 n x r`).
pub fn parameter_block(
    model: &Model,
    x: &[f64],
    p: Parameter,
    modes: MatRef<'_, f64>,
) -> Result<Mat<f64>, DerivativeError> {
    combination_block(model, x, &[(p, 1.0)], modes)
}

/// `Phi^T (sum_i c_i dK/dp_i) Phi` for weighted parameters `(p_i, c_i)` (a design direction's
/// explicit part), with one copy of the modes for all of them.
pub fn combination_block(
    model: &Model,
    x: &[f64],
    parameters: &[(Parameter, f64)],
    modes: MatRef<'_, f64>,
) -> Result<Mat<f64>, DerivativeError> {
    check_count("mode block rows", modes.nrows(), model.dof_count())?;
    let cols = columns(modes);
    let r = cols.len();
    let mut out = Mat::zeros(r, r);
    for &(p, weight) in parameters {
        let local = parameter_local(model, x, p)?;
        for i in 0..r {
            for j in i..r {
                out[(i, j)] += weight * local.form(&cols[i], &cols[j]);
            }
        }
    }
    for i in 0..r {
        for j in 0..i {
            out[(i, j)] = out[(j, i)];
        }
    }
    Ok(out)
}

/// `dK/dp` on the free DOFs of `dofs` (full symmetric CSC).
pub fn parameter_hessian(
    model: &Model,
    x: &[f64],
    p: Parameter,
    dofs: &DofMap,
) -> Result<SparseColMat<usize, f64>, DerivativeError> {
    check_count("DOF map", dofs.dof_count(), model.dof_count())?;
    let mut t = Vec::new();
    match parameter_local(model, x, p)? {
        Local::Axial(ends, h) => push_axial(&mut t, dofs, &signed(&ends), &h),
        Local::EndWeight(w) => w.push(&mut t, dofs),
        Local::Hinge(nodes, m) => push_local(&mut t, dofs, &nodes, |r, c| m[(r, c)]),
    }
    sparse(dofs, &t)
}

/// The parameter changes when the rest state follows a change `v` of the rest shape (as
/// [`Model::set_rest_state_to`] does): `dL0 = e . (v_j - v_i)` for every bar and every cold
/// active bar (installed length = stress-free length; a hot one keeps its free length), and
/// `dtheta0 = grad theta . v_e` for every hinge. Pairs with a zero change are left out.
pub fn rest_state_change(
    model: &Model,
    x: &[f64],
    v: &[f64],
) -> Result<Vec<(Parameter, f64)>, DerivativeError> {
    check_length("direction v", v, model.dof_count())?;
    let p = Prepared::new(model, x)?;
    let mut out = Vec::new();
    let nb = model.bars.len();
    for (i, s) in p.axial.iter().enumerate() {
        let d = s.e.dot(&s.ends.relative(v));
        let param = if i < nb {
            Parameter::BarRestLength(i)
        } else if model.actuators[i - nb].state == ActuatorState::Cold {
            Parameter::ActuatorRestLength(i - nb)
        } else {
            continue;
        };
        if d != 0.0 {
            out.push((param, d));
        }
    }
    for (i, (h, q)) in model.hinges.iter().zip(&p.hinges).enumerate() {
        let f = fold_angle_derivatives(q, false).map_err(|_| ElementError::CollapsedHinge {
            index: Some(i),
            nodes: h.nodes,
            what: "collapsed",
        })?;
        let d: f64 = (0..12).map(|r| f.gradient[r] * v[3 * h.nodes[r / 3] + r % 3]).sum();
        if d != 0.0 {
            out.push((Parameter::HingeRestAngle(i), d));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
