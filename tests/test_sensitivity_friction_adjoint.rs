//! Goal (issue 12, item 7): the adjoint gradients through the gait model `friction` are
//! exact where the active set (which feet stick, slide or lift off) does not change under
//! the finite-difference steps. Model: the paper's corner (m = 1, one cycle) of
//! `problems/woven_corner.toml`, every parameter of `Parameter::all` (SMA free length with
//! coupled and fixed coils, installed length, the four attachment coordinates, payload and,
//! loaded, the load centre), functionals step, L1 and the SMA pull. Reference: central
//! differences of whole friction walks (`sensitivity::check`, Richardson over 2-3 steps),
//! judged at 1e-6 relative. Two regimes: the paper's rule holds (20 x self-weight,
//! `mu = 0.02, 0.8, 8`: front sticks while heating, back feet while cooling), and one where
//! every foot slides while cooling (unloaded, `0.2, 0.8, 0.8`), which exercises the sliding
//! terms (friction Hessian, the normal-force coupling, the heading) in both halves.
//! By default every parameter of `Parameter::all` in the rule regime (the SMA's free length,
//! installed length and ends, the spring's wire and coil diameters and free length with the
//! coils fixed, the payload and both load centres), the weave's three parameters there
//! (form-found again), and the sliding regime on two (free length, wire diameter). Every
//! row is judged by `sensitivity::judgement`: an unresolved row fails unless its test lists
//! it with the reason, and a wrong gradient (each adjoint off by 1e-5) fails. The sliding
//! regime's full set is ignored (minutes of CPU); run it with
//! `cargo test --release --test test_sensitivity_friction_adjoint -- --ignored`.

use activeweave::robot::{walk, FrictionSpec, GaitModel, Robot};
use activeweave::scene::Problem;
use activeweave::sensitivity::check::{active_set, central_difference_with, Status};
use activeweave::sensitivity::judgement::{Judgement, Reason};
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
        // the weave parameters form-find again at every difference: as tight as the states
        p.solver.form_finding.relative_tolerance = 1e-13;
    }
    p.gait.model = GaitModel::Friction;
    p.gait.friction = Some(FrictionSpec::uniform(mu[0], mu[1], mu[2]));
    p.gait.cycles = 1;
    let r = p.assemble_robot().unwrap().with_payload(payload).unwrap();
    (p, r)
}

/// A regime: friction coefficients, payload, contact tolerances (`None`: the defaults), the
/// feet's states of one cycle and the relative steps of the differences.
struct Regime {
    mu: [f64; 3],
    payload: f64,
    contact: Option<Contact>,
    feet: &'static [&'static str],
    steps: &'static [f64],
}

/// Adjoint vs differences for every parameter of `Parameter::all` (or those named in
/// `only`, among them the weave's) over the regime's relative `steps` (the Richardson
/// estimate where neighbouring steps agree best is judged) by `judgement`; the walk must be
/// in the regime's active set. Then the mutation test: every adjoint off by 1e-5 of the row's size (that of the
/// relative error) fails every row that passed.
fn check(regime: &Regime, only: Option<&[&str]>, mut judgement: Judgement) {
    let (p, r) = friction_corner(regime.mu, regime.payload, regime.contact);
    let (gait, newton) = (&p.gait, &p.solver.equilibrium);
    let w = walk(&r, gait, newton).unwrap();
    // the walk runs to its orbit: every cycle walked in the regime (one cycle's feet,
    // `heating back_left: Sliding`, ...), each half one ramp increment
    let one_cycle =
        regime.feet.iter().copied().chain(["heating increments: 1", "cooling increments: 1"]);
    let every_cycle: Vec<String> = (1..=w.cycles.len())
        .flat_map(|c| one_cycle.clone().map(move |e| format!("cycle {c} {e}")))
        .collect();
    let set = active_set(&w);
    assert_eq!(set[0], format!("orbit: {}", w.orbit_summary()));
    assert_eq!(set[1..], every_cycle, "the regime's active set");
    let mut params = Parameter::all(&r);
    if let Some(names) = only {
        params.extend(Parameter::weave(&r));
        params.retain(|q| names.contains(&q.name.as_str()));
        assert_eq!(params.len(), names.len(), "every named parameter exists");
    }
    let fs = [Functional::Step, Functional::L1, Functional::SmaPull];
    let g = gait_gradient(&r, gait, newton, &params, &fs).unwrap();
    let mut mutated = Judgement::new(1e-6);
    for (k, q) in params.iter().enumerate() {
        let fd = central_difference_with(&r, gait, newton, q, &fs, regime.steps);
        for (f, func) in fs.iter().enumerate() {
            let (a, d) = (g.gradient[f][k], &fd[f]);
            if judgement.add(func.name(), &q.name, a, d) == Status::Ok {
                let size = a.abs().max(d.value.abs()).max(d.negligible);
                let wrong = mutated.add(func.name(), &q.name, a + 1e-5 * size, d);
                assert_ne!(wrong, Status::Ok, "{} {}: a wrong adjoint passes", q.name, func.name());
            }
        }
    }
    judgement.assert_passes(&format!("mu {:?}, {} x", regime.mu, regime.payload));
    assert!(!mutated.problems().is_empty(), "the wrong adjoints pass");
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
/// differences agree to 2e-7). Run 2026-12-23: passed, 887 s wall, 617 s CPU, with steps
/// 3e-3 and 1e-3 only. On 2026-12-25 those left the load centre's `x` step rows 9.7e-5 off,
/// the differences agreeing to 1e-4: a change of 3 um moves the step by 9e-12 m, near the
/// walks' noise (at 1e-1 and 3e-2 they agree to 2e-7), hence the wider sweep, where the
/// best-agreeing pair is judged (the free length with fixed coils fails at 1e-2 and above,
/// below the solid length). Every row is resolved (36 of 36), in 21 s of CPU.
#[test]
fn friction_corner_gradients_where_the_rule_holds() {
    check(&RULE, None, Judgement::new(1e-6));
}

/// The rule regime at 20 x with the tight contact settings, steps from 1e-1 to 1e-3
/// (`friction_corner_gradients_where_the_rule_holds`).
const RULE: Regime = Regime {
    mu: [0.02, 0.8, 8.0],
    payload: 20.0,
    contact: Some(TIGHT),
    feet: &[
        "heating back_left: Sliding",
        "heating back_right: Sliding",
        "heating front: Sticking",
        "cooling back_left: Sticking",
        "cooling back_right: Sticking",
        "cooling front: Sliding",
    ],
    steps: &[1e-1, 3e-2, 1e-2, 3e-3, 1e-3],
};

/// Unloaded, `mu = 0.2, 0.8, 0.8`: the front foot sticks while heating, every foot slides
/// while cooling (the sliding terms in both halves), at the contact defaults (the loaded
/// state and the form-finding to 1e-13); steps 3e-3 and 1e-3.
const SLIDING: Regime = Regime {
    mu: [0.2, 0.8, 0.8],
    payload: 0.0,
    contact: Some((1e-9, 1e-8)),
    feet: &[
        "heating back_left: Sliding",
        "heating back_right: Sliding",
        "heating front: Sticking",
        "cooling back_left: Sliding",
        "cooling back_right: Sliding",
        "cooling front: Sliding",
    ],
    steps: &[3e-3, 1e-3],
};

/// The weave's parameters in the rule regime, the robot form-found again at every
/// difference (to 1e-13 relative): ribbon modulus, weave shear factor, ribbon thickness;
/// steps 1e-2 and 3e-3 (at 3e-3 and 1e-3 the shear factor's step row is 1.4e-6 off, its
/// differences agreeing to 1.4e-6: the noise of the form-found rest shape).
#[test]
fn friction_corner_weave_rows() {
    let only = ["youngs_modulus", "weave_shear_factor", "ribbon_thickness"];
    check(&Regime { steps: &[1e-2, 3e-3], ..RULE }, Some(&only), Judgement::new(1e-6));
}

/// The sliding regime on the SMA's free length and the spring's wire diameter (within 1e-8
/// and 7e-8). At the contact defaults the walks leave about 1e-11 m of noise in the step:
/// the coil diameter's, the end `to[0].u`'s, the shear factor's and the modulus's step rows
/// are 1e-6 to 9e-5 off there, their differences agreeing no better, and the payload's
/// (one-sided at 0) 4e-5. Both contact tolerances at 1e-11 resolve the coil diameter (1e-8)
/// and the shear factor (2e-8, steps 1e-2 and 3e-3) but cost 100 s of CPU for three
/// parameters; 1e-12 is below the residual's floor (the second cycle's heating cuts its
/// increment, which the adjoint refuses).
#[test]
fn friction_corner_sliding_rows() {
    check(&SLIDING, Some(&["free_length[0]", "wire_diameter[0]"]), Judgement::new(1e-6));
}

/// Every parameter of the sliding regime, both contact tolerances at 1e-11. Run 2026-12-25
/// (6 min wall, 5 min CPU): 25 of 30 rows resolved, the 5 listed here as an active-set change. The step and L1 rows of the wire
/// diameter (3.8e-3 off, the estimates at 3e-3 and 1e-3 disagreeing by 2.7e-3, where the
/// contact defaults resolve them to 7e-8) and the rows of the end `to[0].v` (4.2e-3, 3.5e-3;
/// the SMA pull's 2.4e-6) jump between steps with no foot changing state: the wire diameter
/// 3e-3 thicker cuts the second cycle's heating increment (2 increments, 26 Newton
/// iterations, against 1 and 119-122 at the nominal value and at -3e-3, +-1.5e-3, +-1e-3,
/// +-5e-4), another friction path, as every walk at 1e-12. The sweep records the increment
/// count, and both parameters' sweeps see it change.
#[test]
#[ignore = "5 min of CPU: every parameter of the sliding regime, contact at 1e-11"]
fn friction_corner_gradients_with_every_foot_sliding_while_cooling() {
    // both contact tolerances at 1e-11 (`friction_corner_sliding_rows`)
    let contact = Some((1e-11, 1e-11));
    let regime = Regime { contact, steps: &[1e-2, 3e-3, 1e-3], ..SLIDING };
    let why = "a perturbed walk cuts a heating increment: another friction path";
    let judgement = Judgement::new(1e-6)
        .allow("step/wire_diameter[0]", Reason::ActiveSetChange, why)
        .allow("l1/wire_diameter[0]", Reason::ActiveSetChange, why)
        .allow("*/to[0].v", Reason::ActiveSetChange, why);
    check(&regime, None, judgement);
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
