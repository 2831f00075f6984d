//! Branch switching on a hinged column against its closed form.
//!
//! A tip node `l` on two bars of stiffness `k_b` to the axis nodes `(0, -+b, 0)` (rest
//! length `sqrt(a^2 + b^2)`, so the tip starts at `(0, 0, a)`), a hinge of stiffness `c`
//! about the y axis against the fixed wing `(-a, 0, 0)`, a load `P` down on the tip. With the
//! tip at `r (sin theta, 0, cos theta)` the bars pass through the axis, so the moment about it
//! balances exactly when `P = c theta / (r sin theta)`, and radially `2 k_b (L - L0) r / L +
//! P cos theta = 0` with `L = sqrt(r^2 + b^2)`. `theta = 0` is the fundamental branch; it
//! bifurcates at `P_cr = c / r_cr` into the two mirror branches of the closed form, stable
//! (supercritical: `P` grows with `|theta|`).

use super::*;
use crate::model::Model;
use crate::model::ModelParameters;
use crate::solve::arc_length::column::{assert_buckled_under, column, radius, tilted, C, P, TIP};
use crate::solve::arc_length::{follow_path, switch_branch, PathStop};
use crate::solve::bifurcation::critical_mode;
use crate::solve::{NewtonSettings, StaticProblem, Supports};

/// Every point of `path` on the buckled branch of the closed form: the moment balance
/// (`lambda P = c theta / (r sin theta)`), the radial balance, the tip in the plane y = 0
/// and tilted to the side `side`; and stable.
fn check_buckled(path: &LoadPath, side: f64) {
    for (p, x) in path.points.iter().zip(&path.states) {
        let (tx, ty, tz) = (x[3 * TIP], x[3 * TIP + 1], x[3 * TIP + 2]);
        let (theta, r) = (tx.atan2(tz), tx.hypot(tz));
        assert!(theta * side > 0.0, "tilt {theta} on the side {side}");
        assert!(ty.abs() < 1e-12, "{ty}");
        let exact = C * theta / (r * theta.sin()) / P;
        assert!((p.lambda - exact).abs() <= 1e-9, "lambda {} vs {exact} at {theta}", p.lambda);
        assert!((r - radius(theta)).abs() <= 1e-11, "r {r} vs {} at {theta}", radius(theta));
        assert!(p.stable, "{p:?}");
    }
}

/// The fundamental path to lambda = 1 and its first unstable point with the critical mode.
fn past_the_bifurcation(m: &Model, s: &Supports) -> (Vec<f64>, f64, Vec<f64>) {
    let problem = StaticProblem::loads_from_zero(m, s);
    let path = follow_path(&problem, &PathSettings::generalized(0.05, 3 * TIP)).unwrap();
    assert_eq!(path.stop, PathStop::LambdaEnd);
    assert!(path.limit_points.is_empty());
    let i = path.points.iter().position(|p| !p.stable).expect("the column buckles");
    let lambda = path.points[i].lambda;
    // on the fundamental branch the tip stays on the axis
    assert!(path.states[i][3 * TIP].abs() < 1e-12);
    let critical = C / radius(0.0) / P;
    assert!(lambda > critical && path.points[i - 1].lambda < critical, "{lambda} vs {critical}");
    let mut at = m.clone();
    at.set_parameters(&ModelParameters::lerp(&problem.start, &m.parameters(), lambda));
    let mode = critical_mode(&at, s, &path.states[i]).unwrap();
    assert!(mode.eigenvalue < 0.0, "{}", mode.eigenvalue);
    (path.states[i].clone(), lambda, mode.mode)
}

#[test]
fn the_switch_follows_either_buckled_branch_of_a_hinged_column_on_its_closed_form() {
    let (m, s) = column();
    let (x, lambda, mode) = past_the_bifurcation(&m, &s);
    // the critical mode tilts the tip sideways (x)
    assert!(mode[3 * TIP].abs() > 0.999, "{mode:?}");
    let problem = StaticProblem::loads_from_zero(&m, &s);
    let settings = PathSettings::generalized(0.05, 3 * TIP);
    let mut ends = Vec::new();
    for sign in [1.0, -1.0] {
        let path = follow_branch(&problem, &settings, &x, lambda, &mode, sign * 1e-3)
            .unwrap()
            .path
            .unwrap();
        let side = sign * mode[3 * TIP].signum();
        check_buckled(&path, side);
        // the first point is the switched one: the amplitude along the mode is 1e-3 m
        let first = &path.states[0];
        let along: f64 = (0..m.dof_count()).map(|d| mode[d] * (first[d] - x[d])).sum();
        assert!((along - sign * 1e-3).abs() < 1e-12, "{along}");
        assert_eq!(path.stop, PathStop::LambdaEnd);
        assert_eq!(path.points.last().unwrap().lambda, 1.0);
        // the load grows along the branch from the switch on (it leaves the bifurcation)
        assert!(path.points.windows(2).all(|w| w[1].lambda > w[0].lambda));
        ends.push(path.states.last().unwrap().clone());
    }
    // the two branches are mirror images (x -> -x)
    let (a, b) = (&ends[0], &ends[1]);
    assert!(
        (a[3 * TIP] + b[3 * TIP]).abs() < 1e-12 && (a[3 * TIP + 2] - b[3 * TIP + 2]).abs() < 1e-12
    );
    // at the full load the tilt solves c theta / (r(theta) sin theta) = P: about 1.0 rad
    let theta = a[3 * TIP].atan2(a[3 * TIP + 2]).abs();
    assert!((0.9..1.2).contains(&theta), "{theta}");
}

#[test]
fn a_bad_branch_switch_is_a_typed_error() {
    let (m, s) = column();
    let problem = StaticProblem::loads_from_zero(&m, &s);
    let settings = PathSettings::generalized(0.05, 3 * TIP);
    let x = m.reference_positions();
    let mode = vec![0.0; m.dof_count()];
    let err = follow_branch(&problem, &settings, &x, 0.9, &mode, 0.0).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid path settings: branch switch: the amplitude 0 must be finite and non-zero"
    );
    let err = follow_branch(&problem, &settings, &x, 0.9, &mode, 1e-3).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid path settings: branch switch: the mode has no finite component on the free DOFs"
    );
    let err = follow_branch(&problem, &settings, &x[..3], 0.9, &mode, 1e-3).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid path settings: branch switch: the state has 3 and the mode 12 entries, the model \
         12 DOFs"
    );
}

/// The column's load ramp from `from` of the load (`lambda = 0` of the path there; past the
/// bifurcation its start is unstable), and its fundamental path.
fn fundamental_path<'a>(m: &'a Model, s: &'a Supports, from: f64) -> (StaticProblem<'a>, LoadPath) {
    let zero = StaticProblem::loads_from_zero(m, s);
    let start = ModelParameters::lerp(&zero.start, &m.parameters(), from);
    let problem = StaticProblem { start, ..zero };
    let path = follow_path(&problem, &PathSettings::generalized(0.05, 3 * TIP)).unwrap();
    (problem, path)
}

#[test]
fn the_switch_from_a_path_finds_the_bifurcation_by_bisection_and_follows_the_chosen_side() {
    let (m, s) = column();
    let critical = C / radius(0.0) / P;
    // from the start (a stable bracket on the path) and from 0.9 of the load, where the path
    // starts unstable and the bracket is found by stepping back along the fundamental branch
    for from in [0.0, 0.9] {
        let (problem, path) = fundamental_path(&m, &s, from);
        // the path's scale: lambda = 0 at `from`; the ramp starts at -from / (1 - from)
        let to_load = |l: f64| from + l * (1.0 - from);
        assert_eq!(path.points[0].stable, from == 0.0);
        let settings = PathSettings::generalized(0.05, 3 * TIP);
        for sign in [1.0, -1.0] {
            let start = -from / (1.0 - from);
            let switched = switch_branch(&problem, &settings, &path, sign, start).unwrap().unwrap();
            // the switched state lies on the buckled branch next to the bifurcation: its load
            // is the critical load to the accuracy of the bisection and the small amplitude
            assert!((to_load(switched.lambda) - critical).abs() < 1e-5, "{}", switched.lambda);
            assert!(switched.stable);
            // +phi: the mode's largest component (the tip's x) is positive
            let tip_x = switched.state[3 * TIP];
            assert_eq!(tip_x.signum(), sign, "{tip_x}");
            let branch = switched.path.unwrap();
            assert_eq!(branch.stop, PathStop::LambdaEnd);
            for (p, x) in branch.points.iter().zip(&branch.states) {
                let (theta, r) =
                    (x[3 * TIP].atan2(x[3 * TIP + 2]), x[3 * TIP].hypot(x[3 * TIP + 2]));
                let exact = C * theta / (r * theta.sin()) / P;
                assert!((to_load(p.lambda) - exact).abs() <= 1e-9, "{} vs {exact}", p.lambda);
            }
        }
    }
}

#[test]
fn a_fundamental_branch_unstable_back_to_its_start_has_no_bifurcation_to_switch_at() {
    // the ramp starts at 0.9 of the load, past the bifurcation, and may not step back before
    // its own start (lambda_start = 0): the whole fundamental branch is unstable
    let (m, s) = column();
    let (problem, path) = fundamental_path(&m, &s, 0.9);
    let settings = PathSettings::generalized(0.05, 3 * TIP);
    let err = switch_branch(&problem, &settings, &path, 1.0, 0.0).unwrap().unwrap_err();
    assert!(
        err.to_string().contains(
            "the fundamental branch is unstable back to the start of the ramp (lambda = \
             0.000000): no bifurcation on it to switch at"
        ),
        "{err}"
    );
}

/// The column under `load` from the straight state with the tip tilted by `tilt` (rad): the
/// straight state is a saddle above the critical load.
fn from_the_saddle(
    load: f64,
    tilt: f64,
    settings: &NewtonSettings,
) -> Result<crate::solve::Equilibrium, crate::solve::SolveError> {
    let (m, s, x0) = tilted(load, tilt);
    let problem = StaticProblem { model: &m, supports: &s, start: m.parameters(), x0 };
    crate::solve::solve_static(&problem, settings)
}

#[test]
fn the_descent_with_negative_curvature_leaves_the_saddle_for_the_buckled_closed_form() {
    // at 1.02 x the critical load the straight column is a saddle: with the exact tangent
    // indefinite the descent steps with a modified tangent, whose step along the tilt grows
    // the tilt by only about 10 % per iteration, so from 1e-5 rad it needs over 100 of them
    // (from 1e-9 rad the residual meets the tolerance at once, and the saddle fails the
    // stability check)
    let load = 1.02 * C / radius(0.0);
    let creeping = NewtonSettings::default();
    let err = from_the_saddle(load, 1e-5, &creeping).unwrap_err();
    assert!(err.to_string().contains("no convergence after 40 iterations"), "{err}");
    // stepping along the direction of negative curvature, it settles on the buckled branch
    // of the closed form, either side by the sign of the tilt
    let settling = NewtonSettings { negative_curvature: true, ..creeping };
    for side in [1.0, -1.0] {
        let eq = from_the_saddle(load, side * 1e-5, &settling).unwrap();
        assert!(eq.stats.negative_curvature_steps >= 1, "{:?}", eq.stats);
        // theta / sin(theta) = 1.02 r / r_cr: about 0.34 rad
        assert_buckled_under(load, side, &eq.positions);
    }
}
