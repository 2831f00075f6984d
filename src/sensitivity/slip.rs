//! The minimum-slip placement `x = M(u, b)` (`crate::gait::minimum_slip`) and its transpose
//! Jacobian.
//!
//! On the (x, y) of every node, `x_i = R(theta) (u_i - p_a) + p_b`; `z` is unchanged. The
//! pivots are the sticking foot (`p_a = u_s`, `p_b = b_s`) or, with no sticking foot, the
//! centres of the sliding feet in `u` and in `b`. The angle minimizes the slip of the
//! sliding feet: `theta = atan2(S, C)`, `S = sum_f a_f x b_f`, `C = sum_f a_f . b_f`, with
//! `a_f = u_f - p_a`, `b_f = b_f - p_b` (2D cross and dot products). With two or more
//! sticking feet `M` is the identity.

use crate::gait::{Foot, Slip};
use nalgebra::{Rotation2, Vector2};

fn xy(x: &[f64], n: usize) -> Vector2<f64> {
    Vector2::new(x[3 * n], x[3 * n + 1])
}

fn add_xy(x: &mut [f64], n: usize, v: Vector2<f64>) {
    x[3 * n] += v.x;
    x[3 * n + 1] += v.y;
}

/// Undoes a recorded placement: the solved configuration `u` from the placed `x`.
pub fn unplace(slip: &Slip, x: &[f64]) -> Vec<f64> {
    let r = Rotation2::new(slip.angle);
    let (pa, pb) = (Vector2::from(slip.pivot_after), Vector2::from(slip.pivot_before));
    let mut u = x.to_vec();
    for p in u.chunks_exact_mut(3) {
        let q = r.inverse() * (Vector2::new(p[0], p[1]) - pb) + pa;
        p[0] = q.x;
        p[1] = q.y;
    }
    u
}

/// The transpose Jacobian of `x = M(u, b)` at the recorded placement: given the adjoint
/// `xbar` of `x`, returns `(ubar, bbar)`, the adjoints of the solved configuration `u` and
/// of the configuration `b` before the phase.
pub fn placement_transpose(
    slip: &Slip,
    u: &[f64],
    before: &[f64],
    feet: &[Foot],
    stick: &[usize],
    xbar: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let mut ubar = xbar.to_vec();
    let mut bbar = vec![0.0; before.len()];
    if stick.len() >= 2 {
        return (ubar, bbar);
    }
    let r = Rotation2::new(slip.angle);
    let (pa, pb) = (Vector2::from(slip.pivot_after), Vector2::from(slip.pivot_before));
    let perp = |v: Vector2<f64>| Vector2::new(-v.y, v.x);
    // x_i = R (u_i - pa) + pb: direct terms and the pivots'
    let (mut pa_bar, mut pb_bar, mut theta_bar) = (Vector2::zeros(), Vector2::zeros(), 0.0);
    for n in 0..u.len() / 3 {
        let w = xy(xbar, n);
        let rt_w = r.inverse() * w;
        ubar[3 * n] = rt_w.x;
        ubar[3 * n + 1] = rt_w.y;
        pa_bar -= rt_w;
        pb_bar += w;
        theta_bar += w.dot(&(r * perp(xy(u, n) - pa)));
    }
    // theta = atan2(S, C) over the sliding feet
    let sliding: Vec<usize> =
        (0..feet.len()).filter(|i| !stick.contains(i)).map(|i| feet[i].node).collect();
    let (mut s, mut c) = (0.0, 0.0);
    for &f in &sliding {
        let (a, b) = (xy(u, f) - pa, xy(before, f) - pb);
        s += a.x * b.y - a.y * b.x;
        c += a.dot(&b);
    }
    let q = s * s + c * c;
    let (s_bar, c_bar) = (theta_bar * c / q, -theta_bar * s / q);
    for &f in &sliding {
        let (a, b) = (xy(u, f) - pa, xy(before, f) - pb);
        let a_bar = s_bar * Vector2::new(b.y, -b.x) + c_bar * b;
        let b_bar = s_bar * Vector2::new(-a.y, a.x) + c_bar * a;
        add_xy(&mut ubar, f, a_bar);
        pa_bar -= a_bar;
        add_xy(&mut bbar, f, b_bar);
        pb_bar -= b_bar;
    }
    match stick {
        [one] => {
            add_xy(&mut ubar, feet[*one].node, pa_bar);
            add_xy(&mut bbar, feet[*one].node, pb_bar);
        }
        _ => {
            let k = sliding.len().max(1) as f64;
            for &f in &sliding {
                add_xy(&mut ubar, f, pa_bar / k);
                add_xy(&mut bbar, f, pb_bar / k);
            }
        }
    }
    (ubar, bbar)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::minimum_slip;
    use rand::{Rng, SeedableRng};

    fn feet() -> Vec<Foot> {
        ["front", "back_left", "back_right"]
            .iter()
            .enumerate()
            .map(|(i, n)| Foot { name: n.to_string(), node: 2 * i + 1 })
            .collect()
    }

    /// `<xbar, dx>` against central differences of `M` along random `du`, `db`, for one
    /// and no sticking foot, and the round trip of `unplace`.
    #[test]
    fn transpose_jacobian_matches_central_differences() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let n = 7;
        let mut rand_vec =
            |s: f64| -> Vec<f64> { (0..3 * n).map(|_| s * rng.gen_range(-1.0..1.0)).collect() };
        let before = rand_vec(0.05);
        // a solved configuration near `before`, turned and shifted
        let mut u = before.clone();
        let r = Rotation2::new(0.3);
        for p in u.chunks_exact_mut(3) {
            let q = r * Vector2::new(p[0], p[1]) + Vector2::new(0.01, -0.02);
            p[0] = q.x + 1e-3;
            p[1] = q.y;
        }
        let (du, db, xbar) = (rand_vec(1.0), rand_vec(1.0), rand_vec(1.0));
        for stick in [vec![0usize], vec![]] {
            let place = |u: &[f64], b: &[f64]| {
                let mut x = u.to_vec();
                minimum_slip(b, &mut x, &feet(), &stick);
                x
            };
            let mut x = u.clone();
            let slip = minimum_slip(&before, &mut x, &feet(), &stick);
            let back = unplace(&slip, &x);
            assert!(back.iter().zip(&u).all(|(a, b)| (a - b).abs() < 1e-14), "unplace");
            let (ubar, bbar) = placement_transpose(&slip, &u, &before, &feet(), &stick, &xbar);
            let h = 1e-6;
            let shift = |v: &[f64], d: &[f64], t: f64| -> Vec<f64> {
                v.iter().zip(d).map(|(a, b)| a + t * b).collect()
            };
            let plus = place(&shift(&u, &du, h), &shift(&before, &db, h));
            let minus = place(&shift(&u, &du, -h), &shift(&before, &db, -h));
            let fd: f64 = xbar
                .iter()
                .zip(plus.iter().zip(&minus))
                .map(|(w, (p, m))| w * (p - m) / (2.0 * h))
                .sum();
            let adj: f64 =
                ubar.iter().zip(&du).chain(bbar.iter().zip(&db)).map(|(a, b)| a * b).sum();
            assert!((fd - adj).abs() <= 1e-8 * fd.abs().max(1.0), "stick {stick:?}: {adj} vs {fd}");
        }
    }
}
