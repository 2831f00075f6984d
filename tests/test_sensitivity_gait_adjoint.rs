//! Goal (issue 10): the adjoint gradients of the gait's planar motion (step, L1, theta1,
//! theta2) are exact. Model: the paper's woven corner (m = 1 at 0, 20 and 70 x self-weight,
//! m = 2 at 20 x, one SMA heated for steering) and the two-legged walker, with tight solver
//! tolerances so that the finite differences resolve 1e-6. Parameters: the SMA free length
//! (coils coupled), the installed length and the payload. Reference: central differences of
//! whole walks with a step sweep (`sensitivity::check`), one-sided at the payload's bound 0.

mod common;

use activeweave::robot::Robot;
use activeweave::scene::Problem;
use activeweave::sensitivity::check::central_difference;
use activeweave::sensitivity::{gait_gradient, Functional, Parameter};

fn tight(mut p: Problem) -> Problem {
    p.solver.equilibrium.relative_tolerance = 1e-13;
    p.solver.equilibrium.path_tolerance = 1e-9;
    p
}

/// Every (functional, parameter) pair: adjoint vs differences to 1e-6 relative where the
/// derivative is resolved; where the differences only see noise (a symmetric gait's
/// steering angles), the adjoint must be zero to the same noise.
fn check(problem: &Problem, robot: &Robot, symmetric: bool) {
    let params = Parameter::all(robot);
    let g =
        gait_gradient(robot, &problem.gait, &problem.solver.equilibrium, &params, &Functional::ALL)
            .unwrap();
    for (k, p) in params.iter().enumerate() {
        let fd = central_difference(
            robot,
            &problem.gait,
            &problem.solver.equilibrium,
            p,
            &Functional::ALL,
        );
        for (f, func) in Functional::ALL.iter().enumerate() {
            let (a, d) = (g.gradient[f][k], &fd[f]);
            let steering = matches!(func, Functional::Theta1 | Functional::Theta2);
            if symmetric && steering {
                // theta = 0 for every design of the mirror-symmetric family: a change of the
                // parameter by its own size turns the robot by less than 1e-8 rad (the rest
                // shape is mirror-symmetric to round-off)
                let size = if g.values[k] != 0.0 { g.values[k].abs() } else { 1.0 };
                assert!(a.abs() * size < 1e-8, "{} {}: {a}", p.name, func.name());
                continue;
            }
            assert!(d.note.is_none(), "{} {}: {:?}", p.name, func.name(), d.note);
            let rel = (a - d.value).abs() / a.abs().max(d.value.abs());
            assert!(
                rel < 1e-6,
                "{} {}: adjoint {a:e} vs differences {:e} (rel {rel:.1e})",
                p.name,
                func.name(),
                d.value
            );
        }
    }
}

#[test]
fn corner_step_gradients_at_0_20_and_70_times_self_weight() {
    let problem = tight(Problem::default_corner());
    let robot = problem.assemble_robot().unwrap();
    for payload in [0.0, 20.0, 70.0] {
        check(&problem, &robot.with_payload(payload).unwrap(), true);
    }
}

#[test]
fn corner_steering_gradients_with_one_sma_heated() {
    let mut problem = tight(Problem::default_corner());
    problem.gait.heated = Some(vec![0]);
    let robot = problem.assemble_robot().unwrap();
    check(&problem, &robot, false);
}

#[test]
fn refined_corner_gradients() {
    let text =
        activeweave::scene::DEFAULT_PROBLEM.replacen("refinement = 1 ", "refinement = 2 ", 1);
    let problem = tight(Problem::from_toml(&text, std::path::Path::new("m2.toml")).unwrap());
    let robot = problem.assemble_robot().unwrap();
    check(&problem, &robot, true);
}

#[test]
fn walker_gradients() {
    let problem = tight(common::robot_problem("walker"));
    let robot = problem.assemble_robot().unwrap();
    check(&problem, &robot, true);
}
