//! Goal (issue 10): the adjoint gradients of the gait's planar motion (step, L1, theta1,
//! theta2), of the loaded apex height, the SMA pull and stress and the stability margin
//! under load are exact. Model: the paper's woven corner (m = 1 at 0, 20 and 70 x self-weight,
//! m = 2 at 20 x, one SMA heated for steering) and the two-legged walker, with tight solver
//! tolerances so that the finite differences resolve 1e-6. Parameters: the SMA free length
//! (coils coupled), the installed length and the payload. Reference: central differences of
//! whole walks with a step sweep (`sensitivity::check`), one-sided at the payload's bound 0.

mod common;

use activeweave::robot::Robot;
use activeweave::scene::Problem;
use activeweave::sensitivity::check::central_difference;
use activeweave::sensitivity::judgement::{Judgement, Reason};
use activeweave::sensitivity::{gait_gradient, Functional, Parameter, ParameterKind};

fn tight(mut p: Problem) -> Problem {
    p.solver.equilibrium.relative_tolerance = 1e-13;
    p.solver.equilibrium.path_tolerance = 1e-9;
    p
}

/// [`tight`] with the rest shape form-found as tightly: the weave parameters form-find
/// again at every difference.
fn tight_rest(p: Problem) -> Problem {
    let mut p = tight(p);
    p.solver.form_finding.relative_tolerance = 1e-13;
    p
}

/// Every (functional, parameter) pair: adjoint vs differences to 1e-6 relative; a row the
/// differences cannot resolve fails unless `judgement` lists it with its reason. For the
/// steering angles of a symmetric gait the adjoint must be zero: a change of the parameter
/// by its own size turns the robot by less than 1e-8 rad (the rest shape is
/// mirror-symmetric to round-off), and such rows are not differenced.
fn check(
    problem: &Problem,
    robot: &Robot,
    symmetric: bool,
    functionals: &[Functional],
    judgement: Judgement,
) {
    let params = Parameter::all(robot);
    check_parameters(problem, robot, symmetric, functionals, &params, judgement);
}

/// [`check`] for the parameters `params`.
fn check_parameters(
    problem: &Problem,
    robot: &Robot,
    symmetric: bool,
    functionals: &[Functional],
    params: &[Parameter],
    mut judgement: Judgement,
) {
    let (gait, newton) = (&problem.gait, &problem.solver.equilibrium);
    let g = gait_gradient(robot, gait, newton, params, functionals).unwrap();
    for (k, p) in params.iter().enumerate() {
        let fd = central_difference(robot, gait, newton, p, functionals);
        for (f, func) in functionals.iter().enumerate() {
            let (a, d) = (g.gradient[f][k], &fd[f]);
            // the mirror (y -> -y) maps every parameter to itself but the sideways load
            // centre, which it reverses: an even functional of an odd parameter and an odd
            // functional (the steering angles) of an even parameter have no derivative
            let steering = matches!(func, Functional::Theta1 | Functional::Theta2);
            let odd_parameter = matches!(p.kind, ParameterKind::LoadCentre { axis: 1 });
            let even_functional = matches!(
                func,
                Functional::Step
                    | Functional::L1
                    | Functional::ApexHeight
                    | Functional::FrontAdvance
                    | Functional::BackAdvance
                    | Functional::StabilityMargin
                    | Functional::FlexibleEigenvalue
            );
            if symmetric && odd_parameter && even_functional {
                let size = p.scale(robot) / g.functional_values[f].abs();
                assert!(a.abs() * size < 1e-8, "{} {}: {a}", p.name, func.name());
                continue;
            }
            if symmetric && steering && !odd_parameter {
                let size = if g.values[k] != 0.0 { g.values[k].abs() } else { 1.0 };
                assert!(a.abs() * size < 1e-8, "{} {}: {a}", p.name, func.name());
                continue;
            }
            judgement.add(func.name(), &p.name, a, d);
        }
    }
    judgement.assert_passes(&format!(
        "{} DOFs, {} x",
        robot.model.dof_count(),
        robot.loads.payload_multiple
    ));
}

/// Why the SMA pull does not depend on the installed length under the rule: the heated
/// state is solved with the front foot pinned where the loaded state put it and the back
/// feet free, so its shape, and the hot SMA's pull with it, is the same for any start; the
/// installed length (the cold SMA's rest length) only moves that start.
const HOT_SHAPE: &str = "the heated shape is invariant under the rigid motion of its start, \
                         the only thing the cold SMA's rest length changes";

/// The judgement at 1e-6 with no unresolved row allowed.
fn strict() -> Judgement {
    Judgement::new(1e-6)
}

/// [`strict`] but for the eigenvalue functionals' rows the differences cannot resolve. Both
/// eigenvalues are about 1e-6 of the largest stiffness, so a dense solve leaves round-off
/// of 1e-10 of their value, and the SMA's and its ends' parameters move them by 1e-3 of
/// themselves per unit or less: the differences' noise `1e-10 / (1e-3 h)` exceeds 1e-6 for
/// every relative step `h` below 0.1. Measured on `from[0].v` at 0 x (one-sided): 4.4e-5
/// (flexible) and 1.2e-5 (margin) off at `h` = 1e-2, 3e-6 and 2e-6 at 3e-2, 2.6e-6 and
/// 3.6e-6 at 0.1, the differences agreeing to 2e-5 there; at 0.3 and above the kinks of the
/// attachment's interpolation (at the next grid line) enter.
fn eigen_noise(judgement: Judgement) -> Judgement {
    let why = "an eigenvalue 1e-6 of the largest stiffness, moved by 1e-3 of itself per unit: \
               the differences' noise exceeds 1e-6 below steps of 0.1";
    judgement.allow("flexible_eigenvalue/*", Reason::BelowDifferenceNoise, why).allow(
        "stability_margin/*",
        Reason::BelowDifferenceNoise,
        why,
    )
}

#[test]
fn corner_step_gradients_at_0_20_and_70_times_self_weight() {
    let problem = tight(Problem::default_corner());
    let robot = problem.assemble_robot().unwrap();
    for payload in [0.0, 20.0, 70.0] {
        let loaded = robot.with_payload(payload).unwrap();
        let mut judgement = eigen_noise(strict());
        if payload == 20.0 {
            // the differences see 7e-8 N/m of noise (1e-9 of the pull over the step), 1.1e-6
            // of the size the row is judged against; at 0 x the same zero is resolved
            judgement =
                judgement.allow("sma_pull/installed_length[0]", Reason::SymmetryZero, HOT_SHAPE);
        }
        check(&problem, &loaded, true, &Functional::ALL, judgement);
    }
}

/// The weave's stiffness parameters (issue 10): the ribbon modulus (rest shape fixed by
/// homogeneity) and the weave shear factor (through form-finding and the placement), with
/// the payload centred and off-centre (the tray weights move with the rest shape).
#[test]
fn corner_weave_stiffness_gradients_through_form_finding() {
    let problem = tight_rest(Problem::default_corner());
    let robot = problem.assemble_robot().unwrap();
    let params = Parameter::weave(&robot);
    let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["youngs_modulus", "weave_shear_factor", "ribbon_thickness"]);
    check_parameters(&problem, &robot, true, &Functional::ALL, &params, strict());
    let load = activeweave::robot::LoadSpec { centre: [1.5e-3, 1.0e-3], ..robot.load.clone() };
    let off_centre = robot.with_load(&load).unwrap();
    check_parameters(&problem, &off_centre, false, &Functional::STATES, &params, strict());
}

#[test]
fn walker_weave_stiffness_gradients() {
    let problem = tight_rest(common::robot_problem("walker"));
    let robot = problem.assemble_robot().unwrap();
    let params = Parameter::weave(&robot);
    check_parameters(&problem, &robot, true, &Functional::STATES, &params, strict());
}

#[test]
fn corner_steering_gradients_with_one_sma_heated() {
    let mut problem = tight(Problem::default_corner());
    problem.gait.heated = Some(vec![0]);
    let robot = problem.assemble_robot().unwrap();
    // the SMA heats after the loaded state, which stays mirror-symmetric
    let why = "the stability margin is read at the mirror-symmetric loaded state, before heating";
    let j = strict().allow("stability_margin/load_centre[y]", Reason::SymmetryZero, why);
    check(&problem, &robot, false, &Functional::ALL, eigen_noise(j));
}

#[test]
fn refined_corner_gradients() {
    let text =
        activeweave::scene::DEFAULT_PROBLEM.replacen("refinement = 1 ", "refinement = 2 ", 1);
    let problem = tight(Problem::from_toml(&text, std::path::Path::new("m2.toml")).unwrap());
    let robot = problem.assemble_robot().unwrap();
    // no eigen solve per evaluation on the larger models (the margin is checked at m = 1)
    check(&problem, &robot, true, &Functional::STATES, strict());
}

#[test]
fn walker_gradients() {
    let problem = tight(common::robot_problem("walker"));
    let robot = problem.assemble_robot().unwrap();
    check(&problem, &robot, true, &Functional::STATES, strict());
}

#[test]
fn check_gradients_passes_and_fails_on_a_flipped_sign() {
    use common::cli::activeweave;
    let (code, out, err) = activeweave(&["check-gradients", "--params", "payload", "--json"]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<serde_json::Value> = serde_json::from_str(&out).unwrap();
    assert_eq!(rows.len(), 12);
    let step = rows.iter().find(|r| r["functional"] == "step").unwrap();
    assert_eq!(step["parameter"], "payload");
    assert_eq!(step["value"], 20.0, "payload in multiples of the self-weight");
    assert_eq!(step["status"], "ok");
    assert!(step["relative_error"].as_f64().unwrap() < 1e-6);
    let (a, d) = (step["adjoint"].as_f64().unwrap(), step["finite_difference"].as_f64().unwrap());
    assert!(a < 0.0 && (a - d).abs() < 1e-6 * d.abs(), "the step falls with the payload");
    // a deliberately wrong derivative (test-only sign flip) makes the check fail
    let (code, out, _) =
        activeweave(&["check-gradients", "--params", "payload", "--flip-sign", "payload"]);
    assert_eq!(code, 1, "{out}");
    let failed = out.lines().filter(|l| l.ends_with("fail")).count();
    assert!(failed >= 2, "{out}");
    let (code, _, err) = activeweave(&["check-gradients", "--params", "stiffness"]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        "error: unknown parameter 'stiffness' (parameters: free_length[0], \
         free_length_fixed_coils[0], installed_length[0], wire_diameter[0], coil_diameter[0], \
         from[0].u, from[0].v, to[0].u, \
         to[0].v, payload, load_centre[x], load_centre[y], youngs_modulus, weave_shear_factor, \
         ribbon_thickness)"
    );
}

#[test]
fn check_gradients_refuses_a_nonsense_tolerance() {
    let (code, _, err) = common::cli::activeweave(&["check-gradients", "--tolerance", "nan"]);
    assert_eq!(code, 2);
    assert_eq!(err.trim(), "error: --tolerance = NaN is out of range: 0 < --tolerance <= 1");
}

#[test]
fn check_gradients_takes_a_list_of_functionals() {
    use common::cli::activeweave;
    let args =
        ["check-gradients", "--params", "payload", "--functionals", "step,sma_pull", "--json"];
    let (code, out, err) = activeweave(&args);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<serde_json::Value> = serde_json::from_str(&out).unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r["functional"].as_str().unwrap()).collect();
    assert_eq!(names, ["step", "sma_pull"]);
    let (code, _, err) = activeweave(&["check-gradients", "--functionals", "speed"]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        "error: unknown functional 'speed' (functionals: step, l1, theta1, theta2, front_advance, \
         back_advance, apex_height, sma_pull, sma_stress, energy, stability_margin, flexible_eigenvalue)"
    );
}

/// The placed rest shape's motion with the weave shear factor and the ribbon thickness
/// (form-finding sensitivity and linearized placement) against central differences of
/// form-found robots: the corner (three feet) and the dog (four feet, placed on their
/// best-fit plane); the ribbon modulus leaves the rest shape where it is.
#[test]
fn rest_shape_motion_matches_differences_of_form_finding() {
    use activeweave::sensitivity::rest_shape::rest_motion;
    for problem in [tight_rest(Problem::default_corner()), tight_rest(common::robot_problem("dog"))]
    {
        let robot = problem.assemble_robot().unwrap();
        let [modulus, shear, thickness] =
            <[Parameter; 3]>::try_from(Parameter::weave(&robot)).unwrap();
        assert!(rest_motion(&robot, &modulus).unwrap().is_none());
        let doubled = modulus.apply(&robot, 2.0 * modulus.value(&robot)).unwrap();
        let moved = |r: &Robot| {
            let d = r.rest.positions.iter().zip(&robot.rest.positions);
            d.map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
        };
        assert!(moved(&doubled) < 1e-12, "modulus moved the rest shape by {}", moved(&doubled));
        for (p, h) in [(shear, 1e-4), (thickness, 1e-8)] {
            let exact = rest_motion(&robot, &p).unwrap().unwrap();
            let v = p.value(&robot);
            let plus = p.apply(&robot, v + h).unwrap().rest.positions;
            let minus = p.apply(&robot, v - h).unwrap().rest.positions;
            let fd: Vec<f64> = plus.iter().zip(&minus).map(|(a, b)| (a - b) / (2.0 * h)).collect();
            let size = fd.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let error = exact.iter().zip(&fd).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            // a change by the value itself moves the rest shape by more than 0.1 mm
            assert!(size * v > 1e-4, "{} moves the rest shape ({size} m per unit)", p.name);
            assert!(error <= 1e-6 * size, "{}: error {error:e} of {size:e}", p.name);
        }
    }
}
