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
use super::pairs::{Mode, Pair};
use super::tray::TrayData;
use crate::model::{node_position, Assembler};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::Vector3;

/// Rows and variables of one pair's tangential part.
#[derive(Debug, Clone, Copy)]
enum Tangential {
    None,
    Stuck { rows: [usize; 2] },
    Friction { var: usize, eq: usize, soc: usize },
}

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
    /// Lagged normal forces per pair (used by pairs in friction mode).
    pub lagged: &'a [f64],
    pub force_scale: f64,
    pub length_scale: f64,
    pub tolerance: f64,
    pub max_iterations: u32,
    /// The rigid tray, its pose and the ramp parameter (its loads), if any.
    pub tray: Option<(&'a TrayData, [f64; 3], f64)>,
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
    /// Tray step `[dh, da, db]` and the tray nodes' normal forces (empty without a tray).
    pub tray_step: [f64; 3],
    pub tray_normal: Vec<f64>,
}

/// The pattern of the program for fixed pairs and modes; values are filled per step.
pub(super) struct Program {
    nf: usize,
    /// Full DOF index of every free DOF.
    free: Vec<usize>,
    nvar: usize,
    /// Tray variables (`0`, `1`: height only, `3`: height and tilts) and tray rows.
    tray_vars: usize,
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
    /// DOFs, with the rigid `tray`'s variables and rows if any; with `condense`, condensed
    /// onto the contact DOFs when they are few.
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
        let friction = (0..pairs.len()).filter(|&j| on(j) && modes[j] == Mode::Friction).count();
        let stuck = (0..pairs.len()).filter(|&j| on(j) && modes[j] == Mode::Stuck).count();
        let n_in = (0..pairs.len()).filter(|&j| on(j)).count();
        let tray_vars = tray.map_or(0, |t| if t.tray.tilts { 3 } else { 1 });
        let tray_nodes = tray.map_or(0, |t| t.tray.nodes.len());
        let (n_zero, n_nonneg) = (friction + 2 * stuck, n_in + 2 * friction + tray_nodes);
        let m = n_zero + n_nonneg + 4 * friction;
        // A by triplets
        let (mut ri, mut cj, mut v) = (Vec::new(), Vec::new(), Vec::new());
        let mut push_vec = |row: usize, p: &Pair, w: Vector3<f64>| {
            for (c, f) in p.free.iter().enumerate() {
                if let Some(col) = *f {
                    if w[c] != 0.0 {
                        ri.push(row);
                        cj.push(col);
                        v.push(w[c]);
                    }
                }
            }
        };
        let mut scalars: Vec<(usize, usize, f64)> = Vec::new();
        let (mut zero_row, mut nonneg_row, mut soc_row) = (0, n_zero, n_zero + n_nonneg);
        let tray_row = n_zero + n_nonneg - tray_nodes;
        // friction variables are numbered after the tray's, from `nf_all` (renumbered below
        // when condensed)
        let mut var = nf_all + tray_vars;
        let mut gap_rows = Vec::with_capacity(pairs.len());
        let mut tangential = Vec::with_capacity(pairs.len());
        for (j, (p, mode)) in pairs.iter().zip(modes).enumerate() {
            if !on(j) {
                gap_rows.push(None);
                tangential.push(Tangential::None);
                continue;
            }
            gap_rows.push(Some(nonneg_row));
            push_vec(nonneg_row, p, -p.normal);
            nonneg_row += 1;
            let [e1, e2] = p.basis;
            tangential.push(match mode {
                Mode::Frictionless => Tangential::None,
                Mode::Stuck => {
                    push_vec(zero_row, p, e1);
                    push_vec(zero_row + 1, p, e2);
                    zero_row += 2;
                    Tangential::Stuck { rows: [zero_row - 2, zero_row - 1] }
                }
                Mode::Friction => {
                    let [mf, mb, ml] = p.mu.unwrap_or([0.0; 3]);
                    let (t, pp, qq) = (var, var + 1, var + 2);
                    // e_f . d - p + q = -e_f . (x - x_ref)
                    push_vec(zero_row, p, e1);
                    scalars.extend([(zero_row, pp, -1.0), (zero_row, qq, 1.0)]);
                    // p >= 0, q >= 0
                    scalars.extend([(nonneg_row, pp, -1.0), (nonneg_row + 1, qq, -1.0)]);
                    // (t, mu_f p, mu_b q, mu_l e_l . slip) in SOC(4)
                    scalars.extend([
                        (soc_row, t, -1.0),
                        (soc_row + 1, pp, -mf),
                        (soc_row + 2, qq, -mb),
                    ]);
                    push_vec(soc_row + 3, p, -ml * e2);
                    let out = Tangential::Friction { var, eq: zero_row, soc: soc_row };
                    zero_row += 1;
                    nonneg_row += 2;
                    soc_row += 4;
                    var += 3;
                    out
                }
            });
        }
        // the contact DOFs: every free DOF a row touches (the tray's rows: its nodes' normal
        // components)
        let mut touched = vec![false; nf_all];
        cj.iter().for_each(|&c| touched[c] = true);
        if let Some(t) = tray {
            let gx = TrayData::node_gradient(&[0.0; 3]);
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
        let tangential = tangential
            .into_iter()
            .map(|t| match t {
                Tangential::Friction { var, eq, soc } => {
                    Tangential::Friction { var: shift_var(var), eq, soc }
                }
                t => t,
            })
            .collect();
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
            tray_vars,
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
                tray_step: [0.0; 3],
                tray_normal: Vec::new(),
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
            let [e1, e2] = p.basis;
            match self.tangential[j] {
                Tangential::None => {}
                Tangential::Stuck { rows } => {
                    b[rows[0]] = -e1.dot(&u) / l;
                    b[rows[1]] = -e2.dot(&u) / l;
                }
                Tangential::Friction { var, eq, soc } => {
                    let ml = p.mu.map_or(0.0, |m| m[2]);
                    b[eq] = -e1.dot(&u) / l;
                    b[soc + 3] = ml * e2.dot(&u) / l;
                    q[var] = inp.lagged[j] / f;
                }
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
                for (j, w) in gt.iter().enumerate().take(self.tray_vars) {
                    let scale = if j == 0 { 1.0 } else { 1.0 / l };
                    if *w != 0.0 {
                        ri.push(row);
                        cj.push(self.nf + j);
                        v.push(-w * scale);
                    }
                }
                b[row] = tray.gap(inp.x, &t, i) / l;
            }
            let g = tray.load_gradient(lambda);
            for j in 0..self.tray_vars {
                q[self.nf + j] = if j == 0 { g[0] / f } else { g[j] / (f * l) };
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
        let tangential = pairs
            .iter()
            .zip(&self.tangential)
            .map(|(p, t)| {
                let [e1, e2] = p.basis;
                match *t {
                    Tangential::None => Vector3::zeros(),
                    Tangential::Stuck { rows } => -(e1 * y[rows[0]] + e2 * y[rows[1]]) * f,
                    Tangential::Friction { eq, soc, .. } => {
                        let ml = p.mu.map_or(0.0, |m| m[2]);
                        (-e1 * y[eq] + e2 * (ml * y[soc + 3])) * f
                    }
                }
            })
            .collect();
        let mut tray_step = [0.0; 3];
        for (j, s) in tray_step.iter_mut().enumerate().take(self.tray_vars) {
            *s = if j == 0 { z[self.nf] * l } else { z[self.nf + j] };
        }
        let tray_normal = (0..self.tray_nodes).map(|k| f * y[self.tray_row + k]).collect();
        Ok(StepOutput { d, normal, tangential, iterations: sol.iterations, tray_step, tray_normal })
    }
}

/// One conic step with its program and the pairs left out of it (see
/// [`CANDIDATE_DISTANCE`]).
pub(super) struct ConicStep<'a> {
    pub asm: &'a Assembler,
    pub condenser: &'a mut Option<Condenser>,
    pub program: &'a mut Program,
    pub pairs: &'a [Pair],
    pub modes: &'a [Mode],
    pub tray: Option<&'a TrayData>,
    pub included: &'a mut [bool],
    pub condense: bool,
}

impl ConicStep<'_> {
    /// Solves the step (condensed when the program is) with the free gradient `rf`; a pair
    /// left out that the step would make penetrate is brought in and the step solved again,
    /// so the step is that of the program with every pair.
    pub fn solve(&mut self, inp: &StepInput, rf: &[f64]) -> Result<StepOutput, StepError> {
        loop {
            let condensed = match self.program.condensed_dofs() {
                None => None,
                Some(dofs) => {
                    if self.condenser.is_none() {
                        *self.condenser = Some(Condenser::new(self.asm).map_err(StepError::Other)?);
                    }
                    let c = self.condenser.as_mut().expect("made above");
                    Some(
                        c.condense(self.asm, inp.values, inp.shift, rf, dofs)
                            .map_err(StepError::Other)?,
                    )
                }
            };
            let cd = self.condenser.as_ref();
            let with = StepInput { condensed: cd.zip(condensed.as_ref()), ..*inp };
            let step = self.program.solve(self.pairs, &with)?;
            let missed = self.program.missed(self.pairs, inp.gaps, &step.d);
            if missed.is_empty() {
                return Ok(step);
            }
            missed.iter().for_each(|&j| self.included[j] = true);
            *self.program = Program::new(
                self.asm,
                self.pairs,
                self.modes,
                self.tray,
                self.included,
                self.condense,
            );
        }
    }
}
