//! The near-flat hinge law from a problem file (`[model] hinge_law = "near_flat"`): on every
//! hinge, off by default, its angle checked, the rest shape unchanged where no fold leaves the
//! linear band, and refused by the adjoint gradients (which assume the linear law).

use activeweave::model::HingeLaw;
use activeweave::scene::{Problem, SceneError};
use activeweave::sensitivity::{gait_gradient, Functional, Parameter, SensitivityError};
use std::path::Path;

fn with_model(section: &str) -> Result<Problem, SceneError> {
    let text = format!("{}\n[model]\n{section}\n", activeweave::scene::DEFAULT_PROBLEM);
    Problem::from_toml(&text, Path::new("near_flat.toml"))
}

#[test]
fn near_flat_law_is_read_checked_and_refused_by_the_adjoint() {
    let linear = Problem::default_corner().assemble_robot().unwrap();
    assert!(linear.model.hinges.iter().all(|h| h.law == HingeLaw::Linear));
    let p = with_model("hinge_law = \"near_flat\"\nnear_flat_angle = 0.5").unwrap();
    let robot = p.assemble_robot().unwrap();
    assert!(robot.model.hinges.iter().all(|h| h.law == HingeLaw::NearFlat { theta1: 0.5 }));
    // every rest-shape fold of the corner lies in [0.5, 2 pi - 0.5]: the same rest shape
    let d = robot
        .rest
        .positions
        .iter()
        .zip(&linear.rest.positions)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(d <= 1e-12, "rest shapes differ by {d} m");
    for bad in ["near_flat_angle = 3.2", "near_flat_angle = 0.0", "hinge_law = \"cubic\""] {
        let e = with_model(bad).expect_err(bad).to_string();
        assert!(e.contains("near_flat_angle") || e.contains("hinge_law"), "{bad}: {e}");
    }
    let params = [Parameter::all(&robot)[0].clone()];
    match gait_gradient(&robot, &p.gait, &p.solver.equilibrium, &params, &[Functional::Step]) {
        Err(SensitivityError::NonlinearHingeLaw { hinge }) => assert_eq!(hinge, 0),
        other => panic!("expected the typed refusal, got {:?}", other.map(|g| g.gradient)),
    }
}
