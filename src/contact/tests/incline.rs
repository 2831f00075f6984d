//! A block on an incline (three nodes joined by stiff bars, lying in the inclined plane
//! `n . x >= 0`, `n = (-sin a, 0, cos a)`, under gravity `-m g e_z` per node, isotropic
//! Coulomb friction `mu`, no supports):
//! * `tan a < mu`: it sticks, every node carries its own weight: `N = m g cos a`,
//!   friction `T = m g sin a` up the slope, no motion;
//! * `tan a > mu`: no equilibrium (the block slides away): `ContactError::Unbounded`;
//! * `tan a > mu` with a soft tether of rate `k_s` along the slope to a fixed anchor: the
//!   block slides down by `u = W (sin a - mu cos a) / k_s` (`W = 3 m g`), every node on the
//!   friction cone, `T = mu N`.

use super::add_bars;
use crate::contact::{
    solve_contact, ContactError, ContactProblem, ContactSettings, ContactStatus, FrictionLaw,
    Obstacle,
};
use crate::model::{Model, STANDARD_GRAVITY};
use crate::solve::{StaticProblem, Supports};
use nalgebra::Vector3;

const MASS: f64 = 0.01;
const SIDE: f64 = 0.02;

/// The block (nodes 0, 1, 2, symmetric about the slope line through node 1) on the incline
/// of angle `alpha`; with `tether`, an anchor node 3 up the slope from node 1, joined to it by
/// a bar of rate `tether` (along the slope line: the block translates without turning).
fn block(alpha: f64, tether: Option<f64>) -> (Model, Supports) {
    let t1 = Vector3::new(alpha.cos(), 0.0, alpha.sin());
    let t2 = Vector3::y();
    let mut nodes = vec![-0.5 * SIDE * t2, SIDE * t1, 0.5 * SIDE * t2];
    if tether.is_some() {
        nodes.push(2.0 * SIDE * t1);
    }
    let mut m = Model::with_nodes(nodes);
    add_bars(&mut m, &[(0, 1), (1, 2), (0, 2)], 1e8);
    for i in 0..3 {
        m.masses[i] = MASS;
    }
    m.add_gravity(Vector3::new(0.0, 0.0, -STANDARD_GRAVITY));
    let mut sup = Supports::none();
    if let Some(k) = tether {
        add_bars(&mut m, &[(1, 3)], k);
        sup = sup.fix(3, [true; 3]);
    }
    (m, sup)
}

fn incline(alpha: f64, mu: f64) -> Vec<Obstacle> {
    let n = Vector3::new(-alpha.sin(), 0.0, alpha.cos());
    vec![Obstacle::plane(n, 0.0)
        .on_nodes(vec![0, 1, 2])
        .with_friction(FrictionLaw::Coulomb { coefficient: mu })]
}

#[test]
fn block_sticks_below_the_friction_angle_with_exact_reactions() {
    let (alpha, mu) = (20f64.to_radians(), 0.5);
    let (m, sup) = block(alpha, None);
    let obs = incline(alpha, mu);
    let problem = ContactProblem {
        statics: StaticProblem::loads_from_zero(&m, &sup),
        obstacles: &obs,
        previous: None,
    };
    let eq = solve_contact(&problem, &ContactSettings::default()).expect("sticks");
    let w = MASS * STANDARD_GRAVITY;
    let up = Vector3::new(alpha.cos(), 0.0, alpha.sin());
    for c in &eq.contacts {
        assert_eq!(c.status, ContactStatus::Sticking, "{c:?}");
        assert!((c.normal_force - w * alpha.cos()).abs() <= 1e-7 * w, "{c:?}");
        let t = Vector3::from(c.friction_force);
        assert!((t - up * (w * alpha.sin())).norm() <= 1e-7 * w, "{c:?}");
        assert!(Vector3::from(c.slip).norm() <= 1e-9, "{c:?}");
    }
    let x0 = m.reference_positions();
    let moved = eq.positions.iter().zip(&x0).map(|(a, b)| (a - b).abs());
    assert!(moved.fold(0.0, f64::max) <= 1e-10);
}

#[test]
fn block_slides_away_above_the_friction_angle() {
    let (alpha, mu) = (30f64.to_radians(), 0.5);
    let (m, sup) = block(alpha, None);
    let obs = incline(alpha, mu);
    let problem = ContactProblem {
        statics: StaticProblem::loads_from_zero(&m, &sup),
        obstacles: &obs,
        previous: None,
    };
    match solve_contact(&problem, &ContactSettings::default()) {
        Err(ContactError::Unbounded { .. }) => {}
        other => panic!("expected the block to slide away, got {other:?}"),
    }
}

#[test]
fn tethered_block_slides_by_the_closed_form() {
    let (alpha, mu, ks) = (30f64.to_radians(), 0.5, 20.0);
    let (m, sup) = block(alpha, Some(ks));
    let obs = incline(alpha, mu);
    let problem = ContactProblem {
        statics: StaticProblem::loads_from_zero(&m, &sup),
        obstacles: &obs,
        previous: None,
    };
    let eq = solve_contact(&problem, &ContactSettings::default()).expect("slides to rest");
    let w = MASS * STANDARD_GRAVITY;
    let u = 3.0 * w * (alpha.sin() - mu * alpha.cos()) / ks;
    let up = Vector3::new(alpha.cos(), 0.0, alpha.sin());
    let x0 = m.reference_positions();
    for c in &eq.contacts {
        assert_eq!(c.status, ContactStatus::Sliding, "{c:?}");
        assert!((c.normal_force - w * alpha.cos()).abs() <= 1e-7 * w, "{c:?}");
        let t = Vector3::from(c.friction_force);
        assert!((t - up * (mu * w * alpha.cos())).norm() <= 1e-6 * w, "{c:?}");
        let d = crate::model::node_position(&eq.positions, c.node)
            - crate::model::node_position(&x0, c.node);
        assert!((d + up * u).norm() <= 1e-6 * u, "node {}: moved {d:?}, expected {u}", c.node);
    }
}
