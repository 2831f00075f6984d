//! The flexible cluster of a large free-free model by the partial eigen solver.
//!
//! The dense path ([`super::functional::flexible_cluster`]) deflates the six rigid motions by a
//! penalty on a dense `K`, which costs `O(n^3)` and `O(n^2)` memory: a few seconds at 1500
//! DOFs, minutes at m = 4. Above [`PARTIAL_FLEXIBLE_DOFS`] the lowest eigenpairs of the sparse
//! `K` come from shift-invert block Lanczos (`crate::modal`, the `partial` module), which
//! returns the six rigid modes (exact null vectors at an unloaded equilibrium, `|lambda| <=
//! rigid_tolerance s`) and the elastic ones above them, orthogonal to them: the rigid ones
//! are dropped and the cluster grouped as on the dense path. The eigenvalue derivative only
//! needs the cluster's vectors, so it is the same on both paths.

use super::cluster::{cluster_size, Grouping};
use super::eigen::StabilityMargin;
use super::tangent_derivative::DerivativeError;
use crate::modal::{eigenpairs, EigenSolver, ModalSettings};
use crate::model::Model;

/// Free-free models above this many DOFs take the partial solver for the flexible cluster.
pub const PARTIAL_FLEXIBLE_DOFS: usize = 1500;

/// Modes asked for beyond the six rigid ones: the cluster and the eigenvalue above it.
const ELASTIC_WANTED: usize = 6;

/// [`super::functional::flexible_cluster`] by the partial solver.
pub(crate) fn flexible_partial(
    model: &Model,
    x: &[f64],
    grouping: Grouping,
) -> Result<StabilityMargin, DerivativeError> {
    let wanted = match grouping {
        Grouping::Count(c) => c.max(1) + 1,
        Grouping::Tolerance(_) => ELASTIC_WANTED,
    };
    let settings =
        ModalSettings { count: 6 + wanted, solver: EigenSolver::Partial, ..Default::default() };
    let pairs =
        eigenpairs(model, x, &settings).map_err(|e| DerivativeError::Eigen(e.to_string()))?;
    let rigid = pairs.rigid_count();
    if rigid != 6 {
        return Err(DerivativeError::Eigen(format!(
            "the free-free model has {rigid} rigid modes at the rest shape, expected 6"
        )));
    }
    let lambda = &pairs.values[rigid..];
    let cluster = cluster_size(lambda, grouping);
    if cluster >= lambda.len() {
        return Err(DerivativeError::Eigen(format!(
            "the flexible cluster fills all {} elastic modes computed: no gap above it",
            lambda.len()
        )));
    }
    Ok(StabilityMargin {
        values: lambda[..cluster].to_vec(),
        vectors: pairs.vectors.subcols(rigid, cluster).to_owned(),
        next: Some(lambda[cluster]),
    })
}
