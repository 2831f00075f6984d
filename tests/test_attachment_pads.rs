//! Goal (issue 31, item 2): each SMA end acts through a square bonded pad of side `pad`
//! (m), the pad average of the face's bilinear interpolation. `pad = 0` is today's point end
//! exactly; a pad inside the sub-squares is the point too (the average of a bilinear
//! function over a centred square is its centre value); the adjoint gradient in the end
//! coordinates stays exact with a pad over several sub-squares (m = 2); bad pads are typed
//! errors that name `actuators[i].pad`.

mod common;
use common::with_ends;

use activeweave::model::element::Attachment;
use activeweave::robot::{walk, Robot};
use activeweave::scene::Problem;
use activeweave::sensitivity::check::{central_difference, judge, Status};
use activeweave::sensitivity::{gait_gradient, Functional, Parameter, ParameterKind};
use std::path::Path;

fn step(problem: &Problem, robot: &Robot) -> f64 {
    walk(robot, &problem.gait, &problem.solver.equilibrium).unwrap().motion().step
}

fn with_pad(problem: &Problem, pad: f64) -> Problem {
    let mut p = problem.clone();
    p.actuators.iter_mut().for_each(|a| a.pad = pad);
    p
}

/// `pad = 0` (the default, or written out) gives the point ends: four bilinear slots an end
/// with the hole's weight 1, the same model and today's step, 0.3225 mm at m = 1.
#[test]
fn a_zero_pad_is_todays_point_end() {
    let problem = Problem::default_corner();
    assert_eq!(problem.actuators[0].pad, 0.0);
    let text =
        activeweave::scene::DEFAULT_PROBLEM.replacen("mirror = true", "mirror = true\npad = 0", 1);
    let written = Problem::from_toml(&text, Path::new("pad0.toml")).unwrap();
    assert_eq!(written.actuators, problem.actuators);
    let robot = problem.assemble_robot().unwrap();
    for a in &robot.model.actuators {
        for e in &a.ends {
            // the hole's node with weight 1, as `Attachment::bilinear` at a corner
            assert_eq!(e.len(), 4);
            let mut w = e.weights().to_vec();
            w.sort_by(|a, b| b.total_cmp(a));
            assert_eq!(w, Attachment::bilinear([0; 4], 0.0, 0.0).weights());
        }
    }
    let s = step(&problem, &robot);
    eprintln!("pad = 0, m = 1: step {s:e} m");
    assert_eq!(format!("{:.4}", s * 1e3), "0.3225");
    assert_eq!(s.to_bits(), step(&written, &written.assemble_robot().unwrap()).to_bits());
}

/// A 5 mm pad at m = 1 around interior points whose pads stay inside their sub-squares: the
/// same weights (to round-off) and the same step (to 1e-9; found: 2e-15). Around the default
/// holes (a grid corner and a point on the fold, where the pad is clipped to the face) it
/// changes the step: 0.3225 -> 0.5366 mm.
#[test]
fn a_pad_inside_the_sub_squares_keeps_the_step() {
    let base = with_ends(&Problem::default_corner(), [0.4, 3.3], [1.3, 2.4]);
    let point = base.assemble_robot().unwrap();
    let padded_problem = with_pad(&base, 0.005);
    let padded = padded_problem.assemble_robot().unwrap();
    for (a, b) in point.model.actuators.iter().zip(&padded.model.actuators) {
        for (p, q) in a.ends.iter().zip(&b.ends) {
            assert_eq!(p.nodes(), q.nodes());
            assert!(p.weights().iter().zip(q.weights()).all(|(x, y)| (x - y).abs() < 1e-15));
        }
    }
    let (s0, s5) = (step(&base, &point), step(&padded_problem, &padded));
    eprintln!("interior ends, m = 1: step {s0:e} m (point), {s5:e} m (5 mm pad)");
    assert!((s5 - s0).abs() <= 1e-9 * s0.abs(), "{s0} vs {s5}");

    let corner = Problem::default_corner();
    let padded = with_pad(&corner, 0.005);
    let robot = padded.assemble_robot().unwrap();
    let lens: Vec<[usize; 2]> =
        robot.model.actuators.iter().map(|a| a.ends.map(|e| e.len())).collect();
    // the fold point xy [0, 3]: clipped to [0, b/2] along u (2 x 3 nodes); the hole zx [1, 2]:
    // four sub-squares around the grid corner (3 x 3)
    assert_eq!(lens, [[6, 9], [6, 9]]);
    let (s0, s5) = (step(&corner, &corner.assemble_robot().unwrap()), step(&padded, &robot));
    eprintln!("default holes, m = 1: step {s0:e} m (point), {s5:e} m (5 mm pad)");
    // 0.3225 -> 0.5366 mm: the clipped pad moves the front end b/4 off the fold and the pad
    // spreads the pull over the neighbours of both holes
    assert_eq!([s0, s5].map(|s| format!("{:.4}", s * 1e3)), ["0.3225", "0.5366"]);
}

/// The adjoint gradient of the step and the SMA pull in the four end coordinates with a
/// 5 mm pad at m = 2, whose pads span sub-square boundaries (2 x 1 and 2 x 2 sub-squares),
/// against central differences of whole walks.
#[test]
fn coordinate_gradients_with_a_pad_match_differences_at_m2() {
    let text =
        activeweave::scene::DEFAULT_PROBLEM.replacen("refinement = 1 ", "refinement = 2 ", 1);
    let problem = Problem::from_toml(&text, Path::new("m2.toml")).unwrap();
    let mut problem = with_pad(&with_ends(&problem, [0.45, 3.2], [1.15, 2.45]), 0.005);
    problem.solver.equilibrium.relative_tolerance = 1e-13;
    problem.solver.equilibrium.path_tolerance = 1e-9;
    let robot = problem.assemble_robot().unwrap();
    assert_eq!(robot.model.actuators[0].ends.map(|e| e.len()), [6, 9]);
    let params: Vec<Parameter> = Parameter::all(&robot)
        .into_iter()
        .filter(|p| matches!(p.kind, ParameterKind::Attachment { .. }))
        .collect();
    assert_eq!(params.len(), 4);
    let (gait, newton) = (&problem.gait, &problem.solver.equilibrium);
    let functionals = [Functional::Step, Functional::SmaPull];
    let g = gait_gradient(&robot, gait, newton, &params, &functionals).unwrap();
    for (k, p) in params.iter().enumerate() {
        let fd = central_difference(&robot, gait, newton, p, &functionals);
        for (f, func) in functionals.iter().enumerate() {
            let status = judge(g.gradient[f][k], &fd[f], 1e-6);
            eprintln!(
                "{} {}: adjoint {:e}, differences {:?}",
                p.name,
                func.name(),
                g.gradient[f][k],
                fd[f]
            );
            assert_eq!(status, Status::Ok, "{} {}", p.name, func.name());
        }
    }
}

/// Negative, NaN and infinite pads in a problem file, and a pad larger than the face, are
/// refused with the key `actuators[0].pad`.
#[test]
fn bad_pads_are_refused_with_the_key() {
    let file = |pad: &str| {
        let text = activeweave::scene::DEFAULT_PROBLEM.replacen(
            "mirror = true",
            &format!("mirror = true\npad = {pad}"),
            1,
        );
        Problem::from_toml(&text, Path::new("pad.toml")).unwrap_err().to_string()
    };
    for (pad, shown) in [("-1e-3", "-0.001"), ("nan", "NaN"), ("inf", "inf"), ("-inf", "-inf")] {
        assert_eq!(
            file(pad),
            format!("actuators[0].pad = {shown} is out of range: 0 <= pad (finite)")
        );
    }
    // built in code, past the file's checks
    let mut p = Problem::default_corner();
    p.actuators[0].pad = -1e-3;
    assert_eq!(
        p.assemble_robot().unwrap_err().to_string(),
        "actuators[0].pad: -0.001 is out of range: the side of the square bonded pad of each end \
         must be finite and >= 0 (m; 0 is a point end)"
    );
    p.actuators[0].pad = 0.07;
    assert_eq!(
        p.assemble_robot().unwrap_err().to_string(),
        "actuators[0].pad: 0.07 m does not fit on face 'xy': the pad's side must be below the \
         face's smaller side, 0.065 m"
    );
}
