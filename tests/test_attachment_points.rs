//! Goal (issue 10): SMA ends anywhere on a face. The active bar between interpolated points
//! reproduces the hole model at integer coordinates (to 1e-12), the step changes smoothly as
//! an end moves within a square and continuously across a grid line, the mirror image is the
//! mirror in face coordinates, and the adjoint gradient in the four coordinates matches
//! central differences of whole walks at a point inside the squares (m = 1 and 2).

mod common;
use common::with_ends;

use activeweave::model::element::Attachment;
use activeweave::robot::{walk, HoleRef, Robot};
use activeweave::scene::Problem;
use activeweave::sensitivity::check::{central_difference, judge, Status};
use activeweave::sensitivity::{gait_gradient, Functional, Parameter, ParameterKind};

fn tight(mut p: Problem) -> Problem {
    p.solver.equilibrium.relative_tolerance = 1e-13;
    p.solver.equilibrium.path_tolerance = 1e-9;
    p
}

fn step(problem: &Problem, robot: &Robot) -> f64 {
    walk(robot, &problem.gait, &problem.solver.equilibrium).unwrap().motion().step
}

/// The paper's holes through the interpolated element (4 nodes an end, weight 1 on the
/// hole's node, an 8-node sparsity pattern) against the two-node hole model.
#[test]
fn integer_coordinates_reproduce_the_hole_model() {
    let problem = tight(Problem::default_corner());
    let robot = problem.assemble_robot().unwrap();
    let mut holes = robot.clone();
    for (a, installed) in holes.model.actuators.iter_mut().zip(&robot.actuators) {
        assert_eq!(a.ends.map(|e| e.weights().iter().filter(|&&w| w != 0.0).count()), [1, 1]);
        assert_ne!(a.ends[0].nodes()[0], a.ends[0].nodes()[1], "four distinct nodes an end");
        a.ends = installed.nodes.map(Attachment::node);
    }
    let (gait, newton) = (&problem.gait, &problem.solver.equilibrium);
    let (a, b) = (walk(&robot, gait, newton).unwrap(), walk(&holes, gait, newton).unwrap());
    let size = robot.rest.positions.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let states = |w: &activeweave::robot::Walk| {
        let c = &w.cycles[0];
        [w.loaded.positions.clone(), c.actuated.positions.clone(), c.relaxed.positions.clone()]
    };
    for (x, y) in states(&a).iter().zip(&states(&b)) {
        let diff = x.iter().zip(y).fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(diff <= 1e-12 * size, "states differ by {diff:e} m");
    }
    let (sa, sb) = (a.motion().step, b.motion().step);
    assert!((sa - sb).abs() <= 1e-12 * sb.abs(), "{sa} vs {sb}");
}

/// Along `from.v` across a whole square and over the grid line at v = 3: the step is
/// continuous, and between samples inside the square it follows its own adjoint slope to
/// second order (the trapezoid rule), so it has no jump and no kink inside the square.
#[test]
fn the_step_changes_smoothly_within_a_square_and_continuously_across_a_grid_line() {
    let base = Problem::default_corner();
    let mut values = Vec::new();
    let samples: Vec<f64> = (0..=10).map(|k| 2.5 + 0.1 * k as f64).collect();
    for &v in &samples {
        let problem = with_ends(&base, [0.4, v], [1.0, 2.0]);
        let robot = problem.assemble_robot().unwrap();
        let p =
            Parameter::new(&robot, ParameterKind::Attachment { spec: 0, end: 0, axis: 1 }).unwrap();
        let g = gait_gradient(
            &robot,
            &problem.gait,
            &problem.solver.equilibrium,
            &[p],
            &[Functional::Step],
        )
        .unwrap();
        values.push((v, g.functional_values[0], g.gradient[0][0]));
    }
    let scale = values.iter().fold(0.0_f64, |m, s| m.max(s.1.abs()));
    for w in values.windows(2) {
        let ((v0, s0, g0), (v1, s1, g1)) = (w[0], w[1]);
        let h = v1 - v0;
        // continuity everywhere: a change bounded by the slopes on both sides
        assert!((s1 - s0).abs() <= h * g0.abs().max(g1.abs()) * 1.5 + 1e-9 * scale);
        if v1 < 3.0 - 1e-12 {
            // inside the square [2, 3] (at v = 3 the adjoint takes the slope of the square
            // above): the trapezoid rule with the adjoint slopes
            let trapezoid = s0 + 0.5 * h * (g0 + g1);
            assert!(
                (s1 - trapezoid).abs() <= 2e-3 * (s1 - s0).abs() + 1e-9 * scale,
                "v {v0} -> {v1}: step {s0} -> {s1}, slopes {g0} {g1}"
            );
        }
    }
    // the step at the grid line is the limit from both sides
    let at = |v: f64| {
        let problem = with_ends(&base, [0.4, v], [1.0, 2.0]);
        step(&problem, &problem.assemble_robot().unwrap())
    };
    let (below, on, above) = (at(3.0 - 1e-7), at(3.0), at(3.0 + 1e-7));
    assert!((below - on).abs() <= 1e-5 * on.abs() && (above - on).abs() <= 1e-5 * on.abs());
}

/// The mirror image of a point on the front face `xy` (swapped by `x <-> y` onto itself) and
/// of a point on `zx` (onto `yz`), in face coordinates, and its placement: the mirror image
/// of the SMA about the x-z plane.
#[test]
fn the_mirror_image_is_the_mirror_in_face_coordinates() {
    let problem = with_ends(&Problem::default_corner(), [0.4, 3.3], [1.3, 2.4]);
    let robot = problem.assemble_robot().unwrap();
    let [own, image] = [&robot.actuators[0], &robot.actuators[1]];
    assert!(image.mirrored);
    // the corner's mirror x <-> y: on xy (u = +y, v = +x) it swaps u and v; it maps zx
    // (u = +x, v = +z) onto yz (u = +z, v = +y)
    let near = |h: &HoleRef, face: &str, at: [f64; 2]| {
        h.face == face && (h.at[0] - at[0]).abs() < 1e-12 && (h.at[1] - at[1]).abs() < 1e-12
    };
    assert!(near(&image.ends[0], "xy", [3.3, 0.4]), "{}", image.ends[0]);
    assert!(near(&image.ends[1], "yz", [2.4, 1.3]), "{}", image.ends[1]);
    // the coordinates swap: the Jacobian of the mirror on xy is [[0, 1], [1, 0]]
    let swap = [0.0, 1.0, 1.0, 0.0];
    assert!(image.coordinate_map[0].iter().flatten().zip(swap).all(|(a, b)| (a - b).abs() < 1e-12));
    assert_eq!(own.coordinate_map[0], [[1.0, 0.0], [0.0, 1.0]]);
    let x = &robot.rest.positions;
    let ends = |i: usize| robot.model.actuators[i].end_positions(x);
    for (p, q) in ends(0).iter().zip(ends(1)) {
        assert!((p.x - q.x).abs() < 1e-9 && (p.y + q.y).abs() < 1e-9 && (p.z - q.z).abs() < 1e-9);
    }
    // a point outside the face is named
    let bad = with_ends(&Problem::default_corner(), [0.4, 5.5], [1.0, 2.0]);
    let e = bad.assemble_robot().unwrap_err().to_string();
    assert_eq!(
        e,
        "actuators[0].from.at: [0.4, 5.5] is outside face 'xy' (0 to 5 along u, 0 to 5 along v, \
         in grid squares)"
    );
}

/// The adjoint gradient of the state functionals in the four coordinates, at a point inside
/// the squares, against central differences (1e-6 relative where the differences resolve).
fn check_coordinates(problem: &Problem) {
    let robot = problem.assemble_robot().unwrap();
    let params: Vec<Parameter> = Parameter::all(&robot)
        .into_iter()
        .filter(|p| matches!(p.kind, ParameterKind::Attachment { .. }))
        .collect();
    assert_eq!(params.len(), 4);
    let (gait, newton) = (&problem.gait, &problem.solver.equilibrium);
    let functionals = [Functional::Step, Functional::ApexHeight, Functional::SmaPull];
    let g = gait_gradient(&robot, gait, newton, &params, &functionals).unwrap();
    for (k, p) in params.iter().enumerate() {
        let fd = central_difference(&robot, gait, newton, p, &functionals);
        for (f, func) in functionals.iter().enumerate() {
            let status = judge(g.gradient[f][k], &fd[f], 1e-6);
            assert_eq!(
                status,
                Status::Ok,
                "{} {}: {} vs {:?}",
                p.name,
                func.name(),
                g.gradient[f][k],
                fd[f]
            );
        }
    }
}

#[test]
fn coordinate_gradients_match_differences_inside_the_squares() {
    check_coordinates(&tight(with_ends(&Problem::default_corner(), [0.4, 3.3], [1.3, 2.4])));
}

#[test]
fn coordinate_gradients_match_differences_on_the_refined_corner() {
    let text =
        activeweave::scene::DEFAULT_PROBLEM.replacen("refinement = 1 ", "refinement = 2 ", 1);
    let problem = Problem::from_toml(&text, std::path::Path::new("m2.toml")).unwrap();
    check_coordinates(&tight(with_ends(&problem, [0.3, 3.2], [1.15, 2.4])));
}
