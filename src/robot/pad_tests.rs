//! Pad weights on the woven corner's faces: partition of unity, exact averages of linear
//! fields, the point's weights inside one sub-square, exact rates against central
//! differences, and convergence of the pad average of a smooth field under refinement.

use super::pad_axis;
use crate::robot::attachment::{locate, locate_pad, Located};
use crate::robot::HoleRef;
use crate::weave::{build_corner, CornerSpec, Weave};
use std::collections::HashMap;

fn corner(m: usize) -> Weave {
    build_corner(&CornerSpec { refinement: m, ..Default::default() }).unwrap()
}

fn pad(weave: &Weave, face: &str, at: [f64; 2], b: f64) -> Located {
    let hole = HoleRef { face: face.into(), at };
    locate_pad(weave, &hole, b, "actuators[0].from", "actuators[0].pad").unwrap()
}

/// Node -> weight (or rate) of an attachment.
fn by_node(l: &Located, column: Option<usize>) -> HashMap<usize, f64> {
    let a = &l.attachment;
    let value = |k: usize| column.map_or(a.weights()[k], |c| l.weight_rates[c][k]);
    (0..a.len()).map(|k| (a.nodes()[k], value(k))).collect()
}

/// Face coordinates (m along `u`, `v`) of every node in the reference shape.
fn face_coordinates(weave: &Weave, face: &str, node: usize) -> [f64; 2] {
    let f = weave.face(face).unwrap();
    let p = weave.model.nodes[node] - f.origin;
    [p.dot(&f.u), p.dot(&f.v)]
}

/// `(1/L) ∫ a_p` of one axis sums to 1 and, unclipped, averages `x` to the centre.
#[test]
fn axis_integrals_are_a_partition_of_unity() {
    for (x, r, n) in
        [(2.3, 0.2, 5), (2.0, 0.77, 5), (0.1, 0.385, 10), (9.9, 1.4, 10), (3.5, 2.5, 7)]
    {
        let a = pad_axis(x, r, n);
        let sum: f64 = a.alpha.iter().sum();
        assert!((sum - 1.0).abs() < 1e-14, "{x}, {r}: sum {sum}");
        assert!(a.rate.iter().sum::<f64>().abs() < 1e-13, "{x}, {r}: the rates sum to 0");
        let (lo, hi) = ((x - r).max(0.0), (x + r).min(n as f64));
        let mean: f64 = a.alpha.iter().enumerate().map(|(i, w)| w * (a.first + i) as f64).sum();
        assert!((mean - 0.5 * (lo + hi)).abs() < 1e-13, "{x}, {r}: mean {mean}");
    }
}

/// On a flat face a linear field is averaged exactly: the pad's weights reproduce the
/// centre's position (unclipped) for pads over 1, 2 x 2 and 3 x 3 sub-squares; inside one
/// sub-square they are the point's bilinear weights; a zero pad is the point, bitwise.
#[test]
fn weights_sum_to_one_reproduce_the_centre_and_the_point_weights() {
    for (m, at, b) in [(1, [2.4, 1.6], 0.005), (2, [2.5, 1.5], 0.005), (4, [2.375, 1.625], 0.005)] {
        let weave = corner(m);
        let l = pad(&weave, "zx", at, b);
        let sum: f64 = l.attachment.weights().iter().sum();
        assert!((sum - 1.0).abs() < 1e-14, "m = {m}: sum {sum}");
        let x = weave.model.reference_positions();
        let face = weave.face("zx").unwrap();
        let a = face.square_side;
        let centre = face.point(at[0] * a, at[1] * a);
        let err = (l.attachment.position(&x) - centre).norm();
        assert!(err < 1e-15, "m = {m}: centre off by {err:e} m");
        let n = l.attachment.len();
        let sides = [4, 9, 16][[1, 2, 4].iter().position(|&k| k == m).unwrap()];
        assert_eq!(n, sides, "m = {m}: nodes");
    }
    let weave = corner(1);
    let hole = HoleRef { face: "zx".into(), at: [2.4, 1.6] };
    let point = locate(&weave, &hole, "k").unwrap();
    let l = pad(&weave, "zx", hole.at, 0.005);
    assert_eq!(l.attachment.nodes(), point.attachment.nodes());
    for (w, p) in l.attachment.weights().iter().zip(point.attachment.weights()) {
        assert!((w - p).abs() < 1e-15, "{w} vs point {p}");
    }
    for c in 0..2 {
        for (w, p) in l.weight_rates[c].iter().zip(&point.weight_rates[c]) {
            assert!((w - p).abs() < 1e-13, "rate {w} vs point {p}");
        }
    }
    for at in [[1.0, 2.0], [0.0, 3.0], [2.4, 1.6]] {
        let hole = HoleRef { face: "xy".into(), at };
        assert_eq!(pad(&weave, "xy", at, 0.0), locate(&weave, &hole, "k").unwrap(), "{at:?}");
    }
}

/// `dw/du`, `dw/dv` against central differences of the weights: pads over 1, 2 x 2 (across
/// a sub-square boundary) and 3 x 3 sub-squares, and a pad clipped by the face's edge.
#[test]
fn weight_rates_match_central_differences() {
    let h = 1e-6;
    for (m, at, b) in [
        (1, [2.4, 1.6], 0.005),
        (2, [2.47, 1.53], 0.005),
        (4, [2.43, 1.71], 0.005),
        (2, [0.1, 4.93], 0.005),
        (6, [2.21, 3.37], 0.005),
    ] {
        let weave = corner(m);
        let l = pad(&weave, "zx", at, b);
        for axis in 0..2 {
            let shifted = |d: f64| {
                let mut p = at;
                p[axis] += d;
                by_node(&pad(&weave, "zx", p, b), None)
            };
            let (plus, minus) = (shifted(h), shifted(-h));
            let exact = by_node(&l, Some(axis));
            for (node, &rate) in &exact {
                let fd =
                    (plus.get(node).unwrap_or(&0.0) - minus.get(node).unwrap_or(&0.0)) / (2.0 * h);
                assert!(
                    (fd - rate).abs() <= 1e-7 * rate.abs().max(1.0),
                    "m = {m}, {at:?}, axis {axis}, node {node}: {rate} vs {fd}"
                );
            }
            assert!(plus.keys().chain(minus.keys()).all(|n| exact.contains_key(n)));
        }
    }
}

/// The pad average of `f = xi^2 + xi eta / 2 + eta^2` (face metres) interpolated from the
/// nodes approaches the exact pad average `f(c) + b^2/6` (c the centre) at refinements 1 to
/// 6, within the interpolation bound `s^2 / 2` (`s` the sub-square side).
#[test]
fn pad_average_of_a_smooth_field_converges_under_refinement() {
    let (at, b) = ([2.5, 1.5], 0.005);
    let mut errors = Vec::new();
    for m in 1..=6 {
        let weave = corner(m);
        let face = weave.face("zx").unwrap();
        let a = face.square_side;
        let f = |[xi, eta]: [f64; 2]| xi * xi + 0.5 * xi * eta + eta * eta;
        let (cx, cy) = (at[0] * a, at[1] * a);
        let exact = f([cx, cy]) + b * b / 6.0;
        let l = pad(&weave, "zx", at, b);
        let approx: f64 = (l.attachment.nodes().iter().zip(l.attachment.weights()))
            .map(|(&n, w)| w * f(face_coordinates(&weave, "zx", n)))
            .sum();
        let err = (approx - exact).abs();
        let s = a / m as f64;
        assert!(
            err <= 0.5 * s * s * (1.0 + 1e-9),
            "m = {m}: error {err:e} above {:e}",
            0.5 * s * s
        );
        errors.push(err);
    }
    let shown: Vec<String> = errors.iter().map(|e| format!("{e:.3e}")).collect();
    eprintln!("pad-average errors, m = 1..6: {shown:?}");
    assert!(errors[5] < errors[0] / 20.0, "{errors:?}");
}

/// Pads that do not fit: too large for the face, too many nodes for one attachment, and
/// non-finite or negative sides, each naming the key.
#[test]
fn bad_pads_are_typed_errors() {
    let weave = corner(2);
    let hole = HoleRef { face: "zx".into(), at: [2.5, 2.5] };
    let err = |b: f64| locate_pad(&weave, &hole, b, "k", "actuators[0].pad").unwrap_err();
    assert_eq!(
        err(0.07).to_string(),
        "actuators[0].pad: 0.07 m does not fit on face 'zx': the pad's side must be below the \
         face's smaller side, 0.065 m"
    );
    for b in [-1e-3, f64::NAN, f64::INFINITY] {
        assert_eq!(
            err(b).to_string(),
            format!(
                "actuators[0].pad: {} is out of range: the side of the square bonded pad of each \
                 end must be finite and >= 0 (m; 0 is a point end)",
                crate::check::short(b)
            )
        );
    }
    let fine = corner(6);
    let e = locate_pad(&fine, &hole, 0.05, "k", "actuators[0].pad").unwrap_err().to_string();
    assert!(e.starts_with("actuators[0].pad: a 0.05 m pad covers 25 x 25 nodes"), "{e}");
}
