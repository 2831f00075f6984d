//! An attachment point: a fixed weighted sum of node positions, `x_a = sum_i w_i x_i`.
//!
//! SMA ends are attached anywhere on a face, not only at nodes: the end is a point of the
//! sub-square that contains it, interpolated bilinearly from the square's four corner nodes
//! (`crate::weave::Face::attachment`). A node itself is the point with weights
//! `[1, 0, 0, 0]`. Since the map `x -> x_a` is linear with constant weights `W`, an element
//! between two attachment points has gradient `W^T g` and Hessian `W^T H W` in terms of the
//! gradient `g` and Hessian `H` of the same element between two free points.

use nalgebra::Vector3;
use serde::Serialize;

/// A point of the mesh as a weighted sum of (up to) four node positions.
///
/// The weights sum to 1. Unused slots repeat a node with weight 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Attachment {
    /// Nodes.
    pub nodes: [usize; 4],
    /// Interpolation weight of each node.
    pub weights: [f64; 4],
}

impl Attachment {
    /// The node `n` itself.
    pub fn node(n: usize) -> Self {
        Self { nodes: [n; 4], weights: [1.0, 0.0, 0.0, 0.0] }
    }

    /// Bilinear interpolation on a square with corners `[c00, c10, c01, c11]` (corner
    /// `c_pq` at local coordinates `(p, q)`) at local coordinates `(s, t)` in `[0, 1]^2`:
    /// `w = [(1-s)(1-t), s(1-t), (1-s)t, st]`.
    pub fn bilinear(corners: [usize; 4], s: f64, t: f64) -> Self {
        Self { nodes: corners, weights: bilinear_weights(s, t) }
    }

    /// Position in configuration `x` (flattened positions).
    #[inline]
    pub fn position(&self, x: &[f64]) -> Vector3<f64> {
        let mut p = Vector3::zeros();
        for (&n, &w) in self.nodes.iter().zip(&self.weights) {
            if w != 0.0 {
                p += w * Vector3::new(x[3 * n], x[3 * n + 1], x[3 * n + 2]);
            }
        }
        p
    }

    /// The node of largest weight (the first such): the node an attachment is reported by.
    pub fn main_node(&self) -> usize {
        let mut best = 0;
        for k in 1..4 {
            if self.weights[k].abs() > self.weights[best].abs() {
                best = k;
            }
        }
        self.nodes[best]
    }

    /// Adds `w_i f` to node `i`'s three entries of `out` for every node with a weight.
    #[inline]
    pub fn spread(&self, f: &Vector3<f64>, out: &mut [f64]) {
        for (&n, &w) in self.nodes.iter().zip(&self.weights) {
            if w != 0.0 {
                for c in 0..3 {
                    out[3 * n + c] += w * f[c];
                }
            }
        }
    }
}

/// Bilinear weights at `(s, t)`: `[(1-s)(1-t), s(1-t), (1-s)t, st]`.
pub fn bilinear_weights(s: f64, t: f64) -> [f64; 4] {
    [(1.0 - s) * (1.0 - t), s * (1.0 - t), (1.0 - s) * t, s * t]
}

/// Derivatives of [`bilinear_weights`] with respect to `s` and to `t`.
pub fn bilinear_weight_derivatives(s: f64, t: f64) -> [[f64; 4]; 2] {
    [[-(1.0 - t), 1.0 - t, -t, t], [-(1.0 - s), -s, 1.0 - s, s]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_weights_partition_unity_and_reproduce_corners() {
        for (s, t) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.3, 0.8)] {
            let w = bilinear_weights(s, t);
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            // the interpolated point of the unit square's corners is (s, t)
            let corners = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
            let p: [f64; 2] = std::array::from_fn(|a| (0..4).map(|k| w[k] * corners[k][a]).sum());
            assert!((p[0] - s).abs() < 1e-15 && (p[1] - t).abs() < 1e-15, "{p:?} at {s}, {t}");
        }
        assert_eq!(bilinear_weights(0.0, 0.0), [1.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn weight_derivatives_match_central_differences() {
        let (s, t, h) = (0.37, 0.61, 1e-6);
        let d = bilinear_weight_derivatives(s, t);
        let central = |a: [f64; 4], b: [f64; 4]| {
            std::array::from_fn::<f64, 4, _>(|k| (a[k] - b[k]) / (2.0 * h))
        };
        let ds = central(bilinear_weights(s + h, t), bilinear_weights(s - h, t));
        let dt = central(bilinear_weights(s, t + h), bilinear_weights(s, t - h));
        for (fd, exact) in [(ds, d[0]), (dt, d[1])] {
            assert!(
                fd.iter().zip(&exact).all(|(a, b)| (a - b).abs() < 1e-9),
                "{fd:?} vs {exact:?}"
            );
        }
    }

    #[test]
    fn position_and_spread_are_transposes() {
        let a = Attachment::bilinear([0, 1, 2, 3], 0.25, 0.5);
        let x: Vec<f64> = (0..12).map(|i| (i as f64).sin()).collect();
        let f = Vector3::new(0.3, -1.2, 0.7);
        let mut out = vec![0.0; 12];
        a.spread(&f, &mut out);
        // f . (W x) = (W^T f) . x
        let lhs = f.dot(&a.position(&x));
        let rhs: f64 = out.iter().zip(&x).map(|(o, xi)| o * xi).sum();
        assert!((lhs - rhs).abs() < 1e-14);
        assert_eq!(Attachment::node(7).main_node(), 7);
        assert_eq!(a.main_node(), 0);
    }
}
