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

use super::eigen::StabilityMargin;
use super::functional::Grouping;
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
    let cluster = super::functional::cluster_size(lambda, grouping);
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

#[cfg(test)]
mod tests {
    use super::flexible_partial;
    use crate::scene::Problem;
    use crate::sensitivity::eigen::TangentChange;
    use crate::sensitivity::functional::{flexible_cluster, Grouping};
    use crate::sensitivity::tangent_derivative::Parameter as Element;

    /// The partial path gives the dense path's flexible cluster and its derivative (the
    /// corner with its SMAs at m = 2, 1059 DOFs, below the switch so that both run).
    #[test]
    fn partial_flexible_cluster_equals_the_dense_one() {
        let text = crate::scene::DEFAULT_PROBLEM.replacen("refinement = 1 ", "refinement = 2 ", 1);
        let problem = Problem::from_toml(&text, std::path::Path::new("m2.toml")).unwrap();
        let robot = problem.assemble_robot().unwrap();
        let (model, x) = (&robot.model, &robot.rest.positions);
        assert!(model.dof_count() < super::PARTIAL_FLEXIBLE_DOFS);
        let grouping = Grouping::Tolerance(1e-6);
        let dense = flexible_cluster(model, x, grouping).unwrap();
        let partial = flexible_partial(model, x, grouping).unwrap();
        assert_eq!(dense.values.len(), partial.values.len());
        for (a, b) in dense.values.iter().zip(&partial.values) {
            assert!((a - b).abs() <= 1e-8 * a.abs(), "{a} vs {b}");
        }
        let (a, b) = (dense.next.unwrap(), partial.next.unwrap());
        assert!((a - b).abs() <= 1e-8 * a, "next {a} vs {b}");
        // a change of every bar's and the SMAs' stiffness, and a state change
        let mut parameters: Vec<(Element, f64)> = (0..model.bars.len())
            .map(|i| (Element::BarStiffness(i), 1.0 + (i % 3) as f64))
            .collect();
        parameters.push((Element::ActuatorRate(0), 50.0));
        let du: Vec<f64> = (0..x.len()).map(|i| 1e-3 * ((i * 7919) % 13) as f64 / 13.0).collect();
        let change = TangentChange::explicit(parameters).with_state(du);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let d_dense = mean(&dense.derivative(model, x, &change).unwrap().values);
        let d_partial = mean(&partial.derivative(model, x, &change).unwrap().values);
        assert!(d_dense.abs() > 0.0);
        assert!((d_dense - d_partial).abs() <= 1e-7 * d_dense.abs(), "{d_dense} vs {d_partial}");
    }
}
