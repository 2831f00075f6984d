//! Central finite differences and the comparison of a derivative with them.
//!
//! For a scalar function `f` and a vector function `G` of `x` (length `n`), with `e_j` the
//! `j`-th unit vector and step `h`:
//!
//! ```text
//! gradient:   g_j  ~ (f(x + h e_j) - f(x - h e_j)) / (2 h)
//! Jacobian:   J_ij ~ (G_i(x + h e_j) - G_i(x - h e_j)) / (2 h)      (J_ij = dG_i/dx_j)
//! Hessian:    the Jacobian of the gradient, H_ij = d^2 f / dx_i dx_j
//! ```
//!
//! Error of one difference: truncation `h^2 |f'''| / 6` plus round-off about `eps |f| / h`
//! (`eps` = 2.2e-16). When `x` varies on a length `scale` (`f''' ~ f / scale^3`) the two
//! balance at `h = eps^(1/3) scale` ([`step_for`], about `6.1e-6 scale`), where each is about
//! `eps^(2/3) ~ 4e-11` of `|f| / scale`. Choose `scale` as the smallest length on which the
//! function changes (for an element: its shortest edge, or the distance of a wing from the
//! hinge axis).
//!
//! When the coordinates are much larger than that length (`magnitude >> scale`: an element
//! far from the origin, a wing nearly on its axis), rounding a coordinate moves the point by
//! `eps magnitude`, a relative change `eps magnitude / scale` of the function, and the
//! balance moves to `h = (eps magnitude / scale)^(1/3) scale` ([`step_with_offset`]), where
//! the relative error is about `(eps magnitude / scale)^(2/3)` (2e-8 at `magnitude / scale
//! = 1e4`): a difference cannot resolve a derivative better than that.
//!
//! A comparison reports the worst entry of the relative error
//!
//! ```text
//! rel(a, b) = |a - b| / max(|a|, |b|, floor)
//! ```
//!
//! where `floor > 0` (in the units of the compared quantity) is stated by the caller: entries
//! far below the floor, which a difference cannot resolve, are compared absolutely against it.
//! [`scaled_floor`] gives the usual choice, a fraction of the largest entry.

use nalgebra::DMatrix;
use std::fmt;

/// `eps^(1/3)` for `f64`: the step of a central difference relative to the length scale.
pub const STEP_FACTOR: f64 = 6.055_454_452_393_343e-6;

/// The balanced central-difference step `h = eps^(1/3) scale` for a function that varies on
/// the length `scale` (module documentation).
pub fn step_for(scale: f64) -> f64 {
    STEP_FACTOR * scale
}

/// The balanced step for a function that varies on the length `scale` of coordinates of
/// size `magnitude`: `h = (eps max(magnitude, scale) / scale)^(1/3) scale` (module
/// documentation); [`step_for`] when `magnitude <= scale`.
pub fn step_with_offset(scale: f64, magnitude: f64) -> f64 {
    (f64::EPSILON * magnitude.max(scale) / scale).cbrt() * scale
}

/// Central-difference gradient of `f` at `x` with step `h`.
pub fn gradient<F: FnMut(&[f64]) -> f64>(mut f: F, x: &[f64], h: f64) -> Vec<f64> {
    let mut y = x.to_vec();
    (0..x.len())
        .map(|j| {
            y[j] = x[j] + h;
            let fp = f(&y);
            y[j] = x[j] - h;
            let fm = f(&y);
            y[j] = x[j];
            (fp - fm) / (2.0 * h)
        })
        .collect()
}

/// Central-difference Jacobian `J_ij = dG_i/dx_j` (`m x n`) of `g`, which writes `G(x)`
/// (length `m`) into its second argument, at `x` with step `h`. With `g` a gradient, this
/// is the Hessian.
pub fn jacobian<G: FnMut(&[f64], &mut [f64])>(
    mut g: G,
    x: &[f64],
    m: usize,
    h: f64,
) -> DMatrix<f64> {
    let n = x.len();
    let mut y = x.to_vec();
    let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
    let mut jac = DMatrix::zeros(m, n);
    for j in 0..n {
        y[j] = x[j] + h;
        g(&y, &mut gp);
        y[j] = x[j] - h;
        g(&y, &mut gm);
        y[j] = x[j];
        for i in 0..m {
            jac[(i, j)] = (gp[i] - gm[i]) / (2.0 * h);
        }
    }
    jac
}

/// `|a - b| / max(|a|, |b|, floor)`; infinite when either value is not finite.
pub fn relative_error(a: f64, b: f64, floor: f64) -> f64 {
    if !(a.is_finite() && b.is_finite()) {
        return f64::INFINITY;
    }
    (a - b).abs() / a.abs().max(b.abs()).max(floor)
}

/// `fraction` times the largest magnitude in `values` (the floor of a comparison relative
/// to the whole vector or matrix), or `fraction` itself when every value is zero.
pub fn scaled_floor(values: &[f64], fraction: f64) -> f64 {
    let top = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if top > 0.0 {
        fraction * top
    } else {
        fraction
    }
}

/// The worst entry of a comparison of an analytic derivative with finite differences.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mismatch {
    /// The largest relative error `rel(a, b)` (module documentation).
    pub worst: f64,
    /// Index (in the compared slices; column-major for matrices) of that entry.
    pub index: usize,
    /// The analytic value there.
    pub analytic: f64,
    /// The finite-difference value there.
    pub numeric: f64,
    /// The floor used.
    pub floor: f64,
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "worst relative error {:.3e} at entry {} (analytic {:e}, finite difference {:e}, floor {:e})",
            self.worst, self.index, self.analytic, self.numeric, self.floor
        )
    }
}

/// Compares `analytic` with `numeric` entry by entry (module documentation). Panics when the
/// lengths differ or `floor` is not positive: both are mistakes of the caller.
pub fn compare(analytic: &[f64], numeric: &[f64], floor: f64) -> Mismatch {
    assert_eq!(analytic.len(), numeric.len(), "compared vectors differ in length");
    assert!(floor > 0.0, "the floor of a relative comparison must be positive, got {floor}");
    let first = |v: &[f64]| v.first().copied().unwrap_or(0.0);
    let mut out = Mismatch {
        worst: 0.0,
        index: 0,
        analytic: first(analytic),
        numeric: first(numeric),
        floor,
    };
    for (index, (&a, &b)) in analytic.iter().zip(numeric).enumerate() {
        let e = relative_error(a, b, floor);
        if e > out.worst {
            out = Mismatch { worst: e, index, analytic: a, numeric: b, floor };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f(x) = exp(x0) x1^2 + sin(x1 x2) + x2^3 / 3`, with its closed-form derivatives.
    fn f(x: &[f64]) -> f64 {
        x[0].exp() * x[1] * x[1] + (x[1] * x[2]).sin() + x[2].powi(3) / 3.0
    }

    fn grad_f(x: &[f64], g: &mut [f64]) {
        let (e, c) = (x[0].exp(), (x[1] * x[2]).cos());
        g[0] = e * x[1] * x[1];
        g[1] = 2.0 * e * x[1] + x[2] * c;
        g[2] = x[1] * c + x[2] * x[2];
    }

    fn hess_f(x: &[f64]) -> DMatrix<f64> {
        let (e, c, s) = (x[0].exp(), (x[1] * x[2]).cos(), (x[1] * x[2]).sin());
        let (a, b) = (x[1], x[2]);
        DMatrix::from_row_slice(
            3,
            3,
            &[
                e * a * a,
                2.0 * e * a,
                0.0,
                2.0 * e * a,
                2.0 * e - b * b * s,
                c - a * b * s,
                0.0,
                c - a * b * s,
                -a * a * s + 2.0 * b,
            ],
        )
    }

    #[test]
    fn step_factor_is_the_cube_root_of_epsilon() {
        assert!(relative_error(STEP_FACTOR, f64::EPSILON.cbrt(), 1e-300) < 1e-15);
        assert_eq!(step_for(2.0), 2.0 * STEP_FACTOR);
        assert!(relative_error(step_with_offset(2.0, 1.0), step_for(2.0), 1e-300) < 1e-15);
        let h = step_with_offset(1e-4, 1.0);
        assert!(relative_error(h, (f64::EPSILON * 1e4).cbrt() * 1e-4, 1e-300) < 1e-15);
    }

    #[test]
    fn gradient_and_hessian_of_a_closed_form_function() {
        let x = [0.3, -1.2, 0.7];
        let h = step_for(1.0);
        let mut g = vec![0.0; 3];
        grad_f(&x, &mut g);
        let fd = gradient(f, &x, h);
        let m = compare(&g, &fd, scaled_floor(&g, 1e-8));
        // truncation h^2 f'''/6 and round-off eps f / h are both about 1e-11 here
        assert!(m.worst < 1e-9, "{m}");
        let hess = jacobian(grad_f, &x, 3, h);
        let exact = hess_f(&x);
        let m = compare(exact.as_slice(), hess.as_slice(), scaled_floor(exact.as_slice(), 1e-8));
        assert!(m.worst < 1e-9, "{m}");
    }

    #[test]
    fn truncation_error_is_h_squared_over_six_times_the_third_derivative() {
        // f = x^3: the central difference is exactly 3 x^2 + h^2 (f''' = 6)
        for h in [1e-1, 1e-2] {
            let fd = gradient(|x| x[0].powi(3), &[2.0], h)[0];
            assert!((fd - (12.0 + h * h)).abs() < 1e-12, "h = {h}: {fd}");
        }
        // a linear map's Jacobian is exact at any step
        let a = [[1.0, -2.0], [0.5, 3.0], [4.0, 0.0]];
        let jac = jacobian(
            |x, out| {
                for (i, row) in a.iter().enumerate() {
                    out[i] = row[0] * x[0] + row[1] * x[1];
                }
            },
            &[0.2, -0.1],
            3,
            0.25,
        );
        for (i, row) in a.iter().enumerate() {
            for (j, &aij) in row.iter().enumerate() {
                assert!((jac[(i, j)] - aij).abs() < 1e-14, "J[{i},{j}]");
            }
        }
    }

    #[test]
    fn relative_error_uses_the_floor_and_rejects_non_finite_values() {
        assert!((relative_error(1.0, 1.1, 1e-3) - 0.1 / 1.1).abs() < 1e-15);
        assert_eq!(relative_error(-2.0, 2.0, 1e-3), 2.0);
        // below the floor the comparison is absolute, against the floor
        assert!((relative_error(1e-9, 3e-9, 1e-6) - 2e-3).abs() < 1e-15);
        assert_eq!(relative_error(0.0, 0.0, 1e-6), 0.0);
        assert_eq!(relative_error(f64::NAN, 1.0, 1.0), f64::INFINITY);
        assert_eq!(relative_error(1.0, f64::INFINITY, 1.0), f64::INFINITY);
        assert_eq!(scaled_floor(&[1.0, -4.0, 2.0], 1e-3), 4e-3);
        assert_eq!(scaled_floor(&[0.0, 0.0], 1e-3), 1e-3);
    }

    #[test]
    fn compare_reports_the_worst_entry() {
        let m = compare(&[1.0, 2.0, 3.0], &[1.0, 2.2, 3.0], 1e-6);
        assert_eq!(m.index, 1);
        assert_eq!((m.analytic, m.numeric, m.floor), (2.0, 2.2, 1e-6));
        assert!((m.worst - 0.2 / 2.2).abs() < 1e-15);
        assert_eq!(
            m.to_string(),
            "worst relative error 9.091e-2 at entry 1 (analytic 2e0, finite difference 2.2e0, floor 1e-6)"
        );
        let nan = compare(&[1.0, f64::NAN], &[1.0, 1.0], 1e-6);
        assert_eq!((nan.index, nan.worst), (1, f64::INFINITY));
        assert_eq!(compare(&[], &[], 1.0).worst, 0.0);
    }

    #[test]
    #[should_panic(expected = "the floor of a relative comparison must be positive, got 0")]
    fn a_zero_floor_is_a_mistake() {
        compare(&[1.0], &[1.0], 0.0);
    }
}
