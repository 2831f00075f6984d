//! Residual derivatives `dR/dp` from the element kernels.
//!
//! `R(x) = dPi/dx = f_int(x) - f`. An active bar of rate `K` and stress-free length `L0`
//! pulls its end `j` with `K (L - L0) e`, `e = (x_j - x_i) / L` (and `i` with the opposite),
//! so along a [`ModelDirection`] `(dL0, dK, df)`:
//!
//! ```text
//! dR_j = (-K dL0 + (L - L0) dK) e,   dR_i = -dR_j,   dR -= df
//! ```

use super::design::ModelDirection;
use crate::model::{node_position, Model};

/// `dR/dp` (all DOFs) of `model` at the configuration `x` along `direction`.
pub fn residual_derivative(model: &Model, x: &[f64], direction: &ModelDirection) -> Vec<f64> {
    let mut out: Vec<f64> = direction.forces.iter().map(|f| -f).collect();
    out.resize(model.dof_count(), 0.0);
    for (a, (dl0, dk)) in
        model.actuators.iter().zip(direction.actuator_rest.iter().zip(&direction.actuator_rate))
    {
        if *dl0 == 0.0 && *dk == 0.0 {
            continue;
        }
        let [i, j] = a.nodes;
        let d = node_position(x, j) - node_position(x, i);
        let length = d.norm();
        let e = d / length;
        let scale = -a.rate() * dl0 + (length - a.rest_length) * dk;
        for c in 0..3 {
            out[3 * j + c] += scale * e[c];
            out[3 * i + c] -= scale * e[c];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{ActiveBar, Assembler, CoilSpring, DofMap};
    use nalgebra::Vector3;

    /// Against central differences of the assembled gradient in the rest length, the rate
    /// (through the coil count) and a force.
    #[test]
    fn matches_central_differences_of_the_gradient() {
        let nodes = vec![Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.03, 0.01, -0.02)];
        let mut m = Model::with_nodes(nodes);
        m.actuators.push(ActiveBar::new([0, 1], CoilSpring::paper(), 0.025));
        let x = m.reference_positions();
        let asm = Assembler::new(&m, DofMap::all_free(6));
        let grad = |m: &Model| {
            let mut g = vec![0.0; 6];
            asm.gradient(m, &x, &mut g).unwrap();
            g
        };
        let fd = |f: &dyn Fn(f64) -> Model, h: f64| -> Vec<f64> {
            let (a, b) = (grad(&f(h)), grad(&f(-h)));
            a.iter().zip(&b).map(|(p, q)| (p - q) / (2.0 * h)).collect()
        };
        let rest = |t: f64| {
            let mut m2 = m.clone();
            m2.actuators[0].rest_length += t;
            m2
        };
        let coils = |t: f64| {
            let mut m2 = m.clone();
            // K = G d^4 / (8 n D^3): dK = t  <=>  n -> n K / (K + t)
            let k = m2.actuators[0].rate();
            m2.actuators[0].spring.active_coils *= k / (k + t);
            m2
        };
        let force = |t: f64| {
            let mut m2 = m.clone();
            m2.forces[4] += t;
            m2
        };
        let dirs = [
            (
                ModelDirection {
                    actuator_rest: vec![1.0],
                    actuator_rate: vec![0.0],
                    forces: vec![0.0; 6],
                },
                &rest as &dyn Fn(f64) -> Model,
                1e-6,
            ),
            (
                ModelDirection {
                    actuator_rest: vec![0.0],
                    actuator_rate: vec![1.0],
                    forces: vec![0.0; 6],
                },
                &coils,
                1e-3,
            ),
            (
                ModelDirection {
                    actuator_rest: vec![0.0],
                    actuator_rate: vec![0.0],
                    forces: vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
                },
                &force,
                1e-3,
            ),
        ];
        for (dir, f, h) in dirs {
            let exact = residual_derivative(&m, &x, &dir);
            let approx = fd(f, h);
            let scale = exact.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
            for (e, a) in exact.iter().zip(&approx) {
                assert!((e - a).abs() <= 1e-7 * scale, "{exact:?} vs {approx:?}");
            }
        }
    }
}
