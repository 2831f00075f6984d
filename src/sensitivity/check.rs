//! Central finite differences of the walk's functionals, for checking the adjoint
//! (`activeweave check-gradients`, like OpenMDAO's `check_partials`).
//!
//! For each parameter `p` the functionals are evaluated at `p +- h` for a sweep of steps
//! `h = s 10^-k` (`s` the parameter's scale: its magnitude, or 1 at zero) and the step is
//! chosen where two consecutive estimates agree best (truncation error falls as `h^2`,
//! round-off grows as `1/h`). Every evaluation walks from the same rest shape along the same
//! load path as the nominal one; where an evaluation fails or the estimates of neighbouring
//! steps disagree by more than 1e-3 relative, the row carries a note (a branch change).

use super::design::Parameter;
use super::functional::Functional;
use super::SensitivityError;
use crate::robot::{walk, GaitSpec, Robot};
use crate::solve::NewtonSettings;
use serde::Serialize;

/// Relative steps of the sweep.
pub const STEPS: [f64; 5] = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6];

/// One functional's central difference with respect to one parameter.
#[derive(Debug, Clone, Serialize)]
pub struct Difference {
    /// The chosen step, in the parameter's units.
    pub step: f64,
    /// `dJ/dp` at the chosen step.
    pub value: f64,
    /// Relative disagreement of the estimates at the chosen and the next step.
    pub agreement: f64,
    /// Why the estimate may not be trusted, if at all.
    pub note: Option<String>,
}

fn functionals_at(
    robot: &Robot,
    gait: &GaitSpec,
    newton: &NewtonSettings,
    p: &Parameter,
    value: f64,
    functionals: &[Functional],
) -> Result<Vec<f64>, SensitivityError> {
    let r = p.apply(robot, value)?;
    let m = walk(&r, gait, newton)?.motion();
    Ok(functionals.iter().map(|f| f.of(&m)).collect())
}

/// Differences of `functionals` with respect to `p` at its value in `robot`: central, or
/// one-sided of second order, `(-3 J(p) + 4 J(p + h) - J(p + 2h)) / 2h`, where `p - h`
/// would leave the parameter's range (a payload of 0). One row per functional.
pub fn central_difference(
    robot: &Robot,
    gait: &GaitSpec,
    newton: &NewtonSettings,
    p: &Parameter,
    functionals: &[Functional],
) -> Vec<Difference> {
    let v = p.value(robot);
    let scale = if v != 0.0 { v.abs() } else { 1.0 };
    let at = |value: f64| functionals_at(robot, gait, newton, p, value, functionals);
    let nominal = at(v);
    let mut estimates: Vec<(f64, Vec<f64>)> = Vec::new();
    let mut failures = Vec::new();
    for rel in STEPS {
        let h = rel * scale;
        let estimate = if v - h >= p.lower_bound() {
            at(v + h).and_then(|a| {
                at(v - h).map(|b| a.iter().zip(&b).map(|(x, y)| (x - y) / (2.0 * h)).collect())
            })
        } else {
            let (n, one, two) = (nominal.as_ref(), at(v + h), at(v + 2.0 * h));
            match (n, one, two) {
                (Ok(n), Ok(a), Ok(b)) => Ok(n
                    .iter()
                    .zip(a.iter().zip(&b))
                    .map(|(j0, (j1, j2))| (-3.0 * j0 + 4.0 * j1 - j2) / (2.0 * h))
                    .collect()),
                (Err(e), _, _) => Err(SensitivityError::Parameter {
                    name: p.name.clone(),
                    reason: format!("the nominal walk fails: {e}"),
                }),
                (_, Err(e), _) | (_, _, Err(e)) => Err(e),
            }
        };
        match estimate {
            Ok(d) => estimates.push((h, d)),
            Err(e) => failures.push(format!("h = {h:.1e}: {e}")),
        }
    }
    let distance = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
    (0..functionals.len())
        .map(|f| {
            let best = (1..estimates.len()).min_by(|&i, &j| {
                let di = distance(estimates[i - 1].1[f], estimates[i].1[f]);
                let dj = distance(estimates[j - 1].1[f], estimates[j].1[f]);
                di.total_cmp(&dj)
            });
            let Some(i) = best else {
                return Difference {
                    step: f64::NAN,
                    value: f64::NAN,
                    agreement: f64::NAN,
                    note: Some(format!("fewer than two steps evaluated: {}", failures.join("; "))),
                };
            };
            let agreement = distance(estimates[i - 1].1[f], estimates[i].1[f]);
            let mut notes = failures.clone();
            if agreement > 1e-3 {
                notes.push(format!(
                    "neighbouring steps disagree by {agreement:.1e} relative: a derivative near \
                     zero, or a walk that changes branch within the sweep"
                ));
            }
            Difference {
                step: estimates[i].0,
                value: estimates[i].1[f],
                agreement,
                note: (!notes.is_empty()).then(|| notes.join("; ")),
            }
        })
        .collect()
}
