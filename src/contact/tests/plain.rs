//! A model that does not touch the obstacles: the Newton solve with contact equals the plain
//! Newton solve (same equilibrium within the tolerances), and every contact is separated
//! with zero reaction.

use crate::contact::{solve_contact, ContactProblem, ContactSettings, ContactStatus, Obstacle};
use crate::model::sample::sheet;
use crate::solve::{solve_static, NewtonSettings, StaticProblem, Supports};
use nalgebra::Vector3;

#[test]
fn contact_solve_away_from_the_ground_equals_the_plain_solve() {
    let mut m = sheet(3, 0.02, 0.05, 1e4, 1e-2);
    for i in 0..m.node_count() {
        m.masses[i] = 1e-3;
    }
    m.add_gravity(Vector3::new(0.0, 0.0, -9.81));
    let x0 = m.reference_positions();
    let sup = Supports::minimal_321(&x0, 0, 3, 12).expect("support");
    let statics = StaticProblem::loads_from_zero(&m, &sup);
    let plain = solve_static(&statics, &NewtonSettings::default()).expect("plain solve");
    let obs =
        [Obstacle::ground()
            .with_friction(crate::contact::FrictionLaw::Coulomb { coefficient: 0.3 })];
    let obs = [Obstacle { offset: -1.0, ..obs[0].clone() }, Obstacle::plate_above(1.0)];
    let problem = ContactProblem { statics, obstacles: &obs, previous: None };
    let eq = solve_contact(&problem, &ContactSettings::default()).expect("contact solve");
    let diff = eq.positions.iter().zip(&plain.positions).map(|(a, b)| (a - b).abs());
    let moved = plain.positions.iter().zip(&x0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let diff = diff.fold(0.0, f64::max);
    assert!(moved > 1e-4, "the load deforms the sheet ({moved} m)");
    assert!(diff <= 1e-8 * moved, "contact and plain solves differ by {diff} m");
    let supports = eq.reactions.iter().zip(&plain.reactions).map(|(a, b)| (a - b).abs());
    assert!(supports.fold(0.0, f64::max) <= 1e-7 * 9.81e-3 * 16.0);
    for c in &eq.contacts {
        assert_eq!(c.status, ContactStatus::Separated);
        assert!(c.normal_force.abs() <= 1e-9, "{c:?}");
    }
}
