//! A rigid tray on four vertical bars (stiffness `k`, length `H`) at the corners `(+-A, +-B)`
//! of a rectangle, bottoms fixed, tops free in z only. The tray's weight `W_t` acts at the
//! centre, the payload `W_p` at `(u, v)`. While all four tops touch, statics of the rigid
//! tray on four springs (lever rule) gives
//!
//! ```text
//! N_i = W / 4 + W_p (u x_i / (4 A^2) + v y_i / (4 B^2)),    W = W_t + W_p
//! a = -W_p v / (4 k B^2),   b = W_p u / (4 k A^2),   h = H - W / (4 k)
//! ```
//!
//! (slopes of the underside `z = h + a y - b x`): the tray tilts toward the payload. The
//! bars stay vertical, so the closed form holds up to the bar's geometric nonlinearity,
//! `O(strain) = O(W / (k H))` (here 1e-6 relative).

use super::add_bars;
use crate::contact::{
    solve_contact_with_tray, ContactError, ContactProblem, ContactSettings, RigidTray,
};
use crate::model::Model;
use crate::solve::{StaticProblem, Supports};
use nalgebra::Vector3;

const A: f64 = 0.02;
const B: f64 = 0.01;
const H: f64 = 0.03;
const K: f64 = 1e4;

fn springs() -> (Model, Supports) {
    let mut nodes = Vec::new();
    for (x, y) in [(A, B), (-A, B), (-A, -B), (A, -B)] {
        nodes.push(Vector3::new(x, y, 0.0));
        nodes.push(Vector3::new(x, y, H));
    }
    let mut m = Model::with_nodes(nodes);
    add_bars(&mut m, &[(0, 1), (2, 3), (4, 5), (6, 7)], K);
    let mut sup = Supports::none();
    for i in 0..4 {
        sup = sup.fix(2 * i, [true; 3]).fix(2 * i + 1, [true, true, false]);
    }
    (m, sup)
}

fn solve(tray: &RigidTray) -> crate::contact::ContactEquilibrium {
    let (m, sup) = springs();
    let statics = StaticProblem::loads_from_zero(&m, &sup);
    let problem = ContactProblem { statics, obstacles: &[], previous: None };
    solve_contact_with_tray(&problem, Some(tray), &ContactSettings::default()).expect("tray")
}

#[test]
fn tray_on_four_springs_follows_the_lever_rule() {
    let (wt, wp, u, v) = (0.05, 0.3, 0.006, -0.004);
    let tray = RigidTray::new(vec![1, 3, 5, 7], wt, wp, [u, v]);
    let eq = solve(&tray);
    let st = eq.tray.as_ref().expect("tray state");
    let w = wt + wp;
    let rel = 1e-5;
    for (k, &(i, gap, n)) in st.contacts.iter().enumerate() {
        let (x, y) = (eq.positions[3 * i], eq.positions[3 * i + 1]);
        let expected = w / 4.0 + wp * (u * x / (4.0 * A * A) + v * y / (4.0 * B * B));
        assert!((n - expected).abs() <= rel * w, "node {k}: N {n} vs lever rule {expected}");
        assert!(gap.abs() <= 1e-9 * H, "node {i} gap {gap}");
        // the bar carries N: the top sank by N / k
        let sink = H - eq.positions[3 * i + 2];
        assert!((sink - n / K).abs() <= rel * n / K, "node {i}: sank {sink}, N / k = {}", n / K);
    }
    assert!((st.total_force - w).abs() <= 1e-9 * w);
    let [h, a, b] = st.pose;
    let (a0, b0) = (-wp * v / (4.0 * K * B * B), wp * u / (4.0 * K * A * A));
    assert!((a - a0).abs() <= rel * a0.abs(), "slope a {a} vs {a0}");
    assert!((b - b0).abs() <= rel * b0.abs(), "slope b {b} vs {b0}");
    assert!(a > 0.0 && b > 0.0, "tilted toward the payload at (+u, -v): a {a}, b {b}");
    assert!((h - (H - w / (4.0 * K))).abs() <= rel * w / K);
    // the supports carry the tray: sum of the vertical reactions = W
    let rz: f64 = (0..8).map(|i| eq.reactions[3 * i + 2]).sum();
    assert!((rz - w).abs() <= 1e-9 * w, "reactions {rz} vs {w}");
    assert!(
        eq.stats.penetration
            <= ContactSettings::default().penetration_tolerance * eq.stats.length_scale
    );
}

#[test]
fn payload_beyond_the_support_edge_tips_the_tray() {
    // beyond the +x edge with W_p u > W A, no contact forces N_i >= 0 balance the moment
    // (the -x springs would have to pull): the tray falls off
    let (wt, wp) = (0.01, 0.3);
    let tray = RigidTray::new(vec![1, 3, 5, 7], wt, wp, [1.5 * A, 0.0]);
    let (m, sup) = springs();
    let statics = StaticProblem::loads_from_zero(&m, &sup);
    let problem = ContactProblem { statics, obstacles: &[], previous: None };
    let e = solve_contact_with_tray(&problem, Some(&tray), &ContactSettings::default());
    match e {
        Err(ContactError::TrayTipped { lambda, slope, limit }) => {
            assert_eq!((lambda, limit), (1.0, 0.25));
            assert!(slope > 0.25, "slope {slope}");
        }
        other => panic!("expected the tray to tip, got {other:?}"),
    }
}
