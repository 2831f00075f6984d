//! `dK_e/dw`: the change of an active bar's tangent when one interpolation weight of one of
//! its ends changes (the weights of a moving attachment point change along a design
//! direction: `dK = sum_k (dw_k/dp) dK/dw_k`).
//!
//! The element's tangent is `K_e = S^T H(S x) S`, with `S x = x_b - x_a` the relative
//! position of its ends (`S = [-W_a, W_b]`, linear in the weights) and `H` the 3 x 3 axial
//! block `k e e^T + (T/L)(I - e e^T)`. With `S' = dS/dw_k` (a single unit entry):
//!
//! ```text
//! dK_e/dw_k = S'^T H S + S^T H S' + S^T dH[S' x] S
//! ```

use super::kernels::{axial_frame, axial_third_block};
use super::DofMap;
use crate::model::element::{Attachment, ElementError};
use crate::model::ActiveBar;
use faer::sparse::Triplet;
use nalgebra::{Matrix3, Vector3};

/// `dK_e/dw_k` of one active bar, in the form of its two 3 x 3 blocks.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct EndWeight {
    ends: [Attachment; 2],
    /// `dW/dw_k` of each end (unit weight at the one node, zero elsewhere).
    rates: [Attachment; 2],
    h: Matrix3<f64>,
    dh: Matrix3<f64>,
}

fn relative(u: &[f64], ends: &[Attachment; 2]) -> Vector3<f64> {
    ends[1].position(u) - ends[0].position(u)
}

impl EndWeight {
    /// For weight `node` (a slot of the end) of end `end` (0 or 1) of `a` at configuration `x`.
    pub(super) fn new(
        a: &ActiveBar,
        index: usize,
        x: &[f64],
        end: usize,
        node: usize,
    ) -> Result<Self, ElementError> {
        let collapsed = ElementError::CollapsedBar {
            kind: "active bar",
            index: Some(index),
            nodes: a.main_nodes(),
        };
        let (e, l) = axial_frame(a.ends[0].position(x), a.ends[1].position(x)).ok_or(collapsed)?;
        let rates = [0, 1].map(|k| {
            let mut r = a.ends[k].with_weights(&[]);
            if k == end {
                r.weights_mut()[node] = 1.0;
            }
            r
        });
        let (k, l0) = (a.rate(), a.rest_length);
        let eet = e * e.transpose();
        let h = k * eet + (k * (l - l0) / l) * (Matrix3::identity() - eet);
        let dh = axial_third_block(&e, l, k, l0, &relative(x, &rates));
        Ok(Self { ends: a.ends, rates, h, dh })
    }

    /// `phi^T (dK_e/dw_k) psi`.
    pub(super) fn form(&self, phi: &[f64], psi: &[f64]) -> f64 {
        let (a, b) = (relative(phi, &self.ends), relative(psi, &self.ends));
        let (da, db) = (relative(phi, &self.rates), relative(psi, &self.rates));
        da.dot(&(self.h * b)) + a.dot(&(self.h * db)) + a.dot(&(self.dh * b))
    }

    /// Adds the element matrix to triplets on the free DOFs of `dofs`.
    pub(super) fn push(&self, t: &mut Vec<Triplet<usize, usize, f64>>, dofs: &DofMap) {
        // every node slot of the two ends: its signed weight in S and in S'
        let sign = [-1.0, 1.0];
        let used: Vec<(usize, f64, f64)> = (0..2)
            .flat_map(|e| {
                let (end, rate) = (&self.ends[e], &self.rates[e]);
                (0..end.len()).map(move |k| {
                    (end.nodes()[k], sign[e] * end.weights()[k], sign[e] * rate.weights()[k])
                })
            })
            .filter(|&(_, s, r)| s != 0.0 || r != 0.0)
            .collect();
        for &(na, sa, ra) in &used {
            for &(nb, sb, rb) in &used {
                for r in 0..3 {
                    let Some(fr) = dofs.free_index(3 * na + r) else { continue };
                    for c in 0..3 {
                        let Some(fc) = dofs.free_index(3 * nb + c) else { continue };
                        let v = (ra * sb + sa * rb) * self.h[(r, c)] + sa * sb * self.dh[(r, c)];
                        t.push(Triplet::new(fr, fc, v));
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{parameter_form, parameter_hessian, Parameter};
    use crate::model::element::{Attachment, EndWeights};
    use crate::model::{ActiveBar, Assembler, CoilSpring, DofMap, Model};
    use crate::sensitivity::design::ModelDirection;
    use crate::sensitivity::residual::residual_derivative;
    use nalgebra::Vector3;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// An active bar between two interpolated points of two random quadrilaterals (nodes
    /// 0..4 and 4..8), stretched beyond its rest length so that every term is exercised.
    fn bar(rng: &mut ChaCha8Rng) -> (Model, Vec<f64>) {
        let mut p = |c: f64| {
            Vector3::new(
                c + rng.gen_range(-0.01..0.01),
                rng.gen_range(-0.01..0.01),
                rng.gen_range(-0.01..0.01),
            )
        };
        let nodes: Vec<Vector3<f64>> = (0..8).map(|k| p(if k < 4 { 0.0 } else { 0.04 })).collect();
        let mut m = Model::with_nodes(nodes);
        let ends = [
            Attachment::bilinear([0, 1, 2, 3], rng.gen_range(0.1..0.9), rng.gen_range(0.1..0.9)),
            Attachment::bilinear([4, 5, 6, 7], rng.gen_range(0.1..0.9), rng.gen_range(0.1..0.9)),
        ];
        m.actuators.push(ActiveBar::attached(ends, CoilSpring::paper(), 0.025));
        let x = m.reference_positions();
        (m, x)
    }

    /// `phi^T K psi` of `model` (all DOFs free) at `x`.
    fn form(model: &Model, x: &[f64], phi: &[f64], psi: &[f64]) -> f64 {
        let asm = Assembler::new(model, DofMap::all_free(model.dof_count()));
        let mut values = asm.new_values();
        asm.hessian(model, x, &mut values).unwrap();
        let k = asm.matrix(&values);
        let mut sum = 0.0;
        for (j, col) in (0..k.ncols()).map(|j| (j, k.col_range(j))) {
            for (i, v) in k.row_idx()[col.clone()].iter().zip(&k.val()[col]) {
                sum += phi[*i] * v * psi[j];
            }
        }
        sum
    }

    fn with_weight(model: &Model, end: usize, node: usize, dw: f64) -> Model {
        let mut m = model.clone();
        m.actuators[0].ends[end].weights_mut()[node] += dw;
        m
    }

    /// `phi^T (dK/dw) psi` and the sparse `dK/dw` against Richardson-extrapolated central
    /// differences of the assembled tangent in each weight.
    #[test]
    fn tangent_change_with_an_end_weight_matches_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..5 {
            let (model, x) = bar(&mut rng);
            let phi: Vec<f64> = (0..24).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let psi: Vec<f64> = (0..24).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let dofs = DofMap::all_free(24);
            for (end, node) in (0..2).flat_map(|e| (0..4).map(move |k| (e, k))) {
                let p = Parameter::ActuatorEndWeight { actuator: 0, end, node };
                let exact = parameter_form(&model, &x, p, &phi, &psi).unwrap();
                let d = |h: f64| {
                    (form(&with_weight(&model, end, node, h), &x, &phi, &psi)
                        - form(&with_weight(&model, end, node, -h), &x, &phi, &psi))
                        / (2.0 * h)
                };
                let h = 1e-3;
                let fd = (4.0 * d(0.5 * h) - d(h)) / 3.0;
                assert!(
                    (exact - fd).abs() <= 1e-7 * fd.abs().max(1.0),
                    "w[{end}][{node}]: {exact} vs {fd}"
                );
                // the sparse matrix gives the same form
                let m = parameter_hessian(&model, &x, p, &dofs).unwrap();
                let mut sparse = 0.0;
                for (j, pj) in psi.iter().enumerate() {
                    let col = m.col_range(j);
                    for (i, v) in m.row_idx()[col.clone()].iter().zip(&m.val()[col]) {
                        sparse += phi[*i] * v * pj;
                    }
                }
                assert!((sparse - exact).abs() <= 1e-12 * exact.abs().max(1.0));
            }
        }
    }

    /// `dR/dp` of a moving end against central differences of the assembled gradient.
    #[test]
    fn residual_change_with_moving_ends_matches_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (model, x) = bar(&mut rng);
        let dw: [EndWeights; 2] = std::array::from_fn(|_| {
            std::array::from_fn(|k| if k < 4 { rng.gen_range(-1.0..1.0) } else { 0.0 })
        });
        let direction = ModelDirection { actuator_ends: vec![dw], ..Default::default() };
        let exact = residual_derivative(&model, &x, &direction).unwrap();
        let gradient = |h: f64| {
            let mut m = model.clone();
            for (end, w) in m.actuators[0].ends.iter_mut().zip(&dw) {
                end.weights_mut().iter_mut().zip(w).for_each(|(a, b)| *a += h * b);
            }
            let asm = Assembler::new(&m, DofMap::all_free(24));
            let mut g = vec![0.0; 24];
            asm.internal_force(&m, &x, &mut g).unwrap();
            g
        };
        let d = |h: f64| -> Vec<f64> {
            gradient(h).iter().zip(gradient(-h)).map(|(a, b)| (a - b) / (2.0 * h)).collect()
        };
        let h = 1e-3;
        let (d1, d2) = (d(h), d(0.5 * h));
        let scale = exact.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (k, e) in exact.iter().enumerate() {
            let fd = (4.0 * d2[k] - d1[k]) / 3.0;
            assert!((e - fd).abs() <= 1e-8 * scale, "dof {k}: {e} vs {fd}");
        }
    }
}
