//! Goal: the picture of a Pareto front's extreme designs shows the points' own designs. An
//! optimized point's robot is rebuilt from the study file (its epsilon bound applied) and
//! its stored best variables, equal to the design's `robot_at` at the walked payload; a
//! point without stored variables is refused with its index; the two extremes are drawn.

mod common;
use activeweave::design::RobotDesign;
use activeweave::study::designs::{draw_extremes, front_robot};
use activeweave::study::export::{Front, FrontPoint};
use activeweave::study::{PointOutput, Study};
use common::cli::scratch;

#[test]
fn optimized_front_points_are_rebuilt_from_their_stored_variables() {
    let dir = scratch("study-designs");
    std::fs::copy("problems/optimize_corner.toml", dir.join("optimize_corner.toml")).unwrap();
    let file = dir.join("pareto.toml");
    std::fs::write(
        &file,
        "problem = \"optimize_corner.toml\"\n[study]\nname = \"designs\"\n\
         [study.pareto]\nconstraint = \"payload\"\nepsilons = [0, 50]\n",
    )
    .unwrap();
    let study = Study::read(&file).unwrap();
    let mut problem = study.problem_at(&study.points[1]).unwrap();
    problem.optimize.as_mut().unwrap().payloads = vec![50.0];
    let design = RobotDesign::new(&problem).unwrap();
    // a design inside the bounds, away from the start
    let x: Vec<f64> = design.bounds.iter().map(|b| b[0] + 0.3 * (b[1] - b[0])).collect();
    assert_ne!(x, design.start());
    let variables: Vec<(String, f64)> =
        design.parameters.iter().map(|p| p.name.clone()).zip(x.clone()).collect();
    let point = |index: usize, objectives: [f64; 2], with_variables: bool| FrontPoint {
        index,
        objectives,
        point: study.points[index].clone(),
        outputs: PointOutput {
            optimization: with_variables
                .then(|| serde_json::json!({ "variables": variables.clone() })),
            ..Default::default()
        },
    };
    let rebuilt = front_robot(&study, &point(1, [50.0, 1.0], true)).unwrap();
    let expected = design.robot_at(&x).unwrap();
    assert_eq!(rebuilt.specs, expected.specs);
    assert_eq!(rebuilt.load.centre, expected.load.centre);
    assert_eq!(rebuilt.loads.payload_multiple, 50.0, "walked at the epsilon bound");
    assert_ne!(rebuilt.specs, design.base.specs, "not the problem file's design");

    let err = front_robot(&study, &point(1, [50.0, 1.0], false)).unwrap_err();
    assert_eq!(err, "point 1: no stored design variables");

    let front = Front {
        objectives: ["payload_multiple".into(), "step_mm".into()],
        minimized: [false, false],
        reference: [0.0, 0.0],
        hypervolume: 0.0,
        candidates: 2,
        points: vec![point(0, [0.0, 2.0], true), point(1, [50.0, 1.0], true)],
    };
    let png = dir.join("extremes.png");
    draw_extremes(&study, &front, &png).unwrap();
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    let empty = Front { points: Vec::new(), ..front };
    assert_eq!(draw_extremes(&study, &empty, &png).unwrap_err(), "the front is empty");
}
