//! The conic program of one Newton step with contact and friction, solved by Clarabel.
//!
//! At the iterate `x` (gradient `r`, positive-definite tangent `K`, possibly modified or
//! shifted), the step `d` on the free DOFs solves
//!
//! ```text
//! min_d  1/2 d^T K d + r^T d + sum_j N_j D_j(s_j + T_j d_j)
//! s.t.   g_j + n_j . d_j >= 0                     (every pair j: node on a plane)
//!        T_j (x_j + d_j - x_ref_j) = 0            (pairs in the stuck phase)
//! ```
//!
//! with `s_j = T_j (x_j - x_ref_j)` the tangential slip since the start of the load increment
//! and `D_j` the dissipation of [`super::FrictionLaw`]. The gaps are exact (planes are linear
//! in `x`), so the linearized gaps are the true ones. `D_j` is written as a second-order
//! cone with the forward slip split into its positive and negative parts
//! (`e_f . slip = p - q`, `p, q >= 0`; at the optimum one of them is zero):
//!
//! ```text
//! min  ... + N_j t_j    s.t.  (t_j, mu_f p_j, mu_b q_j, mu_l e_l . slip_j) in SOC(4)
//! ```
//!
//! Clarabel's standard form is `min 1/2 z^T P z + c^T z`, `A z + s = b`, `s in K`; its dual
//! variables are the contact forces: the normal reaction `N_j = F y_gap >= 0` and the
//! friction force `f_t = F (-e_f y_eq + mu_l e_l y_lat)`, which lies in the set of admissible
//! forces by dual-cone membership (for a stuck pair `f_t = -F (e_f y_1 + e_l y_2)`). The data
//! are scaled by the model size `L` (unknowns `d / L`) and the force scale `F` (objective
//! `/ (F L)`) so Clarabel's tolerances are relative. P is the upper triangle of `K L / F`.
//! (Goulart & Chen 2024, *Clarabel: An interior-point solver for conic programs with
//! quadratic objectives*, arXiv:2405.12762.)

use super::condense::{Condensed, Condenser};
use super::cone_rows::{friction_force, slip_data, Rows, Tangential};
use super::pairs::{Mode, Pair};
use super::tray::{is_length, Pose, TrayData};
use crate::model::{node_position, Assembler};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::Vector3;

/// A conic step that failed.
#[derive(Debug, Clone)]
pub(super) enum StepError {
    Infeasible(String),
    Unbounded,
    Other(String),
}

/// The data of one step besides the tangent.
pub(super) struct StepInput<'a> {
    /// Tangent values on the assembler's pattern, and the diagonal shift to add.
    pub values: &'a [f64],
    pub shift: f64,
    /// Full gradient of `Pi`.
    pub grad: &'a [f64],
    pub x: &'a [f64],
    pub x_ref: &'a [f64],
    /// Gaps of the pairs at `x`.
    pub gaps: &'a [f64],
    /// Lagged normal forces per pair (used by pairs in friction mode), then per tray pair.
    pub lagged: &'a [f64],
    pub force_scale: f64,
    pub length_scale: f64,
    pub tolerance: f64,
    pub max_iterations: u32,
    /// The rigid tray, its pose and the ramp parameter (its loads), if any.
    pub tray: Option<(&'a TrayData, Pose, f64)>,
    /// The tray's pose at the start of the load increment (its pairs' slip reference).
    pub tray_ref: Pose,
    /// The condensed model of the step, when the program is condensed.
    pub condensed: Option<(&'a Condenser, &'a Condensed)>,
}

/// The solution of one step.
pub(super) struct StepOutput {
    /// Step on the free DOFs, m.
    pub d: Vec<f64>,
    /// Normal reaction per pair, N.
    pub normal: Vec<f64>,
    /// Friction force per pair (on the node), N.
    pub tangential: Vec<Vector3<f64>>,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Tray step `dt` and the tray nodes' normal forces (empty without a tray).
    pub tray_step: Pose,
    pub tray_normal: Vec<f64>,
    /// Friction forces of the tray on its nodes (empty without tray friction), N.
    pub tray_tangential: Vec<Vector3<f64>>,
}

/// The pattern of the program for fixed pairs and modes; values are filled per step.
pub(super) struct Program {
    nf: usize,
    /// Full DOF index of every free DOF.
    free: Vec<usize>,
    nvar: usize,
    /// Tray variables (none; `h`; `h` and tilts; then, with friction, the in-plane motion):
    /// the pose component of each, and the tray rows.
    tray_index: Vec<usize>,
    tray_row: usize,
    tray_nodes: usize,
    /// Triplets of A without the tray rows.
    triplets: (Vec<usize>, Vec<usize>, Vec<f64>),
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    /// For each stored entry of P, its slot in the assembler's value array.
    p_src: Vec<usize>,
    /// Positions in P's value array of the diagonal of the free-DOF block.
    p_diag: Vec<usize>,
    cones: Vec<SupportedConeT<f64>>,
    /// Gap row of every pair (`None`: left out of the program, see [`Self::new`]).
    gap_rows: Vec<Option<usize>>,
    tangential: Vec<Tangential>,
    /// Tangential part of every tray pair, and the tray's in-plane entries of its slip rows
    /// `(row, pose component, coefficient before scaling)`.
    tray_tangential: Vec<Tangential>,
    tray_entries: Vec<(usize, usize, f64)>,
    m: usize,
    /// The contact DOFs (free indices) when the program is condensed onto them
    /// ([`super::condense`]); the step's first `nf` variables are then theirs.
    condensed: Option<Vec<usize>>,
}

/// A pair farther than this from its obstacle (relative to the model size `L`) at the start
/// of a Newton solve is left out of the step programs while it is frictionless: a step that
/// would make it penetrate brings it in and is solved again ([`Program::missed`]), so the
/// steps are those of the program with every pair.
pub(super) const CANDIDATE_DISTANCE: f64 = 1e-2;

/// The program is condensed onto its contact DOFs when they are at most this fraction of
/// the free DOFs (the dense Schur complement then costs less than the sparse KKT system).
const CONDENSE_FRACTION: f64 = 0.25;

impl Program {
    /// The pattern for the `included` `pairs` in the given `modes` on the assembler's free
    /// DOFs, with the rigid `tray`'s variables and rows if any (its pairs' modes follow the
    /// pairs' in `modes`); with `condense`, condensed onto the contact DOFs when they are few.
    pub fn new(
        asm: &Assembler,
        pairs: &[Pair],
        modes: &[Mode],
        tray: Option<&TrayData>,
        included: &[bool],
        condense: bool,
    ) -> Self {
        let nf_all = asm.dofs().free_count();
        let on = |j: usize| included[j];
        let np = pairs.len();
        let tray_pairs = tray.map_or(&[][..], |t| &t.pairs[..]);
        let count = |m: Mode| {
            (0..np).filter(|&j| on(j) && modes[j] == m).count()
                + (0..tray_pairs.len()).filter(|&k| modes[np + k] == m).count()
        };
        let (friction, stuck) = (count(Mode::Friction), count(Mode::Stuck));
        let n_in = (0..np).filter(|&j| on(j)).count();
        let mut tray_index: Vec<usize> = match tray {
            None => vec![],
            Some(t) if t.tray.tilts => vec![0, 1, 2],
            Some(_) => vec![0],
        };
        if !tray_pairs.is_empty() {
            tray_index.extend([3, 4, 5]);
        }
        let tray_vars = tray_index.len();
        let tray_nodes = tray.map_or(0, |t| t.tray.nodes.len());
        let (n_zero, n_nonneg) = (friction + 2 * stuck, n_in + 2 * friction + tray_nodes);
        let m = n_zero + n_nonneg + 4 * friction;
        let tray_row = n_zero + n_nonneg - tray_nodes;
        // friction variables are numbered after the tray's, from `nf_all` (renumbered below
        // when condensed)
        let mut rows = Rows {
            ri: Vec::new(),
            cj: Vec::new(),
            v: Vec::new(),
            scalars: Vec::new(),
            zero_row: 0,
            nonneg_row: n_zero,
            soc_row: n_zero + n_nonneg,
            var: nf_all + tray_vars,
            tray_entries: Vec::new(),
        };
        let mut gap_rows = Vec::with_capacity(np);
        let mut tangential = Vec::with_capacity(np);
        let no_columns = |_: &Vector3<f64>| Vec::new();
        for (j, (p, mode)) in pairs.iter().zip(modes).enumerate() {
            if !on(j) {
                gap_rows.push(None);
                tangential.push(Tangential::None);
                continue;
            }
            gap_rows.push(Some(rows.nonneg_row));
            rows.push_vec(rows.nonneg_row, p, -p.normal, &no_columns);
            rows.nonneg_row += 1;
            tangential.push(rows.tangential(p, *mode, &no_columns));
        }
        // the tray pairs: the same rows, each slip row with the tray's in-plane columns
        let mut tray_tangential = Vec::with_capacity(tray_pairs.len());
        if let Some(t) = tray {
            for (k, p) in tray_pairs.iter().enumerate() {
                let columns = |e: &Vector3<f64>| t.slip_columns(p.node, e).to_vec();
                tray_tangential.push(rows.tangential(p, modes[np + k], &columns));
            }
        }
        let Rows { mut ri, mut cj, mut v, scalars, tray_entries, .. } = rows;
        // the contact DOFs: every free DOF a row touches (the tray's rows: its nodes' normal
        // components)
        let mut touched = vec![false; nf_all];
        cj.iter().for_each(|&c| touched[c] = true);
        if let Some(t) = tray {
            let gx = TrayData::node_gradient(&[0.0; 6]);
            let fi = |d: usize| asm.dofs().free_index(d);
            for &i in &t.tray.nodes {
                for (c, w) in gx.iter().enumerate() {
                    if let (Some(k), true) = (fi(3 * i + c), *w != 0.0) {
                        touched[k] = true;
                    }
                }
            }
        }
        let contact: Vec<usize> = (0..nf_all).filter(|&k| touched[k]).collect();
        let small = contact.len() as f64 <= CONDENSE_FRACTION * nf_all as f64;
        let condensed = (condense && small).then_some(contact);
        let nf = condensed.as_ref().map_or(nf_all, |c| c.len());
        if let Some(c) = &condensed {
            let mut at = vec![usize::MAX; nf_all];
            c.iter().enumerate().for_each(|(a, &k)| at[k] = a);
            cj.iter_mut().for_each(|k| *k = at[*k]);
        }
        let shift_var = |c: usize| if c >= nf_all { c - nf_all + nf } else { c };
        for (r, c, w) in scalars {
            if w != 0.0 {
                ri.push(r);
                cj.push(shift_var(c));
                v.push(w);
            }
        }
        let shift = |ts: Vec<Tangential>| -> Vec<Tangential> {
            ts.into_iter()
                .map(|t| match t {
                    Tangential::Friction { var, eq, soc } => {
                        Tangential::Friction { var: shift_var(var), eq, soc }
                    }
                    t => t,
                })
                .collect()
        };
        let (tangential, tray_tangential) = (shift(tangential), shift(tray_tangential));
        let nvar = nf + tray_vars + 3 * friction;
        // P: the upper triangle of the free-DOF block (dense `S` when condensed), then the
        // tray's columns (a proximal diagonal, set per step) and empty columns for t, p, q
        let (mut p_colptr, mut p_rowval, mut p_src, mut p_diag) =
            (vec![0], Vec::new(), Vec::new(), Vec::new());
        if condensed.is_some() {
            for c in 0..nf {
                for r in 0..=c {
                    p_rowval.push(r);
                    p_src.push(r * nf + c);
                }
                p_colptr.push(p_rowval.len());
            }
        } else {
            let s = asm.symbolic();
            for c in 0..nf {
                for k in s.col_ptr()[c]..s.col_ptr()[c + 1] {
                    let r = s.row_idx()[k];
                    if r <= c {
                        if r == c {
                            p_diag.push(p_rowval.len());
                        }
                        p_rowval.push(r);
                        p_src.push(k);
                    }
                }
                p_colptr.push(p_rowval.len());
            }
        }
        for j in 0..tray_vars {
            p_rowval.push(nf + j);
            p_src.push(usize::MAX);
            p_colptr.push(p_rowval.len());
        }
        p_colptr.resize(nvar + 1, p_rowval.len());
        let mut cones = Vec::new();
        if n_zero > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_zero));
        }
        if n_nonneg > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(n_nonneg));
        }
        cones.extend((0..friction).map(|_| SupportedConeT::SecondOrderConeT(4)));
        Self {
            nf,
            free: asm.dofs().free_dofs().to_vec(),
            nvar,
            tray_index,
            tray_row,
            tray_nodes,
            triplets: (ri, cj, v),
            p_colptr,
            p_rowval,
            p_src,
            p_diag,
            cones,
            gap_rows,
            tangential,
            tray_tangential,
            tray_entries,
            m,
            condensed,
        }
    }

    /// The contact DOFs the program is condensed onto, if it is.
    pub fn condensed_dofs(&self) -> Option<&[usize]> {
        self.condensed.as_deref()
    }

    /// The pairs left out of the program that the step `d` (free DOFs) makes penetrate
    /// (`g_j + n_j . d_j < 0`): they must be brought in and the step solved again.
    pub fn missed(&self, pairs: &[Pair], gaps: &[f64], d: &[f64]) -> Vec<usize> {
        let out = (0..pairs.len()).filter(|&j| self.gap_rows[j].is_none());
        out.filter(|&j| {
            let p = &pairs[j];
            let dn: f64 = (0..3).filter_map(|c| p.free[c].map(|k| p.normal[c] * d[k])).sum();
            gaps[j] + dn < 0.0
        })
        .collect()
    }

    /// Solves the step program at the data `inp`.
    pub fn solve(&self, pairs: &[Pair], inp: &StepInput) -> Result<StepOutput, StepError> {
        let (f, l) = (inp.force_scale, inp.length_scale);
        let cond = match (&self.condensed, inp.condensed) {
            (None, _) => None,
            (Some(_), Some(c)) => Some(c),
            (Some(_), None) => return Err(StepError::Other("no condensed model".into())),
        };
        let n = self.nf;
        if self.nvar == 0 {
            // nothing to constrain (no pair, no tray, no contact DOF): the Newton step
            let d = cond.map_or_else(Vec::new, |(cd, c)| cd.expand(c, &[]));
            return Ok(StepOutput {
                d,
                normal: vec![0.0; pairs.len()],
                tangential: vec![Vector3::zeros(); pairs.len()],
                iterations: 0,
                tray_step: [0.0; 6],
                tray_normal: Vec::new(),
                tray_tangential: Vec::new(),
            });
        }
        let mut pv: Vec<f64> = self
            .p_src
            .iter()
            .map(|&k| match (k, cond) {
                (usize::MAX, _) => 0.0,
                (k, Some((_, c))) => c.s[(k / n, k % n)] * l / f,
                (k, None) => inp.values[k] * l / f,
            })
            .collect();
        for &k in &self.p_diag {
            pv[k] += inp.shift * l / f;
        }
        // proximal term `rho/2 |dt|^2` on the tray's step (`rho = 1e-8 max P_ii`): the tray
        // has no stiffness, and this keeps the program strictly convex in its variables
        // without moving the fixed point (the term's gradient vanishes at dt = 0); a tray
        // that really tips still runs away to the slope limit
        let pmax = match cond {
            Some((_, c)) => c.max_diagonal * l / f,
            None => self.p_diag.iter().fold(0.0_f64, |m, &k| m.max(pv[k])),
        };
        let rho = 1e-8 * pmax;
        for (k, pv) in self.p_src.iter().zip(pv.iter_mut()) {
            if *k == usize::MAX {
                *pv = rho;
            }
        }
        let p =
            CscMatrix::new(self.nvar, self.nvar, self.p_colptr.clone(), self.p_rowval.clone(), pv);
        let mut q = vec![0.0; self.nvar];
        let mut b = vec![0.0; self.m];
        match cond {
            Some((_, c)) => q.iter_mut().zip(&c.g).for_each(|(qk, g)| *qk = g / f),
            None => q.iter_mut().zip(&self.free).for_each(|(qk, &dof)| *qk = inp.grad[dof] / f),
        }
        for (j, p) in pairs.iter().enumerate() {
            let Some(row) = self.gap_rows[j] else { continue };
            b[row] = inp.gaps[j] / l;
            let u = node_position(inp.x, p.node) - node_position(inp.x_ref, p.node);
            slip_data(p, self.tangential[j], &u, inp.lagged[j], (f, l), (&mut b, &mut q));
        }
        if let Some((tray, t, _)) = inp.tray {
            for (k, (p, tan)) in tray.pairs.iter().zip(&self.tray_tangential).enumerate() {
                let u = tray.relative_motion(k, inp.x, inp.x_ref, &t, &inp.tray_ref);
                let lagged = inp.lagged[pairs.len() + k];
                slip_data(p, *tan, &u, lagged, (f, l), (&mut b, &mut q));
            }
        }
        let (mut ri, mut cj, mut v) = self.triplets.clone();
        if let Some((tray, t, lambda)) = inp.tray {
            // g_i + dg/dx_i . d_i + dg/dt . dt >= 0 (linearized at the iterate)
            let gx = TrayData::node_gradient(&t);
            let dofs_free = |i: usize, c: usize| {
                let k = self.free.binary_search(&(3 * i + c)).ok()?;
                match cond {
                    Some((cd, _)) => cd.dofs().binary_search(&k).ok(),
                    None => Some(k),
                }
            };
            for (k, &i) in tray.tray.nodes.iter().enumerate() {
                let row = self.tray_row + k;
                for (c, w) in gx.iter().enumerate() {
                    if let (Some(col), true) = (dofs_free(i, c), *w != 0.0) {
                        ri.push(row);
                        cj.push(col);
                        v.push(-w);
                    }
                }
                let gt = tray.tray_gradient(inp.x, i);
                for (j, &pj) in self.tray_index.iter().enumerate().filter(|v| *v.1 < 3) {
                    let (w, scale) = (gt[pj], if is_length(pj) { 1.0 } else { 1.0 / l });
                    if w != 0.0 {
                        ri.push(row);
                        cj.push(self.nf + j);
                        v.push(-w * scale);
                    }
                }
                b[row] = tray.gap(inp.x, &t, i) / l;
            }
            // the in-plane columns of the tray pairs' slip rows
            for &(row, pj, w) in &self.tray_entries {
                let col = self.tray_index.iter().position(|&i| i == pj).expect("in-plane");
                if w != 0.0 {
                    ri.push(row);
                    cj.push(self.nf + col);
                    v.push(if is_length(pj) { w } else { w / l });
                }
            }
            let g = tray.load_gradient(lambda);
            for (j, &pj) in self.tray_index.iter().enumerate() {
                q[self.nf + j] = if is_length(pj) { g[pj] / f } else { g[pj] / (f * l) };
            }
        }
        let a = CscMatrix::new_from_triplets(self.m, self.nvar, ri, cj, v);
        let tol = inp.tolerance;
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            max_iter: inp.max_iterations,
            presolve_enable: false,
            // the tangent spans the bar/hinge stiffness ratio (1e4 to 1e8): regularize the
            // KKT system less and refine more than the defaults
            static_regularization_constant: 1e-12,
            iterative_refinement_max_iter: 50,
            iterative_refinement_reltol: 1e-15,
            iterative_refinement_abstol: 1e-15,
            equilibrate_max_iter: 50,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &self.cones, settings)
            .map_err(|e| StepError::Other(e.to_string()))?;
        solver.solve();
        let sol = &solver.solution;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            // an interior point that stalled is still a usable (approximate) step: the
            // polish and the line search decide whether it helps
            SolverStatus::InsufficientProgress | SolverStatus::MaxIterations
                if sol.x.iter().chain(&sol.z).all(|v| v.is_finite()) => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(StepError::Infeasible(
                    "the obstacles leave no admissible position for the step".into(),
                ))
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                return Err(StepError::Unbounded)
            }
            s => return Err(StepError::Other(format!("status {s:?}"))),
        }
        let (z, y) = (&sol.x, &sol.z);
        let dv: Vec<f64> = z[..self.nf].iter().map(|v| v * l).collect();
        let d = match cond {
            Some((cd, c)) => cd.expand(c, &dv),
            None => dv,
        };
        let normal = self.gap_rows.iter().map(|r| r.map_or(0.0, |r| f * y[r])).collect();
        let tangential =
            pairs.iter().zip(&self.tangential).map(|(p, t)| friction_force(p, *t, y, f)).collect();
        let tray_pairs = inp.tray.map_or(&[][..], |t| &t.0.pairs[..]);
        let tray_tangential = tray_pairs
            .iter()
            .zip(&self.tray_tangential)
            .map(|(p, t)| friction_force(p, *t, y, f))
            .collect();
        let mut tray_step = [0.0; 6];
        for (j, &pj) in self.tray_index.iter().enumerate() {
            tray_step[pj] = if is_length(pj) { z[self.nf + j] * l } else { z[self.nf + j] };
        }
        let tray_normal = (0..self.tray_nodes).map(|k| f * y[self.tray_row + k]).collect();
        Ok(StepOutput {
            d,
            normal,
            tangential,
            iterations: sol.iterations,
            tray_step,
            tray_normal,
            tray_tangential,
        })
    }
}
