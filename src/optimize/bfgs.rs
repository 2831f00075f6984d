//! Damped BFGS approximation of the Lagrangian Hessian (always positive definite).
//!
//! Powell's damping, Nocedal & Wright, *Numerical Optimization*, 2nd ed., Procedure 18.2:
//! with `s = x+ - x`, `y = grad L(x+, lambda+) - grad L(x, lambda+)`,
//!
//! ```text
//! theta = 1                                   if s'y >= 0.2 s'Bs
//!       = 0.8 s'Bs / (s'Bs - s'y)             otherwise
//! r     = theta y + (1 - theta) B s
//! B+    = B - (B s s' B)/(s'Bs) + (r r')/(s'r)
//! ```
//!
//! which guarantees `s'r >= 0.2 s'Bs > 0`, so `B+` stays positive definite. Before the first
//! update `B` is rescaled to `(y'y / s'y) I` when `s'y > 0` (N&W eq. 6.20).

/// A dense symmetric positive definite matrix updated by damped BFGS.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DampedBfgs {
    n: usize,
    /// Row-major `n x n`.
    b: Vec<f64>,
    updated: bool,
}

impl DampedBfgs {
    /// `B_0 = b0 I`.
    pub fn new(n: usize, b0: f64) -> Self {
        let mut b = vec![0.0; n * n];
        (0..n).for_each(|i| b[i * n + i] = b0);
        Self { n, b, updated: false }
    }

    /// The matrix, row-major.
    pub fn matrix(&self) -> &[f64] {
        &self.b
    }

    fn times(&self, s: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|i| self.b[i * self.n..(i + 1) * self.n].iter().zip(s).map(|(a, b)| a * b).sum())
            .collect()
    }

    /// Applies the damped update for step `s` and gradient change `y`; skips it (returns
    /// `false`) when `s'Bs` is not positive or the result would not be finite.
    pub fn update(&mut self, s: &[f64], y: &[f64]) -> bool {
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let sy = dot(s, y);
        if !self.updated && sy > 0.0 {
            let scale = dot(y, y) / sy;
            if scale.is_finite() && scale > 0.0 {
                *self = Self::new(self.n, scale);
            }
        }
        let bs = self.times(s);
        let sbs = dot(s, &bs);
        if !(sbs > 0.0) || !sbs.is_finite() {
            return false;
        }
        let theta = if sy >= 0.2 * sbs { 1.0 } else { 0.8 * sbs / (sbs - sy) };
        let r: Vec<f64> =
            y.iter().zip(&bs).map(|(yi, bi)| theta * yi + (1.0 - theta) * bi).collect();
        let sr = dot(s, &r);
        if !(sr > 0.0) || !sr.is_finite() {
            return false;
        }
        let n = self.n;
        let mut next = self.b.clone();
        for i in 0..n {
            for j in 0..n {
                next[i * n + j] += r[i] * r[j] / sr - bs[i] * bs[j] / sbs;
            }
        }
        // keep it exactly symmetric
        for i in 0..n {
            for j in 0..i {
                let v = 0.5 * (next[i * n + j] + next[j * n + i]);
                next[i * n + j] = v;
                next[j * n + i] = v;
            }
        }
        if next.iter().any(|v| !v.is_finite()) {
            return false;
        }
        self.b = next;
        self.updated = true;
        true
    }
}
