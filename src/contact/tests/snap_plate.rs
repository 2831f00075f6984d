//! An asymmetric von Mises truss pressed by a plate past its limit point: the plate holds
//! the apex on the descending branch, where the truss alone is unstable (its tangent is
//! indefinite) but the truss under the plate is stable.
//!
//! Nodes: supports `0 = (-a, 0, 0)` and `1 = (a, 0, 0)`, apex `2 = (0, 0, h0)` (free in x
//! and z), and a horizontal spring to the fixed node `3 = (2a, 0, h0)` so the apex moves
//! sideways as the unequal bars shorten. With the apex on the plate, `z_2 = h`, and the
//! reference is the scalar equilibrium in `x` (bar forces `N_i = k_i (l_i - L_i)` along the
//! unit vectors from the apex): `sum_i N_i (x_i - x) / l_i = 0`, solved by bisection; the
//! plate load is `P = -sum_i N_i (0 - h) / l_i` over the three bars.

use crate::contact::{solve_contact, ContactProblem, ContactSettings, Obstacle};
use crate::model::Model;
use crate::solve::{StaticProblem, Supports};
use nalgebra::Vector3;

const A: f64 = 0.05;
pub(crate) const H0: f64 = 0.05;
const K: [f64; 3] = [1e4, 3e4, 1e2];

fn ends() -> [Vector3<f64>; 3] {
    [Vector3::new(-A, 0.0, 0.0), Vector3::new(A, 0.0, 0.0), Vector3::new(2.0 * A, 0.0, H0)]
}

pub(crate) fn truss() -> Model {
    let [p0, p1, p3] = ends();
    let mut m = Model::with_nodes(vec![p0, p1, Vector3::new(0.0, 0.0, H0), p3]);
    super::add_bars(&mut m, &[(0, 2), (1, 2), (3, 2)], 1.0);
    for (b, k) in m.bars.iter_mut().zip(K) {
        b.stiffness = k;
    }
    m
}

/// Horizontal and vertical force of the bars on the apex at `(x, h)`.
fn apex_force(x: f64, h: f64) -> (f64, f64) {
    let apex0 = Vector3::new(0.0, 0.0, H0);
    let apex = Vector3::new(x, 0.0, h);
    let mut f = Vector3::zeros();
    for (e, k) in ends().iter().zip(K) {
        let (l0, v) = ((e - apex0).norm(), e - apex);
        f += k * (v.norm() - l0) * v / v.norm();
    }
    (f.x, f.z)
}

/// The apex's sideways position at plate height `h` (bisection on the horizontal force,
/// which decreases in `x` where the truss under the plate is stable) and the plate load.
pub(crate) fn reference(h: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (-A / 2.0, A / 2.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if apex_force(mid, h).0 > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let x = 0.5 * (lo + hi);
    (x, apex_force(x, h).1)
}

/// The truss's supports: the bar ends fixed, the apex free in `x` and `z`.
pub(crate) fn supports() -> Supports {
    Supports::none()
        .fix(0, [true; 3])
        .fix(1, [true; 3])
        .fix(3, [true; 3])
        .fix(2, [false, true, false])
}

#[test]
fn truss_held_past_its_limit_point_by_a_plate_converges_quadratically() {
    let m = truss();
    let sup = supports();
    let h = 0.3 * H0;
    let obs = [Obstacle::moving_plate(H0, h).on_nodes(vec![2])];
    let statics = StaticProblem::loads_from_zero(&m, &sup);
    let problem = ContactProblem { statics, obstacles: &obs, previous: None };
    let settings = ContactSettings { increments: 10, ..Default::default() };
    let eq = solve_contact(&problem, &settings).expect("truss under the plate");
    let (x, p) = reference(h);
    // past the limit point: the load falls as the plate goes down
    assert!(reference(0.35 * H0).1 > p && p > 0.0, "not on the descending branch: {p}");
    let plate = -eq.total_force(0).z;
    assert!((plate - p).abs() <= 1e-9 * p, "plate load {plate} vs reference {p}");
    assert!((eq.positions[6] - x).abs() <= 1e-12, "apex x {} vs {x}", eq.positions[6]);
    assert!((eq.positions[8] - h).abs() <= 1e-12);
    // the exact tangent on the active set converges quadratically: at most 3 iterations
    // per increment, ending far below the tolerance (with the modified tangent of the conic
    // steps alone: 37 iterations, a last residual of 2.2e-7 N just under the tolerance of
    // 2.6e-7 N, and a plate load 1.2e-9 off)
    let s = &eq.stats;
    assert!(s.exact_polished_steps > 0 && s.step_cuts == 0, "{s:?}");
    assert!(s.iterations <= 3 * s.increments, "{s:?}");
    assert!(s.residual <= 1e-2 * settings.relative_tolerance * s.force_scale, "{s:?}");
}
