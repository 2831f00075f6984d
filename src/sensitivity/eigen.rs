//! Eigenvalue sensitivities of the tangent `K` (mass matrix = identity, as in `crate::modal`).
//!
//! Along a design direction `p`, the tangent changes by
//!
//! ```text
//! K' = dK/dp |_x + dK[du/dp]          (explicit part + change of the state)
//! ```
//!
//! ([`TangentChange`]; for a configuration that is an equilibrium `R(u, p) = 0` the caller
//! solves `K du/dp = -dR/dp`; for a rest shape that is a design variable, `du/dp` is the shape
//! change and [`super::tangent_derivative::rest_state_change`] the explicit part).
//!
//! * Simple eigenvalue `K phi = lambda phi`, `|phi| = 1`: `dlambda = phi^T K' phi`
//!   (Haftka & Gurdal, "Elements of Structural Optimization", 3rd ed., 1992, ch. 7).
//! * Eigenvalue of multiplicity `r` with orthonormal basis `Phi` (`n x r`): not differentiable,
//!   only directionally. The directional derivatives are the eigenvalues of the `r x r` cluster
//!   matrix `M = Phi^T K' Phi` (Seyranian, Lund & Olhoff, "Multiple eigenvalues in structural
//!   optimization problems", Struct. Optim. 8, 1994, 207-227): `lambda_i(p + t d) = lambda +
//!   t mu_i(d) + O(t^2)` for `t > 0`, with `mu_1 <= ... <= mu_r` the eigenvalues of `M(d)`,
//!   which is linear in `d`. An optimizer constrains `M` itself ([`ClusterDerivative::matrix`]).
//! * Stability margin under load: the lowest eigenvalue of the supported tangent (free DOFs of a
//!   [`DofMap`]) at an equilibrium ([`stability_margin`]: dense, or sparse shift-invert
//!   subspace iteration for large models); it vanishes at a limit point or bifurcation. Vectors live on the free DOFs and are stored expanded (zero on prescribed
//!   DOFs), so every formula above applies unchanged.
//! * Mode tracking across designs by the modal assurance criterion
//!   `MAC(a, b) = (a . b)^2 / ((a . a)(b . b))` and its subspace form ([`track_cluster`]).

mod lowest;

pub use lowest::{lowest_eigenpairs, LowestSettings};

use super::tangent_derivative::{combination_block, directional_block, DerivativeError, Parameter};
use crate::modal::{same_cluster, Cluster};
use crate::model::{Assembler, DofMap, Model};
use faer::{Mat, MatRef, Side};

/// How the tangent changes along one design direction: `K' = sum_i c_i dK/dp_i + dK[du/dp]`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TangentChange {
    /// Explicit part: element parameters `p_i` and their rates `c_i = dp_i/dp`.
    pub parameters: Vec<(Parameter, f64)>,
    /// State derivative `du/dp` on all `3 n` DOFs (zero on prescribed DOFs), m per unit of `p`;
    /// `None` when the configuration does not move.
    pub state: Option<Vec<f64>>,
}

impl TangentChange {
    /// A change at fixed configuration.
    pub fn explicit(parameters: Vec<(Parameter, f64)>) -> Self {
        Self { parameters, state: None }
    }

    /// A pure change of the state (e.g. a load factor: `K` has no explicit load dependence).
    pub fn state(du: Vec<f64>) -> Self {
        Self { parameters: Vec::new(), state: Some(du) }
    }

    /// The same change with the state derivative `du/dp`.
    pub fn with_state(mut self, du: Vec<f64>) -> Self {
        self.state = Some(du);
        self
    }
}

/// The cluster matrix `M = Phi^T K' Phi` (`r x r`, symmetric) of the columns of `modes`
/// (`3 n x r`, orthonormal, zero on prescribed DOFs for a supported tangent).
pub fn cluster_matrix(
    model: &Model,
    x: &[f64],
    modes: MatRef<'_, f64>,
    change: &TangentChange,
) -> Result<Mat<f64>, DerivativeError> {
    let mut m = combination_block(model, x, &change.parameters, modes)?;
    if let Some(v) = &change.state {
        m += directional_block(model, x, v, modes)?;
    }
    Ok(m)
}

/// `dlambda = phi^T K' phi / (phi^T phi)` of a simple eigenvalue with eigenvector `phi`.
pub fn simple_eigenvalue_derivative(
    model: &Model,
    x: &[f64],
    phi: &[f64],
    change: &TangentChange,
) -> Result<f64, DerivativeError> {
    let col = MatRef::from_column_major_slice(phi, phi.len(), 1);
    let m = cluster_matrix(model, x, col, change)?;
    let norm2: f64 = phi.iter().map(|v| v * v).sum();
    Ok(m[(0, 0)] / norm2)
}

/// Directional derivatives of an eigenvalue cluster along one design direction.
#[derive(Debug, Clone)]
pub struct ClusterDerivative {
    /// The cluster matrix `M = Phi^T K' Phi`, `r x r`.
    pub matrix: Mat<f64>,
    /// Eigenvalues `mu_1 <= ... <= mu_r` of `M`: `lambda_i(p + t d) = lambda + t mu_i + O(t^2)`
    /// for `t > 0` (the sorted eigenvalues of the cluster), N/m per unit of `p`.
    pub values: Vec<f64>,
    /// Orthonormal eigenvectors `Q` of `M` (columns, in the order of `values`): the modes
    /// `Phi Q` are the ones the direction splits the cluster into.
    pub rotation: Mat<f64>,
}

/// Eigenvalues (ascending) and orthonormal eigenvectors of a small symmetric matrix.
pub fn symmetric_eigen(m: MatRef<'_, f64>) -> Result<(Vec<f64>, Mat<f64>), DerivativeError> {
    let sym = Mat::from_fn(m.nrows(), m.ncols(), |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
    let evd = sym
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| DerivativeError::Eigen(format!("{e:?}")))?;
    let values: Vec<f64> = evd.S().column_vector().iter().copied().collect();
    if values.iter().any(|v| !v.is_finite()) {
        return Err(DerivativeError::Eigen("non-finite eigenvalue".to_string()));
    }
    Ok((values, evd.U().to_owned()))
}

/// [`cluster_matrix`] and its eigen decomposition: the directional derivatives of the cluster.
pub fn cluster_derivative(
    model: &Model,
    x: &[f64],
    modes: MatRef<'_, f64>,
    change: &TangentChange,
) -> Result<ClusterDerivative, DerivativeError> {
    let matrix = cluster_matrix(model, x, modes, change)?;
    let (values, rotation) = symmetric_eigen(matrix.as_ref())?;
    Ok(ClusterDerivative { matrix, values, rotation })
}

/// Eigenpairs of the tangent on the free DOFs of `dofs` at `x`, all of them, by the dense
/// solver (`O(n^3)`: meant for models up to a few thousand free DOFs): eigenvalues ascending
/// (N/m) and unit eigenvectors expanded to `3 n` rows (zero on prescribed DOFs).
pub fn supported_eigenpairs(
    model: &Model,
    x: &[f64],
    dofs: &DofMap,
) -> Result<(Vec<f64>, Mat<f64>), DerivativeError> {
    let n = model.dof_count();
    for (what, found) in [("configuration x", x.len()), ("DOF map", dofs.dof_count())] {
        if found != n {
            return Err(DerivativeError::Length { what, found, expected: n });
        }
    }
    let asm = Assembler::new(model, dofs.clone());
    let mut values = asm.new_values();
    asm.hessian(model, x, &mut values)?;
    let (lambda, u) = symmetric_eigen(asm.dense(&values).as_ref())?;
    let mut full = Mat::zeros(model.dof_count(), lambda.len());
    for (i, &d) in dofs.free_dofs().iter().enumerate() {
        for j in 0..lambda.len() {
            full[(d, j)] = u[(i, j)];
        }
    }
    Ok((lambda, full))
}

/// The stability margin: the lowest eigenvalue cluster of the supported tangent.
#[derive(Debug, Clone)]
pub struct StabilityMargin {
    /// The cluster's eigenvalues, ascending, N/m; `values[0]` is the margin.
    pub values: Vec<f64>,
    /// Its orthonormal eigenvectors (`3 n x r`, zero on prescribed DOFs).
    pub vectors: Mat<f64>,
    /// The lowest eigenvalue above the cluster (the gap that keeps it a cluster), N/m.
    pub next: Option<f64>,
}

impl StabilityMargin {
    /// The margin `lambda_min`, N/m.
    pub fn value(&self) -> f64 {
        self.values[0]
    }

    /// Multiplicity of the lowest eigenvalue.
    pub fn multiplicity(&self) -> usize {
        self.values.len()
    }

    /// Directional derivatives of the lowest cluster along `change` (the margin's own
    /// derivative is `values[0]` of the result; for a simple margin, `phi^T K' phi`).
    pub fn derivative(
        &self,
        model: &Model,
        x: &[f64],
        change: &TangentChange,
    ) -> Result<ClusterDerivative, DerivativeError> {
        cluster_derivative(model, x, self.vectors.as_ref(), change)
    }
}

/// How [`stability_margin_with`] computes the lowest eigenpairs of the supported tangent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarginSolver {
    /// All eigenpairs of the dense tangent ([`supported_eigenpairs`]).
    Dense,
    /// The lowest ones by sparse shift-invert subspace iteration ([`lowest_eigenpairs`]);
    /// `count` is the first guess of how many are needed, raised until the cluster ends.
    Sparse(LowestSettings),
    /// Dense up to [`DENSE_MARGIN_MAX_DOFS`] free DOFs, sparse with default settings above.
    Auto,
}

/// Largest number of free DOFs [`MarginSolver::Auto`] solves densely.
pub const DENSE_MARGIN_MAX_DOFS: usize = 1500;

/// The stability margin of `model` at the equilibrium `x` with the supports `dofs`:
/// [`stability_margin_with`] and [`MarginSolver::Auto`].
pub fn stability_margin(
    model: &Model,
    x: &[f64],
    dofs: &DofMap,
    cluster_tolerance: f64,
) -> Result<StabilityMargin, DerivativeError> {
    stability_margin_with(model, x, dofs, cluster_tolerance, MarginSolver::Auto)
}

/// The stability margin: the eigenvalues of the supported tangent within `cluster_tolerance`
/// (relative, see [`same_cluster`]; floor `1e-12` times the largest computed `|lambda|`) of the
/// lowest one, with their eigenvectors and the next eigenvalue.
pub fn stability_margin_with(
    model: &Model,
    x: &[f64],
    dofs: &DofMap,
    cluster_tolerance: f64,
    solver: MarginSolver,
) -> Result<StabilityMargin, DerivativeError> {
    let solver = match solver {
        MarginSolver::Auto if dofs.free_count() <= DENSE_MARGIN_MAX_DOFS => MarginSolver::Dense,
        MarginSolver::Auto => MarginSolver::Sparse(LowestSettings::default()),
        s => s,
    };
    let mut settings = match solver {
        MarginSolver::Sparse(s) => s,
        _ => LowestSettings::default(),
    };
    loop {
        let (values, vectors) = match solver {
            MarginSolver::Sparse(_) => lowest_eigenpairs(model, x, dofs, &settings)?,
            _ => supported_eigenpairs(model, x, dofs)?,
        };
        if values.is_empty() {
            return Err(DerivativeError::Eigen("no free degree of freedom".to_string()));
        }
        let scale = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let floor = 1e-12 * scale;
        let r = 1 + values
            .windows(2)
            .take_while(|w| same_cluster(w[0], w[1], cluster_tolerance, floor))
            .count();
        let complete = r < values.len() || values.len() == dofs.free_count();
        if complete || !matches!(solver, MarginSolver::Sparse(_)) {
            return Ok(StabilityMargin {
                values: values[..r].to_vec(),
                vectors: vectors.subcols(0, r).to_owned(),
                next: values.get(r).copied(),
            });
        }
        settings.count *= 2;
    }
}

/// Modal assurance criterion `(a . b)^2 / ((a . a)(b . b))`, in `[0, 1]` (0 for a zero vector).
pub fn mac(a: &[f64], b: &[f64]) -> f64 {
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(p, q)| p * q).sum::<f64>();
    let d = dot(a, a) * dot(b, b);
    if d > 0.0 {
        dot(a, b).powi(2) / d
    } else {
        0.0
    }
}

/// Orthonormal basis of the columns of `m` (modified Gram-Schmidt, twice).
fn orthonormal(m: MatRef<'_, f64>) -> Vec<Vec<f64>> {
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(m.ncols());
    for j in 0..m.ncols() {
        let mut v: Vec<f64> = (0..m.nrows()).map(|i| m[(i, j)]).collect();
        let norm0 = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        for _ in 0..2 {
            for b in &basis {
                let d: f64 = b.iter().zip(&v).map(|(p, q)| p * q).sum();
                v.iter_mut().zip(b).for_each(|(a, q)| *a -= d * q);
            }
        }
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm > 1e-10 * norm0 {
            v.iter_mut().for_each(|a| *a /= norm);
            basis.push(v);
        }
    }
    basis
}

/// Subspace MAC of two blocks of vectors (same number of rows): `||Q_a^T Q_b||_F^2 /
/// max(r_a, r_b)` with orthonormal bases `Q` of their column spaces, the mean squared cosine
/// of the principal angles; 1 when the spans agree, the plain [`mac`] for single vectors.
pub fn subspace_mac(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    let (qa, qb) = (orthonormal(a), orthonormal(b));
    let r = qa.len().max(qb.len());
    if r == 0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for u in &qa {
        for v in &qb {
            sum += u.iter().zip(v).map(|(p, q)| p * q).sum::<f64>().powi(2);
        }
    }
    sum / r as f64
}

/// The cluster a reference cluster became, chosen by subspace MAC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackedCluster {
    /// The chosen cluster of the new modes.
    pub cluster: Cluster,
    /// Its subspace MAC with the reference modes, in `[0, 1]`.
    pub score: f64,
    /// The best score among the other clusters (0 when there is none): a tracked cluster is
    /// unambiguous when `score` is well above it.
    pub runner_up: f64,
}

/// Among `clusters` of the new modes `vectors` (columns, `Cluster::indices`), the one whose
/// span is closest to the reference modes (`reference`, same rows) by [`subspace_mac`]; `None`
/// without clusters. Tracks the stiff cluster identified at a reference design across designs.
pub fn track_cluster(
    reference: MatRef<'_, f64>,
    vectors: MatRef<'_, f64>,
    clusters: &[Cluster],
) -> Option<TrackedCluster> {
    let mut scored: Vec<(f64, Cluster)> = clusters
        .iter()
        .filter(|c| c.indices().end <= vectors.ncols())
        .map(|c| {
            let r = c.indices();
            (subspace_mac(reference, vectors.subcols(r.start, r.len())), *c)
        })
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (score, cluster) = *scored.first()?;
    Some(TrackedCluster { cluster, score, runner_up: scored.get(1).map_or(0.0, |s| s.0) })
}

#[cfg(test)]
mod corner_tests;
#[cfg(test)]
mod tests;
