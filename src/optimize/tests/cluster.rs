//! The 2 x 2 cluster constraint as a second-order cone: same feasible set as the eigenvalue
//! condition, through the formula and through clarabel, and a problem with a closed form.

use nalgebra::Matrix2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::fixtures::{trace_under_eigenvalue_bound, variable_shift_cluster};
use crate::optimize::qp::{in_second_order_cone, soc_form, solve_qp, Linearization, QpMode};
use crate::optimize::{ClusterConstraint, Sqp, SqpSettings, Sym2, Termination};

/// `(s, M)` with entries uniform in [-2, 2].
fn random_cluster(rng: &mut ChaCha8Rng) -> (f64, Sym2) {
    let mut u = || rng.gen_range(-2.0..2.0);
    (u(), Sym2::new(u(), u(), u()))
}

/// Smallest eigenvalue of `s I - M` by nalgebra (independent of the formulas under test).
fn reference_min_eigenvalue(s: f64, m: &Sym2) -> f64 {
    let a = Matrix2::new(s - m.a, -m.b, -m.b, s - m.c);
    a.symmetric_eigen().eigenvalues.min()
}

#[test]
fn soc_form_has_the_feasible_set_of_the_eigenvalue_condition() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut inside, mut outside) = (0, 0);
    for _ in 0..1000 {
        let (s, m) = random_cluster(&mut rng);
        let lmin = reference_min_eigenvalue(s, &m);
        let w = soc_form(&Sym2::new(s - m.a, -m.b, s - m.c));
        assert!((0.5 * (w[0] - w[1].hypot(w[2])) - lmin).abs() < 1e-12);
        assert!((s - m.max_eigenvalue() - lmin).abs() < 1e-12);
        if lmin.abs() < 1e-12 {
            continue;
        }
        assert_eq!(in_second_order_cone(&w), lmin >= 0.0, "s = {s}, M = {m:?}");
        if lmin >= 0.0 {
            inside += 1;
        } else {
            outside += 1;
        }
    }
    // both sides of the boundary are sampled
    assert!(inside > 100 && outside > 100, "{inside} inside, {outside} outside");
}

/// A linearization with one variable `d` (the shift increment) and one cluster.
fn shift_problem(s: f64, m: Sym2) -> Linearization {
    Linearization {
        f: 0.0,
        g: vec![1.0],
        c: vec![],
        jac: vec![],
        clusters: vec![ClusterConstraint {
            shift: s,
            shift_gradient: vec![1.0],
            matrix: m,
            matrix_derivatives: vec![Sym2::default()],
        }],
    }
}

#[test]
fn clarabel_cone_gives_the_eigenvalue_feasible_set() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for _ in 0..200 {
        let (s, m) = random_cluster(&mut rng);
        let lin = shift_problem(s, m);
        // d fixed at 0: the elastic slack is u* = max(0, -lambda_min(s I - M))
        let fixed = solve_qp(&lin, &[0.0], &[0.0], &[0.0], QpMode::Feasibility).unwrap();
        let u_star = (-reference_min_eigenvalue(s, &m)).max(0.0);
        assert!((lin.violation_at(&fixed.d) - u_star).abs() < 1e-12);
        assert!((fixed.elastic[0] - u_star).abs() < 1e-7, "u = {:?}, u* = {u_star}", fixed.elastic);
        let z0 = fixed.cluster_duals[0][0];
        // the dual of an active cone is nonzero, of an inactive one zero
        assert_eq!(u_star > 1e-6, z0 > 1e-6, "u* = {u_star}, z = {:?}", fixed.cluster_duals);
        // smallest feasible shift: min d s.t. (s + d) I - M ⪰ 0  =>  d* = lambda_max(M) - s
        let step =
            solve_qp(&lin, &[0.0], &[-10.0], &[10.0], QpMode::Elastic { penalty: 10.0 }).unwrap();
        let d_star = m.max_eigenvalue() - s;
        assert!((step.d[0] - d_star).abs() < 1e-7, "d = {}, d* = {d_star}", step.d[0]);
        assert!(lin.violation_at(&step.d) < 1e-7);
        // one unit of shift is worth one unit of objective: multiplier 2 z0 = 1
        assert!((step.cluster_multipliers()[0] - 1.0).abs() < 1e-6);
    }
}

#[test]
fn trace_under_an_eigenvalue_bound_reaches_the_double_eigenvalue() {
    let sqp = Sqp::new(SqpSettings::default()).unwrap();
    for x0 in [[0.0, 0.0, 0.5], [2.5, 2.0, 1.0]] {
        let r = sqp.run(&trace_under_eigenvalue_bound(), &x0).unwrap();
        assert!(matches!(r.termination, Termination::KktConverged), "{:?}", r.termination);
        for (x, e) in r.x.iter().zip([1.0, 1.0, 0.0]) {
            assert!((x - e).abs() < 1e-6, "{:?}", r.x);
        }
        assert!((r.objective - 2.0).abs() < 1e-6);
        let gap = &r.constraints[0];
        assert!(gap.cluster && gap.active && gap.name == "eigen_gap", "{gap:?}");
        assert!((gap.multiplier - 2.0).abs() < 1e-4, "{gap:?}");
    }
}

#[test]
fn variable_shift_and_matrix_reach_the_closed_form_optimum() {
    let sqp = Sqp::new(SqpSettings::default()).unwrap();
    let r = sqp.run(&variable_shift_cluster(), &[0.0, -1.0]).unwrap();
    let t = (11.8f64.sqrt() - 1.0) / 2.0;
    assert!(matches!(r.termination, Termination::KktConverged), "{:?}", r.termination);
    assert!((r.x[0] - t).abs() < 1e-6 && (r.x[1] - t).abs() < 1e-6, "{:?} vs {t}", r.x);
    assert!((r.objective - 2.0 * t).abs() < 1e-6 * 2.0 * t);
    assert!(r.constraints[0].active && r.constraints[0].value.abs() < 1e-8);
}
