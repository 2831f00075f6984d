//! The eigenvalue sensitivities on the paper's woven corner (`Problem::default_corner`): the
//! free-free flexible cluster of the rest shape with the cold SMAs installed, and the stability
//! margin standing under load.

use super::tests::{central, polish, state_derivative};
use super::*;
use crate::gait::ground_supports;
use crate::modal::clusters;
use crate::robot::Robot;
use crate::scene::Problem;
use crate::solve::{solve_static, StaticProblem};

fn paper_robot() -> (Problem, Robot) {
    let problem = Problem::default_corner();
    let weave = problem.robot.build().unwrap();
    let robot =
        Robot::assemble(weave, &problem.actuators, &problem.load, &problem.solver.form_finding)
            .unwrap();
    (problem, robot)
}

#[test]
fn flexible_cluster_with_cold_smas_depends_on_the_spring_rate() {
    let (_, robot) = paper_robot();
    let model = robot.model.clone();
    assert_eq!(model.actuators.len(), 2);
    let x = model.reference_positions();
    let dofs = DofMap::all_free(model.dof_count());
    let first_elastic = |m: &Model| -> (Vec<f64>, Mat<f64>, Cluster) {
        let (values, vectors) = supported_eigenpairs(m, &x, &dofs).unwrap();
        let scale = values.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let cl = clusters(&values, 1e-6, 1e-9 * scale);
        assert_eq!(cl[0].multiplicity, 6, "six rigid modes: {:?}", &cl[..2]);
        let c = cl[1];
        (values, vectors, c)
    };
    let (values, vectors, c) = first_elastic(&model);
    let modes = vectors.subcols(c.first_mode - 1, c.multiplicity);
    // both SMAs' rates together (the mirror pair), the rest shape fixed: a cold SMA carries no
    // force at its installed length, so the rest shape does not depend on its rate
    let rates = vec![(Parameter::ActuatorRate(0), 1.0), (Parameter::ActuatorRate(1), 1.0)];
    let cd = cluster_derivative(&model, &x, modes, &TangentChange::explicit(rates)).unwrap();
    let with_rate = |t: f64| {
        let mut m = model.clone();
        for a in &mut m.actuators {
            let k = a.rate();
            a.spring.shear_modulus *= (k + t) / k;
        }
        let (v, _, c2) = first_elastic(&m);
        assert_eq!(c2.first_mode, c.first_mode);
        v[c.indices()].to_vec()
    };
    // the derivative is small (5e-4 per N/m): the differences are round-off limited, eps
    // max|lambda| / h (h = 1, 10, 40 N/m: 4e-7, 9e-8, 1e-8), with no visible truncation
    let fd = central(with_rate, 40.0);
    let mut worst = 0.0_f64;
    for (k, (mu, d)) in cd.values.iter().zip(&fd).enumerate() {
        let err = (mu - d).abs() / mu.abs();
        worst = worst.max(err);
        assert!(err < 1e-6, "branch {k}: {mu} vs {d} (relative {err:e})");
    }
    assert!(cd.values.iter().all(|&mu| mu > 0.0), "a stiffer SMA stiffens the flexible mode");
    eprintln!(
        "corner flexible cluster (modes {}..={}, lambda {:.4e} N/m): d lambda/dK_SMA {:?} vs {:?}, worst relative error {worst:.1e}",
        c.first_mode,
        c.last_mode(),
        values[c.first_mode - 1],
        cd.values,
        fd
    );
}

#[test]
fn stability_margin_derivative_of_the_loaded_corner_matches_re_solved_equilibria() {
    let (problem, robot) = paper_robot();
    let x0 = robot.model.reference_positions();
    // standing on frictionless ground, loads ramped from zero (as `gait::relax_on_ground`)
    let (supports, _) = ground_supports(&x0, &robot.feet, &[]);
    let dofs = supports.dof_map(&robot.model);
    let solve = |payload: f64| -> (Model, Vec<f64>) {
        let r = robot.with_payload(payload).unwrap();
        let mut p = StaticProblem::loads_from_zero(&r.model, &supports);
        p.x0 = x0.clone();
        let eq = solve_static(&p, &problem.solver.equilibrium).unwrap();
        let x = polish(&r.model, &supports, eq.positions);
        (r.model, x)
    };
    let payload = problem.load.payload;
    let (model, x) = solve(payload);
    let margin = stability_margin(&model, &x, &dofs, 1e-8).unwrap();
    // dR/dp = -df/dp: the payload per unit multiple, spread over the tray, points down
    let tray = robot.weave.set("tray").unwrap();
    let mut dr_dp = vec![0.0; model.dof_count()];
    for &t in tray {
        dr_dp[3 * t + 2] = robot.loads.self_weight / tray.len() as f64;
    }
    let du = state_derivative(&model, &x, &dofs, &dr_dp);
    let d = margin.derivative(&model, &x, &TangentChange::state(du)).unwrap().values[0];
    // h = 0.5 x self-weight: the truncation error is O(h^4) (h = 2 leaves 5e-7, h = 8 1e-4)
    let fd = central(
        |t| {
            let (m, xt) = solve(payload + t);
            vec![stability_margin(&m, &xt, &dofs, 1e-8).unwrap().value()]
        },
        0.5,
    )[0];
    let err = (d - fd).abs() / d.abs();
    eprintln!(
        "corner at {payload} x self-weight: margin {:.6e} N/m, d/dp {d:.6e} vs {fd:.6e} (relative {err:.1e}), {} free DOFs",
        margin.value(),
        dofs.free_count()
    );
    assert!(err < 1e-6, "{d} vs {fd} (relative {err:e})");
}

#[test]
fn sparse_margin_solver_agrees_with_the_dense_one_on_the_loaded_corner() {
    let (problem, robot) = paper_robot();
    let x0 = robot.model.reference_positions();
    let (supports, _) = ground_supports(&x0, &robot.feet, &[]);
    let dofs = supports.dof_map(&robot.model);
    let model = &robot.model;
    let mut p = StaticProblem::loads_from_zero(model, &supports);
    p.x0 = x0.clone();
    let x = solve_static(&p, &problem.solver.equilibrium).unwrap().positions;
    let dense = stability_margin_with(model, &x, &dofs, 1e-8, MarginSolver::Dense).unwrap();
    // the Lanczos residual tolerance is relative to max|K_ii| (~1e5 N/m here): at the
    // default 1e-10 the value agrees to ~1e-10 only by luck of the fill ordering, so the
    // comparison at 1e-10 asks for a residual of 1e-12
    let settings = LowestSettings { count: 1, guard: 4, tolerance: 1e-12, ..Default::default() };
    let sparse =
        stability_margin_with(model, &x, &dofs, 1e-8, MarginSolver::Sparse(settings)).unwrap();
    assert_eq!(dense.multiplicity(), sparse.multiplicity());
    // a backward-stable dense eigensolver is exact to about eps ||K||_2 in absolute terms
    // (Golub & Van Loan, 4th ed., sec. 8.3.6): with ||K||_2 ~ 1e6 N/m that is ~1e-10 of this
    // margin, so the agreement asked for is 1e-10 relative plus 16 eps ||K||_2
    let (all, _) = supported_eigenpairs(model, &x, &dofs).unwrap();
    let norm = all.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let agree = |a: f64, b: f64| (a - b).abs() <= 1e-10 * b.abs() + 16.0 * f64::EPSILON * norm;
    assert!(
        agree(sparse.value(), dense.value()),
        "{} vs {} (||K|| = {norm:e})",
        sparse.value(),
        dense.value()
    );
    assert!(agree(sparse.next.unwrap(), dense.next.unwrap()));
    let overlap = subspace_mac(sparse.vectors.as_ref(), dense.vectors.as_ref());
    assert!((overlap - 1.0).abs() < 1e-10, "subspace MAC {overlap}");
    // the five lowest pairs as well
    let five = LowestSettings { count: 5, ..Default::default() };
    let (low, _) = lowest_eigenpairs(model, &x, &dofs, &five).unwrap();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    for (a, b) in low.iter().zip(&all) {
        assert!(rel(*a, *b) < 1e-9, "{low:?} vs {:?}", &all[..5]);
    }
}
