//! Goal (issue 12, item 7): the adjoint gradients through the gait model `friction` are
//! exact where the active set (which feet stick, slide or lift off) does not change under
//! the finite-difference steps. Model: the paper's corner (m = 1, one cycle) of
//! `problems/woven_corner.toml`, every parameter of `Parameter::all` (SMA free length with
//! coupled and fixed coils, installed length, the four attachment coordinates, payload and,
//! loaded, the load centre), functionals step, L1 and the SMA pull. Reference: central
//! differences of whole friction walks (`sensitivity::check`, Richardson over two steps),
//! judged at 1e-6 relative. Two regimes: the paper's rule holds (20 x self-weight,
//! `mu = 0.02, 0.8, 8`: front sticks while heating, back feet while cooling), and one where
//! every foot slides while cooling (unloaded, `0.2, 0.8, 0.8`), which exercises the sliding
//! terms (friction Hessian, the normal-force coupling, the heading) in both halves.
//! Each walk takes 1-3 s, so the tests are ignored by default (the first is a known open
//! check, see its doc); run with
//! `cargo test --release --test test_sensitivity_friction_adjoint -- --ignored` (~10 min).

use activeweave::robot::{walk, FrictionSpec, GaitModel, Robot};
use activeweave::scene::Problem;
use activeweave::sensitivity::check::{active_set, central_difference_with, judge, Status};
use activeweave::sensitivity::{gait_gradient, Functional, Parameter};
use std::path::Path;

fn friction_corner(mu: [f64; 3], payload: f64, tight: bool) -> (Problem, Robot) {
    let mut p = Problem::read(Path::new("problems/woven_corner.toml")).unwrap();
    if tight {
        // the loaded state (no contact solve) to 1e-13 relative, as the rule's adjoint tests
        p.solver.equilibrium.relative_tolerance = 1e-13;
        p.solver.equilibrium.path_tolerance = 1e-9;
    }
    p.gait.model = GaitModel::Friction;
    p.gait.friction = Some(FrictionSpec::uniform(mu[0], mu[1], mu[2]));
    p.gait.cycles = 1;
    let r = p.assemble_robot().unwrap().with_payload(payload).unwrap();
    (p, r)
}

/// Adjoint vs differences for every parameter over the relative `steps` (the smaller one's
/// Richardson estimate is judged); `expected` the walk's active set.
fn check(mu: [f64; 3], payload: f64, expected: &[&str], steps: &[f64]) {
    let (p, r) = friction_corner(mu, payload, payload > 0.0);
    let (gait, newton) = (&p.gait, &p.solver.equilibrium);
    let w = walk(&r, gait, newton).unwrap();
    let set = active_set(&w);
    assert_eq!(set, expected, "the regime's active set");
    let params = Parameter::all(&r);
    let fs = [Functional::Step, Functional::L1, Functional::SmaPull];
    let g = gait_gradient(&r, gait, newton, &params, &fs).unwrap();
    let mut resolved = 0;
    let mut failures = Vec::new();
    for (k, q) in params.iter().enumerate() {
        let fd = central_difference_with(&r, gait, newton, q, &fs, steps);
        for (f, func) in fs.iter().enumerate() {
            let (a, d) = (g.gradient[f][k], &fd[f]);
            eprintln!(
                "{} {}: adjoint {a:e}, differences {:e} ({:?})",
                q.name,
                func.name(),
                d.value,
                d.note
            );
            match judge(a, d, 1e-6) {
                Status::Ok => resolved += 1,
                Status::Unresolved => {}
                Status::Fail => failures.push(format!(
                    "{} {}: adjoint {a:e} vs differences {:e} ({:?})",
                    q.name,
                    func.name(),
                    d.value,
                    d.note
                )),
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(resolved >= 2 * params.len(), "only {resolved} rows resolved");
}

/// Known open (2026-12-16): the length parameters' step and L1 rows agree to 1.2e-6 only
/// (installed length 4.7e-8, attachment coordinates 4-5e-7, every SMA-pull row 1e-9); the
/// differences agree between steps 1e-3 s and 1e-4 s to 1e-9, so the gap is not their
/// noise, and a tighter loaded state does not change it. Not yet explained.
#[test]
#[ignore = "known open: length rows agree to 1.2e-6, above the 1e-6 criterion (see its doc)"]
fn friction_corner_gradients_where_the_rule_holds() {
    let set = [
        "cycle 1 heating back_left: Sliding",
        "cycle 1 heating back_right: Sliding",
        "cycle 1 heating front: Sticking",
        "cycle 1 cooling back_left: Sticking",
        "cycle 1 cooling back_right: Sticking",
        "cycle 1 cooling front: Sliding",
    ];
    // steps 3e-3 s and 1e-3 s (a free length 1e-2 shorter with its coils fixed would be
    // below the solid length)
    check([0.02, 0.8, 8.0], 20.0, &set, &[3e-3, 1e-3]);
}

#[test]
#[ignore]
fn friction_corner_gradients_with_every_foot_sliding_while_cooling() {
    let set = [
        "cycle 1 heating back_left: Sliding",
        "cycle 1 heating back_right: Sliding",
        "cycle 1 heating front: Sticking",
        "cycle 1 cooling back_left: Sliding",
        "cycle 1 cooling back_right: Sliding",
        "cycle 1 cooling front: Sliding",
    ];
    check([0.2, 0.8, 0.8], 0.0, &set, &[1e-3, 1e-4]);
}
