//! An attachment point: a fixed weighted sum of node positions, `x_a = sum_i w_i x_i`.
//!
//! SMA ends are attached anywhere on a face, not only at nodes: a point end is interpolated
//! bilinearly from the four corner nodes of the sub-square that contains it
//! (`crate::robot::attachment::locate`); an end bonded through a pad of finite size is the
//! pad average of that interpolation, a weighted sum of every node whose shape function the
//! pad touches (up to [`ATTACHMENT_CAPACITY`]). A node itself is the point with weight `[1]`.
//! Since the map `x -> x_a` is linear with constant weights `W`, an element between two
//! attachment points has gradient `W^T g` and Hessian `W^T H W` in terms of the gradient `g`
//! and Hessian `H` of the same element between two free points.
//!
//! The storage is a fixed-capacity array with a length: `Copy`, no allocation, and the hot
//! loops run over the used entries only.

use nalgebra::Vector3;
use serde::ser::SerializeStruct;
use serde::Serialize;

/// Most nodes one attachment may hold: 8 x 8, a pad over up to 7 sub-squares per side.
pub const ATTACHMENT_CAPACITY: usize = 64;

/// A weight (or weight rate) per node slot of an [`Attachment`]; slots past its length are 0.
pub type EndWeights = [f64; ATTACHMENT_CAPACITY];

/// A point of the mesh as a weighted sum of up to [`ATTACHMENT_CAPACITY`] node positions.
///
/// The weights sum to 1. A bilinear point always has four slots (`[c00, c10, c01, c11]`,
/// some of weight 0 on a grid line); slots past [`Attachment::len`] are unused.
#[derive(Clone, Copy, PartialEq)]
pub struct Attachment {
    nodes: [usize; ATTACHMENT_CAPACITY],
    weights: EndWeights,
    len: usize,
}

impl Attachment {
    /// The node `n` itself.
    pub fn node(n: usize) -> Self {
        Self::from_parts(&[n], &[1.0]).expect("one node fits")
    }

    /// Bilinear interpolation on a square with corners `[c00, c10, c01, c11]` (corner
    /// `c_pq` at local coordinates `(p, q)`) at local coordinates `(s, t)` in `[0, 1]^2`:
    /// `w = [(1-s)(1-t), s(1-t), (1-s)t, st]`.
    pub fn bilinear(corners: [usize; 4], s: f64, t: f64) -> Self {
        Self::from_parts(&corners, &bilinear_weights(s, t)).expect("four nodes fit")
    }

    /// The attachment with `nodes[k]` weighted by `weights[k]`; `None` when the lengths differ
    /// or exceed [`ATTACHMENT_CAPACITY`].
    pub fn from_parts(nodes: &[usize], weights: &[f64]) -> Option<Self> {
        let len = nodes.len();
        if len != weights.len() || len > ATTACHMENT_CAPACITY {
            return None;
        }
        let mut a =
            Self { nodes: [0; ATTACHMENT_CAPACITY], weights: [0.0; ATTACHMENT_CAPACITY], len };
        a.nodes[..len].copy_from_slice(nodes);
        a.weights[..len].copy_from_slice(weights);
        Some(a)
    }

    /// The same nodes with the weights `weights[..len]` (e.g. weight rates `dw/dp`, whose
    /// "position" is the motion `sum_k (dw_k/dp) x_k`).
    pub fn with_weights(&self, weights: &[f64]) -> Self {
        let mut a = *self;
        let n = self.len.min(weights.len());
        a.weights = [0.0; ATTACHMENT_CAPACITY];
        a.weights[..n].copy_from_slice(&weights[..n]);
        a
    }

    /// Number of node slots.
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no node slots (never, for the constructors above).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The nodes, one per slot.
    #[inline]
    pub fn nodes(&self) -> &[usize] {
        &self.nodes[..self.len]
    }

    /// The weight of each slot.
    #[inline]
    pub fn weights(&self) -> &[f64] {
        &self.weights[..self.len]
    }

    /// The weights, to change (differences in tests and design directions).
    #[inline]
    pub fn weights_mut(&mut self) -> &mut [f64] {
        &mut self.weights[..self.len]
    }

    /// Position in configuration `x` (flattened positions).
    #[inline]
    pub fn position(&self, x: &[f64]) -> Vector3<f64> {
        let mut p = Vector3::zeros();
        for (&n, &w) in self.nodes().iter().zip(self.weights()) {
            if w != 0.0 {
                p += w * Vector3::new(x[3 * n], x[3 * n + 1], x[3 * n + 2]);
            }
        }
        p
    }

    /// The node of largest weight (the first such): the node an attachment is reported by.
    pub fn main_node(&self) -> usize {
        let mut best = 0;
        for k in 1..self.len {
            if self.weights[k].abs() > self.weights[best].abs() {
                best = k;
            }
        }
        self.nodes[best]
    }

    /// Adds `w_i f` to node `i`'s three entries of `out` for every node with a weight.
    #[inline]
    pub fn spread(&self, f: &Vector3<f64>, out: &mut [f64]) {
        for (&n, &w) in self.nodes().iter().zip(self.weights()) {
            if w != 0.0 {
                for c in 0..3 {
                    out[3 * n + c] += w * f[c];
                }
            }
        }
    }
}

/// The used slots only.
impl std::fmt::Debug for Attachment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Attachment")
            .field("nodes", &self.nodes())
            .field("weights", &self.weights())
            .finish()
    }
}

/// Serialized as its used slots: `{ nodes: [..], weights: [..] }`.
impl Serialize for Attachment {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("Attachment", 2)?;
        s.serialize_field("nodes", self.nodes())?;
        s.serialize_field("weights", self.weights())?;
        s.end()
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
        assert_eq!((a.len(), Attachment::node(7).len()), (4, 1));
    }
}
