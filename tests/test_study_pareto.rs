//! Goal: the Pareto filter and the 2-D hypervolume are right: against a brute-force
//! filter and an exact union-of-boxes area on random sets (proptest), and on a staircase
//! computed by hand.

use activeweave::study::pareto::{hypervolume, non_dominated};
use proptest::prelude::*;

fn dominates(a: [f64; 2], b: [f64; 2]) -> bool {
    a[0] >= b[0] && a[1] >= b[1] && (a[0] > b[0] || a[1] > b[1])
}

fn brute_front(p: &[[f64; 2]]) -> Vec<usize> {
    (0..p.len()).filter(|&i| !(0..p.len()).any(|j| dominates(p[j], p[i]))).collect()
}

/// Exact area of the union of the boxes `[r, p]` by coordinate compression.
fn brute_area(p: &[[f64; 2]], r: [f64; 2]) -> f64 {
    let mut xs: Vec<f64> = p.iter().map(|q| q[0].max(r[0])).chain([r[0]]).collect();
    let mut ys: Vec<f64> = p.iter().map(|q| q[1].max(r[1])).chain([r[1]]).collect();
    xs.sort_by(f64::total_cmp);
    ys.sort_by(f64::total_cmp);
    let mut area = 0.0;
    for wx in xs.windows(2) {
        for wy in ys.windows(2) {
            let (cx, cy) = (0.5 * (wx[0] + wx[1]), 0.5 * (wy[0] + wy[1]));
            if p.iter().any(|q| q[0] >= cx && q[1] >= cy) {
                area += (wx[1] - wx[0]) * (wy[1] - wy[0]);
            }
        }
    }
    area
}

#[test]
fn staircase_by_hand() {
    // Steps (3, 1), (2, 2), (1, 3) over (0, 0): 3*1 + 2*1 + 1*1 = 6; the dominated
    // (1, 1) and (2, 0.5) add nothing.
    let p = [[3.0, 1.0], [1.0, 1.0], [2.0, 2.0], [1.0, 3.0], [2.0, 0.5]];
    assert_eq!(non_dominated(&p), vec![0, 2, 3]);
    assert_eq!(hypervolume(&p, [0.0, 0.0]), 6.0);
    // Reference (1.5, 0.5): (3-1.5)*0.5 + (2-1.5)*1 = 1.25; (1, 3) is not above it.
    assert_eq!(hypervolume(&p, [1.5, 0.5]), 1.25);
    assert_eq!(hypervolume(&[], [0.0, 0.0]), 0.0);
}

#[test]
fn ties_and_non_finite_points() {
    let p = [[1.0, 2.0], [1.0, 2.0], [1.0, 1.0], [f64::NAN, 9.0], [0.5, 2.0]];
    assert_eq!(non_dominated(&p), vec![0, 1]);
}

proptest! {
    #[test]
    fn filter_matches_brute_force(p in prop::collection::vec((0i32..8, 0i32..8), 0..30)) {
        let p: Vec<[f64; 2]> = p.into_iter().map(|(a, b)| [a as f64, b as f64]).collect();
        prop_assert_eq!(non_dominated(&p), brute_front(&p));
    }

    #[test]
    fn hypervolume_matches_union_of_boxes(
        p in prop::collection::vec((-2.0f64..5.0, -2.0f64..5.0), 0..20),
        r in (-1.0f64..1.0, -1.0f64..1.0),
    ) {
        let p: Vec<[f64; 2]> = p.into_iter().map(|(a, b)| [a, b]).collect();
        let r = [r.0, r.1];
        let exact = brute_area(&p, r);
        prop_assert!((hypervolume(&p, r) - exact).abs() <= 1e-12 * (1.0 + exact));
    }
}
