//! Goal (issue 32, item 5): the optimizer paths no other test reaches, against enumeration.
//! Several payloads combined by `worst` (the SQP's epigraph variable `t`, `f_P - t >= 0`) and
//! by `mean`, and the `l1` and `theta2` objectives, on the paper's corner (m = 1). The SMA's
//! `from` end takes the six holes of a small box on face xy (the `to` end fixed); the other
//! constraints are set so that none binds (no eigenvalue gap, no self-contact check, wide
//! pre-stretch and stress limits). The oracle walks every hole at every payload from a
//! fresh assembly of the problem file and combines the payloads itself (min or mean of the
//! walks' motion). `enumerate` and the SQP (one start from the paper's `from` hole, rounded
//! to holes and polished by the neighbour search) must both return the oracle's best hole
//! and its value to 1e-9; the SQP's iterates carry `t` exactly when the objective is a worst
//! case. The continuous SQP's design walks as far as it reports (to 1e-9) and its `t` is at
//! most the worst payload's value. On the aggregates' box (to at zx [0, 2]) the worst of 0 and 70 x picks xy [1, 3]
//! and the mean picks xy [1, 4], so each aggregate is seen to decide.

mod common;

use activeweave::design::DesignReport;
use activeweave::robot::walk;
use activeweave::scene::optimize::{Aggregate, Method, VariableSpec};
use activeweave::scene::Problem;

/// One optimizer path and its candidate holes.
struct Case {
    objective: &'static str,
    payloads: &'static [f64],
    aggregate: Aggregate,
    /// Whether the SMA pair is mirrored (a single SMA turns the corner: `theta2 != 0`).
    mirror: bool,
    /// The `from` end's holes: u values, v values on face xy.
    u: &'static [f64],
    v: &'static [f64],
    /// The `to` end, on face zx.
    to: [f64; 2],
}

/// The holes xy u in {0, 1}, v in {2, 3, 4} to zx [0, 2], where the payloads trade off.
const TRADE_OFF: ([f64; 2], [f64; 3], [f64; 2]) = ([0.0, 1.0], [2.0, 3.0, 4.0], [0.0, 2.0]);

/// `problems/optimize_corner.toml` with the case's objective and payloads, the `from` end
/// free on the holes' box, one SQP start, no binding constraint.
fn problem(case: &Case, holes: bool) -> Problem {
    let mut p = common::optimize_corner();
    p.actuators[0].mirror = case.mirror;
    p.actuators[0].to.at = case.to;
    let spec = p.optimize.as_mut().unwrap();
    spec.objective = case.objective.into();
    spec.payloads = case.payloads.to_vec();
    spec.aggregate = case.aggregate;
    spec.starts = 1;
    spec.holes = holes;
    let range = |values: &[f64]| [values[0], values[values.len() - 1]];
    spec.variables = [("from[0].u", range(case.u)), ("from[0].v", range(case.v))]
        .map(|(name, [lower, upper])| VariableSpec {
            name: name.into(),
            lower: Some(lower),
            upper: Some(upper),
        })
        .to_vec();
    let c = &mut spec.constraints;
    (c.eigen_gap, c.self_contact, c.max_wire_stress) = (0.0, false, 1e12);
    (c.min_prestretch, c.max_prestretch, c.min_end_distance) = (0.1, 10.0, 1e-4);
    p
}

/// The objective of one walk, read from its motion: mm for lengths, rad for angles.
fn objective_of(case: &Case, p: &Problem) -> f64 {
    let robot = p.assemble_robot().unwrap();
    let newton =
        activeweave::solve::NewtonSettings { limit_points: false, ..p.solver.equilibrium.clone() };
    let m = walk(&robot, &p.gait, &newton).unwrap().motion();
    match case.objective {
        "step" => 1e3 * m.step,
        "l1" => 1e3 * m.l1,
        "theta2" => m.theta2,
        other => panic!("no oracle for {other}"),
    }
}

/// The payloads' values at the `from` end `at` and their aggregate, walked one payload at
/// a time from the problem file.
fn walks(case: &Case, base: &Problem, at: [f64; 2]) -> (Vec<f64>, f64) {
    let mut p = common::with_ends(base, at, case.to);
    let values: Vec<f64> = case
        .payloads
        .iter()
        .map(|&payload| {
            p.load.payload = payload;
            objective_of(case, &p)
        })
        .collect();
    let combined = match case.aggregate {
        Aggregate::Worst => values.iter().copied().fold(f64::INFINITY, f64::min),
        Aggregate::Mean => values.iter().sum::<f64>() / values.len() as f64,
    };
    (values, combined)
}

/// Every hole `[u, v]` with the payloads' values and their aggregate.
fn oracle(case: &Case) -> Vec<([f64; 2], Vec<f64>, f64)> {
    let base = problem(case, false);
    let holes = case.u.iter().flat_map(|&u| case.v.iter().map(move |&v| [u, v]));
    holes
        .map(|at| {
            let (values, combined) = walks(case, &base, at);
            (at, values, combined)
        })
        .collect()
}

fn run(p: &Problem, method: Method) -> DesignReport {
    common::optimized(p, method).1
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1e-3)
}

/// Enumeration, the rounded and the continuous SQP against the oracle (the table is printed).
fn check(case: &Case) {
    let table = oracle(case);
    let mut ranked: Vec<&([f64; 2], Vec<f64>, f64)> = table.iter().collect();
    ranked.sort_by(|a, b| b.2.total_cmp(&a.2));
    let (best, second) = (ranked[0], ranked[1]);
    println!("{} ({:?} of {:?}):", case.objective, case.aggregate, case.payloads);
    for (hole, values, combined) in &table {
        println!("  xy {hole:?}: {values:?} -> {combined}");
    }
    assert!(best.2 - second.2 > 1e-6 * best.2.abs(), "a clear best hole: {table:?}");
    let alone = |k: usize| table.iter().max_by(|a, b| a.1[k].total_cmp(&b.1[k])).unwrap().0;
    let n = case.payloads.len();
    assert!(n == 1 || (0..n).any(|k| alone(k) != best.0), "the aggregate decides: {table:?}");
    let at = |r: &DesignReport| [r.best.variables[0].1, r.best.variables[1].1];

    let e = run(&problem(case, false), Method::Enumerate);
    assert_eq!(e.evaluations, table.len());
    assert!(e.best.feasible, "{:?}", e.best.constraints);
    assert_eq!(at(&e), best.0, "enumeration {} vs oracle {:?}", e.best.objective, best);
    assert!(close(e.best.objective, best.2), "{} vs {}", e.best.objective, best.2);
    let start = table.iter().find(|t| t.0 == [0.0, 3.0]).unwrap();
    assert!(close(e.start.objective, start.2), "{} vs {}", e.start.objective, start.2);

    let s = run(&problem(case, true), Method::Sqp);
    assert!(s.best.feasible, "{:?}", s.best.constraints);
    assert_eq!(at(&s), best.0, "rounded SQP {} vs oracle {:?}", s.best.objective, best);
    assert!(close(s.best.objective, best.2), "{} vs {}", s.best.objective, best.2);
    let epigraph = case.aggregate == Aggregate::Worst && case.payloads.len() > 1;
    let width = 2 + usize::from(epigraph);
    assert!(s.history.iter().all(|h| h.x.len() == width), "SQP variables: {width}");

    // The continuous SQP walks as far as it reports; with the epigraph, `t` is at most the
    // worst payload's value. It need not reach the best hole: from the paper's hole the
    // worst case climbs to xy [0.5045, 2.1012] (0.916 mm) where the 70 x step jumps down by
    // 0.036 mm within 1e-5 squares, and the trust region collapses there (StepConverged).
    let c = run(&problem(case, false), Method::Sqp);
    let (values, combined) = walks(case, &problem(case, false), at(&c));
    let x = &c.history.last().unwrap().x;
    println!("  continuous SQP ({:?}) at {x:?}: {values:?} -> {combined}", c.termination);
    assert!(close(c.best.objective, combined), "{} vs {combined}", c.best.objective);
    assert!(!epigraph || x[2] <= combined + 1e-9 * combined.abs(), "t = {} > {combined}", x[2]);
}

/// The step over the trade-off holes at 0 and 70 x, combined by `aggregate`.
fn check_unloaded_and_70x(aggregate: Aggregate) {
    let (u, v, to) = (&TRADE_OFF.0, &TRADE_OFF.1, TRADE_OFF.2);
    check(&Case { objective: "step", payloads: &[0.0, 70.0], aggregate, mirror: true, u, v, to });
}

#[test]
fn the_worst_of_two_payloads_is_the_enumerated_maximin() {
    check_unloaded_and_70x(Aggregate::Worst);
}

#[test]
fn the_mean_of_two_payloads_is_the_enumerated_best_mean() {
    check_unloaded_and_70x(Aggregate::Mean);
}

#[test]
fn the_l1_objective_is_the_enumerated_longest_translation() {
    let (u, v, to) = (&TRADE_OFF.0, &TRADE_OFF.1, TRADE_OFF.2);
    let payloads = &[20.0];
    check(&Case { objective: "l1", payloads, aggregate: Aggregate::Worst, mirror: true, u, v, to });
}

#[test]
fn the_theta2_objective_is_the_enumerated_largest_turn() {
    // One SMA (no mirror image) on the holes xy u in {0, 1, 2}, v in {2, 3} to zx [1, 2].
    let (u, v, to) = (&[0.0, 1.0, 2.0], &[2.0, 3.0], [1.0, 2.0]);
    let payloads = &[20.0];
    check(&Case {
        objective: "theta2",
        payloads,
        aggregate: Aggregate::Worst,
        mirror: false,
        u,
        v,
        to,
    });
}
