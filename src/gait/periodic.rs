//! The periodic orbit of a walk. A stick-slip walk is a map from one relaxed state to the
//! next; its steady gait is the map's periodic orbit, and the step a design is judged by is
//! the mean over one period (docs/theory.md, "Limit cycles"). Optimized designs can settle
//! into period 2 (steps that alternate), so the last cycle alone is not the step.
//!
//! With `s_0` the loaded state and `s_k` the relaxed state after cycle `k`, the gait is
//! periodic with period `p` at cycle `k` when
//!
//! ```text
//! min_(R, t) max_n |s_k[n] - (R s_(k-p)[n] + t)| <= tol * max(mean L1, FLOOR * size)
//! ```
//!
//! over planar rigid motions (a rotation `R` about the vertical and a horizontal
//! translation `t`, the motion the period itself makes: the weave steps and turns), with
//! `mean L1` the period's mean foot-centre translation and `size` the model's diagonal. The
//! smallest such `p` is the period; the transient is the number of cycles before the first
//! state from which the orbit repeats.

use super::motion::PlanarMotion;
use nalgebra::{Matrix2, Vector2};
use serde::Serialize;

/// Fraction of the model size below which a period's translation is compared in absolute
/// terms (a gait that barely moves: the stuck cube steps about 1 um).
pub const FLOOR: f64 = 1e-4;

/// How a walk looks for its periodic orbit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PeriodSearch {
    /// Longest period sought (default 4).
    pub max_period: usize,
    /// Largest mismatch of the repeated state, relative to the period's translation
    /// (default 1e-3; the mean step is then known to about this fraction).
    pub tolerance: f64,
}

impl Default for PeriodSearch {
    fn default() -> Self {
        Self { max_period: 4, tolerance: 1e-3 }
    }
}

/// The periodic orbit a walk settled into.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Orbit {
    /// Cycles in one period.
    pub period: usize,
    /// Cycles walked before the orbit starts.
    pub transient: usize,
    /// Means over the last period walked: step, L1, theta1 and theta2.
    pub mean: PlanarMotion,
    /// The repeated state's mismatch relative to the period's translation scale
    /// (at most [`PeriodSearch::tolerance`]).
    pub mismatch: f64,
}

impl Orbit {
    /// Indices (0-based) of the cycles of the last period of a walk of `walked` cycles.
    pub fn last_period(&self, walked: usize) -> std::ops::Range<usize> {
        walked.saturating_sub(self.period)..walked
    }
}

/// Largest node distance between `b` and `a` moved by the planar rigid motion (rotation
/// about `z`, translation in `x, y`) that best fits it in least squares (the 2D Procrustes
/// fit: `phi = atan2(sum a' x b', sum a' . b')` of the centred `x, y`).
pub fn planar_mismatch(a: &[f64], b: &[f64]) -> f64 {
    let n = (a.len() / 3).max(1) as f64;
    let xy = |x: &[f64], i: usize| Vector2::new(x[3 * i], x[3 * i + 1]);
    let nodes = a.len() / 3;
    let (ca, cb) = (0..nodes).fold((Vector2::zeros(), Vector2::zeros()), |(sa, sb), i| {
        (sa + xy(a, i) / n, sb + xy(b, i) / n)
    });
    let (mut cross, mut dot) = (0.0, 0.0);
    for i in 0..nodes {
        let (p, q) = (xy(a, i) - ca, xy(b, i) - cb);
        cross += p.x * q.y - p.y * q.x;
        dot += p.dot(&q);
    }
    let phi = cross.atan2(dot);
    let r = Matrix2::new(phi.cos(), -phi.sin(), phi.sin(), phi.cos());
    (0..nodes)
        .map(|i| {
            let d = r * (xy(a, i) - ca) + cb - xy(b, i);
            (d.norm_squared() + (a[3 * i + 2] - b[3 * i + 2]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
}

/// Means of the motions `cycles`.
pub fn mean_motion(cycles: &[PlanarMotion]) -> PlanarMotion {
    let n = cycles.len().max(1) as f64;
    let sum = |f: fn(&PlanarMotion) -> f64| cycles.iter().map(f).sum::<f64>() / n;
    PlanarMotion {
        step: sum(|m| m.step),
        l1: sum(|m| m.l1),
        theta1: sum(|m| m.theta1),
        theta2: sum(|m| m.theta2),
    }
}

impl PeriodSearch {
    /// The orbit of the states `states` (`s_0` loaded, `s_k` after cycle `k`) with the
    /// cycles' motions `motions` (`motions[k - 1]` from `s_(k-1)` to `s_k`), if the last
    /// state repeats one of the `max_period` before it; `size` is the model size, m.
    pub fn orbit(&self, states: &[&[f64]], motions: &[PlanarMotion], size: f64) -> Option<Orbit> {
        let k = motions.len();
        (1..=self.max_period.min(k)).find_map(|p| {
            let mean = mean_motion(&motions[k - p..]);
            let scale = mean.l1.max(FLOOR * size);
            let relative = |j: usize| planar_mismatch(states[j], states[j + p]) / scale;
            let mismatch = relative(k - p);
            if !(mismatch <= self.tolerance) {
                return None;
            }
            let transient = (0..k - p).rev().find(|&j| !(relative(j) <= self.tolerance));
            Some(Orbit { period: p, transient: transient.map_or(0, |j| j + 1), mean, mismatch })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motion(step: f64) -> PlanarMotion {
        PlanarMotion { step, l1: step.abs(), theta1: 0.0, theta2: 0.0 }
    }

    /// Three nodes of a triangle turned by `phi` about the vertical and moved by `(dx, dy)`,
    /// its apex raised by `dz`.
    fn triangle(phi: f64, dx: f64, dy: f64, dz: f64) -> Vec<f64> {
        let base = [[0.0, 0.0, 0.0], [0.05, 0.0, 0.0], [0.02, 0.04, 0.03]];
        let (c, s) = (phi.cos(), phi.sin());
        base.iter()
            .enumerate()
            .flat_map(|(i, p)| {
                let z = p[2] + if i == 2 { dz } else { 0.0 };
                [c * p[0] - s * p[1] + dx, s * p[0] + c * p[1] + dy, z]
            })
            .collect()
    }

    #[test]
    fn a_rigid_planar_motion_has_no_mismatch_and_a_lift_is_measured() {
        let a = triangle(0.0, 0.0, 0.0, 0.0);
        assert!(planar_mismatch(&a, &triangle(0.7, 0.01, -0.02, 0.0)) < 1e-15);
        // the apex 1 mm up: the fit cannot remove it, the other nodes stay
        let m = planar_mismatch(&a, &triangle(0.3, 0.01, 0.0, 1e-3));
        assert!((m - 1e-3).abs() < 1e-15, "{m}");
    }

    /// A walk whose states alternate between two shapes after `transient` cycles, stepping
    /// 3 mm then 2 mm: the orbit has period 2, the mean is 2.5 mm.
    #[test]
    fn a_constructed_period_two_walk_is_found_with_its_transient_and_mean() {
        let shapes = [triangle(0.0, 0.0, 0.0, 0.0), triangle(0.0, 0.0, 0.0, 2e-3)];
        let steps = [8e-3, 3e-3, 2e-3, 3e-3, 2e-3];
        // s_0 and s_1 are transient shapes; from s_1 on the shapes alternate
        let mut states = vec![triangle(0.1, 0.0, 0.0, 5e-3), triangle(0.0, 0.0, 0.0, 0.0)];
        let mut x = 8e-3;
        for (k, s) in steps[1..].iter().enumerate() {
            x += s;
            let mut next = shapes[(k + 1) % 2].clone();
            next.iter_mut().step_by(3).for_each(|v| *v += x);
            states.push(next);
        }
        let refs: Vec<&[f64]> = states.iter().map(Vec::as_slice).collect();
        let motions: Vec<PlanarMotion> = steps.iter().map(|&s| motion(s)).collect();
        let search = PeriodSearch::default();
        // after three cycles s_3 repeats s_1: period 2, one transient cycle
        let o = search.orbit(&refs[..4], &motions[..3], 0.1).expect("periodic");
        assert_eq!((o.period, o.transient), (2, 1));
        assert!((o.mean.step - 2.5e-3).abs() < 1e-15, "{:?}", o.mean);
        // after two cycles nothing repeats yet
        assert_eq!(search.orbit(&refs[..3], &motions[..2], 0.1), None);
        // after five cycles the same orbit, read over its last period (3 then 2 mm)
        let o = search.orbit(&refs, &motions, 0.1).expect("periodic");
        assert_eq!((o.period, o.transient), (2, 1));
        assert!((o.mean.step - 2.5e-3).abs() < 1e-15);
        // a period-1 search does not find it
        let one = PeriodSearch { max_period: 1, ..search };
        assert_eq!(one.orbit(&refs, &motions, 0.1), None);
    }

    #[test]
    fn a_period_one_walk_has_period_one_not_two() {
        let s: Vec<Vec<f64>> = (0..4).map(|k| triangle(0.0, 1e-3 * k as f64, 0.0, 0.0)).collect();
        let refs: Vec<&[f64]> = s.iter().map(Vec::as_slice).collect();
        let o = PeriodSearch::default().orbit(&refs, &[motion(1e-3); 3], 0.1).unwrap();
        assert_eq!((o.period, o.transient), (1, 0));
    }

    #[test]
    fn a_mismatch_just_above_the_tolerance_is_not_periodic() {
        // a 1 mm step; the repeated shape's apex off by 1.5e-3 of it, then by 0.5e-3
        let a = triangle(0.0, 0.0, 0.0, 0.0);
        let motions = [motion(1e-3)];
        let off = |dz: f64| triangle(0.0, 1e-3, 0.0, dz);
        let search = PeriodSearch::default();
        let (b, c) = (off(1.5e-6), off(0.5e-6));
        assert_eq!(search.orbit(&[&a, &b], &motions, 0.1), None);
        let o = search.orbit(&[&a, &c], &motions, 0.1).unwrap();
        assert!((o.mismatch - 0.5e-3).abs() < 1e-9, "{}", o.mismatch);
    }
}
