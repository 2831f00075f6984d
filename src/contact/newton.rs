//! Newton iterations with contact at fixed parameters, fixed lagged normal forces and a
//! fixed slip reference (the start of the load increment).
//!
//! Each iteration: assemble `r` and `K`; pick a positive-definite tangent (the exact one,
//! else tension-only, else convex, each with a relative regularization of `1e-12 max|K_ii|`
//! that admits the rigid motions the contacts hold; else the convex one shifted by
//! `tau I`, as [`crate::solve::newton`] does; [`super::descent_tangent`]); take the step on
//! the last step's active set where it is consistent ([`super::polish::on_last_active_set`]),
//! else solve the conic step ([`super::program`]);
//! backtrack (Armijo) on the merit `Phi(x) = Pi(x) + sum_j N_j D_j(slip_j(x))` with the
//! predicted decrease `r^T d + sum_j N_j (D_j(s_j + T d_j) - D_j(s_j))` (which is
//! `<= -d^T K d`: proximal Newton, Lee, Sun & Saunders 2014, SIAM J. Optim. 24); project
//! the iterate onto the obstacles (removes the conic solver's feasibility error).
//!
//! **Stopping test** at an iterate `x` with the contact forces `f_c` of the step that led to
//! it (zero at the first iterate): every one of
//! * `max|r_free(x) - f_c| <= rtol F + atol + floor` and `<= LOAD_ACCURACY max|f_ext|`;
//! * penetration `max_j(-g_j) <= penetration_tolerance L`;
//! * complementarity: every pair with `g_j > contact_distance L` has `N_j <= ` the force
//!   tolerance;
//! * with friction, the step that led to `x` was taken in full (its friction forces belong to
//!   the slips of `x`: maximal dissipation holds at `x`).
//!
//! The active set is never carried between iterations: each conic step decides it from
//! scratch, so there is no active-set cycling to stall on.

pub(super) use super::attempt::{Attempt, Converged, FailKind, Failure};
use super::condense::Condenser;
use super::conic_step::ConicStep;
use super::pairs::{project, Mode, Pair};
use super::polish::{on_last_active_set, polish};
use super::polish_rows::{node_block_slots, PolishInput, Polished, TrayPolish};
use super::program::{Program, StepError, StepInput, StepOutput, CANDIDATE_DISTANCE};
use super::settings::ContactSettings;
use super::stopping::{residual_cycle, separated_pair, stall_summary, with_collapse, Measures};
use super::tray::{Pose, TrayData};
use crate::model::Assembler;
use crate::solve::linear::TangentSolver;
use crate::solve::newton::load_cap;
use nalgebra::Vector3;

/// Consecutive modified-tangent steps after which, with
/// [`ContactSettings::negative_curvature`], a step along the direction of negative curvature
/// is tried ([`super::saddle`]).
const STALLED_ITERATIONS: usize = 3;

/// A stalled attempt of condensed programs whose last residual is at most this times the
/// force tolerance is retried with the full programs ([`ContactNewton::solve`]).
const FULL_RETRY: f64 = 100.0;

/// Workspaces of the Newton iterations with contact.
pub(super) struct ContactNewton<'s> {
    pub asm: Assembler,
    pub(super) lin: TangentSolver,
    pub(super) values: Vec<f64>,
    /// The exact tangent of the iterate when `values` hold a modified one.
    pub(super) exact: Vec<f64>,
    pub grad: Vec<f64>,
    pub(super) force: Vec<f64>,
    pub pairs: Vec<Pair>,
    /// Value slots of each pair's node block (for the dissipation Hessian of the polish).
    pub(super) slots: Vec<[[Option<usize>; 3]; 3]>,
    pub settings: &'s ContactSettings,
    pub length_scale: f64,
    pub roundoff_floor: f64,
    /// Workspace of the condensed step programs (made at the first one).
    condenser: Option<Condenser>,
    /// Condensed steps of the last attempt.
    condensed_steps: usize,
    /// Force tolerance at the last iterate of the last attempt, N.
    last_tolerance: f64,
}

impl<'s> ContactNewton<'s> {
    pub fn new(
        asm: Assembler,
        pairs: Vec<Pair>,
        settings: &'s ContactSettings,
        length_scale: f64,
        roundoff_floor: f64,
    ) -> Result<Self, crate::solve::linear::FactorizationError> {
        Ok(Self {
            lin: TangentSolver::new(&asm)?,
            values: asm.new_values(),
            exact: asm.new_values(),
            grad: vec![0.0; asm.dofs().dof_count()],
            force: vec![0.0; asm.dofs().dof_count()],
            slots: pairs.iter().map(|p| node_block_slots(&asm, &p.free)).collect(),
            asm,
            pairs,
            settings,
            length_scale,
            roundoff_floor,
            condenser: None,
            condensed_steps: 0,
            last_tolerance: 0.0,
        })
    }

    /// Newton iterations from `x` (feasible or projected) to the stopping test, with the
    /// step programs condensed where they are small ([`super::condense`]); an attempt of
    /// condensed programs that stalls on a step (no descent, no decrease) or runs out of
    /// iterations near the tolerance (last residual at most [`FULL_RETRY`] times it) is run
    /// again from `x` with the full ones (the condensed and the full program have the same
    /// solution, but not always the same interior-point accuracy). One that runs out of
    /// iterations farther from it takes the same iterates with the full programs at about
    /// twice the cost: over the friction tests none of the 34 such retries converged, and
    /// on the corner at m = 4 under 40 x one took 70 s to end where the condensed one had.
    pub fn solve(&mut self, at: &Attempt, x: &mut [f64]) -> Result<Converged, Box<Failure>> {
        let start = x.to_vec();
        self.condensed_steps = 0;
        match self.solve_with(at, x, true) {
            Err(f)
                if matches!(f.kind, FailKind::Stalled)
                    && self.condensed_steps > 0
                    && (f.iteration < self.settings.max_iterations
                        || f.residuals
                            .last()
                            .is_some_and(|r| *r <= FULL_RETRY * self.last_tolerance)) =>
            {
                x.copy_from_slice(&start);
                self.solve_with(at, x, false)
            }
            out => out,
        }
    }

    fn solve_with(
        &mut self,
        at: &Attempt,
        x: &mut [f64],
        condense: bool,
    ) -> Result<Converged, Box<Failure>> {
        let s = self.settings;
        let l = self.length_scale;
        let tray = at.tray.map(|t| t.0);
        let t_ref = at.tray.map_or([0.0; 6], |t| t.1);
        let mut t = t_ref;
        let mut t_trial = t;
        let mut tray_normal = vec![0.0; tray.map_or(0, |tr| tr.tray.nodes.len())];
        let mut tray_tangential = vec![Vector3::zeros(); tray.map_or(0, |tr| tr.pairs.len())];
        let dofs = self.asm.dofs();
        let zf: Vec<bool> =
            (0..dofs.dof_count() / 3).map(|i| dofs.free_index(3 * i + 2).is_some()).collect();
        let z_free = |i: usize| zf[i];
        let friction = at.modes.contains(&Mode::Friction);
        let np = self.pairs.len();
        let mut normal = vec![0.0; np];
        let mut tangential = vec![Vector3::zeros(); np];
        let mut gaps = vec![0.0; np];
        let mut residuals = Vec::new();
        let mut unmet = String::new();
        let free = self.asm.dofs().free_dofs().to_vec();
        let cap = load_cap(at.model, &free);
        let mut trial = x.to_vec();
        let (mut full_step, mut modified, mut program_iterations) = (true, 0, 0);
        let (mut polished_steps, mut exact_steps, mut reused) = (0, 0, 0);
        let mut lagged = at.lagged.to_vec();
        let mut lag_change = 0.0_f64;
        let mut balanced_at = None;
        // consecutive steps with a modified tangent (a creeping descent near a saddle)
        let mut creeping = 0;
        let mut pen = project(&self.pairs, at.obstacles, x, at.lambda);
        if let Some(tr) = tray {
            pen = pen.max(tr.project(x, &t, &z_free));
        }
        // frictionless pairs far from their obstacle stay out of the programs until a step
        // would make them penetrate
        let mut included: Vec<bool> = self
            .pairs
            .iter()
            .zip(at.modes)
            .map(|(p, m)| {
                *m != Mode::Frictionless
                    || p.gap(at.obstacles, x, at.lambda) <= CANDIDATE_DISTANCE * l
            })
            .collect();
        let mut program = Program::new(&self.asm, &self.pairs, at.modes, tray, &included, condense);
        let mut worst = 0;
        let fail = |kind, reason: String, it, res: &Vec<f64>, pen, worst| {
            Box::new(Failure {
                kind,
                reason,
                iteration: it,
                residuals: res.clone(),
                penetration: pen,
                worst_node: worst,
            })
        };
        for it in 0..=s.max_iterations {
            let scale = match self.asm.tangent(at.model, x, &mut self.values, &mut self.grad) {
                Ok(v) => v,
                Err(e) => {
                    let r = e.to_string();
                    return Err(fail(FailKind::Element(e), r, it, &residuals, pen, worst));
                }
            };
            self.contact_force(&normal, &tangential);
            if let Some(tr) = tray {
                tr.add_forces(&t, &tray_normal, &tray_tangential, &mut self.force);
            }
            let (mut res, mut node) = (0.0_f64, 0);
            for &d in &free {
                let v = (self.grad[d] - self.force[d]).abs();
                if !(v <= res) {
                    (res, node) = (v, d / 3);
                }
            }
            worst = node;
            if let Some(tr) = tray {
                let rt = tr.residual(at.lambda, x, &tray_normal, &tray_tangential, l);
                res = rt.iter().fold(res, |m, v| m.max(v.abs()));
            }
            residuals.push(res);
            let ftol = s.relative_tolerance * scale + s.absolute_tolerance + self.roundoff_floor;
            self.last_tolerance = ftol;
            for (g, p) in gaps.iter_mut().zip(&self.pairs) {
                *g = p.gap(at.obstacles, x, at.lambda);
            }
            let (mut separated_force, separated) =
                separated_pair(&self.pairs, &gaps, &normal, s.contact_distance * l);
            if let Some(tr) = tray {
                for (&i, n) in tr.tray.nodes.iter().zip(&tray_normal) {
                    if tr.gap(x, &t, i) > s.contact_distance * l {
                        separated_force = separated_force.max(n.abs());
                    }
                }
            }
            let nmax = normal.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if !res.is_finite() {
                let r = "the residual is not finite".to_string();
                return Err(fail(FailKind::Stalled, r, it, &residuals, pen, worst));
            }
            let measures = Measures {
                residual: res,
                force_tolerance: ftol,
                cap,
                penetration: pen,
                penetration_tolerance: s.penetration_tolerance * l,
                separated_force,
                separated,
                dissipation_holds: full_step || !friction,
                lag_change,
                lag_tolerance: s.fixed_point_tolerance * nmax.max(ftol),
            };
            unmet = measures.unmet();
            // a joint iteration whose iterates cycle through a balance of the forces on
            // normals that keep moving (a foot on the verge of slipping): the plain fixed
            // point settles the normals
            if at.update_lagged && measures.balanced() {
                balanced_at = Some(it);
            }
            // (near the balance round-off leaves the residuals repeating to about 1e-4)
            let cycle = residual_cycle(&residuals, 1e-3).filter(|_| at.update_lagged);
            if let (Some(p), Some(b), false) = (cycle, balanced_at, unmet.is_empty()) {
                if it - b < p {
                    let r = format!(
                        "the iterates cycle with period {p} through a balance of the forces, \
                         the lagged normal forces moving by {lag_change:.3e} N"
                    );
                    return Err(fail(FailKind::LagCycle, r, it, &residuals, pen, worst));
                }
            }
            if unmet.is_empty() {
                return Ok(Converged {
                    iterations: it,
                    normal,
                    tangential,
                    residual: res,
                    force_scale: scale,
                    penetration: pen,
                    program_iterations,
                    modified,
                    polished: polished_steps,
                    exact_polished: exact_steps,
                    reused,
                    tray_pose: t,
                    tray_normal,
                    tray_tangential,
                });
            }
            if it == s.max_iterations {
                break;
            }
            let (shift, was_modified) = match self.descent_tangent(at.model, x) {
                Ok(v) => v,
                Err(r) => return Err(fail(FailKind::Stalled, r, it, &residuals, pen, worst)),
            };
            modified += usize::from(was_modified);
            creeping = if was_modified { creeping + 1 } else { 0 };
            if s.negative_curvature && creeping >= STALLED_ITERATIONS {
                creeping = 0;
                if self.escape_saddle(at, x, &free, &lagged) {
                    pen = project(&self.pairs, at.obstacles, x, at.lambda);
                    full_step = false;
                    continue;
                }
                // the escape overwrote the tangent: assemble and factorize it again
                let again = self
                    .asm
                    .tangent(at.model, x, &mut self.values, &mut self.grad)
                    .map_err(|e| e.to_string())
                    .and_then(|_| self.descent_tangent(at.model, x));
                if let Err(r) = again {
                    return Err(fail(FailKind::Stalled, r, it, &residuals, pen, worst));
                }
            }
            let force_scale = scale.max(lagged.iter().fold(0.0, |m: f64, v| m.max(v.abs())));
            let force_scale = if force_scale > 0.0 { force_scale } else { 1.0 };
            let slips: Vec<[f64; 2]> = self.pairs.iter().map(|p| p.slip(x, at.x_ref)).collect();
            let zero = vec![0.0; free.len()];
            let tray_polish = |step, normal| {
                tray.map(|tr| TrayPolish {
                    tray: tr,
                    x,
                    pose: t,
                    lambda: at.lambda,
                    step,
                    normal,
                    x_ref: at.x_ref,
                    pose_ref: t_ref,
                })
            };
            let last = PolishInput {
                pairs: &self.pairs,
                slots: &self.slots,
                modes: at.modes,
                lagged: &lagged,
                grad: &self.grad,
                free: &free,
                gaps: &gaps,
                slips: &slips,
                d: &zero,
                normal: &normal,
                force_scale,
                length_scale: l,
                stick_slip: s.contact_distance * l,
                gap_tolerance: s.penetration_tolerance * l,
                active: None,
                tray: tray_polish([0.0; 6], &tray_normal),
            };
            let reuse = (s.reuse_active_set && on_last_active_set(&last))
                .then(|| {
                    let updates = s.active_set_updates;
                    polish(&self.asm, &mut self.lin, &mut self.values, shift, &last, updates)
                })
                .flatten();
            reused += usize::from(reuse.is_some());
            let solved = match reuse.clone() {
                Some(p) => Ok(p.into()),
                None => {
                    let inp = StepInput {
                        values: &self.values,
                        shift,
                        grad: &self.grad,
                        x,
                        x_ref: at.x_ref,
                        gaps: &gaps,
                        lagged: &lagged,
                        force_scale,
                        length_scale: l,
                        tolerance: s.program_tolerance,
                        max_iterations: s.program_max_iterations,
                        tray: tray.map(|tr| (tr, t, at.lambda)),
                        tray_ref: t_ref,
                        condensed: None,
                    };
                    let rf: Vec<f64> = free.iter().map(|&d| self.grad[d]).collect();
                    self.condensed_steps += usize::from(program.condensed_dofs().is_some());
                    let mut cs = ConicStep {
                        asm: &self.asm,
                        condenser: &mut self.condenser,
                        program: &mut program,
                        pairs: &self.pairs,
                        modes: at.modes,
                        tray,
                        included: &mut included,
                        condense,
                    };
                    cs.solve(&inp, &rf)
                }
            };
            let step: StepOutput = match solved {
                Ok(v) => v,
                Err(StepError::Infeasible(w)) => {
                    let r = w.clone();
                    return Err(fail(FailKind::Infeasible(w), r, it, &residuals, pen, worst));
                }
                Err(StepError::Unbounded) if tray.is_some() => {
                    // the structure's tangent is positive definite: only the tray's linear
                    // potential can run away (its moment exceeds what the contacts hold)
                    let slope = f64::INFINITY;
                    let r = "the step program is unbounded: the tray tips".to_string();
                    return Err(fail(FailKind::Tipped { slope }, r, it, &residuals, pen, worst));
                }
                Err(StepError::Unbounded) => {
                    let k = FailKind::Unbounded { node: worst, displacement: f64::INFINITY };
                    let r = "the step program is unbounded".to_string();
                    return Err(fail(k, r, it, &residuals, pen, worst));
                }
                Err(StepError::Other(w)) => {
                    return Err(fail(FailKind::Stalled, w, it, &residuals, pen, worst))
                }
            };
            program_iterations += step.iterations as usize;
            let pin = PolishInput {
                d: &step.d,
                normal: &step.normal,
                tray: tray_polish(step.tray_step, &step.tray_normal),
                ..last
            };
            // with a tray, a polish far longer than the interior-point step is an active set
            // the tray cannot stand on: keep the interior-point step
            let ip_len = step.d.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let standing = |p: &Polished| {
                tray.is_none() || p.0.iter().all(|v| v.abs() <= 100.0 * ip_len + 1e-9 * l)
            };
            // a modified tangent makes the polished step a modified Newton step, linearly
            // convergent where the contacts hold a structure whose own tangent is
            // indefinite (a buckled weave under the plate): polish with the exact tangent
            // first, whose reduced matrix on the active set is positive definite at a
            // stable constrained equilibrium, and keep it where it or a fraction descends
            let exact = if was_modified {
                let reg = 1e-12 * TangentSolver::max_diagonal(&self.asm, &self.exact);
                polish(&self.asm, &mut self.lin, &mut self.exact, reg, &pin, 0)
                    .filter(|p| standing(p))
                    .and_then(|mut p| {
                        let a = self.descent_fraction(at, &lagged, (x, &t), (&p.0, &p.3))?;
                        p.0.iter_mut().for_each(|v| *v *= a);
                        p.3.iter_mut().for_each(|v| *v *= a);
                        Some(p)
                    })
            } else {
                None
            };
            exact_steps += usize::from(exact.is_some());
            // the step on the last active set is its own polish
            let polished = exact.or(reuse).or_else(|| {
                polish(&self.asm, &mut self.lin, &mut self.values, shift, &pin, 0)
                    .filter(|p| standing(p))
            });
            let (step_d, step_normal, step_tangential, step_t, step_tn, step_tt) = match polished {
                Some(p) => {
                    polished_steps += 1;
                    p
                }
                None => (
                    step.d,
                    step.normal,
                    step.tangential,
                    step.tray_step,
                    step.tray_normal,
                    step.tray_tangential,
                ),
            };
            // the polish may move a pair left out of the program into its obstacle: bring
            // it in and take this iteration's step again
            let missed = program.missed(&self.pairs, &gaps, &step_d);
            if !missed.is_empty() {
                missed.iter().for_each(|&j| included[j] = true);
                program = Program::new(&self.asm, &self.pairs, at.modes, tray, &included, condense);
                continue;
            }
            if let Some(tr) = tray {
                // a step that tilts the tray past its limit: it tips (the payload's moment
                // exceeds what its contacts hold, and nothing else bounds the tilt)
                let after: Pose = std::array::from_fn(|k| t[k] + step_t[k]);
                let slope = TrayData::slope(&after);
                if slope > tr.tray.max_slope {
                    let r = format!("the tray's step tips it (slope {slope:.3})");
                    return Err(fail(FailKind::Tipped { slope }, r, it, &residuals, pen, worst));
                }
            }
            let (dmax, dnode) = step_d.iter().zip(&free).fold((0.0_f64, 0), |b, (v, &d)| {
                if v.abs() > b.0 {
                    (v.abs(), d / 3)
                } else {
                    b
                }
            });
            if !(dmax <= s.max_displacement * l) {
                let k = FailKind::Unbounded { node: dnode, displacement: dmax };
                let r = "the step runs away".to_string();
                return Err(fail(k, r, it, &residuals, pen, dnode));
            }
            // predicted decrease of the merit (first order plus the exact dissipation change)
            let (pred, pred_scale) =
                self.predicted(at, &lagged, (x, &t), (&step_d, &step_t), &mut trial);
            if at.tray.is_some() {
                let tmax = [0, 3, 4].iter().fold(0.0_f64, |m, &k| m.max(step_t[k].abs()));
                if !(tmax <= s.max_displacement * l) {
                    let k = FailKind::Unbounded { node: dnode, displacement: tmax };
                    let r = "the tray's step runs away".to_string();
                    return Err(fail(k, r, it, &residuals, pen, dnode));
                }
            }
            let phi0 = match self.merit(at, &lagged, x, &t) {
                Some(v) => v,
                None => {
                    let r = "the merit is not finite".to_string();
                    return Err(fail(FailKind::Stalled, r, it, &residuals, pen, worst));
                }
            };
            let allowance = 1e-12 * phi0.abs().max(scale * l);
            if pred > 1e-3 * pred_scale + allowance {
                // a convex model decreases along its minimizer; an inaccurate conic solution
                // that does not is no step
                let r = format!(
                    "the conic step is not a descent direction (inaccurate solution): predicted \
                     change {pred:.3e} J of terms {pred_scale:.3e} J"
                );
                return Err(fail(FailKind::Stalled, r, it, &residuals, pen, worst));
            }
            let (mut alpha, mut accepted) = (1.0, false);
            for _ in 0..=s.max_backtracks {
                trial.copy_from_slice(x);
                for (&d, u) in free.iter().zip(&step_d) {
                    trial[d] += alpha * u;
                }
                (0..6).for_each(|k| t_trial[k] = t[k] + alpha * step_t[k]);
                if let Some(phi) = self.merit(at, &lagged, &trial, &t_trial) {
                    if phi <= phi0 + 1e-4 * alpha * pred.min(0.0) + allowance {
                        accepted = true;
                        break;
                    }
                }
                alpha *= 0.5;
            }
            if !accepted {
                let r = "the line search found no decrease of the merit".to_string();
                let r = with_collapse(r, at.model, x);
                return Err(fail(FailKind::Stalled, r, it, &residuals, pen, worst));
            }
            full_step = alpha == 1.0;
            x.copy_from_slice(&trial);
            t = t_trial;
            pen = project(&self.pairs, at.obstacles, x, at.lambda);
            if let Some(tr) = tray {
                pen = pen.max(tr.project(x, &t, &z_free));
                let slope = TrayData::slope(&t);
                if slope > tr.tray.max_slope {
                    let r = format!("the tray tipped (slope {slope:.3})");
                    return Err(fail(FailKind::Tipped { slope }, r, it, &residuals, pen, worst));
                }
            }
            normal = step_normal;
            tangential = step_tangential;
            tray_normal = step_tn;
            tray_tangential = step_tt;
            if at.update_lagged {
                lag_change = 0.0;
                let tray_lag =
                    if tray.is_some_and(|tr| tr.has_friction()) { &tray_normal[..] } else { &[] };
                for (l, n) in lagged.iter_mut().zip(normal.iter().chain(tray_lag)) {
                    lag_change = lag_change.max((n - *l).abs());
                    *l = n.max(0.0);
                }
            }
        }
        let touching: Vec<usize> = (self.pairs.iter().zip(&gaps).zip(&normal))
            .filter(|((_, g), n)| **g <= s.contact_distance * l && **n > 0.0)
            .map(|((p, _), _)| p.node)
            .collect();
        let counts = (s.max_iterations, modified, exact_steps);
        Err(fail(
            FailKind::Stalled,
            format!(
                "no convergence (unmet at the last iterate: {unmet}; {})",
                with_collapse(stall_summary(&residuals, &touching, counts), at.model, x)
            ),
            s.max_iterations,
            &residuals,
            pen,
            worst,
        ))
    }

    /// Fills `self.force` with the contact forces on the nodes (full DOF vector).
    fn contact_force(&mut self, normal: &[f64], tangential: &[Vector3<f64>]) {
        self.force.iter_mut().for_each(|v| *v = 0.0);
        for ((p, n), t) in self.pairs.iter().zip(normal).zip(tangential) {
            for c in 0..3 {
                self.force[3 * p.node + c] += n * p.normal[c] + t[c];
            }
        }
    }

    /// The contact force vector of the last call to [`Self::solve`]'s result.
    pub fn contact_forces(&mut self, normal: &[f64], tangential: &[Vector3<f64>]) -> Vec<f64> {
        self.contact_force(normal, tangential);
        self.force.clone()
    }
}
