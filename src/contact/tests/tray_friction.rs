//! Coulomb friction between the rigid tray and its nodes, against closed forms.
//!
//! Two tops at `(-A, 0, H)` and `(A, 0, H)`, each on a vertical bar (stiffness `k_v`,
//! bottom fixed) and held sideways by a horizontal bar (stiffness `k_h`) to a fixed anchor
//! outside; the tops move in x and z (y held). A level tray of weight `W` rests on both
//! (`N = W / 2` each, by symmetry) and loads `-P` on the left top and `+P` on the right one
//! push them apart, ramped from zero. The tray is in horizontal equilibrium, so the friction
//! forces on the two tops are opposite: the tray ties them together while it sticks, which it
//! does iff `P <= mu N`. Sticking, the tops do not move in x and the friction forces are `+-P`;
//! sliding, each top slides outward by
//!
//! ```text
//! dx = (P - mu N) / (k_h - C / L_v),   C = N,   L_v = H - N / k_v
//! ```
//!
//! (`C / L_v`: the compressed vertical bar's geometric stiffness, which pushes a displaced top
//! further out), with friction forces `-+mu N`. The remaining nonlinearity is of the order of
//! the rotations `dx / H` (below 1e-4 here) and of the horizontal bars' tilt when the tops
//! sink by `N / k_v` (a force `k_h (N / k_v)^2 / (2 L_h)`, about 1e-6 P here).

use super::add_bars;
use crate::contact::{
    solve_contact_with_tray, ContactEquilibrium, ContactError, ContactProblem, ContactSettings,
    ContactStatus, RigidTray,
};
use crate::model::Model;
use crate::solve::{StaticProblem, Supports};
use nalgebra::Vector3;

const A: f64 = 0.02;
const H: f64 = 0.03;
const LH: f64 = 0.1;
const KV: f64 = 1e5;
const KH: f64 = 1e3;
const W: f64 = 1.0;
const P: f64 = 0.1;

fn model([pl, pr]: [f64; 2]) -> (Model, Supports) {
    let nodes = vec![
        Vector3::new(-A, 0.0, 0.0),
        Vector3::new(-A, 0.0, H),
        Vector3::new(A, 0.0, 0.0),
        Vector3::new(A, 0.0, H),
        Vector3::new(-A - LH, 0.0, H),
        Vector3::new(A + LH, 0.0, H),
    ];
    let mut m = Model::with_nodes(nodes);
    add_bars(&mut m, &[(0, 1), (2, 3)], KV);
    add_bars(&mut m, &[(1, 4), (3, 5)], KH);
    m.add_force(1, Vector3::new(-pl, 0.0, 0.0));
    m.add_force(3, Vector3::new(pr, 0.0, 0.0));
    let mut sup = Supports::none();
    for i in [0, 2, 4, 5] {
        sup = sup.fix(i, [true; 3]);
    }
    sup = sup.fix(1, [false, true, false]).fix(3, [false, true, false]);
    (m, sup)
}

fn solve(mu: f64, p: [f64; 2]) -> ContactEquilibrium {
    try_solve(mu, p).unwrap_or_else(|e| panic!("mu = {mu}: {e}"))
}

fn try_solve(mu: f64, p: [f64; 2]) -> Result<ContactEquilibrium, ContactError> {
    let (m, sup) = model(p);
    let statics = StaticProblem::loads_from_zero(&m, &sup);
    let problem = ContactProblem { statics, obstacles: &[], previous: None };
    let mut tray = RigidTray::new(vec![1, 3], 0.0, W, [0.0; 2]);
    tray.tilts = false;
    tray.friction = mu;
    solve_contact_with_tray(&problem, Some(&tray), &ContactSettings::default())
}

/// Outward x motion of the two tops `(left, right)`, m.
fn spread(eq: &ContactEquilibrium) -> (f64, f64) {
    (-(eq.positions[3] + A), eq.positions[9] - A)
}

/// `dx` of the sliding closed form at friction resistance `r`.
fn sliding(r: f64) -> f64 {
    let n = W / 2.0;
    (P - r) / (KH - n / (H - n / KV))
}

#[test]
fn without_friction_the_tops_spread_freely_and_the_report_is_unchanged() {
    let eq = solve(0.0, [P; 2]);
    let (l, r) = spread(&eq);
    let dx = sliding(0.0);
    assert!((l - dx).abs() <= 1e-4 * dx && (r - dx).abs() <= 1e-4 * dx, "{l} {r} vs {dx}");
    let st = eq.tray.as_ref().expect("tray");
    assert!(st.friction.is_none());
    let text = serde_json::to_string(st).expect("json");
    assert!(!text.contains("friction"), "{text}");
    let tray = RigidTray::new(vec![1, 3], 0.0, W, [0.0; 2]);
    assert!(!serde_json::to_string(&tray).expect("json").contains("friction"));
}

#[test]
fn a_rough_tray_ties_the_tops_together() {
    let free = spread(&solve(0.0, [P; 2]));
    assert!(free.0 > 1e-5 && free.1 > 1e-5, "without friction they spread: {free:?}");
    let eq = solve(10.0, [P; 2]);
    let (l, r) = spread(&eq);
    let tol = ContactSettings::default().contact_distance * eq.stats.length_scale;
    assert!(l.abs() <= tol && r.abs() <= tol, "stuck tops moved {l}, {r} m (tolerance {tol})");
    let fr = eq.tray.as_ref().and_then(|t| t.friction.as_ref()).expect("tray friction");
    for (c, sign) in fr.contacts.iter().zip([1.0, -1.0]) {
        assert_eq!(c.status, ContactStatus::Sticking, "{c:?}");
        let f = c.friction_force[0];
        assert!((f - sign * P).abs() <= 1e-5 * P, "node {}: friction {f} vs {}", c.node, sign * P);
    }
}

#[test]
fn the_tray_sticks_below_the_slip_threshold_and_slides_above_it() {
    let n = W / 2.0;
    let threshold = P / n;
    for (mu, sticks) in [(1.05 * threshold, true), (0.95 * threshold, false)] {
        let eq = solve(mu, [P; 2]);
        let (l, r) = spread(&eq);
        let fr = eq.tray.as_ref().and_then(|t| t.friction.as_ref()).expect("tray friction");
        let status = if sticks { ContactStatus::Sticking } else { ContactStatus::Sliding };
        assert!(fr.contacts.iter().all(|c| c.status == status), "mu = {mu}: {fr:?}");
        let dx = if sticks { 0.0 } else { sliding(mu * n) };
        let tol = 1e-4 * sliding(0.0);
        assert!((l - dx).abs() <= tol && (r - dx).abs() <= tol, "mu = {mu}: {l}, {r} vs {dx}");
        let resistance = if sticks { P } else { mu * n };
        for (c, sign) in fr.contacts.iter().zip([1.0, -1.0]) {
            let f = c.friction_force[0];
            assert!((f - sign * resistance).abs() <= 1e-5 * P, "mu = {mu}: {f} vs {resistance}");
        }
    }
}

#[test]
fn the_friction_forces_on_the_tray_balance() {
    // unequal loads (0.1 N out on the left, 0.04 N on the right): no symmetry balances the
    // friction forces, the tray's in-plane equilibrium does
    for mu in [10.0, 0.15] {
        let eq = solve(mu, [P, 0.4 * P]);
        let st = eq.tray.as_ref().expect("tray");
        let fr = st.friction.as_ref().expect("tray friction");
        let norm = |c: &crate::contact::TrayPairState| Vector3::from(c.friction_force).norm();
        let fmax = fr.contacts.iter().map(norm).fold(0.0, f64::max);
        let sum = Vector3::from(fr.total_force).norm();
        let moment: f64 = fr
            .contacts
            .iter()
            .map(|c| {
                let x = eq.positions[3 * c.node] - st.centre[0];
                let y = eq.positions[3 * c.node + 1] - st.centre[1];
                x * c.friction_force[1] - y * c.friction_force[0]
            })
            .sum();
        let status: Vec<_> = fr.contacts.iter().map(|c| c.status).collect();
        println!("mu = {mu}: {status:?}, |sum f| = {sum:e} N, moment {moment:e} N m, max |f| = {fmax:e} N, tray x {:e} m", fr.motion[0]);
        assert!(fmax > 0.01 * P, "mu = {mu}: the friction carries load ({fmax} N)");
        assert!(sum <= 1e-12 * fmax, "mu = {mu}: |sum f| = {sum} N of {fmax} N");
        assert!(moment.abs() <= 1e-12 * fmax * A, "mu = {mu}: moment {moment} N m");
    }
}

#[test]
fn a_bad_tray_friction_is_refused() {
    for mu in [-0.1, f64::NAN, f64::INFINITY] {
        let e = try_solve(mu, [P; 2]).expect_err("bad friction");
        assert_eq!(
            e.to_string(),
            format!("invalid tray: the tray's friction coefficient {mu} must be finite and >= 0")
        );
    }
}

/// A tray on one node is free to follow it in the plane, so its friction carries no force
/// and the solve is the frictionless one (the woven corner's tray on its apex). Regression
/// (from 996ae53): the stuck predictor's first step on the last active set, no tray row
/// active yet, solved the tray's stationarity by least norm, dropped its vertical balance
/// and repeated a zero step until the ramp fell below `min_step`.
#[test]
fn a_tray_on_one_node_carries_no_friction() {
    // one top on a vertical bar, held in x and y by horizontal bars to fixed anchors,
    // pushed sideways by P and down by its own weight 0.2 W
    let nodes = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.0, 0.0, H),
        Vector3::new(-LH, 0.0, H),
        Vector3::new(0.0, -LH, H),
    ];
    let mut m = Model::with_nodes(nodes);
    add_bars(&mut m, &[(0, 1)], KV);
    add_bars(&mut m, &[(1, 2), (1, 3)], KH);
    m.add_force(1, Vector3::new(-P, 0.0, -0.2 * W));
    let sup = [0, 2, 3].iter().fold(Supports::none(), |s, &i| s.fix(i, [true; 3]));
    let solve_one = |mu: f64| {
        let statics = StaticProblem::loads_from_zero(&m, &sup);
        let problem = ContactProblem { statics, obstacles: &[], previous: None };
        let mut tray = RigidTray::new(vec![1], 0.0, W, [0.0; 2]);
        tray.tilts = false;
        tray.friction = mu;
        solve_contact_with_tray(&problem, Some(&tray), &ContactSettings::default())
            .unwrap_or_else(|e| panic!("mu = {mu}: {e}"))
    };
    let (free, rough) = (solve_one(0.0), solve_one(0.5));
    // the sliding closed form without resistance, at the top's normal force N = 1.2 W
    let n = 1.2 * W;
    let closed = P / (KH - n / (H - n / KV));
    let dx = -free.positions[3];
    assert!((dx - closed).abs() <= 1e-4 * closed, "the top moves {dx} m, not {closed} m");
    let gap = free.positions.iter().zip(&rough.positions).map(|(a, b)| (a - b).abs());
    let gap = gap.fold(0.0, f64::max);
    assert!(gap <= 1e-9 * dx, "mu = 0.5 moves the nodes by {gap:e} m from mu = 0");
    let fr = rough.tray.as_ref().and_then(|t| t.friction.as_ref()).expect("tray friction");
    let f = Vector3::from(fr.contacts[0].friction_force).norm();
    assert!(f <= 1e-9 * W, "friction force {f:e} N on the only tray node");
    assert!((fr.motion[0] + dx).abs() <= 1e-9 * dx, "the tray follows the top: {:?}", fr.motion);
}
