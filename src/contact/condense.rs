//! Static condensation of a step program onto the DOFs its constraints touch.
//!
//! The conic step minimizes `1/2 d^T K d + r^T d` plus terms of the contact DOFs `c` only
//! (the gaps and slips of the pairs in the program, the tray's nodes). Splitting the free
//! DOFs into `c` and the rest `f`, the minimum over `d_f` for given `d_c` is
//!
//! ```text
//! d_f = -K_ff^{-1} (r_f + K_fc d_c),   leaving   1/2 d_c^T S d_c + g^T d_c,
//! S = K_cc - K_cf K_ff^{-1} K_fc,      g = r_c - K_cf K_ff^{-1} r_f
//! ```
//!
//! (the Schur complement; e.g. Wriggers 2006, *Computational Contact Mechanics*, 2nd ed.,
//! sec. 6.5, "static condensation"), a program in `|c|` unknowns with a dense `S` that
//! Clarabel solves in a fraction of the time of the full one (whose KKT factorization with
//! the whole tangent is what a refined weave spends its time on). The step and the
//! multipliers are those of the full program: the substitution is exact. `K_ff` is
//! factorized on the tangent's own pattern with the `c` rows and columns replaced by the
//! identity (it is `K` with the contact DOFs clamped: better conditioned than `K`, whose
//! rigid motions only the contacts hold).

use crate::model::Assembler;
use crate::solve::linear::{Factorization, TangentSolver};
use nalgebra::DMatrix;

/// The condensed quadratic model of one step.
pub(super) struct Condensed {
    /// `S` (dense, symmetric), N/m.
    pub s: DMatrix<f64>,
    /// `g`, N.
    pub g: Vec<f64>,
    /// Largest diagonal entry of `K + tau I` (the full tangent's), N/m.
    pub max_diagonal: f64,
    /// `K_ff^{-1} r_f` (zero on `c`), m.
    w: Vec<f64>,
    /// `K_ff^{-1} K_fc e_a` for every contact DOF `a` (zero on `c`), m/m.
    y: Vec<Vec<f64>>,
}

/// Workspace of the condensation for one tangent pattern.
pub(super) struct Condenser {
    lin: TangentSolver,
    values: Vec<f64>,
    /// Position in the contact DOFs of every free DOF.
    index: Vec<Option<usize>>,
    /// The contact DOFs of the last condensation (free indices, ascending).
    dofs: Vec<usize>,
}

impl Condenser {
    /// A workspace for the assembler's pattern (its symbolic factorization).
    pub fn new(asm: &Assembler) -> Result<Self, String> {
        Ok(Self {
            lin: TangentSolver::new(asm).map_err(|e| e.to_string())?,
            values: asm.new_values(),
            index: vec![None; asm.dofs().free_count()],
            dofs: Vec::new(),
        })
    }

    /// The contact DOFs.
    pub fn dofs(&self) -> &[usize] {
        &self.dofs
    }

    /// Condenses `K + shift I` (assembler `values`) and the free gradient `r` onto the
    /// contact DOFs `dofs` (free indices, ascending).
    pub fn condense(
        &mut self,
        asm: &Assembler,
        values: &[f64],
        shift: f64,
        r: &[f64],
        dofs: &[usize],
    ) -> Result<Condensed, String> {
        if self.dofs != dofs {
            self.dofs.iter().for_each(|&d| self.index[d] = None);
            self.dofs = dofs.to_vec();
            dofs.iter().enumerate().for_each(|(a, &d)| self.index[d] = Some(a));
        }
        let nc = self.dofs.len();
        let sym = asm.symbolic();
        let (cp, ri) = (sym.col_ptr(), sym.row_idx());
        // K_fc columns (sparse), K_cc, and K with the contact rows and columns clamped
        let mut kfc: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nc];
        let mut s = DMatrix::zeros(nc, nc);
        self.values.copy_from_slice(values);
        for col in 0..cp.len() - 1 {
            for k in cp[col]..cp[col + 1] {
                let row = ri[k];
                match (self.index[row], self.index[col]) {
                    (None, None) => continue,
                    (Some(a), Some(b)) => s[(a, b)] = values[k],
                    (None, Some(b)) => kfc[b].push((row, values[k])),
                    (Some(_), None) => {}
                }
                self.values[k] = if row == col { 1.0 } else { 0.0 };
            }
        }
        match self.lin.factorize(asm, &self.values, shift).map_err(|e| e.to_string())? {
            Factorization::PositiveDefinite => {}
            Factorization::NotPositiveDefinite { .. } => {
                return Err("the clamped tangent of the condensation is not positive".into())
            }
        }
        let nf = r.len();
        let mut y = Vec::with_capacity(nc);
        for col in &kfc {
            let mut v = vec![0.0; nf];
            col.iter().for_each(|&(i, k)| v[i] = k);
            self.lin.solve_in_place(&mut v);
            y.push(v);
        }
        let mut w: Vec<f64> = r.to_vec();
        self.dofs.iter().for_each(|&d| w[d] = 0.0);
        self.lin.solve_in_place(&mut w);
        for a in 0..nc {
            s[(a, a)] += shift;
            for b in 0..nc {
                s[(a, b)] -= kfc[a].iter().map(|&(i, k)| k * y[b][i]).sum::<f64>();
            }
        }
        let s = (&s + s.transpose()) * 0.5;
        let g = (0..nc)
            .map(|a| r[self.dofs[a]] - kfc[a].iter().map(|&(i, k)| k * w[i]).sum::<f64>())
            .collect();
        let max_diagonal =
            asm.diagonal_slots().iter().map(|&k| values[k] + shift).fold(0.0, f64::max);
        Ok(Condensed { s, g, max_diagonal, w, y })
    }

    /// The full free-DOF step of the contact DOFs' step `dc`.
    pub fn expand(&self, c: &Condensed, dc: &[f64]) -> Vec<f64> {
        let mut d: Vec<f64> = c.w.iter().map(|v| -v).collect();
        for (ya, u) in c.y.iter().zip(dc) {
            d.iter_mut().zip(ya).for_each(|(di, yi)| *di -= yi * u);
        }
        for (&k, u) in self.dofs.iter().zip(dc) {
            d[k] = *u;
        }
        d
    }
}
