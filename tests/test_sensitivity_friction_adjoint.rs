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
//! Each walk takes 1-3 s (more with the tight contact settings below), so the full checks
//! are ignored by default; run with
//! `cargo test --release --test test_sensitivity_friction_adjoint -- --ignored` (the rule
//! regime about 10 min of CPU, 15 min wall on the shared 2-core machine; the other ~10 min).
//! `friction_corner_sma_force_rows_converged` runs by default (about 8 s): the rows that
//! were open at the contact defaults, with the fixed point converged to 1e-11.

use activeweave::robot::{walk, FrictionSpec, GaitModel, Robot};
use activeweave::scene::Problem;
use activeweave::sensitivity::check::{active_set, central_difference_with, judge, Status};
use activeweave::sensitivity::{gait_gradient, Functional, Parameter};
use std::path::Path;

/// Contact tolerances of the friction halves: `(relative_tolerance, fixed_point_tolerance)`.
type Contact = (f64, f64);

/// Tight enough for every row of the rule regime (see
/// `friction_corner_gradients_where_the_rule_holds`).
const TIGHT: Contact = (1e-12, 1e-12);

fn friction_corner(mu: [f64; 3], payload: f64, contact: Option<Contact>) -> (Problem, Robot) {
    let mut p = Problem::read(Path::new("problems/woven_corner.toml")).unwrap();
    if let Some((rtol, fpt)) = contact {
        // the loaded state (no contact solve) to 1e-13 relative, as the rule's adjoint tests
        p.solver.equilibrium.relative_tolerance = 1e-13;
        p.solver.equilibrium.path_tolerance = 1e-9;
        // and the friction halves' joint Newton / lagged-normal iteration: at the defaults
        // (1e-9, 1e-8) the walk's step carries a truncation error of 5e-7 relative that is
        // smooth in the parameters, which the differences differentiate (see
        // `friction_corner_gradients_where_the_rule_holds`)
        p.solver.contact.relative_tolerance = rtol;
        p.solver.contact.fixed_point_tolerance = fpt;
    }
    p.gait.model = GaitModel::Friction;
    p.gait.friction = Some(FrictionSpec::uniform(mu[0], mu[1], mu[2]));
    p.gait.cycles = 1;
    let r = p.assemble_robot().unwrap().with_payload(payload).unwrap();
    (p, r)
}

/// Adjoint vs differences for every parameter (or those named in `only`) over the relative
/// `steps` (the smaller one's Richardson estimate is judged); `expected` the walk's active
/// set.
fn check(
    (mu, payload, contact): ([f64; 3], f64, Option<Contact>),
    expected: &[&str],
    steps: &[f64],
    only: Option<&[&str]>,
) {
    let (p, r) = friction_corner(mu, payload, contact);
    let (gait, newton) = (&p.gait, &p.solver.equilibrium);
    let w = walk(&r, gait, newton).unwrap();
    // the walk runs to its orbit: every cycle walked in the regime `expected` (one cycle's
    // feet, `heating back_left: Sliding`, ...)
    let every_cycle: Vec<String> = (1..=w.cycles.len())
        .flat_map(|c| expected.iter().map(move |e| format!("cycle {c} {e}")))
        .collect();
    let set = active_set(&w);
    assert_eq!(set[0], format!("orbit: {}", w.orbit_summary()));
    assert_eq!(set[1..], every_cycle, "the regime's active set");
    let mut params = Parameter::all(&r);
    if let Some(names) = only {
        params.retain(|q| names.contains(&q.name.as_str()));
        assert_eq!(params.len(), names.len(), "every named parameter exists");
    }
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

/// The paper's rule regime at 20 x. Was a known open check (2026-12-16: the step and L1
/// rows of the free lengths, wire and coil diameters and SMA end `to` agreed to 1.2e-6-1.4e-6
/// only, the differences agreeing between steps to 1e-8). Explained (2026-12-23): a
/// convergence floor of the *walks*, not a missing adjoint term. Each friction half is a
/// joint Newton / lagged-normal iteration that converges linearly (66 of 67 steps with a
/// modified tangent) and stops at the contact defaults, residual `1e-9 F` and lag change
/// `1e-8 max N` (the residual binds: `fixed_point_tolerance = 1e-6` gives the same walk).
/// The state it stops at is off the fixed point by about 1e-10 m, a smooth function of the
/// parameters (same iteration count in every evaluation), so the differences agree between
/// steps but differentiate it: the step (0.246 mm, a small difference of two states) is off
/// by 5e-7 relative (2.45762465e-4 vs 2.45762586e-4 m converged) and its derivatives by
/// 1.2e-6. Tightening one knob at a time (free length, step row): `fixed_point_tolerance`
/// 1e-9 -> 1.8e-7, 1e-10 to 1e-12 -> 3e-9 to 2e-8 (the residual's floor, not monotone);
/// `relative_tolerance` 1e-10 -> 1.3e-7; both 1e-12 -> 2.2e-10 (SMA end `to.u` 1.3e-9);
/// `program_tolerance` 1e-13 -> 1.2e-6 (no effect). The adjoint moves by 3e-8 only between
/// the default and the converged walk, so it is the more accurate of the two. Hence
/// [`friction_corner`]'s tight contact settings (both 1e-12); with them the SMA pull's row
/// against the load centre's `y` (1.2e-4 at the defaults, the differences agreeing to 5e-6
/// only; 3.6e-6 with the fixed point alone at 1e-11, 5e-6 with both at 1e-11) agrees to
/// 3e-8 as well, and the largest error left is 2.1e-7 (load centre `x`, step, where the
/// differences agree to 2e-7). Run 2026-12-23: passed, 887 s wall, 617 s CPU (the
/// residual at 1e-12 costs 20 x the CPU of the defaults' 30 s).
#[test]
#[ignore = "about 10 min of CPU: every parameter with the tight contact settings"]
fn friction_corner_gradients_where_the_rule_holds() {
    let set = RULE_SET;
    // steps 3e-3 s and 1e-3 s (a free length 1e-2 shorter with its coils fixed would be
    // below the solid length)
    check(([0.02, 0.8, 8.0], 20.0, Some(TIGHT)), &set, &[3e-3, 1e-3], None);
}

/// The rows open at the contact defaults (1.2e-6 and 1.4e-6 there), with the fixed point
/// converged to 1e-11 and the residual at its default 1e-9: within 2e-8 (the residual's
/// floor), in about 8 s. (At these settings every row but one is within 4e-7; the SMA
/// pull against the load centre's `y` needs the residual at 1e-12 too.)
#[test]
fn friction_corner_sma_force_rows_converged() {
    let only = ["free_length[0]", "to[0].u"];
    check(([0.02, 0.8, 8.0], 20.0, Some((1e-9, 1e-11))), &RULE_SET, &[3e-3, 1e-3], Some(&only));
}

/// The feet's states of the rule regime (20 x, `0.02, 0.8, 8`).
const RULE_SET: [&str; 6] = [
    "heating back_left: Sliding",
    "heating back_right: Sliding",
    "heating front: Sticking",
    "cooling back_left: Sticking",
    "cooling back_right: Sticking",
    "cooling front: Sliding",
];

#[test]
#[ignore]
fn friction_corner_gradients_with_every_foot_sliding_while_cooling() {
    let set = [
        "heating back_left: Sliding",
        "heating back_right: Sliding",
        "heating front: Sticking",
        "cooling back_left: Sliding",
        "cooling back_right: Sliding",
        "cooling front: Sliding",
    ];
    check(([0.2, 0.8, 0.8], 0.0, None), &set, &[1e-3, 1e-4], None);
}

/// The adjoint follows friction at the feet only: a walk with friction on the rest of the
/// weave (`gait.friction.body`) is refused with the exact error, before any solve.
#[test]
fn friction_on_the_body_is_refused_by_the_adjoint() {
    let (mut p, r) = friction_corner([0.2, 0.8, 8.0], 0.0, None);
    p.gait.friction.as_mut().unwrap().body = Some(0.3);
    let params = Parameter::all(&r);
    let err = gait_gradient(&r, &p.gait, &p.solver.equilibrium, &params, &[Functional::Step])
        .map(|_| ())
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "gait.friction.body: the adjoint covers friction at the feet; on the rest of the weave it is not implemented"
    );
}
