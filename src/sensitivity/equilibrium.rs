//! Sensitivities of one equilibrium `R(x; p) = 0` with its prescribed DOFs held:
//! the state derivative `K_ff dx_f = -dR_f/dp` (forward, one parameter) and the adjoint
//! `K_ff lambda = dJ/dx_f`, `dJ/dp = -lambda^T dR/dp` (one solve for every parameter).

use super::design::ModelDirection;
use super::linearization::Linearization;
use super::residual::residual_derivative;
use super::SensitivityError;
use crate::model::Model;

/// `dx/dp` of the equilibrium `x` of `model` along `direction` (zero at the DOFs where
/// `fixed` is true).
pub fn state_derivative(
    model: &Model,
    fixed: &[bool],
    x: &[f64],
    direction: &ModelDirection,
) -> Result<Vec<f64>, SensitivityError> {
    let mut lin = Linearization::at(model, fixed, x, "equilibrium")?;
    let dr = residual_derivative(model, x, direction)?;
    Ok(lin.solve(&dr).iter().map(|v| -v).collect())
}

/// `dJ/dp` for every direction, for a functional `J(x)` with gradient `dj_dx` at the
/// equilibrium `x` (no explicit dependence on `p`).
pub fn adjoint_gradient(
    model: &Model,
    fixed: &[bool],
    x: &[f64],
    dj_dx: &[f64],
    directions: &[ModelDirection],
) -> Result<Vec<f64>, SensitivityError> {
    let mut lin = Linearization::at(model, fixed, x, "equilibrium")?;
    let lambda = lin.solve(dj_dx);
    directions
        .iter()
        .map(|d| {
            let dr = residual_derivative(model, x, d)?;
            Ok(-lambda.iter().zip(&dr).map(|(a, b)| a * b).sum::<f64>())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::sample::folding_panels;
    use crate::solve::{solve_static, NewtonSettings, StaticProblem, Supports};

    fn fold(k: f64, f: f64, bar_k: f64) -> (Model, Supports, Vec<f64>) {
        let m = folding_panels(0.05, bar_k, k, f);
        let s = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]).fix(2, [true; 3]);
        let settings =
            NewtonSettings { relative_tolerance: 1e-13, increments: 4, ..Default::default() };
        let eq = solve_static(&StaticProblem::loads_from_zero(&m, &s), &settings).unwrap();
        (m, s, eq.positions)
    }

    /// The rigid-panel fold `k phi = F r cos phi` (tip at `z = -r sin phi`, `y = -r cos phi`):
    /// `dphi/dk = -phi / (k + F r sin phi)`, `dphi/dF = r cos phi / (k + F r sin phi)`.
    #[test]
    fn panel_fold_sensitivities_match_the_closed_form() {
        let (r, k) = (0.05, 0.05);
        for f in [0.2, 1.0, 3.0] {
            let (m, s, x) = fold(k, f, 1e10);
            let fixed = s.fixed_mask(m.node_count());
            // rigid panels to the bars' compliance, F / (k_bar r) ~ 1e-8
            let phi = (-x[11]).atan2(-x[10]);
            assert!((k * phi - f * r * phi.cos()).abs() < 1e-7 * k * phi, "F = {f}: phi {phi}");
            let denom = k + f * r * phi.sin();
            let dphi = [-phi / denom, r * phi.cos() / denom];
            let mut dk = ModelDirection { hinge_stiffness: vec![1.0], ..Default::default() };
            let mut df = ModelDirection { forces: vec![0.0; 12], ..Default::default() };
            df.forces[11] = -1.0;
            // forward: dz/dp = -r cos phi dphi/dp
            for (dir, expected) in [(&dk, dphi[0]), (&df, dphi[1])] {
                let dx = state_derivative(&m, &fixed, &x, dir).unwrap();
                let dz = -r * phi.cos() * expected;
                assert!((dx[11] - dz).abs() < 1e-5 * dz.abs(), "F = {f}: {} vs {dz}", dx[11]);
            }
            // adjoint of J = z_tip gives both at once
            let mut dj = vec![0.0; 12];
            dj[11] = 1.0;
            dk.bar_stiffness = vec![0.0; 5];
            let g = adjoint_gradient(&m, &fixed, &x, &dj, &[dk.clone(), df.clone()]).unwrap();
            for (gi, e) in g.iter().zip(dphi) {
                let dz = -r * phi.cos() * e;
                assert!((gi - dz).abs() < 1e-5 * dz.abs(), "F = {f}: adjoint {gi} vs {dz}");
            }
            // and central differences of re-solved equilibria (softer bars: a smaller
            // round-off floor), to 1e-7
            let (m, s, x) = fold(k, f, 1e8);
            let g =
                adjoint_gradient(&m, &s.fixed_mask(4), &x, &dj, &[dk.clone(), df.clone()]).unwrap();
            let tip = |k: f64, f: f64| fold(k, f, 1e8).2[11];
            let (h, hk) = (1e-4 * f, 1e-4 * k);
            let fd = [
                (tip(k + hk, f) - tip(k - hk, f)) / (2.0 * hk),
                (tip(k, f + h) - tip(k, f - h)) / (2.0 * h),
            ];
            for (gi, d) in g.iter().zip(fd) {
                assert!((gi - d).abs() < 1e-7 * d.abs(), "F = {f}: adjoint {gi} vs {d}");
            }
        }
    }
}
