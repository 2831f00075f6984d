//! Which of the lowest eigenvalues of a tangent form the cluster an eigenvalue functional
//! follows (shared by the dense and the partial eigen paths).

/// Which of the lowest elastic eigenvalues form the cluster.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Grouping {
    /// Neighbours within this relative gap of each other.
    Tolerance(f64),
    /// This many (at least one, at most all).
    Count(usize),
}

/// How many of the ascending eigenvalues `lambda` form the lowest cluster by `grouping`.
pub(crate) fn cluster_size(lambda: &[f64], grouping: Grouping) -> usize {
    let floor = 1e-12 * lambda.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    match grouping {
        Grouping::Tolerance(tolerance) => {
            1 + lambda
                .windows(2)
                .take_while(|w| (w[1] - w[0]).abs() <= tolerance * w[0].abs().max(floor))
                .count()
        }
        Grouping::Count(c) => c.clamp(1, lambda.len().max(1)),
    }
}
