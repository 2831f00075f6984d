//! SQP on problems with published optima (Hock & Schittkowski 1981) and Rosenbrock.

use super::fixtures::{hs21, hs35, hs43, rosenbrock};
use crate::optimize::{SmoothProblem, Sqp, SqpResult, SqpSettings, Termination};

fn solve<P: SmoothProblem>(problem: &P, x0: &[f64]) -> SqpResult {
    Sqp::new(SqpSettings::default()).unwrap().run(problem, x0).unwrap()
}

fn assert_converged(r: &SqpResult, x_star: &[f64], objective: f64, tol: f64) {
    eprintln!(
        "{:?} iterations {} evaluations {} kkt {:?} x {:?}",
        r.termination, r.iterations, r.evaluations, r.kkt_residual, r.x
    );
    assert!(
        matches!(r.termination, Termination::KktConverged | Termination::StepConverged),
        "termination {:?} after {} iterations",
        r.termination,
        r.iterations
    );
    assert!(r.feasible, "worst violation {}", r.worst_violation);
    for (k, (x, e)) in r.x.iter().zip(x_star).enumerate() {
        assert!((x - e).abs() <= tol * e.abs().max(1.0), "x{k} = {x}, expected {e}");
    }
    let rel = (r.objective - objective).abs() / objective.abs().max(1.0);
    assert!(rel <= tol, "objective {} vs {objective}: {rel:e}", r.objective);
}

#[test]
fn rosenbrock_bounded_reaches_its_minimum() {
    let r = solve(&rosenbrock(), &[-1.2, 1.0]);
    assert_converged(&r, &[1.0, 1.0], 0.0, 1e-6);
    assert!(r.iterations < 150, "{} iterations", r.iterations);
    assert_eq!(r.history.len(), r.iterations);
}

#[test]
fn rosenbrock_with_active_upper_bound() {
    // with x1 <= 0.5 the minimum of Rosenbrock is on the bound: x = (0.5, 0.25), f = 0.25
    let mut p = rosenbrock();
    p.upper[0] = 0.5;
    let r = solve(&p, &[-1.2, 1.0]);
    assert_converged(&r, &[0.5, 0.25], -0.25, 1e-6);
}

#[test]
fn hs21_bound_active_inequality_inactive() {
    let r = solve(&hs21(), &[-1.0, -1.0]);
    assert_converged(&r, &[2.0, 0.0], 99.96, 1e-6);
    assert!(!r.constraints[0].active, "{:?}", r.constraints[0]);
    assert!((r.constraints[0].value - 10.0).abs() < 1e-6);
    assert!(r.constraints[0].multiplier.abs() < 1e-6);
}

#[test]
fn hs35_inequality_active() {
    let r = solve(&hs35(), &[0.5, 0.5, 0.5]);
    assert_converged(&r, &[4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0], -1.0 / 9.0, 1e-6);
    assert_eq!(r.active_constraints(), vec!["hs35_c1"]);
    // multiplier of the published solution: grad f = -lambda grad c, lambda = 2/9
    assert!((r.constraints[0].multiplier - 2.0 / 9.0).abs() < 1e-5, "{:?}", r.constraints[0]);
}

#[test]
fn hs43_nonlinear_constraints_two_active_one_inactive() {
    let r = solve(&hs43(), &[0.0; 4]);
    assert_converged(&r, &[0.0, 1.0, 2.0, -1.0], 44.0, 1e-6);
    assert_eq!(r.active_constraints(), vec!["hs43_c1", "hs43_c3"]);
    assert!((r.constraints[1].value - 1.0).abs() < 1e-5);
    // published multipliers (Hock & Schittkowski): lambda = (1, 0, 2)
    for (c, l) in r.constraints.iter().zip([1.0, 0.0, 2.0]) {
        assert!((c.multiplier - l).abs() < 1e-4, "{c:?}");
    }
}

#[test]
fn infeasible_start_is_brought_to_feasibility() {
    let p = hs43();
    let x0 = [3.0, -3.0, 3.0, 3.0];
    let r = solve(&p, &x0);
    assert!(r.history[0].worst_violation > 1.0 || r.history.len() == 1);
    assert!(p.evaluate(&x0).unwrap().constraints.iter().any(|&c| c < -10.0));
    assert_converged(&r, &[0.0, 1.0, 2.0, -1.0], 44.0, 1e-6);
}

#[test]
fn maratos_example_converges_on_the_curved_active_constraint() {
    // Nocedal & Wright (2006), Example 15.4 with the equality as x1^2 + x2^2 >= 1:
    // min 2 (x1^2 + x2^2 - 1) - x1, x* = (1, 0), f* = -1, lambda* = 3/2. Full SQP steps
    // from points on the circle increase the l1 merit function (the Maratos effect).
    let p = super::fixtures::Fun {
        lower: vec![-2.0; 2],
        upper: vec![2.0; 2],
        constraints: vec!["outside_unit_circle"],
        clusters: vec![],
        f: |x: &[f64]| {
            let (a, b) = (x[0], x[1]);
            let f = 2.0 * (a * a + b * b - 1.0) - a;
            let c = (a * a + b * b - 1.0, vec![2.0 * a, 2.0 * b]);
            Ok(super::fixtures::eval(-f, vec![-(4.0 * a - 1.0), -4.0 * b], vec![c]))
        },
    };
    let r = solve(&p, &[0.8f64.cos(), 0.8f64.sin()]);
    assert_converged(&r, &[1.0, 0.0], 1.0, 1e-6);
    assert!((r.constraints[0].multiplier - 1.5).abs() < 1e-5, "{:?}", r.constraints[0]);
    assert!(r.iterations < 40, "{} iterations", r.iterations);
}
