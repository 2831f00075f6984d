//! Infeasible problems, failed evaluations, bad input, the damped BFGS matrix, the log.

use super::fixtures::{eval, rosenbrock, Fun};
use crate::optimize::bfgs::DampedBfgs;
use crate::optimize::{
    EvalFailure, IterationRecord, SettingsError, Sqp, SqpError, SqpSettings, Termination,
};

fn sqp() -> Sqp {
    Sqp::new(SqpSettings::default()).unwrap()
}

#[test]
fn infeasible_problem_is_reported_with_the_violated_constraint() {
    // x1 + x2 >= 3 and x1^2 + x2^2 <= 1 do not intersect; the l1 violation is least at
    // (1/sqrt 2, 1/sqrt 2), where only the first is violated (by 3 - sqrt 2).
    let p = Fun {
        lower: vec![-5.0; 2],
        upper: vec![5.0; 2],
        constraints: vec!["sum_at_least_3", "inside_unit_disk"],
        clusters: vec![],
        f: |x: &[f64]| {
            let c1 = (x[0] + x[1] - 3.0, vec![1.0, 1.0]);
            let c2 = (1.0 - x[0] * x[0] - x[1] * x[1], vec![-2.0 * x[0], -2.0 * x[1]]);
            Ok(eval(-x[0] * x[0], vec![-2.0 * x[0], 0.0], vec![c1, c2]))
        },
    };
    let r = sqp().run(&p, &[-2.0, 1.0]).unwrap();
    eprintln!("{} iterations, last: {}", r.iterations, r.history.last().unwrap().message);
    assert!(!r.feasible);
    match &r.termination {
        Termination::Infeasible { worst, violation, violated } => {
            assert_eq!(worst, "sum_at_least_3");
            assert!(violated.contains(&"sum_at_least_3".to_string()), "{violated:?}");
            assert!((violation - (3.0 - 2f64.sqrt())).abs() < 1e-3, "{violation}");
        }
        other => panic!("expected Infeasible, got {other:?} after {} iterations", r.iterations),
    }
}

#[test]
fn failed_evaluations_shrink_the_radius_and_the_run_converges() {
    // maximize -(x-1)^2 - (y-1)^2 on [-2, 2]^2; evaluations beyond 1.2 fail (2 solves spent),
    // successful ones cost 1 solve. The first full-box step lands in the failing region.
    let p = Fun {
        lower: vec![-2.0; 2],
        upper: vec![2.0; 2],
        constraints: vec![],
        clusters: vec![],
        f: |x: &[f64]| {
            if x.iter().any(|&v| v > 1.2) {
                return Err(EvalFailure::with_solves("Newton stopped at 83% of the ramp", 2));
            }
            let f = -(x[0] - 1.0).powi(2) - (x[1] - 1.0).powi(2);
            Ok(eval(f, vec![-2.0 * (x[0] - 1.0), -2.0 * (x[1] - 1.0)], vec![]))
        },
    };
    let settings = SqpSettings { initial_radius: 1.0, ..SqpSettings::default() };
    let r = Sqp::new(settings).unwrap().run(&p, &[-1.5, -1.5]).unwrap();
    assert!(matches!(r.termination, Termination::KktConverged), "{:?}", r.termination);
    assert!((r.x[0] - 1.0).abs() < 1e-6 && (r.x[1] - 1.0).abs() < 1e-6, "{:?}", r.x);
    assert!(r.failed_evaluations >= 1);
    assert_eq!(r.solves, (r.evaluations - r.failed_evaluations) + 2 * r.failed_evaluations);
    let fail = r.history.iter().position(|h| h.message.contains("83% of the ramp")).unwrap();
    let next = &r.history[fail + 1];
    assert!(!r.history[fail].accepted);
    assert!(next.radius < r.history[fail].radius, "{} -> {}", r.history[fail].radius, next.radius);
}

#[test]
fn malformed_evaluation_is_a_failed_start_not_a_panic() {
    let p = Fun {
        lower: vec![0.0; 2],
        upper: vec![1.0; 2],
        constraints: vec![],
        clusters: vec![],
        f: |_: &[f64]| Ok(eval(1.0, vec![0.0], vec![])),
    };
    let r = sqp().run(&p, &[0.5, 0.5]).unwrap();
    let expected = "gradient has 1 entries, expected 2".to_string();
    assert_eq!(r.termination, Termination::StartFailed { reason: expected });
    assert_eq!(r.failed_evaluations, 1);
}

#[test]
fn bad_input_gives_typed_errors_with_exact_messages() {
    let bad = SqpSettings { initial_radius: -1.0, ..SqpSettings::default() };
    assert_eq!(
        bad.validate().unwrap_err().to_string(),
        "initial_radius must be positive and finite, got -1"
    );
    let bad = SqpSettings { max_radius: 0.01, ..SqpSettings::default() };
    let err = Sqp::new(bad).unwrap_err();
    assert_eq!(
        err,
        SqpError::Settings(SettingsError::Order {
            relation: "min_radius <= initial_radius <= max_radius"
        })
    );
    let bad = SqpSettings { accept_ratio: 0.5, ..SqpSettings::default() };
    assert_eq!(
        bad.validate().unwrap_err().to_string(),
        "settings must satisfy 0 < accept_ratio <= shrink_ratio < expand_ratio < 1"
    );
    let err = sqp().run(&rosenbrock(), &[1.0]).unwrap_err();
    assert_eq!(err.to_string(), "x0 has 1 entries, expected 2");
    let mut crossed = rosenbrock();
    crossed.lower[1] = 3.0;
    let err = sqp().run(&crossed, &[0.0, 0.0]).unwrap_err();
    assert_eq!(err.to_string(), "variable x2: bounds [3, 2] are not an interval");
    let err = sqp().run(&rosenbrock(), &[0.0, f64::NAN]).unwrap_err();
    assert_eq!(err.to_string(), "start value of x2 is not finite");
}

#[test]
fn damped_bfgs_stays_positive_definite_and_satisfies_the_secant_condition() {
    let mut b = DampedBfgs::new(2, 1.0);
    // positive curvature: theta = 1, so B+ s = y exactly
    let (s, y) = ([0.3, -0.1], [1.0, 0.2]);
    assert!(b.update(&s, &y));
    let m = b.matrix();
    let bs = [m[0] * s[0] + m[1] * s[1], m[2] * s[0] + m[3] * s[1]];
    assert!((bs[0] - y[0]).abs() < 1e-12 && (bs[1] - y[1]).abs() < 1e-12, "{bs:?}");
    // negative curvature s'y < 0: damped, still symmetric positive definite
    assert!(b.update(&[0.5, 0.5], &[-1.0, -0.3]));
    let m = b.matrix();
    assert_eq!(m[1], m[2]);
    assert!(m[0] > 0.0 && m[0] * m[3] - m[1] * m[2] > 0.0, "{m:?}");
    // a zero step is skipped
    assert!(!b.update(&[0.0, 0.0], &[1.0, 1.0]));
}

#[test]
fn every_iteration_is_one_json_line_that_reads_back() {
    let mut seen = Vec::new();
    let r = sqp()
        .run_with_observer(&rosenbrock(), &[-1.2, 1.0], &mut |rec| seen.push(rec.clone()))
        .unwrap();
    assert_eq!(seen, r.history);
    let lines = r.history_json_lines().unwrap();
    let records: Vec<IterationRecord> =
        lines.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(records, r.history);
    assert_eq!(records.len(), r.iterations);
    assert!(records.windows(2).all(|w| w[1].solves >= w[0].solves));
    assert_eq!(records.last().unwrap().solves, r.solves);
}

#[test]
fn iteration_limit_is_a_termination_reason() {
    let settings = SqpSettings { max_iterations: 3, ..SqpSettings::default() };
    let r = Sqp::new(settings).unwrap().run(&rosenbrock(), &[-1.2, 1.0]).unwrap();
    assert_eq!(r.termination, Termination::MaxIterations);
    assert_eq!((r.iterations, r.history.len(), r.evaluations), (3, 3, 4));
    assert!(r.feasible && r.kkt_residual.is_some());
}

#[test]
fn settings_read_from_toml_with_defaults_and_unknown_fields_rejected() {
    let s: SqpSettings = toml::from_str("max_iterations = 5\nmin_radius = 1e-6").unwrap();
    assert_eq!(s, SqpSettings { max_iterations: 5, min_radius: 1e-6, ..SqpSettings::default() });
    let err = toml::from_str::<SqpSettings>("max_iteration = 5").unwrap_err();
    assert!(err.to_string().contains("unknown field `max_iteration`"), "{err}");
}
