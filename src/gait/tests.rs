//! Unit tests of the gait's read-out and placement on a rigid triangle of feet, against
//! closed forms: the planar motion (L1, theta1, theta2, step) of a known rigid motion, the
//! minimum-slip placement (the least-squares rotation, and the exact undoing of a rigid
//! motion of the sliding feet) and the ground supports of each phase.

use super::{ground_supports, minimum_slip, Foot, FootFrame, PlanarMotion};
use nalgebra::{Rotation2, Vector2};
use std::f64::consts::PI;

/// A triangle of feet: front (node 0) at `(a, 0)`, back left (1) at `(-b, w)`, back right
/// (2) at `(-b, -w)`, at height `z` (ignored by the planar read-out); then turned by `turn`
/// (counterclockwise) and moved by `shift`.
fn triangle(turn: f64, shift: Vector2<f64>, z: f64) -> Vec<f64> {
    let rot = Rotation2::new(turn);
    [(0.06, 0.0), (-0.03, 0.05), (-0.03, -0.05)]
        .iter()
        .flat_map(|&(x, y)| {
            let p = rot * Vector2::new(x, y) + shift;
            [p.x, p.y, z]
        })
        .collect()
}

fn feet() -> (Vec<Foot>, FootFrame) {
    let feet = ["front", "back_left", "back_right"]
        .iter()
        .enumerate()
        .map(|(node, name)| Foot { name: name.to_string(), node })
        .collect();
    (feet, FootFrame { front: vec![0], back: vec![1, 2] })
}

/// `x` moved rigidly in the ground plane: rotated by `alpha` (counterclockwise) about the
/// point `pivot`, then translated by `t`; z unchanged.
fn moved(x: &[f64], alpha: f64, pivot: Vector2<f64>, t: Vector2<f64>) -> Vec<f64> {
    let rot = Rotation2::new(alpha);
    x.chunks(3)
        .flat_map(|p| {
            let q = rot * (Vector2::new(p[0], p[1]) - pivot) + pivot + t;
            [q.x, q.y, p[2]]
        })
        .collect()
}

#[test]
fn planar_motion_of_a_rigid_triangle() {
    let (_, frame) = feet();
    for (turn, alpha, t) in [
        (0.0, 0.0, Vector2::new(0.004, 0.0)),
        (0.0, 0.1, Vector2::new(0.003, 0.002)),
        (0.7, -0.25, Vector2::new(-0.001, 0.005)),
        (-2.0, 0.05, Vector2::new(0.0, -0.002)),
    ] {
        let x0 = triangle(turn, Vector2::new(0.2, -0.1), 0.0);
        let c0 = frame.centre(&x0);
        // the centre of the feet is (a - 2 b) / 3 along the centreline from the origin
        let h0 = Vector2::new(turn.cos(), turn.sin());
        let expected_c0 = Vector2::new(0.2, -0.1) + h0 * (0.06 - 2.0 * 0.03) / 3.0;
        assert!((c0 - expected_c0).norm() < 1e-15, "centre {c0:?}");
        assert!((frame.heading(&x0) - h0).norm() < 1e-15);
        // rotation about the centre, then translation: the centre moves by t, the centreline
        // turns by alpha (counterclockwise), i.e. theta2 = -alpha (clockwise positive)
        let x1 = moved(&x0, alpha, c0, t);
        let m = PlanarMotion::between(&frame, &x0, &x1);
        let (along, across) = (t.dot(&h0), h0.x * t.y - h0.y * t.x);
        assert!((m.l1 - t.norm()).abs() < 1e-15, "{m:?}");
        assert!((m.step - along).abs() < 1e-15, "{m:?}");
        assert!((m.theta1 - across.atan2(along)).abs() < 1e-12, "{m:?}");
        assert!((m.theta2 + alpha).abs() < 1e-12, "{m:?}");
    }
    // the height of the feet does not enter; no motion is no motion
    let x0 = triangle(0.3, Vector2::zeros(), 0.0);
    let lifted = triangle(0.3, Vector2::zeros(), 0.01);
    let m = PlanarMotion::between(&frame, &x0, &lifted);
    assert!(m.l1 < 1e-16 && m.theta2.abs() < 1e-16 && m.step.abs() < 1e-16, "{m:?}");
    assert_eq!(m.theta1, 0.0, "no translation, no direction");
    // a straight step backward is theta1 = pi
    let back = moved(&x0, 0.0, Vector2::zeros(), -0.002 * Vector2::new(0.3f64.cos(), 0.3f64.sin()));
    let m = PlanarMotion::between(&frame, &x0, &back);
    assert!((m.theta1.abs() - PI).abs() < 1e-12 && (m.step + 0.002).abs() < 1e-15, "{m:?}");
}

#[test]
fn minimum_slip_undoes_a_rigid_motion_of_the_sliding_feet() {
    let (feet, _) = feet();
    let before = triangle(0.4, Vector2::new(0.1, 0.05), 0.0);
    // one sticking foot (the front): a rotation about it
    let front = Vector2::new(before[0], before[1]);
    let mut after = moved(&before, 0.3, front, Vector2::zeros());
    minimum_slip(&before, &mut after, &feet, &[0]);
    let err = before.iter().zip(&after).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(err < 1e-15, "one sticking foot: {err}");
    // no sticking foot: any rigid motion in the plane
    let mut after = moved(&before, -0.8, Vector2::new(1.0, 2.0), Vector2::new(0.3, -0.2));
    minimum_slip(&before, &mut after, &feet, &[]);
    let err = before.iter().zip(&after).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(err < 1e-15, "no sticking foot: {err}");
    // two sticking feet: nothing moves
    let original = moved(&before, 0.2, Vector2::zeros(), Vector2::new(0.01, 0.0));
    let mut after = original.clone();
    minimum_slip(&before, &mut after, &feet, &[1, 2]);
    assert_eq!(after, original);
}

#[test]
fn minimum_slip_is_the_least_squares_rotation_about_the_sticking_foot() {
    let (feet, _) = feet();
    let before = triangle(0.0, Vector2::zeros(), 0.0);
    // the back feet slide apart by different amounts and the body turns: the sticking
    // front foot stays, the sum of squared slips is stationary and minimal in the rotation
    let mut after = before.clone();
    after[3] -= 0.004;
    after[4] += 0.003;
    after[6] -= 0.001;
    after[7] -= 0.002;
    let after = moved(&after, 0.05, Vector2::new(before[0], before[1]), Vector2::zeros());
    let mut placed = after.clone();
    minimum_slip(&before, &mut placed, &feet, &[0]);
    assert!((placed[0] - before[0]).abs() < 1e-16 && (placed[1] - before[1]).abs() < 1e-16);
    let slip = |x: &[f64]| -> f64 {
        [1, 2]
            .iter()
            .map(|&n| {
                (x[3 * n] - before[3 * n]).powi(2) + (x[3 * n + 1] - before[3 * n + 1]).powi(2)
            })
            .sum()
    };
    let pivot = Vector2::new(before[0], before[1]);
    let s0 = slip(&placed);
    for delta in [1e-4, -1e-4, 1e-2, -1e-2] {
        let turned = moved(&placed, delta, pivot, Vector2::zeros());
        assert!(slip(&turned) > s0, "a turn by {delta} slips less");
    }
    // closed form: the optimal angle makes sum_i (a_i x b_i) = 0 (a after, b before, both
    // relative to the pivot)
    let cross: f64 = [1, 2]
        .iter()
        .map(|&n| {
            let a = Vector2::new(placed[3 * n], placed[3 * n + 1]) - pivot;
            let b = Vector2::new(before[3 * n], before[3 * n + 1]) - pivot;
            a.x * b.y - a.y * b.x
        })
        .sum();
    assert!(cross.abs() < 1e-18, "stationarity {cross:e}");
    // z is untouched
    assert_eq!([placed[2], placed[5], placed[8]], [after[2], after[5], after[8]]);
}

#[test]
fn ground_supports_remove_exactly_the_rigid_motions() {
    let (feet, _) = feet();
    let x = triangle(0.0, Vector2::zeros(), 0.0);
    let count = |s: &crate::solve::Supports| -> usize {
        s.list.iter().map(|p| p.fixed.iter().filter(|&&f| f).count()).sum()
    };
    // front sticks: xyz there, z at the back feet, and the tangential component of the
    // farthest sliding foot (both back feet are equally far: the last of them, back_right;
    // the line front-back_right is mostly along x, so the tangential axis is y)
    let (s, gauge) = ground_supports(&x, &feet, &[0]);
    assert_eq!(gauge, Some((2, 1)));
    assert_eq!(s.list[0].fixed, [true; 3]);
    assert_eq!(s.list[1].fixed, [false, false, true]);
    assert_eq!(s.list[2].fixed, [false, true, true]);
    assert_eq!(count(&s), 6);
    // the back feet stick: no gauge, 3 + 3 + 1
    let (s, gauge) = ground_supports(&x, &feet, &[1, 2]);
    assert_eq!((gauge, count(&s)), (None, 7));
    assert_eq!(s.list[0].fixed, [false, false, true]);
    // none sticks: the first foot fixed in the plane too, and a gauge at the farthest
    let (s, gauge) = ground_supports(&x, &feet, &[]);
    assert_eq!(gauge, Some((2, 1)));
    assert_eq!((s.list[0].fixed, count(&s)), ([true; 3], 6));
    // a foot line mostly along y puts the gauge on x
    let turned = triangle(PI / 2.0, Vector2::zeros(), 0.0);
    let (s, gauge) = ground_supports(&turned, &feet, &[0]);
    assert_eq!(gauge, Some((2, 0)));
    assert_eq!(s.list[2].fixed, [true, false, true]);
}
