//! Axial bar: a linear spring on the distance between two nodes.
//!
//! `E = 1/2 k (L - L0)^2`, `L = |x_j - x_i|`, `e = (x_j - x_i)/L`. Force on `j`: `k (L - L0) e`.
//! Hessian block `H = k e e^T + k (L - L0)/L (I - e e^T)`; element matrix `[[H, -H], [-H, H]]`.
//! The second (geometric) term is negative in compression, so the tangent can be indefinite.
//! Reference: Filipov et al. (2017), IJSS 124, eq. for bar elements.

use super::{Derivatives, ElementError};
use crate::model::node_position;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// What a bar stands for in the weave (used for energy splits and calibration).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BarKind {
    /// Along a ribbon: stretching.
    Ribbon,
    /// Across a grid square: in-plane shearing of the weave.
    Shear,
    /// Imported or otherwise unspecified.
    #[default]
    Generic,
}

/// A passive bar between two nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// End nodes `[i, j]`.
    pub nodes: [usize; 2],
    /// Axial stiffness `k`, N/m.
    pub stiffness: f64,
    /// Stress-free length `L0`, m.
    pub rest_length: f64,
    /// What the bar models.
    pub kind: BarKind,
}

/// Energy, force on the second node and (optionally) the 3 x 3 block `H` of a bar.
type ForceBlock = (f64, Vector3<f64>, Option<Matrix3<f64>>);

/// Energy, force on `b` (`k (L - L0) e`; the force on `a` is its negative) and, when
/// `with_hessian`, the block `H = k e e^T + max(N, N_min)/L (I - e e^T)` of the element
/// matrix `[[H, -H], [-H, H]]` (exactly symmetric), `N = k (L - L0)`. The exact Hessian has
/// `N_min = -inf`; `N_min = 0` drops the negative geometric stiffness of a compressed bar,
/// which leaves `H` positive semi-definite.
///
/// Returns `None` when `|b - a| = 0` (direction undefined).
#[inline(always)]
fn axial_block(
    a: Vector3<f64>,
    b: Vector3<f64>,
    k: f64,
    rest_length: f64,
    with_hessian: bool,
    min_geometric_tension: f64,
) -> Option<ForceBlock> {
    let d = b - a;
    let length = d.norm();
    if length.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let e = d / length;
    let stretch = length - rest_length;
    let tension = k * stretch;
    let hess = with_hessian.then(|| {
        let eet = e * e.transpose();
        k * eet + (tension.max(min_geometric_tension) / length) * (Matrix3::identity() - eet)
    });
    Some((0.5 * k * stretch * stretch, tension * e, hess))
}

/// Energy, gradient (6) and optionally Hessian (6x6) of an axial spring between `a` and `b`.
///
/// Returns `None` when `|b - a| = 0` (direction undefined).
#[inline]
pub fn axial_spring(
    a: Vector3<f64>,
    b: Vector3<f64>,
    k: f64,
    rest_length: f64,
    with_hessian: bool,
) -> Option<(f64, SVector<f64, 6>, Option<SMatrix<f64, 6, 6>>)> {
    let (energy, f, h) = axial_block(a, b, k, rest_length, with_hessian, f64::NEG_INFINITY)?;
    let mut grad = SVector::<f64, 6>::zeros();
    grad.fixed_rows_mut::<3>(0).copy_from(&(-f));
    grad.fixed_rows_mut::<3>(3).copy_from(&f);
    let hess = h.map(|h| {
        let mut m = SMatrix::<f64, 6, 6>::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&h);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&h);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-h));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-h));
        m
    });
    Some((energy, grad, hess))
}

impl Bar {
    /// Current length in configuration `x`, m.
    #[inline]
    pub fn length(&self, x: &[f64]) -> f64 {
        (node_position(x, self.nodes[1]) - node_position(x, self.nodes[0])).norm()
    }

    /// Axial tension `k (L - L0)`, N (negative in compression).
    #[inline]
    pub fn tension(&self, x: &[f64]) -> f64 {
        self.stiffness * (self.length(x) - self.rest_length)
    }

    /// Strain energy, J.
    #[inline]
    pub fn energy(&self, x: &[f64]) -> f64 {
        let s = self.length(x) - self.rest_length;
        0.5 * self.stiffness * s * s
    }

    /// Energy, force on node `j` (`k (L - L0) e`, the gradient with respect to `x_j`; that with
    /// respect to `x_i` is its negative) and, when `with_hessian`, the 3 x 3 block `H` of the
    /// element matrix `[[H, -H], [-H, H]]` of [`Bar::derivatives`], without forming it.
    #[inline(always)]
    pub fn force_block(&self, x: &[f64], with_hessian: bool) -> Result<ForceBlock, ElementError> {
        self.block(x, with_hessian, f64::NEG_INFINITY)
    }

    /// [`Bar::force_block`] with the Hessian block of the tension-only tangent: the
    /// geometric stiffness `N/L (I - e e^T)` of a compressed bar (`N < 0`) is dropped, so
    /// the block is positive semi-definite (a per-element convexification of the tangent,
    /// as in Teran, Sifakis, Irving & Fedkiw, "Robust quasistatic finite elements", 2005).
    #[inline(always)]
    pub fn tension_only_block(&self, x: &[f64]) -> Result<ForceBlock, ElementError> {
        self.block(x, true, 0.0)
    }

    #[inline(always)]
    fn block(&self, x: &[f64], with_hessian: bool, min_n: f64) -> Result<ForceBlock, ElementError> {
        let [i, j] = self.nodes;
        axial_block(
            node_position(x, i),
            node_position(x, j),
            self.stiffness,
            self.rest_length,
            with_hessian,
            min_n,
        )
        .ok_or_else(|| self.zero_length())
    }

    #[cold]
    fn zero_length(&self) -> ElementError {
        ElementError::CollapsedBar { kind: "bar", index: None, nodes: self.nodes }
    }

    /// Energy, gradient and (optionally) Hessian with respect to the 6 end coordinates.
    #[inline]
    pub fn derivatives(
        &self,
        x: &[f64],
        with_hessian: bool,
    ) -> Result<Derivatives<6>, ElementError> {
        let [i, j] = self.nodes;
        axial_spring(
            node_position(x, i),
            node_position(x, j),
            self.stiffness,
            self.rest_length,
            with_hessian,
        )
        .ok_or_else(|| self.zero_length())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A random configuration of two nodes and a bar between them with random `k`, `L0`.
    fn random_bar(rng: &mut ChaCha8Rng, nodes: [usize; 2]) -> (Vec<f64>, Bar) {
        let x: Vec<f64> = (0..6).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let bar = Bar {
            nodes,
            stiffness: rng.gen_range(0.1..10.0),
            rest_length: rng.gen_range(0.1..2.0),
            kind: BarKind::Generic,
        };
        (x, bar)
    }

    /// Relative tolerances of the energy-level finite-difference test (docs/validation.md):
    /// gradient, Hessian; entries below `FLOOR x` the largest are compared against that floor.
    const TOLERANCE: [f64; 2] = [1e-8, 1e-7];
    const FLOOR: f64 = 1e-3;

    #[test]
    fn derivatives_match_central_differences() {
        use crate::numeric::finite_difference::{
            compare, gradient, jacobian, scaled_floor, step_with_offset,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut worst = [0.0_f64; 2];
        let (mut stretched, mut compressed) = (0, 0);
        for trial in 0..100 {
            let (x, bar) = random_bar(&mut rng, [0, 1]);
            let length = bar.length(&x);
            if length > bar.rest_length {
                stretched += 1;
            } else {
                compressed += 1;
            }
            let (_, g, h) = bar.derivatives(&x, true).unwrap();
            let h = h.unwrap();
            let magnitude = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let step = step_with_offset(length, magnitude);
            let fd = gradient(|y| bar.energy(y), &x, step);
            let m = compare(g.as_slice(), &fd, scaled_floor(g.as_slice(), FLOOR));
            assert!(m.worst <= TOLERANCE[0], "trial {trial}: gradient {m}");
            let fd2 = jacobian(
                |y, out| out.copy_from_slice(bar.derivatives(y, false).unwrap().1.as_slice()),
                &x,
                6,
                step,
            );
            let m2 = compare(h.as_slice(), fd2.as_slice(), scaled_floor(h.as_slice(), FLOOR));
            assert!(m2.worst <= TOLERANCE[1], "trial {trial}: Hessian {m2}");
            worst = [worst[0].max(m.worst), worst[1].max(m2.worst)];
        }
        assert!(
            stretched > 20 && compressed > 20,
            "{stretched} stretched, {compressed} compressed"
        );
        println!("bar: worst relative error, gradient {:.1e}, Hessian {:.1e}", worst[0], worst[1]);
    }

    #[test]
    fn force_block_is_the_element_matrix_block() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..100 {
            let (x, bar) = random_bar(&mut rng, [1, 0]);
            let (e, g, h) = bar.derivatives(&x, true).unwrap();
            let h = h.unwrap();
            let (e2, f, blk) = bar.force_block(&x, true).unwrap();
            let blk = blk.unwrap();
            assert_eq!(e, e2);
            assert_eq!(blk, blk.transpose());
            for r in 0..3 {
                assert_eq!(g[3 + r], f[r]);
                assert_eq!(g[r], -f[r]);
                for c in 0..3 {
                    assert_eq!(h[(3 + r, 3 + c)], blk[(r, c)]);
                    assert_eq!(h[(r, c)], blk[(r, c)]);
                    assert_eq!(h[(r, 3 + c)], -blk[(r, c)]);
                }
            }
            assert!(bar.force_block(&x, false).unwrap().2.is_none());
        }
    }

    #[test]
    fn tension_only_block_drops_exactly_the_compressive_geometric_stiffness() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for _ in 0..200 {
            let (x, bar) = random_bar(&mut rng, [0, 1]);
            let (e, f, exact) = bar.force_block(&x, true).unwrap();
            let (e2, f2, convex) = bar.tension_only_block(&x).unwrap();
            let (exact, convex) = (exact.unwrap(), convex.unwrap());
            assert_eq!((e, f), (e2, f2), "energy and force are unchanged");
            let (t, l) = (bar.tension(&x), bar.length(&x));
            let d = node_position(&x, 1) - node_position(&x, 0);
            let p = Matrix3::identity() - d * d.transpose() / (l * l);
            let expected = if t < 0.0 { exact - (t / l) * p } else { exact };
            assert!((convex - expected).amax() <= 1e-12 * exact.amax().max(1.0));
            let min_eig = convex.symmetric_eigenvalues().min();
            assert!(min_eig >= -1e-12 * bar.stiffness, "eigenvalue {min_eig}");
        }
    }

    #[test]
    fn axial_force_closed_form() {
        let x = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0];
        let bar = Bar { nodes: [0, 1], stiffness: 5.0, rest_length: 1.5, kind: BarKind::Ribbon };
        assert_eq!(bar.tension(&x), 2.5);
        let (e, g, _) = bar.derivatives(&x, false).unwrap();
        assert_eq!(e, 0.5 * 5.0 * 0.25);
        assert_eq!(g.as_slice(), &[-2.5, 0.0, 0.0, 2.5, 0.0, 0.0]);
        let zero = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
        let err = bar.derivatives(&zero, false).unwrap_err();
        assert_eq!(err.to_string(), "bar (nodes [0, 1]) has zero length");
        assert_eq!(err.at(2).to_string(), "bar 2 (nodes [0, 1]) has zero length");
    }
}
