//! Small generated models for tests, benchmarks and examples: a triangulated sheet and a
//! pair of folding panels.

use super::{Bar, BarKind, Hinge, HingeKind, Model};
use nalgebra::Vector3;
use std::collections::HashMap;

/// A triangulated `n x n` sheet of squares of side `side` (one diagonal each, alternating
/// direction), a bar on every edge (stiffness `bar_k`) and a hinge (stiffness `hinge_k`) on
/// every interior edge. Node `(i, j)` sits at `(j side, i side, z_ij)` with
/// `z_ij = wobble * side * s_ij`, `s_ij` in [-1, 1] from a fixed hash (deterministic).
/// Stress-free in the built configuration.
pub fn sheet(n: usize, side: f64, wobble: f64, bar_k: f64, hinge_k: f64) -> Model {
    let id = |i: usize, j: usize| i * (n + 1) + j;
    let jitter = |i: usize, j: usize| {
        let h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (j as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        let h = h ^ (h >> 29);
        (h % 2001) as f64 / 1000.0 - 1.0
    };
    let mut nodes = Vec::with_capacity((n + 1) * (n + 1));
    for i in 0..=n {
        for j in 0..=n {
            nodes.push(Vector3::new(
                j as f64 * side,
                i as f64 * side,
                wobble * side * jitter(i, j),
            ));
        }
    }
    let mut model = Model::with_nodes(nodes);
    let x = model.reference_positions();
    let mut edges: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j));
            let tris =
                if (i + j) % 2 == 0 { [[a, b, c], [a, c, d]] } else { [[a, b, d], [b, c, d]] };
            for t in tris {
                for e in 0..3 {
                    let (p, q) = (t[e], t[(e + 1) % 3]);
                    edges.entry((p.min(q), p.max(q))).or_default().push(t[(e + 2) % 3]);
                }
            }
        }
    }
    let mut keys: Vec<_> = edges.keys().copied().collect();
    keys.sort_unstable();
    for (p, q) in keys {
        let mut bar =
            Bar { nodes: [p, q], stiffness: bar_k, rest_length: 0.0, kind: BarKind::Ribbon };
        bar.rest_length = bar.length(&x);
        model.bars.push(bar);
        if let [w1, w2] = edges[&(p, q)][..] {
            let mut h = Hinge {
                nodes: [w1, p, q, w2],
                stiffness: hinge_k,
                rest_angle: 0.0,
                kind: HingeKind::Bending,
                law: crate::model::HingeLaw::Linear,
            };
            h.rest_angle = h.angle(&x).expect("sheet hinges are well formed");
            model.hinges.push(h);
        }
    }
    model
}

/// Two triangular panels of bars (stiffness `bar_k`) folding about their shared axis, nodes
/// `0` (wing), `1`, `2` (axis, along x) and `3` (the free tip), flat, with a hinge
/// (`hinge_k`, rest angle pi) on the axis and a tip force `-tip_force` along z. The wing and
/// axis nodes are meant to be clamped; the tip then moves on the circle of radius `r` about
/// the axis, and for rigid panels `hinge_k phi = tip_force r cos phi`. Stress-free as built.
pub fn folding_panels(r: f64, bar_k: f64, hinge_k: f64, tip_force: f64) -> Model {
    let nodes = vec![
        Vector3::new(0.4 * r, r, 0.0),
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.8 * r, 0.0, 0.0),
        Vector3::new(0.4 * r, -r, 0.0),
    ];
    let mut model = Model::with_nodes(nodes);
    let x = model.reference_positions();
    for (p, q) in [(0, 1), (0, 2), (1, 2), (1, 3), (2, 3)] {
        let mut b =
            Bar { nodes: [p, q], stiffness: bar_k, rest_length: 0.0, kind: BarKind::Generic };
        b.rest_length = b.length(&x);
        model.bars.push(b);
    }
    model.hinges.push(Hinge {
        nodes: [0, 1, 2, 3],
        stiffness: hinge_k,
        rest_angle: std::f64::consts::PI,
        kind: HingeKind::Generic,
        law: crate::model::HingeLaw::Linear,
    });
    model.add_force(3, Vector3::new(0.0, 0.0, -tip_force));
    model
}
