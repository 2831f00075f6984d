//! Richardson extrapolation of a mesh-dependent quantity (Richardson 1911; Roache 1998,
//! "Verification and Validation in Computational Science and Engineering", ch. 5). With
//! refinement `m` (mesh size `h = 1/m`) and `Q(h) = Q* + C h^p` in the asymptotic range,
//! three levels `h1 > h2 > h3` give the observed order `p` from
//!
//! ```text
//! (Q1 - Q2) / (Q2 - Q3) = (h1^p - h2^p) / (h2^p - h3^p)
//! ```
//!
//! (`2^p` for halving meshes; solved by bisection for other ratios), then
//! `Q* = Q3 - (Q2 - Q3) h3^p / (h2^p - h3^p)` and each level's error `Q_i - Q*`. Differences
//! that change sign mean the levels are not in the asymptotic range: no order is observed
//! and no error is claimed. With two levels the order must be assumed.

use serde::Serialize;

/// Orders searched for the observed one.
const ORDERS: (f64, f64) = (0.05, 12.0);

/// A quantity at several refinements and what extrapolation says of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Richardson {
    /// Refinement levels `m`, increasing.
    pub levels: Vec<usize>,
    /// The quantity at each level.
    pub values: Vec<f64>,
    /// Observed order `p` (three levels in the asymptotic range), or the assumed one.
    pub order: Option<f64>,
    /// Whether `order` was observed (not assumed).
    pub observed: bool,
    /// The extrapolated value `Q*`.
    pub extrapolated: Option<f64>,
    /// Each level's estimated discretization error `Q_i - Q*`.
    pub errors: Vec<Option<f64>>,
    /// Why no order or error is given, if none is.
    pub note: Option<String>,
}

impl Richardson {
    /// The estimate from `levels` (increasing, at least two) and `values`. With two levels
    /// the order `assumed` is used (none: no extrapolation).
    pub fn new(levels: &[usize], values: &[f64], assumed: Option<f64>) -> Self {
        let mut out = Self {
            levels: levels.to_vec(),
            values: values.to_vec(),
            order: None,
            observed: false,
            extrapolated: None,
            errors: vec![None; values.len()],
            note: None,
        };
        let n = values.len().min(levels.len());
        if n < 2 || values.iter().any(|v| !v.is_finite()) {
            out.note = Some("needs two or more finite values".into());
            return out;
        }
        let h: Vec<f64> = levels[n - 3.min(n)..n].iter().map(|&m| 1.0 / m as f64).collect();
        let q = &values[n - h.len()..n];
        let order = if h.len() == 3 {
            match observed_order(&h, q) {
                Ok(p) => {
                    out.observed = true;
                    p
                }
                Err(why) => {
                    out.note = Some(why);
                    return out;
                }
            }
        } else if let Some(p) = assumed {
            p
        } else {
            out.note = Some("two levels observe no order".into());
            return out;
        };
        let (h2, h3) = (h[h.len() - 2], h[h.len() - 1]);
        let (q2, q3) = (q[q.len() - 2], q[q.len() - 1]);
        let star = q3 - (q2 - q3) * h3.powf(order) / (h2.powf(order) - h3.powf(order));
        out.order = Some(order);
        out.extrapolated = Some(star);
        out.errors = values.iter().map(|v| Some(v - star)).collect();
        out
    }
}

/// The order `p` with `(q1 - q2) / (q2 - q3) = (h1^p - h2^p) / (h2^p - h3^p)`.
fn observed_order(h: &[f64], q: &[f64]) -> Result<f64, String> {
    let (d12, d23) = (q[0] - q[1], q[1] - q[2]);
    if d23 == 0.0 || d12 == 0.0 {
        return Err("two levels agree exactly: no order is observed".into());
    }
    let r = d12 / d23;
    if r <= 0.0 {
        return Err(format!(
            "the differences change sign ({:.3e}, then {:.3e}): the levels are not in the \
             asymptotic range",
            d12, d23
        ));
    }
    let f = |p: f64| (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p)) - r;
    let (mut lo, mut hi) = ORDERS;
    if f(lo) * f(hi) > 0.0 {
        return Err(format!(
            "the ratio of differences {r:.3} gives an order outside {lo} to {hi}: the levels \
             are not in the asymptotic range"
        ));
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Q(m) = 2 + 3 / m^p` at the levels given.
    fn exact(levels: &[usize], p: f64) -> Vec<f64> {
        levels.iter().map(|&m| 2.0 + 3.0 * (m as f64).powf(-p)).collect()
    }

    #[test]
    fn halving_meshes_recover_the_order_and_the_limit() {
        for p in [0.5, 1.0, 2.0, 3.3] {
            let r = Richardson::new(&[1, 2, 4], &exact(&[1, 2, 4], p), None);
            assert!(r.observed);
            assert!((r.order.unwrap() - p).abs() < 1e-9, "{r:?}");
            assert!((r.extrapolated.unwrap() - 2.0).abs() < 1e-9);
            assert!((r.errors[0].unwrap() - 3.0).abs() < 1e-9);
        }
    }

    #[test]
    fn uneven_levels_recover_the_order() {
        let r = Richardson::new(&[1, 2, 3], &exact(&[1, 2, 3], 1.7), None);
        assert!((r.order.unwrap() - 1.7).abs() < 1e-9, "{r:?}");
        assert!((r.errors[2].unwrap() - 3.0 * 3f64.powf(-1.7)).abs() < 1e-9);
    }

    #[test]
    fn differences_of_opposite_sign_claim_no_error() {
        // the corner's step at m = 1, 2, 3 (0.3225, 0.7164, 0.4774 mm): the spike at m = 2
        let r = Richardson::new(&[1, 2, 3], &[0.3225, 0.7164, 0.4774], None);
        assert_eq!((r.order, r.extrapolated), (None, None));
        assert!(r.note.unwrap().contains("change sign"));
        assert!(r.errors.iter().all(Option::is_none));
    }

    #[test]
    fn two_levels_extrapolate_only_with_an_assumed_order() {
        let q = exact(&[2, 4], 1.0);
        let none = Richardson::new(&[2, 4], &q, None);
        assert_eq!(none.extrapolated, None);
        let r = Richardson::new(&[2, 4], &q, Some(1.0));
        assert!(!r.observed);
        assert!((r.extrapolated.unwrap() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn a_non_finite_value_is_refused() {
        let r = Richardson::new(&[1, 2, 4], &[1.0, f64::NAN, 2.0], None);
        assert!(r.note.is_some() && r.order.is_none());
    }
}
