//! Bad input is an error with a message, never a panic.

use crate::contact::{
    solve_contact, ContactError, ContactProblem, ContactSettings, FrictionLaw, Obstacle,
};
use crate::model::Model;
use crate::solve::{StaticProblem, Supports};
use nalgebra::Vector3;

/// Two nodes 0.1 m above the ground joined by a bar, each pushed down by 1 N.
fn one_node() -> Model {
    let mut m = Model::with_nodes(vec![Vector3::new(0.0, 0.0, 0.1), Vector3::new(0.1, 0.0, 0.1)]);
    super::add_bars(&mut m, &[(0, 1)], 100.0);
    m.add_force(0, Vector3::new(0.0, 0.0, -1.0));
    m.add_force(1, Vector3::new(0.0, 0.0, -1.0));
    m
}

fn solve(obs: &[Obstacle], settings: &ContactSettings) -> Result<(), ContactError> {
    let m = one_node();
    let sup = Supports::none();
    let statics = StaticProblem::loads_from_zero(&m, &sup);
    solve_contact(&ContactProblem { statics, obstacles: obs, previous: None }, settings).map(|_| ())
}

#[test]
fn malformed_obstacles_and_settings_are_errors() {
    let ok = ContactSettings::default();
    let zero = Obstacle::plane(Vector3::zeros(), 0.0);
    assert!(matches!(solve(&[zero], &ok), Err(ContactError::Obstacle { index: 0, .. })));
    let far = Obstacle::ground().on_nodes(vec![5]);
    let e = solve(&[far], &ok).unwrap_err().to_string();
    assert!(e.contains("node 5 is out of range"), "{e}");
    let neg = Obstacle::ground().with_friction(FrictionLaw::Coulomb { coefficient: -0.1 });
    assert!(matches!(solve(&[neg], &ok), Err(ContactError::Obstacle { .. })));
    let normal_forward = Obstacle::ground().with_friction(FrictionLaw::Directional {
        forward: Vector3::z(),
        forward_coefficient: 0.1,
        backward_coefficient: 0.2,
        lateral_coefficient: 0.2,
    });
    let e = solve(&[normal_forward], &ok).unwrap_err().to_string();
    assert!(e.contains("no component in the contact plane"), "{e}");
    let bad = ContactSettings { penetration_tolerance: f64::NAN, ..Default::default() };
    let e = solve(&[Obstacle::ground()], &bad).unwrap_err().to_string();
    assert!(e.contains("contact.penetration_tolerance"), "{e}");
}

#[test]
fn a_point_load_on_a_free_node_lands_on_the_ground() {
    // the bar falls 0.1 m onto the ground and each node is held by N = 1 N; without the
    // ground nothing holds it
    let ok = ContactSettings::default();
    let m = one_node();
    let sup = Supports::none();
    let obs = [Obstacle::ground()];
    let statics = StaticProblem::loads_from_zero(&m, &sup);
    let eq = solve_contact(&ContactProblem { statics, obstacles: &obs, previous: None }, &ok)
        .expect("lands");
    for c in &eq.contacts {
        assert!(eq.positions[3 * c.node + 2].abs() <= 1e-12, "{:?}", eq.positions);
        assert!((c.normal_force - 1.0).abs() <= 1e-9, "{c:?}");
    }
    assert!(matches!(solve(&[], &ok), Err(ContactError::Unbounded { .. })));
}
