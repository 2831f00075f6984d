//! The hinged column of the branch-switching tests (`branch_tests.rs`, with its closed
//! form) and of the contact solver's saddle escape (`src/contact/tests/saddle.rs`).
//!
//! A tip node on two bars of stiffness `KB` to the axis nodes `(0, -+B, 0)`, a hinge of
//! stiffness `C` about the y axis against the fixed wing `(-A, 0, 0)`, a load `P` down on the
//! tip. With the tip at `r (sin theta, 0, cos theta)` the moment balances when
//! `P = C theta / (r sin theta)`; the straight column bifurcates at `C / r_cr`.

use crate::model::{Bar, BarKind, Hinge, HingeKind, HingeLaw, Model};
use crate::solve::Supports;
use nalgebra::Vector3;

pub(crate) const A: f64 = 0.1;
pub(crate) const B: f64 = 0.1;
pub(crate) const C: f64 = 1.0;
pub(crate) const KB: f64 = 1e5;
/// 1.2 x the critical load (about 10 N).
pub(crate) const P: f64 = 12.0;
pub(crate) const TIP: usize = 3;

pub(crate) fn column() -> (Model, Supports) {
    let mut m = Model::with_nodes(vec![
        Vector3::new(-A, 0.0, 0.0),
        Vector3::new(0.0, -B, 0.0),
        Vector3::new(0.0, B, 0.0),
        Vector3::new(0.0, 0.0, A),
    ]);
    let l0 = (A * A + B * B).sqrt();
    for nodes in [[1, TIP], [2, TIP]] {
        m.bars.push(Bar { nodes, stiffness: KB, rest_length: l0, kind: BarKind::Generic });
    }
    let p = &m.nodes;
    let rest = crate::model::element::fold_angle(&[p[0], p[1], p[2], p[3]]).unwrap();
    m.hinges.push(Hinge {
        nodes: [0, 1, 2, TIP],
        stiffness: C,
        rest_angle: rest,
        kind: HingeKind::Generic,
        law: HingeLaw::Linear,
    });
    m.add_force(TIP, Vector3::new(0.0, 0.0, -P));
    let s = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]).fix(2, [true; 3]);
    (m, s)
}

/// The tip's radius where the radial balance holds at tilt `theta` (bisection).
pub(crate) fn radius(theta: f64) -> f64 {
    let moment = if theta == 0.0 { C } else { C * theta / theta.sin() };
    let l0 = (A * A + B * B).sqrt();
    let g = |r: f64| {
        let l = (r * r + B * B).sqrt();
        2.0 * KB * (l - l0) * r / l + moment * theta.cos() / r
    };
    let (mut lo, mut hi) = (0.5 * A, A);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The column under `load` with the tip tilted by `tilt` (rad) from the straight state at
/// its unloaded radius, that start: a saddle above the critical load.
pub(crate) fn tilted(load: f64, tilt: f64) -> (Model, Supports, Vec<f64>) {
    let (mut m, s) = column();
    m.forces[3 * TIP + 2] = -load;
    let mut x0 = m.reference_positions();
    let r = radius(0.0);
    x0[3 * TIP] = r * tilt.sin();
    x0[3 * TIP + 2] = r * tilt.cos();
    (m, s, x0)
}

/// Asserts that `x` lies on the buckled branch of the closed form under `load`, tilted to
/// `side` by more than 0.3 rad: the moment balance `c theta / (r sin theta) = load` to 1e-9,
/// the radial balance to 1e-11 m, the tip in the plane y = 0.
pub(crate) fn assert_buckled_under(load: f64, side: f64, x: &[f64]) {
    let (theta, r) = (x[3 * TIP].atan2(x[3 * TIP + 2]), x[3 * TIP].hypot(x[3 * TIP + 2]));
    assert!(theta * side > 0.3, "{theta}");
    let balance = C * theta / (r * theta.sin());
    assert!((balance - load).abs() <= 1e-9 * load, "{balance} at {theta}");
    assert!((r - radius(theta)).abs() <= 1e-11, "r {r}");
    assert!(x[3 * TIP + 1].abs() < 1e-12);
}
