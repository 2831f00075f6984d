//! Unit tests of the robot assembly: the feet and their centreline, the load case (its sum is
//! the payload plus the self-weight, spread on the tray) and the load-case variants.

use super::*;
use crate::model::STANDARD_GRAVITY;
use crate::weave::{build_corner, CornerSpec};
use nalgebra::Vector3;

fn corner() -> Weave {
    build_corner(&CornerSpec::default()).unwrap()
}

#[test]
fn feet_and_centreline_of_the_corner() {
    let w = corner();
    let (feet, frame) = feet_of(&w).unwrap();
    let names: Vec<&str> = feet.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["back_left", "back_right", "front"]);
    for f in &feet {
        assert_eq!(f.node, w.node(&format!("foot_{}", f.name)).unwrap());
    }
    assert_eq!(frame.front, vec![w.node("foot_front").unwrap()]);
    assert_eq!(
        frame.back,
        vec![w.node("foot_back_left").unwrap(), w.node("foot_back_right").unwrap()]
    );
    // without a front foot, or with two feet, the robot cannot walk
    let mut no_front = w.clone();
    let n = no_front.sets.remove("foot_front").unwrap();
    no_front.sets.insert("foot_middle".into(), n);
    assert_eq!(
        feet_of(&no_front).unwrap_err().to_string(),
        "robot: a walking robot needs at least three feet with a front one; found [\"back_left\", \
         \"back_right\", \"middle\"]"
    );
    let mut two = w.clone();
    two.sets.remove("foot_back_left");
    assert_eq!(
        feet_of(&two).unwrap_err().to_string(),
        "robot: a walking robot needs at least three feet with a front one; found [\"back_right\", \
         \"front\"]"
    );
}

/// A three-node model with masses 1, 2, 3 g.
fn small_model() -> Model {
    let mut m = Model::with_nodes(vec![Vector3::zeros(), Vector3::x(), Vector3::y()]);
    m.masses = vec![1e-3, 2e-3, 3e-3];
    m
}

#[test]
fn loads_are_the_self_weight_plus_the_payload_on_the_tray() {
    let mut m = small_model();
    m.add_force(0, Vector3::new(5.0, 0.0, 0.0)); // replaced, not added to
    let s = apply_loads(
        &mut m,
        &[1, 2],
        &LoadSpec { payload: 20.0, gravity: true, ..Default::default() },
    )
    .unwrap();
    let weight = 6e-3 * STANDARD_GRAVITY;
    assert!((s.mass - 6e-3).abs() < 1e-18 && (s.self_weight - weight).abs() < 1e-15);
    assert!((s.payload - 20.0 * weight).abs() < 1e-14 && s.payload_multiple == 20.0);
    // node forces: its own weight, plus half the payload on each tray node
    let expected = [
        -1e-3 * STANDARD_GRAVITY,
        -2e-3 * STANDARD_GRAVITY - 10.0 * weight,
        -3e-3 * STANDARD_GRAVITY - 10.0 * weight,
    ];
    for (n, e) in expected.iter().enumerate() {
        assert_eq!([m.forces[3 * n], m.forces[3 * n + 1]], [0.0, 0.0], "node {n}");
        assert!((m.forces[3 * n + 2] - e).abs() < 1e-15, "node {n}: {}", m.forces[3 * n + 2]);
    }
    let total: f64 = m.forces.iter().skip(2).step_by(3).sum();
    assert!((total + 21.0 * weight).abs() < 1e-14, "sum {total}");
    // without gravity the payload is still a multiple of the (lumped) weight
    let s =
        apply_loads(&mut m, &[2], &LoadSpec { payload: 2.0, gravity: false, ..Default::default() })
            .unwrap();
    assert_eq!(m.forces[2], 0.0);
    assert!((m.forces[8] + 2.0 * weight).abs() < 1e-15 && (s.payload - 2.0 * weight).abs() < 1e-15);
}

#[test]
fn bad_load_cases_are_named() {
    let mut m = small_model();
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let e = apply_loads(
            &mut m,
            &[1],
            &LoadSpec { payload: bad, gravity: true, ..Default::default() },
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("load.payload = {bad} is out of range: 0 <= payload <= 1000000")
        );
    }
    let e = apply_loads(&mut m, &[], &LoadSpec::default()).unwrap_err();
    assert_eq!(e.to_string(), "load.payload: the robot has no tray nodes");
}

#[test]
fn tray_weights_sum_to_one_put_the_centre_of_pressure_at_c_and_are_linear() {
    use super::loading::tray_weights;
    let q = [[0.0, 0.0], [0.01, 0.002], [-0.004, 0.009], [0.003, -0.008], [0.006, 0.006]];
    let (even, _) = tray_weights(&q, [0.0; 2]).unwrap();
    assert!(even.iter().all(|w| (w - 0.2).abs() < 1e-15));
    let mean = q.iter().fold([0.0; 2], |m, p| [m[0] + p[0] / 5.0, m[1] + p[1] / 5.0]);
    let d = [0.001, -0.0005];
    let (w, dw) = tray_weights(&q, d).unwrap();
    assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    for a in 0..2 {
        let cp: f64 = w.iter().zip(&q).map(|(wi, p)| wi * p[a]).sum();
        assert!((cp - (mean[a] + d[a])).abs() < 1e-15, "axis {a}: {cp}");
        // linear in d: the derivative is exact against any difference
        let mut d2 = d;
        d2[a] += 1e-4;
        let (w2, _) = tray_weights(&q, d2).unwrap();
        for (k, (x, y)) in w.iter().zip(&w2).enumerate() {
            assert!(((y - x) / 1e-4 - dw[k][a]).abs() < 1e-9 * dw[k][a].abs().max(1.0));
        }
    }
    let e = tray_weights(&q, [0.02, 0.0]).unwrap_err();
    assert!(e.starts_with("centre [0.02, 0] m pulls tray node 0 up (weight -4.04e-1)"), "{e}");
    let line = [[0.0, 0.0], [0.01, 0.0], [0.02, 0.0]];
    assert!(tray_weights(&line, [0.0; 2]).is_ok());
    assert_eq!(
        tray_weights(&line, [0.001, 0.0]).unwrap_err(),
        "the tray nodes lie on a line or a point: the payload cannot be moved off their centre"
    );
}
