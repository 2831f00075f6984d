//! Two masses on the ground joined by a spring (a bar of rate `k`) whose rest length is
//! cycled by `delta` (extension, then contraction), each foot with direction-dependent
//! friction: `mu_f` resists sliding forward (+x), `mu_b` backward.
//!
//! Closed form. Spring tension `s = k (x_2 - x_1 - L0 - e)` (`e` the rest-length change),
//! friction force on a foot `f_i in [-mu_f N_i, mu_b N_i]` (positive forward). Statics:
//! `f_1 = -s` (rear), `f_2 = s` (front), so both stick while
//! `-min(mu_b N_1, mu_f N_2) <= s <= min(mu_f N_1, mu_b N_2)`. In the regime
//! `mu_f N_2 < mu_b N_1` and `mu_f N_1 < mu_b N_2`, an extension lowers `s` to `-mu_f N_2`,
//! where the front slides forward; a contraction raises it to `mu_f N_1`, where the rear
//! slides forward. In the steady cycle `s` swings between these two values: each half sticks
//! while the rest length changes by `mu_f (N_1 + N_2) / k` and slides for the rest, so both
//! feet advance per cycle by
//!
//! ```text
//! step = max(0, delta - mu_f (N_1 + N_2) / k)
//! ```
//!
//! (the issue's formula, with `mu_f` the coefficient against forward sliding; the regime
//! needs the *forward* coefficient to be the low one, as in a ratchet that walks forward).
//! The first cycle starts from `s = 0` and advances more; the test measures cycles 2 and 3.
//! Masses differ (`N_1 != N_2`) so that `N_1 + N_2` is distinguished from `2 N_i`.

use super::add_bars;
use crate::contact::{
    solve_contact, ContactEquilibrium, ContactProblem, ContactSettings, ContactStatus, FrictionLaw,
    Obstacle,
};
use crate::model::{Model, STANDARD_GRAVITY};
use crate::solve::{StaticProblem, Supports};
use nalgebra::Vector3;

const K: f64 = 10.0;
const L0: f64 = 0.05;
const MASSES: [f64; 2] = [0.01, 0.02];
const MU_F: f64 = 0.1;
const MU_B: f64 = 0.5;

fn walker() -> Model {
    let mut m = Model::with_nodes(vec![Vector3::zeros(), Vector3::new(L0, 0.0, 0.0)]);
    add_bars(&mut m, &[(0, 1)], K);
    m.masses = MASSES.to_vec();
    m.add_gravity(Vector3::new(0.0, 0.0, -STANDARD_GRAVITY));
    m
}

fn feet() -> Vec<Obstacle> {
    vec![Obstacle::ground().with_friction(FrictionLaw::Directional {
        forward: Vector3::x(),
        forward_coefficient: MU_F,
        backward_coefficient: MU_B,
        lateral_coefficient: MU_B,
    })]
}

/// One half cycle: the rest length ramped from `from` to `to`, starting at `x`.
fn half(
    m: &Model,
    obs: &[Obstacle],
    x: &[f64],
    from: f64,
    to: f64,
    prev: Option<&ContactEquilibrium>,
) -> ContactEquilibrium {
    let sup = Supports::none();
    let mut target = m.clone();
    target.bars[0].rest_length = to;
    let mut start = target.parameters();
    start.bar_rest[0] = from;
    let statics = StaticProblem { model: &target, supports: &sup, start, x0: x.to_vec() };
    let problem =
        ContactProblem { statics, obstacles: obs, previous: prev.map(|p| p.contacts.as_slice()) };
    solve_contact(&problem, &ContactSettings::default()).expect("half cycle converges")
}

/// Rear-foot positions after each of `cycles` cycles of amplitude `delta`, and the
/// statuses (front, rear) at the end of the last extension and contraction.
fn walk(delta: f64, cycles: usize) -> (Vec<f64>, [ContactStatus; 4]) {
    let m = walker();
    let obs = feet();
    let mut x = m.reference_positions();
    let mut prev: Option<ContactEquilibrium> = None;
    let mut rear = vec![x[0]];
    let mut st = [ContactStatus::Separated; 4];
    for _ in 0..cycles {
        let ext = half(&m, &obs, &x, L0, L0 + delta, prev.as_ref());
        let con = half(&m, &obs, &ext.positions, L0 + delta, L0, Some(&ext));
        st = [
            ext.contacts[1].status,
            ext.contacts[0].status,
            con.contacts[1].status,
            con.contacts[0].status,
        ];
        x = con.positions.clone();
        rear.push(x[0]);
        prev = Some(con);
    }
    (rear, st)
}

#[test]
fn ratchet_steps_by_the_closed_form() {
    let n = (MASSES[0] + MASSES[1]) * STANDARD_GRAVITY;
    let delta = 0.01;
    let expected = delta - MU_F * n / K;
    let (rear, st) = walk(delta, 3);
    for c in 2..=3 {
        let step = rear[c] - rear[c - 1];
        assert!(
            (step - expected).abs() <= 1e-6 * expected,
            "cycle {c}: step {step}, expected {expected}"
        );
    }
    // extension: the front slides, the rear sticks; contraction: the other way round
    use ContactStatus::*;
    assert_eq!(st, [Sliding, Sticking, Sticking, Sliding]);
}

#[test]
fn ratchet_does_not_step_below_the_friction_threshold() {
    let n = (MASSES[0] + MASSES[1]) * STANDARD_GRAVITY;
    let delta = 0.8 * MU_F * n / K;
    let (rear, _) = walk(delta, 3);
    let step = rear[3] - rear[2];
    assert!(step.abs() <= 1e-9, "steady step {step} should vanish");
}
