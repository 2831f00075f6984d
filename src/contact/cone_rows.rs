//! The rows of one pair's tangential part in the step program ([`super::program`]): the
//! stuck rows or the friction cone, for a node on an obstacle and for a node under the
//! rigid tray (whose slip rows also carry the tray's in-plane unknowns,
//! [`super::tray_friction`]).

use super::pairs::{Mode, Pair};
use nalgebra::Vector3;

/// Rows and variables of one pair's tangential part.
#[derive(Debug, Clone, Copy)]
pub(super) enum Tangential {
    None,
    Stuck { rows: [usize; 2] },
    Friction { var: usize, eq: usize, soc: usize },
}

/// The rows of A under construction, with the next free row of each cone and the next
/// friction variable.
pub(super) struct Rows {
    pub ri: Vec<usize>,
    pub cj: Vec<usize>,
    pub v: Vec<f64>,
    /// Entries in the friction variables (columns from `nf_all`, renumbered when condensed).
    pub scalars: Vec<(usize, usize, f64)>,
    pub zero_row: usize,
    pub nonneg_row: usize,
    pub soc_row: usize,
    pub var: usize,
    /// Entries in the tray's in-plane unknowns `(row, pose component, coefficient)`.
    pub tray_entries: Vec<(usize, usize, f64)>,
}

/// The extra entries of a slip row `w . d`: `(pose component, coefficient)` of the tray's
/// in-plane unknowns (none for a pair on an obstacle).
pub(super) type Columns<'c> = dyn Fn(&Vector3<f64>) -> Vec<(usize, f64)> + 'c;

impl Rows {
    /// The row `w . d_node` on the pair's free DOFs, plus its `columns(w)`.
    pub fn push_vec(&mut self, row: usize, p: &Pair, w: Vector3<f64>, columns: &Columns) {
        for (c, f) in p.free.iter().enumerate() {
            if let Some(col) = *f {
                if w[c] != 0.0 {
                    self.ri.push(row);
                    self.cj.push(col);
                    self.v.push(w[c]);
                }
            }
        }
        self.tray_entries.extend(columns(&w).into_iter().map(|(j, c)| (row, j, c)));
    }

    /// The tangential rows of a pair in `mode` (its slip rows with their `columns`).
    pub fn tangential(&mut self, p: &Pair, mode: Mode, columns: &Columns) -> Tangential {
        let [e1, e2] = p.basis;
        match mode {
            Mode::Frictionless => Tangential::None,
            Mode::Stuck => {
                let z = self.zero_row;
                self.push_vec(z, p, e1, columns);
                self.push_vec(z + 1, p, e2, columns);
                self.zero_row += 2;
                Tangential::Stuck { rows: [z, z + 1] }
            }
            Mode::Friction => {
                let [mf, mb, ml] = p.mu.unwrap_or([0.0; 3]);
                let (var, zero_row, nonneg_row, soc_row) =
                    (self.var, self.zero_row, self.nonneg_row, self.soc_row);
                let (t, pp, qq) = (var, var + 1, var + 2);
                // e_f . d - p + q = -e_f . (x - x_ref)
                self.push_vec(zero_row, p, e1, columns);
                self.scalars.extend([(zero_row, pp, -1.0), (zero_row, qq, 1.0)]);
                // p >= 0, q >= 0
                self.scalars.extend([(nonneg_row, pp, -1.0), (nonneg_row + 1, qq, -1.0)]);
                // (t, mu_f p, mu_b q, mu_l e_l . slip) in SOC(4)
                self.scalars.extend([
                    (soc_row, t, -1.0),
                    (soc_row + 1, pp, -mf),
                    (soc_row + 2, qq, -mb),
                ]);
                self.push_vec(soc_row + 3, p, -ml * e2, columns);
                self.zero_row += 1;
                self.nonneg_row += 2;
                self.soc_row += 4;
                self.var += 3;
                Tangential::Friction { var, eq: zero_row, soc: soc_row }
            }
        }
    }
}

/// The right-hand sides and the cost of a pair's tangential rows for the motion `u` of its
/// node since the slip reference (relative to the tray for a tray pair), with the scales
/// `(F, L)`.
pub(super) fn slip_data(
    p: &Pair,
    t: Tangential,
    u: &Vector3<f64>,
    lagged: f64,
    (f, l): (f64, f64),
    (b, q): (&mut [f64], &mut [f64]),
) {
    let [e1, e2] = p.basis;
    match t {
        Tangential::None => {}
        Tangential::Stuck { rows } => {
            b[rows[0]] = -e1.dot(u) / l;
            b[rows[1]] = -e2.dot(u) / l;
        }
        Tangential::Friction { var, eq, soc } => {
            let ml = p.mu.map_or(0.0, |m| m[2]);
            b[eq] = -e1.dot(u) / l;
            b[soc + 3] = ml * e2.dot(u) / l;
            q[var] = lagged / f;
        }
    }
}

/// The friction force on a pair's node from the duals `y` of its tangential rows, N.
pub(super) fn friction_force(p: &Pair, t: Tangential, y: &[f64], f: f64) -> Vector3<f64> {
    let [e1, e2] = p.basis;
    match t {
        Tangential::None => Vector3::zeros(),
        Tangential::Stuck { rows } => -(e1 * y[rows[0]] + e2 * y[rows[1]]) * f,
        Tangential::Friction { eq, soc, .. } => {
            let ml = p.mu.map_or(0.0, |m| m[2]);
            (-e1 * y[eq] + e2 * (ml * y[soc + 3])) * f
        }
    }
}
