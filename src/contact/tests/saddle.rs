//! The contact solver's negative-curvature steps (`src/contact/saddle.rs`) on the hinged
//! column of the branch tests, with a ground far below it (frictionless, never touched):
//! from the straight saddle at 1.02 x the critical load, tilted by 1e-3 rad, the plain
//! contact descent creeps and does not converge in 60 iterations (from 1e-5 rad its first
//! modified step runs away, typed `Unbounded`, with or without the steps), and with the steps the solve lands on the
//! buckled closed form `P = c theta / (r sin theta)`, either side by the sign of the tilt.

use crate::contact::{solve_contact, ContactError, ContactProblem, ContactSettings, Obstacle};
use crate::solve::arc_length::column::{assert_buckled_under, radius, tilted, C};
use crate::solve::StaticProblem;

fn from_the_saddle(
    load: f64,
    tilt: f64,
    settings: &ContactSettings,
) -> Result<Vec<f64>, ContactError> {
    let (m, s, x0) = tilted(load, tilt);
    let statics = StaticProblem { model: &m, supports: &s, start: m.parameters(), x0 };
    let obstacles = [Obstacle { offset: -1.0, ..Obstacle::ground() }];
    let problem = ContactProblem { statics, obstacles: &obstacles, previous: None };
    solve_contact(&problem, settings).map(|eq| eq.positions)
}

#[test]
fn the_contact_descent_with_negative_curvature_leaves_the_saddle_for_the_buckled_column() {
    let load = 1.02 * C / radius(0.0);
    let creeping = ContactSettings::default();
    let err = from_the_saddle(load, 1e-3, &creeping).unwrap_err();
    assert!(matches!(err, ContactError::NotConverged(_)), "{err}");
    assert!(
        err.to_string().contains("no convergence (")
            && err.to_string().contains("after 60 iterations")
            && err.to_string().contains("the exact tangent was indefinite at every iterate"),
        "{err}"
    );
    let settling = ContactSettings { negative_curvature: true, ..creeping };
    for side in [1.0, -1.0] {
        let x = from_the_saddle(load, side * 1e-3, &settling).unwrap();
        assert_buckled_under(load, side, &x);
    }
}
