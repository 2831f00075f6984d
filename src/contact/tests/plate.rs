//! A ribbon folded into a tent (a strip of `NW` squares along y, one square per panel
//! across, a fold line of `NW` hinges along the apex), standing on frictionless ground and
//! pressed down by a rigid plate from the apex height `H0 = a cos phi0` to `h`.
//!
//! Closed form (rigid panels, stress-free at `phi0`, half-angle `phi` from the vertical,
//! `h = a cos phi`): the fold angle changes by `2 (phi - phi0)`, so
//! `E = NW k_h / 2 (2 (phi - phi0))^2` and the plate load is
//!
//! ```text
//! P = dE/dphi / (-dh/dphi) = 4 NW k_h (phi - phi0) / (a sin phi)
//! ```
//!
//! With a mesh mirror-symmetric about the fold, flat panels are an exact equilibrium (each
//! node's out-of-panel force is taken by its own contact), so only the bar compliance
//! (bar forces of about `k_h dtheta / a` stretch the bars by about 5e-10 m, 4e-8 of `a`) separates the model from the closed form. Statics:
//! the plate load equals the total ground reaction.

use crate::contact::{solve_contact, ContactProblem, ContactSettings, Obstacle};
use crate::model::{Bar, BarKind, Hinge, HingeKind, Model};
use crate::solve::{StaticProblem, Supports};
use nalgebra::Vector3;
use std::collections::HashMap;

const NW: usize = 3;
const A: f64 = 0.013;
const KH: f64 = 1e-3;
const KB: f64 = 1e8;

/// Node ids: apex `j`, left foot `NW + 1 + j`, right foot `2 (NW + 1) + j`.
fn tent(phi0: f64) -> Model {
    let (w, s) = (A, A * phi0.sin());
    let mut nodes = Vec::new();
    for x in [0.0, -s, s] {
        for j in 0..=NW {
            let z = if x == 0.0 { A * phi0.cos() } else { 0.0 };
            nodes.push(Vector3::new(x, j as f64 * w, z));
        }
    }
    let mut m = Model::with_nodes(nodes);
    let x0 = m.reference_positions();
    let (ap, le, ri) = (|j| j, |j| NW + 1 + j, |j| 2 * (NW + 1) + j);
    let mut tris = Vec::new();
    for j in 0..NW {
        tris.push([le(j), ap(j + 1), ap(j)]);
        tris.push([le(j), le(j + 1), ap(j + 1)]);
        tris.push([ri(j), ap(j), ap(j + 1)]);
        tris.push([ri(j), ap(j + 1), ri(j + 1)]);
    }
    let mut edges: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for t in &tris {
        for e in 0..3 {
            let (p, q) = (t[e], t[(e + 1) % 3]);
            edges.entry((p.min(q), p.max(q))).or_default().push(t[(e + 2) % 3]);
        }
    }
    let mut keys: Vec<_> = edges.keys().copied().collect();
    keys.sort_unstable();
    for (p, q) in keys {
        let mut b = Bar { nodes: [p, q], stiffness: KB, rest_length: 0.0, kind: BarKind::Ribbon };
        b.rest_length = b.length(&x0);
        m.bars.push(b);
        if let [w1, w2] = edges[&(p, q)][..] {
            m.hinges.push(Hinge {
                nodes: [w1, p, q, w2],
                stiffness: KH,
                rest_angle: 0.0,
                kind: HingeKind::Bending,
                law: crate::model::HingeLaw::Linear,
            });
        }
    }
    m.set_rest_state_to(&x0).expect("well-formed tent");
    m
}

#[test]
fn ribbon_pressed_by_a_plate_reaches_the_analytic_reaction() {
    let phi0 = 40f64.to_radians();
    let m = tent(phi0);
    let h0 = A * phi0.cos();
    let h = 0.7 * h0;
    // the apex stays on the symmetry plane x = 0; y of one apex node removes the last
    // rigid motion the frictionless contacts leave
    let mut sup = Supports::none().fix(0, [true, true, false]);
    for j in 1..=NW {
        sup = sup.fix(j, [true, false, false]);
    }
    let obs = [Obstacle::ground(), Obstacle::moving_plate(h0, h)];
    let statics = StaticProblem::loads_from_zero(&m, &sup);
    let problem = ContactProblem { statics, obstacles: &obs, previous: None };
    let settings = ContactSettings { increments: 4, ..Default::default() };
    let eq = solve_contact(&problem, &settings).expect("pressed tent");
    let phi = (h / A).acos();
    let p = 4.0 * NW as f64 * KH * (phi - phi0) / (A * phi.sin());
    let plate = eq.total_force(1);
    let ground = eq.total_force(0);
    assert!((-plate.z - p).abs() <= 1e-6 * p, "plate load {} vs closed form {p}", -plate.z);
    assert!((ground.z + plate.z).abs() <= 1e-9 * p, "ground {ground:?} vs plate {plate:?}");
    assert!(plate.x.abs() + plate.y.abs() + ground.x.abs() + ground.y.abs() <= 1e-12 * p);
    let l = eq.stats.length_scale;
    assert!(eq.stats.penetration <= settings.penetration_tolerance * l);
    for c in &eq.contacts {
        assert!(c.gap >= -settings.penetration_tolerance * l, "{c:?}");
        assert!(c.normal_force >= -1e-9 * p, "{c:?}");
    }
    // the panels stay flat: only the fold hinges (axis on the apex line) turn
    for hg in &m.hinges {
        let fold = hg.nodes[1] <= NW && hg.nodes[2] <= NW;
        let turn = (hg.angle(&eq.positions).expect("hinge") - hg.rest_angle).abs();
        if fold {
            assert!((turn - 2.0 * (phi - phi0)).abs() <= 1e-6, "fold hinge {:?}: {turn}", hg.nodes);
        } else {
            assert!(turn <= 1e-6, "panel hinge {:?} turned by {turn}", hg.nodes);
        }
    }
    // the apex reached the plate, the feet the ground
    for j in 0..=NW {
        assert!((eq.positions[3 * j + 2] - h).abs() <= 1e-9 * l);
    }
}

/// The steps on the last active set (`reuse_active_set`) are the program's minimizers: the
/// tent under the plate reaches the same equilibrium with and without them, with fewer
/// interior-point solves when they are taken.
#[test]
fn steps_on_the_last_active_set_reach_the_conic_steps_equilibrium() {
    let phi0 = 40f64.to_radians();
    let m = tent(phi0);
    let h0 = A * phi0.cos();
    let mut sup = Supports::none().fix(0, [true, true, false]);
    for j in 1..=NW {
        sup = sup.fix(j, [true, false, false]);
    }
    let obs = [Obstacle::ground(), Obstacle::moving_plate(h0, 0.7 * h0)];
    let solve = |reuse_active_set| {
        let statics = StaticProblem::loads_from_zero(&m, &sup);
        let problem = ContactProblem { statics, obstacles: &obs, previous: None };
        let settings = ContactSettings { increments: 4, reuse_active_set, ..Default::default() };
        solve_contact(&problem, &settings).expect("pressed tent")
    };
    let (with, without) = (solve(true), solve(false));
    assert!(with.stats.reused_active_sets > 0, "{:?}", with.stats);
    assert_eq!(without.stats.reused_active_sets, 0);
    assert!(with.stats.program_iterations < without.stats.program_iterations);
    let p = -without.total_force(1).z;
    assert!((with.total_force(1).z + p).abs() <= 1e-9 * p);
    let l = with.stats.length_scale;
    for (a, b) in with.positions.iter().zip(&without.positions) {
        assert!((a - b).abs() <= 1e-9 * l, "{a} vs {b}");
    }
}
