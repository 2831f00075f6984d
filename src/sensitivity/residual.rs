//! Residual derivatives `dR/dp` from the element kernels.
//!
//! `R(x) = dPi/dx = f_int(x) - f`. A bar or active bar of stiffness `K` and stress-free
//! length `L0` pulls its end `j` with `K (L - L0) e`, `e = (x_j - x_i) / L` (and `i` with
//! the opposite); a hinge exerts `k (theta - theta0) dtheta/dx`. Along a
//! [`ModelDirection`] `(dk_b, dk_h, dL0, dK, df)`:
//!
//! ```text
//! bar:      dR_j = (L - L0) dk_b e
//! hinge:    dR   = (theta - theta0) dk_h dtheta/dx
//! actuator: dR_j = (-K dL0 + (L - L0) dK) e,   dR_i = -dR_j
//! loads:    dR  -= df
//! ```
//!
//! (for an actuator between interpolated points the end forces are spread by the weights
//! `W`, and a change `W'` of the weights adds `W'^T g + W^T H (W' x)`.)

use super::design::ModelDirection;
use crate::model::element::{ElementError, EndWeights};
use crate::model::{node_position, Model};

fn axial(out: &mut [f64], x: &[f64], [i, j]: [usize; 2], scale: impl Fn(f64) -> f64) {
    let d = node_position(x, j) - node_position(x, i);
    let length = d.norm();
    let s = scale(length) / length;
    for c in 0..3 {
        out[3 * j + c] += s * d[c];
        out[3 * i + c] -= s * d[c];
    }
}

/// Adds `dR/dp` of active bar `a` whose end weights change by `dw`: with the end
/// gradient `g` and Hessian `H` (6 coordinates of the two end points), `R = W^T g(W x)`, so
/// `dR = W'^T g + W^T H (W' x)`.
fn moving_ends(
    out: &mut [f64],
    x: &[f64],
    a: &crate::model::ActiveBar,
    dw: &[EndWeights; 2],
) -> Result<(), ElementError> {
    let (_, g, h) = a.derivatives(x, true)?;
    let Some(h) = h else { unreachable!("the Hessian was asked for") };
    let rates = [0, 1].map(|e| a.ends[e].with_weights(&dw[e]));
    let moved: Vec<f64> =
        rates.iter().flat_map(|r| r.position(x).iter().copied().collect::<Vec<_>>()).collect();
    let f = h * nalgebra::SVector::<f64, 6>::from_column_slice(&moved);
    a.spread(&f, out);
    for (e, r) in rates.iter().enumerate() {
        r.spread(&g.fixed_rows::<3>(3 * e).into_owned(), out);
    }
    Ok(())
}

/// `dR/dp` (all DOFs) of `model` at the configuration `x` along `direction`.
pub fn residual_derivative(
    model: &Model,
    x: &[f64],
    direction: &ModelDirection,
) -> Result<Vec<f64>, ElementError> {
    let mut out = vec![0.0; model.dof_count()];
    for (o, f) in out.iter_mut().zip(&direction.forces) {
        *o -= f;
    }
    for (b, &dk) in model.bars.iter().zip(&direction.bar_stiffness) {
        if dk != 0.0 {
            axial(&mut out, x, b.nodes, |l| (l - b.rest_length) * dk);
        }
    }
    for (e, (h, &dk)) in model.hinges.iter().zip(&direction.hinge_stiffness).enumerate() {
        if dk != 0.0 {
            // the gradient of a unit-stiffness copy is (theta - theta0) dtheta/dx
            let unit = crate::model::Hinge { stiffness: 1.0, ..h.clone() };
            let (_, g) = unit.energy_gradient(x).map_err(|err| err.at(e))?;
            for (gs, &n) in g.iter().zip(&h.nodes) {
                for c in 0..3 {
                    out[3 * n + c] += dk * gs[c];
                }
            }
        }
    }
    let none = 0.0;
    for (i, a) in model.actuators.iter().enumerate() {
        let dl0 = *direction.actuator_rest.get(i).unwrap_or(&none);
        let dk = *direction.actuator_rate.get(i).unwrap_or(&none);
        if let Some(dw) =
            direction.actuator_ends.get(i).filter(|dw| dw.iter().flatten().any(|&w| w != 0.0))
        {
            moving_ends(&mut out, x, a, dw).map_err(|err| err.at(i))?;
        }
        if dl0 != 0.0 || dk != 0.0 {
            // the end forces, spread on the nodes by the interpolation weights
            let [xa, xb] = a.end_positions(x);
            let (d, l) = (xb - xa, (xb - xa).norm());
            let f = (-a.rate() * dl0 + (l - a.rest_length) * dk) / l * d;
            a.ends[1].spread(&f, &mut out);
            a.ends[0].spread(&-f, &mut out);
        }
    }
    Ok(out)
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
                    ..Default::default()
                },
                &rest as &dyn Fn(f64) -> Model,
                1e-6,
            ),
            (
                ModelDirection {
                    actuator_rest: vec![0.0],
                    actuator_rate: vec![1.0],
                    forces: vec![0.0; 6],
                    ..Default::default()
                },
                &coils,
                1e-3,
            ),
            (
                ModelDirection {
                    actuator_rest: vec![0.0],
                    actuator_rate: vec![0.0],
                    forces: vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
                    ..Default::default()
                },
                &force,
                1e-3,
            ),
        ];
        for (dir, f, h) in dirs {
            let exact = residual_derivative(&m, &x, &dir).unwrap();
            let approx = fd(f, h);
            let scale = exact.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
            for (e, a) in exact.iter().zip(&approx) {
                assert!((e - a).abs() <= 1e-7 * scale, "{exact:?} vs {approx:?}");
            }
        }
    }
}
