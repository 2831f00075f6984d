//! Pareto fronts of two maximized objectives: the non-dominated filter and the 2-D
//! hypervolume against a reference point.
//!
//! `a` dominates `b` when `a >= b` in both objectives and `a > b` in at least one (equal
//! points do not dominate each other). The hypervolume of a set `P` against a reference
//! `r` is the area of `{z : r <= z <= p for some p in P}` (Zitzler & Thiele 1998); for a
//! front sorted by decreasing `x` (so increasing `y`) it is the staircase sum
//! `sum_i (x_i - r_x) (y_i - y_{i-1})`, `y_0 = r_y`, over the points above `r` in both.

/// Indices (ascending) of the non-dominated points among the finite ones; `O(n log n)`.
pub fn non_dominated(points: &[[f64; 2]]) -> Vec<usize> {
    let mut order: Vec<usize> =
        (0..points.len()).filter(|&i| points[i].iter().all(|v| v.is_finite())).collect();
    order.sort_by(|&a, &b| {
        let (p, q) = (points[a], points[b]);
        q[0].total_cmp(&p[0]).then(q[1].total_cmp(&p[1]))
    });
    let mut front = Vec::new();
    // Highest y so far, and the largest x among the earlier points at that y.
    let mut best: Option<(f64, f64)> = None;
    for i in order {
        let [x, y] = points[i];
        let dominated = best.is_some_and(|(by, bx)| by > y || (by == y && bx > x));
        if !dominated {
            front.push(i);
        }
        if best.is_none_or(|(by, _)| y > by) {
            best = Some((y, x));
        }
    }
    front.sort_unstable();
    front
}

/// The hypervolume (area) dominated by `points` and dominating `reference`; points not
/// above the reference in both objectives add nothing.
pub fn hypervolume(points: &[[f64; 2]], reference: [f64; 2]) -> f64 {
    let above: Vec<[f64; 2]> =
        points.iter().copied().filter(|p| p[0] > reference[0] && p[1] > reference[1]).collect();
    let mut front: Vec<[f64; 2]> = non_dominated(&above).into_iter().map(|i| above[i]).collect();
    front.sort_by(|p, q| q[0].total_cmp(&p[0]));
    let mut area = 0.0;
    let mut previous_y = reference[1];
    for [x, y] in front {
        if y > previous_y {
            area += (x - reference[0]) * (y - previous_y);
            previous_y = y;
        }
    }
    area
}
