//! Hand-built models for the modal tests.
//!
//! Sheet: `n x n` squares of side `L = 10 mm`, nodes at the corners, bars on sides (ribbon,
//! 1e3 N/m) and one diagonal per square (shear, 1e3 N/m), a hinge on every interior bar (sides:
//! bending, diagonals: twisting, 1e-3 N m/rad). The diagonal of each square is perpendicular to
//! the direction from the sheet centre ("concentric" pattern), so for even `n` the pattern has
//! the square's full four-fold symmetry (D4), whose 2D irreducible representations double
//! eigenvalues; and a sheet corner node is the wing of exactly one hinge (its square's diagonal
//! does not pass through it). Optional random out-of-plane perturbation (seeded ChaCha8), made
//! stress-free by setting every rest length/angle to the perturbed configuration.

use crate::model::{Bar, BarKind, Hinge, HingeKind, Model};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

pub const SPACING: f64 = 0.01;
pub const BAR_K: f64 = 1e3;
pub const HINGE_K: f64 = 1e-3;

/// Node index of grid point `(i, j)`, `0 <= i, j <= n`.
pub fn node(n: usize, i: usize, j: usize) -> usize {
    j * (n + 1) + i
}

/// The sheet model and its (stress-free) configuration.
pub fn sheet(n: usize, perturbation: f64, seed: u64) -> (Model, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let c = 0.5 * n as f64 * SPACING;
    let mut nodes = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            let z = if perturbation > 0.0 {
                perturbation * SPACING * rng.gen_range(-1.0..1.0)
            } else {
                0.0
            };
            nodes.push(Vector3::new(i as f64 * SPACING - c, j as f64 * SPACING - c, z));
        }
    }
    let mut triangles = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            let (a, b, cc, d) =
                (node(n, i, j), node(n, i + 1, j), node(n, i + 1, j + 1), node(n, i, j + 1));
            let cx = i as f64 + 0.5 - 0.5 * n as f64;
            let cy = j as f64 + 0.5 - 0.5 * n as f64;
            if cx * cy > 0.0 {
                // diagonal b-d ("\"), perpendicular to the radial direction (1, 1)
                triangles.push([a, b, d]);
                triangles.push([b, cc, d]);
            } else {
                // diagonal a-c ("/")
                triangles.push([a, b, cc]);
                triangles.push([a, cc, d]);
            }
        }
    }
    let mut edges: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
    for t in &triangles {
        for s in 0..3 {
            let (p, q, o) = (t[s], t[(s + 1) % 3], t[(s + 2) % 3]);
            edges.entry((p.min(q), p.max(q))).or_default().push(o);
        }
    }
    let mut model = Model::with_nodes(nodes);
    let x = model.reference_positions();
    for (&(p, q), opposite) in &edges {
        let side = q - p == 1 || q - p == n + 1;
        model.bars.push(Bar {
            nodes: [p, q],
            stiffness: BAR_K,
            rest_length: 0.0,
            kind: if side { BarKind::Ribbon } else { BarKind::Shear },
        });
        if let [o1, o2] = opposite[..] {
            model.hinges.push(Hinge {
                nodes: [o1, p, q, o2],
                stiffness: HINGE_K,
                rest_angle: 0.0,
                kind: if side { HingeKind::Bending } else { HingeKind::Twisting },
                law: crate::model::HingeLaw::Linear,
            });
        }
    }
    model.set_rest_state_to(&x).expect("sheet hinges are not degenerate");
    (model, x)
}

/// Removes the hinge whose wing is the sheet corner `(n, n)`: the corner triangle becomes a
/// free flap (one more zero mode).
pub fn remove_corner_hinge(model: &mut Model, n: usize) {
    let corner = node(n, n, n);
    let before = model.hinges.len();
    model.hinges.retain(|h| h.nodes[0] != corner && h.nodes[3] != corner);
    assert_eq!(model.hinges.len(), before - 1, "the corner is the wing of exactly one hinge");
}

/// A toy woven corner: three `n x n` triangulated square faces on the planes XY, YZ and ZX
/// meeting at the origin, with the same local pattern on every face, so that the cyclic map
/// `(x, y, z) -> (z, x, y)` carries the model onto itself (three-fold symmetry about the
/// `(1, 1, 1)` axis). Stress-free at its trivial shape; the fold hinges on the axes have rest
/// angles of 90 or 270 degrees.
pub fn corner(n: usize) -> (Model, Vec<f64>) {
    let local = |f: usize, u: f64, v: f64| match f {
        0 => Vector3::new(u, v, 0.0),
        1 => Vector3::new(0.0, u, v),
        _ => Vector3::new(v, 0.0, u),
    };
    let mut nodes: Vec<Vector3<f64>> = Vec::new();
    let index = |p: Vector3<f64>, nodes: &mut Vec<Vector3<f64>>| match nodes
        .iter()
        .position(|q| (q - p).norm() < 1e-9)
    {
        Some(i) => i,
        None => {
            nodes.push(p);
            nodes.len() - 1
        }
    };
    let mut triangles = Vec::new();
    for f in 0..3 {
        let mut id = vec![vec![0; n + 1]; n + 1];
        for (j, row) in id.iter_mut().enumerate() {
            for (i, slot) in row.iter_mut().enumerate() {
                *slot = index(local(f, i as f64 * SPACING, j as f64 * SPACING), &mut nodes);
            }
        }
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (id[j][i], id[j][i + 1], id[j + 1][i + 1], id[j + 1][i]);
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
        }
    }
    let mut model = Model::with_nodes(nodes);
    let x = model.reference_positions();
    let mut edges: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
    for t in &triangles {
        for s in 0..3 {
            let (p, q, o) = (t[s], t[(s + 1) % 3], t[(s + 2) % 3]);
            edges.entry((p.min(q), p.max(q))).or_default().push(o);
        }
    }
    for (&(p, q), opposite) in &edges {
        let d = model.nodes[q] - model.nodes[p];
        let side = (d.norm() - SPACING).abs() < 1e-12;
        model.bars.push(Bar {
            nodes: [p, q],
            stiffness: BAR_K,
            rest_length: 0.0,
            kind: if side { BarKind::Ribbon } else { BarKind::Shear },
        });
        if let [o1, o2] = opposite[..] {
            model.hinges.push(Hinge {
                nodes: [o1, p, q, o2],
                stiffness: HINGE_K,
                rest_angle: 0.0,
                kind: if side { HingeKind::Bending } else { HingeKind::Twisting },
                law: crate::model::HingeLaw::Linear,
            });
        }
    }
    model.set_rest_state_to(&x).expect("corner hinges are not degenerate");
    (model, x)
}

/// One bar of 1e3 N/m between two nodes, stress-free.
pub fn single_bar() -> (Model, Vec<f64>) {
    let mut model = Model::with_nodes(vec![Vector3::zeros(), Vector3::new(0.03, 0.04, 0.0)]);
    model.bars.push(Bar {
        nodes: [0, 1],
        stiffness: BAR_K,
        rest_length: 0.05,
        kind: BarKind::Ribbon,
    });
    let x = model.reference_positions();
    (model, x)
}
