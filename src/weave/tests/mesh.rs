//! Counts by formula, well-formedness, trivial geometry, masses and the stress-free gradient.

use crate::model::{Assembler, BarKind, DofMap, HingeKind};
use crate::weave::{
    build_corner, build_strip, CornerSpec, Diagonals, RibbonSpec, SideHinges, StripSpec, Weave,
    PAPER_CORNER_MASS,
};
use std::collections::HashMap;
use std::f64::consts::PI;

const PATTERNS: [Diagonals; 2] = [Diagonals::One, Diagonals::Two];

fn corner(n: usize, m: usize, diagonals: Diagonals) -> Weave {
    let spec = CornerSpec { ribbons_per_group: n, refinement: m, diagonals, ..Default::default() };
    build_corner(&spec).expect("corner")
}

/// Corner with `N = n m` sub-squares per face side. Nodes: three `(N+1)^2` grids minus the
/// three shared fold lines plus the apex counted thrice (inclusion-exclusion), plus `3 N^2`
/// centres for `Two`. Ribbon bars: `2 N (N+1)` per face, the `3 N` fold bars shared. Shear bars:
/// `N^2` (One) or `4 N^2` (Two) per face. Twisting hinges: one per shear bar. Bending hinges:
/// two (Paired) or one (TriangleWings) per side bar except the `6 N` outer-edge bars.
#[test]
fn corner_counts_match_formulas() {
    for n in [1, 2, 5] {
        for m in [1, 2, 3] {
            for d in PATTERNS {
                for sh in [SideHinges::Paired, SideHinges::TriangleWings] {
                    let spec = CornerSpec {
                        ribbons_per_group: n,
                        refinement: m,
                        diagonals: d,
                        side_hinges: sh,
                        ..Default::default()
                    };
                    let w = build_corner(&spec).unwrap();
                    let c = w.element_counts();
                    let big_n = n * m;
                    let two = d == Diagonals::Two;
                    let centres = if two { 3 * big_n * big_n } else { 0 };
                    let ribbon = 6 * big_n * (big_n + 1) - 3 * big_n;
                    let per_side = if sh == SideHinges::Paired { 2 } else { 1 };
                    assert_eq!(c.nodes, 3 * (big_n + 1).pow(2) - 3 * (big_n + 1) + 1 + centres);
                    assert_eq!(c.ribbon_bars, ribbon, "n={n} m={m} {d:?}");
                    assert_eq!(c.shear_bars, 3 * if two { 4 } else { 1 } * big_n * big_n);
                    assert_eq!(c.bending_hinges, per_side * (ribbon - 6 * big_n));
                    assert_eq!(c.twisting_hinges, c.shear_bars);
                    assert_eq!(c.triangles, 3 * if two { 4 } else { 2 } * big_n * big_n);
                    assert_eq!(w.model.bars.len(), c.ribbon_bars + c.shear_bars);
                }
            }
        }
    }
    // The default corner, by hand (N = 5): 3*36 - 18 + 1 = 91 nodes; 165 ribbon bars and 75
    // diagonals = 240 bars; 2 * (165 - 30) = 270 bending and 75 twisting hinges = 345.
    let w = build_corner(&CornerSpec::default()).unwrap();
    assert_eq!((w.model.node_count(), w.model.bars.len(), w.model.hinges.len()), (91, 240, 345));
}

/// A single face of `a x b` squares refined `m` (`A = a m`, `B = b m`): `(A+1)(B+1)` nodes
/// (+ `A B` centres), `A (B+1) + B (A+1)` ribbon bars, `A B` or `4 A B` shear bars, two bending
/// hinges on each of the ribbon bars but the `2 (A + B)` boundary ones, a twisting hinge on each
/// shear bar.
#[test]
fn strip_counts_match_formulas() {
    for squares in [1, 3, 10] {
        for m in [1, 2, 4] {
            for d in PATTERNS {
                let spec = StripSpec { squares, refinement: m, diagonals: d, ..Default::default() };
                let w = build_strip(&spec).unwrap();
                let c = w.element_counts();
                let (a, b) = (squares * m, m);
                let two = d == Diagonals::Two;
                assert_eq!(c.nodes, (a + 1) * (b + 1) + if two { a * b } else { 0 });
                assert_eq!(c.ribbon_bars, a * (b + 1) + b * (a + 1));
                assert_eq!(c.shear_bars, if two { 4 } else { 1 } * a * b);
                assert_eq!(c.triangles, if two { 4 } else { 2 } * a * b);
                assert_eq!(c.bending_hinges, 2 * (c.ribbon_bars - 2 * (a + b)));
                assert_eq!(c.twisting_hinges, c.shear_bars);
            }
        }
    }
}

fn check_well_formed(w: &Weave) {
    let model = &w.model;
    model.validate().expect("model validates");
    let x = model.reference_positions();
    // No duplicate nodes (exact keys on a lattice of half sub-squares).
    let h = 0.5 * w.calibration.square_side / w.calibration.refinement as f64;
    let mut seen = HashMap::new();
    for (i, p) in model.nodes.iter().enumerate() {
        let key = p.map(|c| (c / h).round() as i64);
        assert!((p - key.map(|k| k as f64 * h)).norm() < 1e-12, "node {i} off the lattice");
        assert!(seen.insert(key, i).is_none(), "duplicate node {i}");
    }
    for b in &model.bars {
        assert!(b.length(&x) > 0.1 * h && (b.length(&x) - b.rest_length).abs() == 0.0);
        assert!(b.stiffness > 0.0);
    }
    // Triangles per bar.
    let mut tri_count: HashMap<[usize; 2], usize> = HashMap::new();
    let mut tri_set = std::collections::HashSet::new();
    for t in &w.triangles {
        let mut sorted = *t;
        sorted.sort_unstable();
        tri_set.insert(sorted);
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            *tri_count.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    for b in &model.bars {
        let c = tri_count.get(&b.nodes).copied().unwrap_or(0);
        assert!((1..=2).contains(&c), "bar {:?} in {c} triangles", b.nodes);
    }
    assert_eq!(tri_count.len(), model.bars.len(), "every triangle edge is a bar");
    let bars: std::collections::HashSet<[usize; 2]> = model.bars.iter().map(|b| b.nodes).collect();
    let mut hinges_per_axis: HashMap<[usize; 2], usize> = HashMap::new();
    for (e, hg) in model.hinges.iter().enumerate() {
        let [i, j, k, l] = hg.nodes;
        let mut d = hg.nodes;
        d.sort_unstable();
        assert!(d.windows(2).all(|p| p[0] != p[1]), "hinge {e} repeats a node");
        let axis = [j.min(k), j.max(k)];
        assert_eq!(tri_count[&axis], 2, "hinge {e} on a boundary bar");
        *hinges_per_axis.entry(axis).or_default() += 1;
        // Each wing is joined by a bar to an axis node (a triangle or sub-square neighbour).
        let joined = |w: usize| [j, k].iter().any(|&a| bars.contains(&[w.min(a), w.max(a)]));
        assert!(joined(i) && joined(l), "hinge {e}: wings not next to the axis");
        // Diagonal hinges and triangle-wing side hinges: wings on the two axis triangles.
        if hg.kind == HingeKind::Twisting || w.calibration.side_hinges == SideHinges::TriangleWings
        {
            let (mut t1, mut t2) = ([i, j, k], [l, j, k]);
            t1.sort_unstable();
            t2.sort_unstable();
            assert!(tri_set.contains(&t1) && tri_set.contains(&t2), "hinge {e}");
        }
        // Wings on the two different sides of the axis: flat pi or fold 3 pi / 2.
        let theta = hg.angle(&x).expect("well-defined angle");
        assert!(
            (theta - PI).abs() < 1e-12 || (theta - 1.5 * PI).abs() < 1e-12,
            "hinge {e}: {theta}"
        );
        assert!(hg.stiffness > 0.0);
    }
    for (axis, &c) in &tri_count {
        if c == 2 {
            let kind = model.bars.iter().find(|b| b.nodes == *axis).unwrap().kind;
            let paired = w.calibration.side_hinges == SideHinges::Paired;
            let per_bar = if kind == BarKind::Ribbon && paired { 2 } else { 1 };
            assert_eq!(hinges_per_axis.get(axis), Some(&per_bar), "interior bar {axis:?}");
        }
    }
}

#[test]
fn meshes_are_well_formed() {
    for d in PATTERNS {
        for (n, m) in [(1, 1), (2, 3), (5, 1), (5, 2)] {
            check_well_formed(&corner(n, m, d));
        }
        let spec = CornerSpec {
            diagonals: d,
            side_hinges: SideHinges::TriangleWings,
            refinement: 2,
            ..Default::default()
        };
        check_well_formed(&build_corner(&spec).unwrap());
        for m in [1, 3] {
            let s = StripSpec { squares: 4, refinement: m, diagonals: d, ..Default::default() };
            check_well_formed(&build_strip(&s).unwrap());
        }
    }
}

#[test]
fn trivial_shape_is_a_trirectangular_corner() {
    for d in PATTERNS {
        let w = corner(5, 2, d);
        let big_l = 5.0 * 13e-3;
        let [xy, yz, zx] = [&w.faces[0], &w.faces[1], &w.faces[2]];
        for (f, g) in [(xy, yz), (yz, zx), (zx, xy)] {
            assert_eq!(f.normal.dot(&g.normal), 0.0, "faces {} and {}", f.name, g.name);
        }
        for f in &w.faces {
            for n in f.nodes() {
                assert_eq!(f.normal.dot(&w.model.nodes[n]), 0.0, "node {n} off face {}", f.name);
            }
        }
        let pos = |set: &str| w.model.nodes[w.node(set).unwrap()];
        assert_eq!(pos("apex").norm(), 0.0);
        assert!((pos("foot_front") - nalgebra::Vector3::new(big_l, big_l, 0.0)).norm() < 1e-15);
        assert!((pos("foot_back_left") - nalgebra::Vector3::new(big_l, 0.0, big_l)).norm() < 1e-15);
        assert!(
            (pos("foot_back_right") - nalgebra::Vector3::new(0.0, big_l, big_l)).norm() < 1e-15
        );
        // Trivial angles: pi inside faces, 3 pi / 2 on the 3 N fold hinges.
        let angles = w.trivial_angles().unwrap();
        let folds = angles.iter().filter(|&&t| (t - 1.5 * PI).abs() < 1e-12).count();
        let flat = angles.iter().filter(|&&t| (t - PI).abs() < 1e-12).count();
        assert_eq!(folds, 2 * 3 * 10);
        assert_eq!(flat + folds, angles.len());
        assert!(w.model.hinges.iter().all(|h| h.rest_angle == PI));
    }
}

#[test]
fn node_sets_have_their_sizes() {
    for m in [1, 2] {
        let w = corner(5, m, Diagonals::One);
        let big_n = 5 * m;
        let size = |s: &str| w.set(s).unwrap().len();
        assert_eq!(size("holes"), 3 * 25 - 3 * 5 + 1);
        assert_eq!(size("fold_edges"), 3 * big_n + 1);
        assert_eq!(size("boundary"), 6 * big_n);
        assert_eq!(size("tray"), 3 * (m + 1).pow(2) - 3 * (m + 1) + 1);
        assert_eq!(size("feet"), 3);
        for s in ["apex", "foot_front", "foot_back_left", "foot_back_right"] {
            assert_eq!(size(s), 1);
        }
        let boundary = w.set("boundary").unwrap();
        assert!(w.set("holes").unwrap().iter().all(|h| !boundary.contains(h)));
    }
}

#[test]
fn masses_are_exact() {
    let ribbon = RibbonSpec::default();
    let by_hand = 15.0 * 135e-3 * 13e-3 * 0.2159e-3 * 1390.0;
    assert!((15.0 * ribbon.mass() - by_hand).abs() <= 1e-15 * by_hand);
    for d in PATTERNS {
        for m in [1, 2, 3] {
            let spec = CornerSpec { refinement: m, diagonals: d, ..Default::default() };
            let w = build_corner(&spec).unwrap();
            let ribbons = w.model.total_mass() - spec.extra_mass;
            assert!((ribbons - by_hand).abs() <= 1e-12 * by_hand, "{ribbons} vs {by_hand}");
            let total = w.model.total_mass();
            assert!((total - PAPER_CORNER_MASS).abs() <= 1e-12 * PAPER_CORNER_MASS);
            let tray: f64 = w.set("tray").unwrap().len() as f64;
            assert!(w.model.masses.iter().all(|&m| m > 0.0));
            assert!(spec.extra_mass / tray > 0.0);
        }
    }
}

#[test]
fn gradient_vanishes_when_rest_state_is_trivial() {
    for d in PATTERNS {
        let mut w = corner(5, 2, d);
        let x = w.model.reference_positions();
        let asm = Assembler::new(&w.model, DofMap::all_free(x.len()));
        let mut g = vec![0.0; x.len()];
        // As built (rest angles pi), only the fold hinges are stressed.
        asm.gradient(&w.model, &x, &mut g).unwrap();
        let scale = w.calibration.bending_hinge * (0.5 * PI) / (13e-3 / 2.0);
        assert!(g.iter().fold(0.0_f64, |a, v| a.max(v.abs())) > 0.1 * scale);
        let fold_nodes: std::collections::HashSet<usize> = w
            .model
            .hinges
            .iter()
            .filter(|h| (h.angle(&x).unwrap() - PI).abs() > 1e-9)
            .flat_map(|h| h.nodes)
            .collect();
        for (dof, v) in g.iter().enumerate() {
            if !fold_nodes.contains(&(dof / 3)) {
                assert!(v.abs() <= 1e-12 * scale, "dof {dof}: {v}");
            }
        }
        w.model.set_rest_state_to(&x).unwrap();
        asm.gradient(&w.model, &x, &mut g).unwrap();
        let max = g.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        assert!(max <= 1e-12 * scale, "gradient {max} at the stress-free trivial shape");
    }
}

#[test]
fn calibration_values_are_the_elements() {
    let w = build_corner(&CornerSpec::default()).unwrap();
    let c = w.calibration;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    let boundary = w.set("boundary").unwrap();
    for b in &w.model.bars {
        match b.kind {
            BarKind::Shear => assert!(close(b.stiffness, c.shear_bar)),
            _ if b.nodes.iter().all(|n| boundary.contains(n)) => {
                assert!(close(b.stiffness, c.ribbon_bar_boundary))
            }
            _ => assert!(close(b.stiffness, c.ribbon_bar)),
        }
    }
    for h in &w.model.hinges {
        let k = if h.kind == HingeKind::Bending { 0.5 * c.bending_hinge } else { c.twisting_hinge };
        assert!(close(h.stiffness, k));
    }
    let text = c.to_string();
    assert!(text.contains("bending scale S = 3.9195"), "{text}");
}
