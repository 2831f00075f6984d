//! The von Mises truss through its limit points against its closed form.
//!
//! Two bars of stiffness `k` from `(-a, 0, 0)` and `(a, 0, 0)` to the apex `(0, 0, z)`, rest
//! length `L0`, apex free in z only, load `F` down. With the model's bar energy
//! `1/2 k (L - L0)^2`, `L = sqrt(a^2 + z^2)`, vertical equilibrium of the apex is
//! `F(z) = 2 k z (L0 / L - 1)`. Its limit points are at `dF/dz = 0`, i.e. `L^3 = L0 a^2`,
//! `z* = +-sqrt(L*^2 - a^2)`; the outer branches `|z| > z*` are stable.

use super::*;
use crate::model::{Bar, BarKind, Model};
use crate::solve::{solve_static, NewtonSettings, StaticProblem, Supports};
use nalgebra::Vector3;

const K: f64 = 1000.0;
const A: f64 = 1.0;
pub(crate) const H0: f64 = 0.5;
/// The apex z DOF.
const APEX_Z: usize = 8;

pub(crate) fn truss(load: f64) -> (Model, Supports) {
    let mut m = Model::with_nodes(vec![
        Vector3::new(-A, 0.0, 0.0),
        Vector3::new(A, 0.0, 0.0),
        Vector3::new(0.0, 0.0, H0),
    ]);
    let l0 = (A * A + H0 * H0).sqrt();
    for nodes in [[0, 2], [1, 2]] {
        m.bars.push(Bar { nodes, stiffness: K, rest_length: l0, kind: BarKind::Generic });
    }
    m.add_force(2, Vector3::new(0.0, 0.0, -load));
    let s = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]).fix(2, [true, true, false]);
    (m, s)
}

/// The closed-form load `F(z)` at apex height `z` for rest length `l0`.
pub(crate) fn load_at(z: f64, l0: f64) -> f64 {
    let l = (A * A + z * z).sqrt();
    2.0 * K * z * (l0 / l - 1.0)
}

/// The apex height `z* > 0` of the limit point for rest length `l0`.
fn limit_height(l0: f64) -> f64 {
    ((l0 * A * A).powf(2.0 / 3.0) - A * A).sqrt()
}

pub(crate) fn l0() -> f64 {
    (A * A + H0 * H0).sqrt()
}

/// Every point: `lambda F = F(z)`; the stability flag matches `|z| > z*`.
fn check_curve(path: &LoadPath, load: f64) {
    let zs = limit_height(l0());
    for p in &path.points {
        let z = H0 + p.displacement;
        let exact = load_at(z, l0()) / load;
        assert!((p.lambda - exact).abs() <= 1e-8, "lambda {} vs {exact} at z = {z}", p.lambda);
        if (z.abs() - zs).abs() > 1e-3 {
            assert_eq!(p.stable, z.abs() > zs, "stability at z = {z}");
        }
    }
}

#[test]
fn generalized_displacement_control_snaps_through_on_the_closed_form() {
    let load = 100.0;
    let (m, s) = truss(load);
    let problem = StaticProblem::loads_from_zero(&m, &s);
    let path = follow_path(&problem, &PathSettings::generalized(0.05, APEX_Z)).unwrap();
    assert_eq!(path.stop, PathStop::LambdaEnd);
    check_curve(&path, load);
    // both limit points: the load maximum at z*, then the minimum at -z*
    assert_eq!(path.limit_points.len(), 2, "{:?}", path.limit_points);
    let zs = limit_height(l0());
    let fmax = load_at(zs, l0()) / load;
    let top = path.points[path.limit_points[0]].lambda;
    let bottom = path.points[path.limit_points[1]].lambda;
    assert!(top <= fmax + 1e-9 && top > 0.97 * fmax, "{top} vs {fmax}");
    assert!(bottom >= -fmax - 1e-9 && bottom < -0.97 * fmax, "{bottom} vs {}", -fmax);
    // points on every branch: stable before, unstable between, stable after the snap
    let zs_of = |p: &PathPoint| H0 + p.displacement;
    assert!(path.points.iter().any(|p| zs_of(p) > zs && p.lambda > 0.5 * fmax));
    assert!(path.points.iter().any(|p| zs_of(p).abs() < 0.5 * zs && !p.stable));
    let end = path.points.last().unwrap();
    assert_eq!(end.lambda, 1.0);
    assert!(end.stable && zs_of(end) < -H0, "{end:?}");
    assert!((load_at(zs_of(end), l0()) - load).abs() < 1e-7 * load);
}

#[test]
fn displacement_control_moves_the_apex_by_equal_steps_through_the_snap() {
    let load = 100.0;
    let (m, s) = truss(load);
    let problem = StaticProblem::loads_from_zero(&m, &s);
    let settings = PathSettings {
        control_limit: 1.5,
        lambda_end: 10.0,
        ..PathSettings::displacement(APEX_Z, -0.02)
    };
    let path = follow_path(&problem, &settings).unwrap();
    assert_eq!(path.stop, PathStop::ControlLimit);
    check_curve(&path, load);
    for (k, p) in path.points.iter().enumerate() {
        assert!((p.displacement + 0.02 * k as f64).abs() < 1e-12, "point {k}: {p:?}");
    }
    assert_eq!(path.limit_points.len(), 2, "{:?}", path.limit_points);
}

#[test]
fn path_following_reproduces_the_load_controlled_solution_before_the_limit_point() {
    // 40 N is below the limit load 42.9 N: the load ramp and the path end at the same state
    let (m, s) = truss(40.0);
    let problem = StaticProblem::loads_from_zero(&m, &s);
    let reference = solve_static(&problem, &NewtonSettings::default()).unwrap();
    let path = follow_path(&problem, &PathSettings::generalized(0.1, APEX_Z)).unwrap();
    assert_eq!(path.stop, PathStop::LambdaEnd);
    assert!(path.limit_points.is_empty());
    let end = path.states.last().unwrap();
    let gap = end.iter().zip(&reference.positions).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(gap < 1e-9, "{gap}");
    check_curve(&path, 40.0);
}

#[test]
fn a_rest_length_ramp_passes_a_limit_point_like_heating() {
    // a constant 30 N while the bars' rest length shrinks from L0 to 1.02 a (an SMA
    // contracting): equilibrium F = 2 k z (L0(lambda) / L - 1) gives lambda(z) in closed
    // form. lambda peaks near z = 0.25 (the limit point, where the ramp makes the truss
    // snap) and then falls on the unstable branch towards z = 0, where no rest length
    // carries the load: the snapped state (z < 0) is on a branch of its own.
    let (mut m, s) = truss(30.0);
    let start = m.parameters();
    let (la, lb) = (l0(), 1.02 * A);
    m.bars.iter_mut().for_each(|b| b.rest_length = lb);
    let problem = StaticProblem { model: &m, supports: &s, start, x0: m.reference_positions() };
    let settings = PathSettings { control_limit: 0.45, ..PathSettings::generalized(0.05, APEX_Z) };
    let path = follow_path(&problem, &settings).unwrap();

    assert_eq!(path.stop, PathStop::ControlLimit);
    let exact = |z: f64| {
        let l = (A * A + z * z).sqrt();
        ((30.0 / (2.0 * K * z) + 1.0) * l - la) / (lb - la)
    };
    for p in &path.points {
        let z = H0 + p.displacement;
        assert!(
            (p.lambda - exact(z)).abs() < 1e-6,
            "lambda {} vs {} at z = {z}",
            p.lambda,
            exact(z)
        );
    }
    // the peak of the closed form, by a fine scan
    let peak = (1..10_000).map(|i| exact(0.05 + 0.35 * i as f64 / 1e4)).fold(f64::MIN, f64::max);
    assert_eq!(path.limit_points.len(), 1, "{:?}", path.limit_points);
    let top = path.first_limit_lambda().unwrap();
    assert!(top <= peak + 1e-9 && top > peak - 0.02, "{top} vs {peak}");
    assert!(path.points[0].stable && !path.points.last().unwrap().stable);
}

#[test]
fn bad_path_inputs_are_typed_errors() {
    let (m, s) = truss(100.0);
    let problem = StaticProblem::loads_from_zero(&m, &s);
    let bad = |settings: PathSettings| follow_path(&problem, &settings).unwrap_err().to_string();
    assert_eq!(
        bad(PathSettings::generalized(0.0, APEX_Z)),
        "invalid path settings: path.step = 0 must be finite and non-zero"
    );
    assert_eq!(
        bad(PathSettings::generalized(0.1, 7)),
        "path.monitor: DOF 7 (node 2, axis y) is not a free DOF of the model"
    );
    assert_eq!(
        bad(PathSettings::displacement(99, 0.1)),
        "path.monitor: DOF 99 (node 33, axis x) is not a free DOF of the model"
    );
    assert_eq!(
        bad(PathSettings { growth: 0.5, ..PathSettings::generalized(0.1, APEX_Z) }),
        "invalid path settings: path.growth = 0.5 is out of range: 1 <= growth <= 10"
    );
    let (unloaded, s0) = truss(0.0);
    let none = StaticProblem::loads_from_zero(&unloaded, &s0);
    assert_eq!(
        follow_path(&none, &PathSettings::generalized(0.1, APEX_Z)).unwrap_err(),
        PathError::NoLoad
    );
}

#[test]
fn a_mechanism_stops_the_path_with_its_reason_and_place() {
    // the apex free in y too: nothing resists y at the unstressed start (the tangent is
    // singular), and no step size helps
    let (m, _) = truss(100.0);
    let s = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]);
    let problem = StaticProblem::loads_from_zero(&m, &s);
    match follow_path(&problem, &PathSettings::generalized(0.05, APEX_Z)) {
        Err(PathError::NotConverged(d)) => {
            assert_eq!(d.reason, "the tangent is singular (a limit or bifurcation point)");
            assert_eq!((d.lambda, d.points), (0.0, 1));
            assert!(d.step < 0.05 * 1e-6, "{d:?}");
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}
