//! Design suggestions read off the modes (Tu & Filipov: "We use these flexible modes to decide
//! where to install the SMA actuators ... we use these stiff modes to decide where to place the
//! external load").
//!
//! Actuator pair: to first order a modal displacement `phi` changes the distance between nodes
//! `a` and `b` by `delta d = (phi_b - phi_a) . e_ab`, `e_ab = (x_b - x_a)/|x_b - x_a|`. Over a
//! cluster `Phi` (orthonormal columns) the largest change of any unit combination is
//! `|(delta d_k)_k|` (Euclidean norm over the cluster's modes), which is the score.
//! Load node: the `|phi_iz|` of the stiff direction at node `i`.

use super::ModalError;
use faer::MatRef;
use serde::Serialize;

/// A candidate actuator attachment pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ActuatorSuggestion {
    /// The two hole nodes.
    pub nodes: [usize; 2],
    /// First-order distance change per unit modal amplitude, `|(phi_b - phi_a) . e_ab|`.
    pub score: f64,
    /// Current distance between the nodes, m.
    pub distance: f64,
}

/// A candidate load node.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LoadSuggestion {
    /// The node.
    pub node: usize,
    /// `|phi_iz|` of the unit-norm stiff direction.
    pub score: f64,
}

fn distinct_candidates(candidates: &[usize], count: usize) -> Result<Vec<usize>, ModalError> {
    let mut out: Vec<usize> = Vec::with_capacity(candidates.len());
    for &c in candidates {
        if c >= count {
            return Err(ModalError::NodeOutOfRange { node: c, count });
        }
        if !out.contains(&c) {
            out.push(c);
        }
    }
    Ok(out)
}

/// Candidate pairs ranked by their first-order distance change in the modes `modes` (the
/// flexible cluster's columns, `3 n x c`) at configuration `x`; at most `top` pairs, best first.
/// Pairs of coincident nodes are skipped.
pub fn suggest_actuator_pairs(
    x: &[f64],
    modes: MatRef<'_, f64>,
    candidates: &[usize],
    top: usize,
) -> Result<Vec<ActuatorSuggestion>, ModalError> {
    if modes.nrows() != x.len() {
        return Err(ModalError::ConfigurationLength { found: x.len(), expected: modes.nrows() });
    }
    let nodes = distinct_candidates(candidates, x.len() / 3)?;
    if nodes.len() < 2 {
        return Err(ModalError::TooFewCandidates {
            what: "actuator pair suggestion",
            needed: 2,
            found: nodes.len(),
        });
    }
    let mut out = Vec::new();
    for (s, &a) in nodes.iter().enumerate() {
        for &b in &nodes[s + 1..] {
            let d: [f64; 3] = std::array::from_fn(|k| x[3 * b + k] - x[3 * a + k]);
            let distance = d.iter().map(|v| v * v).sum::<f64>().sqrt();
            if !(distance > 0.0) {
                continue;
            }
            let score = (0..modes.ncols())
                .map(|j| {
                    let change: f64 = (0..3)
                        .map(|k| (modes[(3 * b + k, j)] - modes[(3 * a + k, j)]) * d[k])
                        .sum();
                    (change / distance).powi(2)
                })
                .sum::<f64>()
                .sqrt();
            out.push(ActuatorSuggestion { nodes: [a, b], score, distance });
        }
    }
    out.sort_by(|p, q| q.score.total_cmp(&p.score));
    out.truncate(top);
    Ok(out)
}

/// Candidate load nodes ranked by `|z|` motion in the stiff `direction` (length `3 n`); at most
/// `top`, best first.
pub fn suggest_load_nodes(
    direction: &[f64],
    candidates: &[usize],
    top: usize,
) -> Result<Vec<LoadSuggestion>, ModalError> {
    let nodes = distinct_candidates(candidates, direction.len() / 3)?;
    if nodes.is_empty() {
        return Err(ModalError::TooFewCandidates {
            what: "load node suggestion",
            needed: 1,
            found: 0,
        });
    }
    let mut out: Vec<LoadSuggestion> = nodes
        .iter()
        .map(|&node| LoadSuggestion { node, score: direction[3 * node + 2].abs() })
        .collect();
    out.sort_by(|p, q| q.score.total_cmp(&p.score));
    out.truncate(top);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    #[test]
    fn pair_score_is_the_first_order_distance_change() {
        // nodes 0, 1, 2 on the x axis; mode moves node 2 along +x and node 1 along +y
        let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.0];
        let mut phi = Mat::<f64>::zeros(9, 1);
        phi[(6, 0)] = 0.8;
        phi[(4, 0)] = 0.6;
        let s = suggest_actuator_pairs(&x, phi.as_ref(), &[0, 1, 2, 2], 10).unwrap();
        assert_eq!(s.len(), 3);
        assert_eq!(s[0].nodes, [0, 2]);
        assert!((s[0].score - 0.8).abs() < 1e-15 && (s[0].distance - 2.0).abs() < 1e-15);
        // pair (0, 1): transverse motion does not change the distance to first order
        let p01 = s.iter().find(|p| p.nodes == [0, 1]).unwrap();
        assert!(p01.score.abs() < 1e-15);
        let e = suggest_actuator_pairs(&x, phi.as_ref(), &[1, 1], 3).unwrap_err();
        assert!(matches!(e, ModalError::TooFewCandidates { found: 1, .. }), "{e}");
        assert_eq!(
            e.to_string(),
            "actuator pair suggestion: need at least 2 distinct candidate nodes, got 1"
        );
        let e = suggest_actuator_pairs(&x, phi.as_ref(), &[0, 7], 3).unwrap_err();
        assert!(matches!(e, ModalError::NodeOutOfRange { node: 7, count: 3 }), "{e}");
        assert_eq!(e.to_string(), "candidate node 7 is out of range (the model has 3 nodes)");
    }

    #[test]
    fn cluster_score_is_basis_invariant() {
        let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0];
        let (c, s) = (0.6_f64, 0.8_f64);
        // two orthonormal modes moving node 1 along x and y, and a rotated basis of their span
        let mut a = Mat::<f64>::zeros(6, 2);
        a[(3, 0)] = 1.0;
        a[(4, 1)] = 1.0;
        let b = Mat::from_fn(6, 2, |i, j| match j {
            0 => c * a[(i, 0)] + s * a[(i, 1)],
            _ => -s * a[(i, 0)] + c * a[(i, 1)],
        });
        let sa = suggest_actuator_pairs(&x, a.as_ref(), &[0, 1], 1).unwrap()[0].score;
        let sb = suggest_actuator_pairs(&x, b.as_ref(), &[0, 1], 1).unwrap()[0].score;
        assert!((sa - 1.0).abs() < 1e-15 && (sb - 1.0).abs() < 1e-15);
    }

    #[test]
    fn load_nodes_rank_by_vertical_motion() {
        let dir = [0.0, 0.0, 0.1, 0.9, 0.0, -0.5, 0.0, 0.0, 0.3];
        let s = suggest_load_nodes(&dir, &[0, 1, 2], 2).unwrap();
        assert_eq!(s.iter().map(|l| l.node).collect::<Vec<_>>(), vec![1, 2]);
        assert_eq!(s[0].score, 0.5);
        assert_eq!(
            suggest_load_nodes(&dir, &[], 2).unwrap_err().to_string(),
            "load node suggestion: need at least 1 distinct candidate nodes, got 0"
        );
    }
}
