//! Exact-enough predicates on two triangles: do they intersect (Möller 1997), and how far
//! apart are they (Ericson 2005).
//!
//! Intersection follows T. Möller, "A fast triangle-triangle intersection test", Journal of
//! Graphics Tools 2(2), 1997, 25-30. With `N2 = (U1 - U0) x (U2 - U0)` the signed distances of
//! the vertices of `V` to the plane of `U` are `dv_i = N2 . (V_i - U0) / |N2|` (and `du_i` the
//! other way). If all three `dv_i` (or `du_i`) have the same strict sign the triangles are
//! apart. Otherwise both triangles cross the line `L = O + t D`, `D = N1 x N2`, where the
//! planes meet, each in one interval: for the vertex `a` alone on its side and the other two
//! `b`, `c`, the interval's ends are `t = p_b + (p_a - p_b) d_b / (d_b - d_a)` (and the same
//! with `c`), `p_i` the projection of `V_i` on the coordinate axis of the largest `|D_k|`
//! (Möller's simplification: an affine image of the parameter on `L`). The triangles
//! intersect iff the two intervals overlap. Coplanar triangles (every `dv_i` zero) are
//! projected on the coordinate plane of the largest normal component and intersect iff an
//! edge of one crosses an edge of the other or a vertex of one lies in the other.
//!
//! Triangles are closed: touching counts as intersecting. A distance within
//! [`TOLERANCE`] times the longest edge of the pair counts as zero.
//!
//! The distance between two triangles that do not intersect is the smallest of the six
//! vertex-to-triangle and the nine edge-to-edge distances (the closest pair of points has
//! one point at a vertex, or both on edges). Closest points: C. Ericson, "Real-Time
//! Collision Detection", Morgan Kaufmann 2005, sections 5.1.5 (point-triangle, by Voronoi
//! regions) and 5.1.9 (segment-segment, clamped line parameters).

use nalgebra::{Vector2, Vector3};

/// Relative tolerance of the predicates: distances below `TOLERANCE * L` (`L` the longest
/// edge of the two triangles) count as zero.
pub const TOLERANCE: f64 = 1e-12;

/// A triangle by its three vertices.
pub type Triangle = [Vector3<f64>; 3];

/// The longest edge of a triangle, m.
pub fn longest_edge(t: &Triangle) -> f64 {
    (t[1] - t[0]).norm().max((t[2] - t[1]).norm()).max((t[0] - t[2]).norm())
}

/// `(b - a) x (c - a) / s^2`: the normal of a triangle scaled by a length `s` (so that it
/// neither overflows nor underflows for any finite triangle with `s` its longest edge).
fn scaled_normal(t: &Triangle, s: f64) -> Vector3<f64> {
    ((t[1] - t[0]) / s).cross(&((t[2] - t[0]) / s))
}

/// Whether a triangle has (numerically) zero area: `|(b - a) x (c - a)| <= TOLERANCE L^2`
/// (`L` its longest edge), or a non-finite coordinate. The predicates below assume
/// non-degenerate triangles.
pub fn is_degenerate(t: &Triangle) -> bool {
    let l = longest_edge(t);
    !(l.is_finite() && l > 0.0 && scaled_normal(t, l).norm() > TOLERANCE)
}

/// Signed distances of the vertices of `t` to the plane of `p` (unit normal `n`, through
/// `p[0]`), values within `eps` set to zero.
fn plane_distances(t: &Triangle, n: &Vector3<f64>, origin: &Vector3<f64>, eps: f64) -> [f64; 3] {
    t.map(|v| {
        let d = n.dot(&(v - origin));
        if d.abs() <= eps {
            0.0
        } else {
            d
        }
    })
}

fn same_strict_sign(d: &[f64; 3]) -> bool {
    (d[0] > 0.0 && d[1] > 0.0 && d[2] > 0.0) || (d[0] < 0.0 && d[1] < 0.0 && d[2] < 0.0)
}

/// The interval a triangle (projections `p`, plane distances `d`) cuts from the line of
/// the two planes, `[min, max]`; `None` when every `d` is zero (coplanar).
fn interval(p: [f64; 3], d: [f64; 3]) -> Option<[f64; 2]> {
    // the vertex alone on its side of the other plane (Möller's case analysis)
    let alone = if d[0] * d[1] > 0.0 {
        2
    } else if d[0] * d[2] > 0.0 {
        1
    } else if d[1] * d[2] > 0.0 || d[0] != 0.0 {
        0
    } else if d[1] != 0.0 {
        1
    } else if d[2] != 0.0 {
        2
    } else {
        return None;
    };
    let (b, c) = ((alone + 1) % 3, (alone + 2) % 3);
    let end = |o: usize| p[o] + (p[alone] - p[o]) * d[o] / (d[o] - d[alone]);
    let (t1, t2) = (end(b), end(c));
    Some([t1.min(t2), t1.max(t2)])
}

/// Whether two non-degenerate triangles intersect (Möller 1997, see the module notes).
pub fn triangles_intersect(v: &Triangle, u: &Triangle) -> bool {
    let scale = longest_edge(v).max(longest_edge(u));
    let eps = TOLERANCE * scale;
    if !(scale.is_finite() && scale > 0.0) {
        return false;
    }
    let (n1, n2) = (scaled_normal(v, scale), scaled_normal(u, scale));
    let (l1, l2) = (n1.norm(), n2.norm());
    if !(l1 > 0.0 && l2 > 0.0) {
        return false;
    }
    let (n1, n2) = (n1 / l1, n2 / l2);
    let dv = plane_distances(v, &n2, &u[0], eps);
    if same_strict_sign(&dv) {
        return false;
    }
    let du = plane_distances(u, &n1, &v[0], eps);
    if same_strict_sign(&du) {
        return false;
    }
    if dv.iter().all(|&d| d == 0.0) || du.iter().all(|&d| d == 0.0) {
        return coplanar_intersect(v, u, &n1, eps);
    }
    let dir = n1.cross(&n2);
    let axis = dir.iamax();
    let (iv, iu) = match (interval(v.map(|p| p[axis]), dv), interval(u.map(|p| p[axis]), du)) {
        (Some(a), Some(b)) => (a, b),
        _ => return coplanar_intersect(v, u, &n1, eps),
    };
    iv[1] >= iu[0] - eps && iu[1] >= iv[0] - eps
}

/// Twice the signed area of `(a, b, c)`.
fn orient(a: Vector2<f64>, b: Vector2<f64>, c: Vector2<f64>) -> f64 {
    (b - a).perp(&(c - a))
}

/// Whether the closed segments `ab` and `cd` of the plane meet (`tol`: area tolerance).
fn segments_meet(
    a: Vector2<f64>,
    b: Vector2<f64>,
    c: Vector2<f64>,
    d: Vector2<f64>,
    tol: f64,
) -> bool {
    let side = |x: f64| {
        if x > tol {
            1
        } else if x < -tol {
            -1
        } else {
            0
        }
    };
    let (o1, o2) = (side(orient(a, b, c)), side(orient(a, b, d)));
    let (o3, o4) = (side(orient(c, d, a)), side(orient(c, d, b)));
    if (o1 * o2 > 0) || (o3 * o4 > 0) {
        return false;
    }
    if o1 == 0 && o2 == 0 {
        // collinear: overlap of the projections on the longer axis of ab (or cd)
        let e = if (b - a).norm_squared() > 0.0 { b - a } else { d - c };
        let k = e.iamax();
        let (lo1, hi1) = (a[k].min(b[k]), a[k].max(b[k]));
        let (lo2, hi2) = (c[k].min(d[k]), c[k].max(d[k]));
        return hi1 >= lo2 && hi2 >= lo1;
    }
    true
}

/// Whether point `p` lies in the closed triangle `t` of the plane.
fn inside(p: Vector2<f64>, t: &[Vector2<f64>; 3], tol: f64) -> bool {
    let o = [orient(t[0], t[1], p), orient(t[1], t[2], p), orient(t[2], t[0], p)];
    o.iter().all(|&x| x >= -tol) || o.iter().all(|&x| x <= tol)
}

/// Coplanar triangles: projected on the coordinate plane most nearly parallel to theirs,
/// they meet iff two edges cross or a vertex of one lies in the other.
fn coplanar_intersect(v: &Triangle, u: &Triangle, n: &Vector3<f64>, eps: f64) -> bool {
    let drop = n.iamax();
    let (i, j) = ((drop + 1) % 3, (drop + 2) % 3);
    let flat = |t: &Triangle| t.map(|p| Vector2::new(p[i], p[j]));
    let (a, b) = (flat(v), flat(u));
    let scale = longest_edge(v).max(longest_edge(u));
    let tol = eps * scale;
    for e in 0..3 {
        for f in 0..3 {
            if segments_meet(a[e], a[(e + 1) % 3], b[f], b[(f + 1) % 3], tol) {
                return true;
            }
        }
    }
    inside(a[0], &b, tol) || inside(b[0], &a, tol)
}

/// A lower bound of the distance between two triangles, m: the gap between their
/// projections on the line through their centroids, `max(0, min_k d . U_k - max_k d . V_k)`
/// with `d` the unit vector from the centroid of `V` to that of `U` (projection on a line
/// shortens no distance). Cheap, and near the distance for triangles side by side.
pub fn separation_bound(v: &Triangle, u: &Triangle) -> f64 {
    let d = (u[0] + u[1] + u[2]) - (v[0] + v[1] + v[2]);
    let l = d.norm();
    if !(l > 0.0 && l.is_finite()) {
        return 0.0;
    }
    let d = d / l;
    let hi = v.iter().map(|p| d.dot(p)).fold(f64::NEG_INFINITY, f64::max);
    let lo = u.iter().map(|p| d.dot(p)).fold(f64::INFINITY, f64::min);
    (lo - hi).max(0.0)
}

/// The point of triangle `(a, b, c)` closest to `p` (Ericson 2005, section 5.1.5).
pub fn closest_on_triangle(p: &Vector3<f64>, t: &Triangle) -> Vector3<f64> {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    a + ab * (vb / denom) + ac * (vc / denom)
}

/// The distance between the closed segments `p1 q1` and `p2 q2` (Ericson 2005, 5.1.9).
pub fn segment_distance(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let clamp = |x: f64| if x.is_finite() { x.clamp(0.0, 1.0) } else { 0.0 };
    let (s, t) = if a <= 0.0 && e <= 0.0 {
        (0.0, 0.0)
    } else if a <= 0.0 {
        (0.0, clamp(f / e))
    } else {
        let c = d1.dot(&r);
        if e <= 0.0 {
            (clamp(-c / a), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let s = if denom > 0.0 { clamp((b * f - c * e) / denom) } else { 0.0 };
            let t = (b * s + f) / e;
            if t < 0.0 {
                (clamp(-c / a), 0.0)
            } else if t > 1.0 {
                (clamp((b - c) / a), 1.0)
            } else {
                (s, t)
            }
        }
    };
    ((p1 + d1 * s) - (p2 + d2 * t)).norm()
}

/// The distance between two triangles that do not intersect: the smallest of the six
/// vertex-to-triangle and nine edge-to-edge distances, m. (For intersecting triangles it is
/// an upper bound of zero's neighbourhood, not zero: test [`triangles_intersect`] first.)
pub fn triangle_distance(v: &Triangle, u: &Triangle) -> f64 {
    let mut best = f64::INFINITY;
    for p in v {
        best = best.min((p - closest_on_triangle(p, u)).norm());
    }
    for p in u {
        best = best.min((p - closest_on_triangle(p, v)).norm());
    }
    for e in 0..3 {
        for f in 0..3 {
            let d = segment_distance(&v[e], &v[(e + 1) % 3], &u[f], &u[(f + 1) % 3]);
            best = best.min(d);
        }
    }
    best
}
