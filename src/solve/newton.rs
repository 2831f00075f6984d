//! One Newton-Raphson solve of `r(x) = dPi/dx = 0` on the free DOFs at fixed parameters:
//! * a Cholesky factorization of the exact tangent `K`; where `K` is indefinite, of a
//!   modified tangent (compressed bars without their geometric stiffness, then also
//!   Gauss-Newton hinges), shifted by `tau I` if even that is indefinite, so every step is
//!   a descent direction;
//! * a backtracking (Armijo) line search on `Pi`;
//! * chord corrections that reuse the factorization.
//!
//! Convergence is measured on `max|r|` relative to the force scale (largest external force
//! or element force component) plus the round-off floor of the coordinates, and never above
//! [`LOAD_ACCURACY`] times the largest external force (a residual comparable to the load is
//! no equilibrium, however large the internal forces). The final check
//! that the tangent is positive definite beyond `singular_ratio * max|K_ii|` lives here too.
//! The load path that calls it is [`super::path`].

use super::degenerate::crossing;
use super::equilibrium::SolveError;
use super::linear::{Factorization, FactorizationError, TangentSolver};
use super::settings::{NewtonSettings, LOAD_ACCURACY};
use crate::model::assembly::EnergyParts;
use crate::model::element::ElementError;
use crate::model::{Assembler, Model, TangentKind};

pub(super) struct Failure {
    pub(super) reason: String,
    pub(super) crushed: bool,
    /// The residual met the tolerance but stalled above [`LOAD_ACCURACY`] times the load.
    pub(super) ill_conditioned: bool,
    pub(super) iteration: usize,
    pub(super) residuals: Vec<f64>,
    pub(super) worst_node: usize,
    pub(super) last_increment: f64,
}

/// Which tangent a Newton step was computed with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tangent {
    /// The exact Hessian.
    Exact,
    /// A modified tangent, tension-only or convex (the exact one was indefinite).
    Modified,
    /// The convex tangent plus a diagonal shift.
    Shifted,
}

/// One Newton solve at fixed parameters; owns the workspaces.
pub(super) struct Newton<'s> {
    pub(super) asm: Assembler,
    pub(super) lin: TangentSolver,
    pub(super) settings: &'s NewtonSettings,
    pub(super) grad: Vec<f64>,
    pub(super) values: Vec<f64>,
    pub(super) shifted: usize,
    pub(super) modified: usize,
    pub(super) iterations: usize,
    pub(super) factorizations: usize,
    /// Steps along a direction of negative curvature ([`super::negative_curvature`]).
    pub(super) escapes: usize,
    /// Relative shift (`tau / max|K_ii|`) that last made the tangent positive definite.
    last_shift: f64,
    pub(super) roundoff_floor: f64,
}

/// Residual level that round-off in the coordinates alone produces:
/// `8 eps max|x| max_e k_e`, with `k_e` the bar stiffness or `k_h / L_axis^2` for hinges.
pub(crate) fn roundoff_floor(model: &Model, x: &[f64]) -> f64 {
    let xmax = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let bars = model.bars.iter().map(|b| b.stiffness);
    let acts = model.actuators.iter().map(|a| a.rate());
    let hinges = model.hinges.iter().map(|h| {
        let l = (crate::model::node_position(x, h.nodes[2])
            - crate::model::node_position(x, h.nodes[1]))
        .norm();
        h.stiffness / (l * l).max(f64::MIN_POSITIVE)
    });
    let kmax = bars.chain(acts).chain(hinges).fold(0.0_f64, f64::max);
    8.0 * f64::EPSILON * xmax * kmax
}

/// Consecutive Newton iterations with a modified tangent (the exact one indefinite) after
/// which, with [`NewtonSettings::negative_curvature`], the descent is taken to creep near a
/// saddle and a step along the direction of negative curvature is tried
/// ([`super::negative_curvature`]).
const STALLED_ITERATIONS: usize = 3;

/// Newton iterations that met the force-scale tolerance but not the load cap before the
/// state is declared ill-conditioned ([`SolveError::IllConditioned`]).
const STALL_ITERATIONS: usize = 4;

/// Largest residual a converged state may keep: [`LOAD_ACCURACY`] times the largest
/// external force on a free DOF (no cap without external forces).
pub(crate) fn load_cap(model: &Model, free: &[usize]) -> f64 {
    let load = free.iter().map(|&d| model.forces[d].abs()).fold(0.0_f64, f64::max);
    if load > 0.0 {
        LOAD_ACCURACY * load
    } else {
        f64::INFINITY
    }
}

fn max_abs_free(asm: &Assembler, g: &[f64]) -> (f64, usize) {
    let mut best = (0.0, 0);
    for &d in asm.dofs().free_dofs() {
        let v = g[d].abs();
        if !(v <= best.0) {
            best = (v, d / 3);
        }
    }
    best
}

impl<'s> Newton<'s> {
    /// Workspaces for the pattern of `asm`.
    pub(super) fn new(
        asm: Assembler,
        settings: &'s NewtonSettings,
        roundoff_floor: f64,
    ) -> Result<Self, FactorizationError> {
        Ok(Self {
            grad: vec![0.0; asm.dofs().dof_count()],
            values: asm.new_values(),
            lin: TangentSolver::new(&asm)?,
            asm,
            settings,
            shifted: 0,
            modified: 0,
            iterations: 0,
            factorizations: 0,
            escapes: 0,
            last_shift: 0.0,
            roundoff_floor,
        })
    }

    pub(super) fn residual(
        &mut self,
        model: &Model,
        x: &[f64],
    ) -> Result<(f64, usize, f64), ElementError> {
        let scale = self.asm.gradient(model, x, &mut self.grad)?;
        let (r, node) = max_abs_free(&self.asm, &self.grad);
        Ok((r, node, scale))
    }

    /// Factorizes a positive-definite tangent for a descent step, in this order:
    /// 1. the exact tangent `K` (the Newton step);
    /// 2. where `K` is indefinite, the tension-only tangent (compressed bars without their
    ///    negative geometric stiffness): the usual culprit is compression that a trial step
    ///    put into stiff bars, whose `N/L` swamps the soft bending directions; a uniform
    ///    shift large enough to cover it would cut those directions too;
    /// 3. the convex tangent (also Gauss-Newton hinges, every element block positive
    ///    semi-definite, [`TangentKind::Convex`]);
    /// 4. the convex tangent `+ tau I`, `tau` growing by 10 from a decade below the last
    ///    shift that worked (or from `1e-10 max|K_ii|`): only a first-order mechanism of the
    ///    supported structure gets here.
    fn factorize_descent(&mut self, model: &Model, x: &[f64]) -> Result<Tangent, String> {
        if self.try_factorize(0.0)? {
            return Ok(Tangent::Exact);
        }
        for kind in [TangentKind::TensionOnly, TangentKind::Convex] {
            self.asm
                .modified_hessian(model, x, kind, &mut self.values)
                .map_err(|e| e.to_string())?;
            if self.try_factorize(0.0)? {
                return Ok(Tangent::Modified);
            }
        }
        let dmax = TangentSolver::max_diagonal(&self.asm, &self.values).max(f64::MIN_POSITIVE);
        let mut rel = (0.1 * self.last_shift).max(1e-10);
        while rel <= 1e4 {
            if self.try_factorize(rel * dmax)? {
                self.last_shift = rel;
                return Ok(Tangent::Shifted);
            }
            rel *= 10.0;
        }
        Err("no positive-definite shift of the tangent found".into())
    }

    /// One numeric factorization of `values + shift I`; `Ok(true)` when positive definite.
    fn try_factorize(&mut self, shift: f64) -> Result<bool, String> {
        self.factorizations += 1;
        match self.lin.factorize(&self.asm, &self.values, shift) {
            Ok(Factorization::PositiveDefinite) => Ok(true),
            Ok(Factorization::NotPositiveDefinite { .. }) => Ok(false),
            Err(e) => Err(e.to_string()),
        }
    }

    /// Newton iterations from `x` to `max|r_free| <= rtol * scale + floor`; with `final`
    /// (the end of a load path, not an intermediate increment) also to at most
    /// [`LOAD_ACCURACY`] times the largest external force.
    pub(super) fn solve(
        &mut self,
        model: &Model,
        x: &mut [f64],
        rtol: f64,
        final_state: bool,
    ) -> Result<(usize, Vec<f64>), Failure> {
        let s = self.settings;
        let mut residuals = Vec::new();
        let fail = |reason: String, it: usize, res: &Vec<f64>, node: usize, inc: f64| Failure {
            reason,
            crushed: false,
            ill_conditioned: false,
            iteration: it,
            residuals: res.clone(),
            worst_node: node,
            last_increment: inc,
        };
        let mut last_inc = 0.0;
        let free: Vec<usize> = self.asm.dofs().free_dofs().to_vec();
        let mut step = vec![0.0; free.len()];
        let mut trial = x.to_vec();
        let mut e0 =
            self.asm.energy(model, x).map_err(|e| fail(e.to_string(), 0, &residuals, 0, 0.0))?;
        let mut node = 0;
        let cap = if final_state { load_cap(model, &free) } else { f64::INFINITY };
        let mut stalled = 0;
        // consecutive steps with a modified tangent (a creeping descent near a saddle)
        let mut creeping = 0;
        for it in 0..=s.max_iterations {
            let scale = self
                .asm
                .tangent(model, x, &mut self.values, &mut self.grad)
                .map_err(|e| fail(e.to_string(), it, &residuals, node, last_inc))?;
            let (res, worst) = max_abs_free(&self.asm, &self.grad);
            node = worst;
            // relative to the forces of this iterate: a predictor or a rejected step may
            // stretch stiff bars far beyond the equilibrium's forces, and a tolerance frozen
            // at such a start would accept a wrong state
            let tol = rtol * scale + s.absolute_tolerance + self.roundoff_floor;
            residuals.push(res);
            if !res.is_finite() {
                return Err(fail(
                    "the residual is not finite".into(),
                    it,
                    &residuals,
                    node,
                    last_inc,
                ));
            }
            if res <= tol && res <= cap {
                return Ok((it, residuals));
            }
            if res <= tol {
                // converged by the force scale, not by the load: round-off of stiff elements
                // swamps the load; a few more steps tell a slow start from a stall
                stalled += 1;
                if stalled >= STALL_ITERATIONS {
                    let mut f = fail(
                        "the residual stalls above the load accuracy".into(),
                        it,
                        &residuals,
                        node,
                        last_inc,
                    );
                    f.ill_conditioned = true;
                    return Err(f);
                }
            }
            if it == s.max_iterations {
                break;
            }
            self.iterations += 1;
            let mut tangent = self
                .factorize_descent(model, x)
                .map_err(|e| fail(e, it, &residuals, node, last_inc))?;
            creeping = if tangent == Tangent::Exact { 0 } else { creeping + 1 };
            if s.negative_curvature && creeping >= STALLED_ITERATIONS {
                creeping = 0;
                if let Some(e) = self.escape_saddle(model, x, &free, &e0, &mut trial) {
                    e0 = e;
                    continue;
                }
                tangent = self
                    .factorize_descent(model, x)
                    .map_err(|e| fail(e, it, &residuals, node, last_inc))?;
            }
            self.modified += (tangent != Tangent::Exact) as usize;
            self.shifted += (tangent == Tangent::Shifted) as usize;
            for (k, &d) in free.iter().enumerate() {
                step[k] = -self.grad[d];
            }
            self.lin.solve_in_place(&mut step);
            let slope: f64 = free.iter().zip(&step).map(|(&d, u)| self.grad[d] * u).sum();
            let allowance = 1e-12 * (e0.strain().abs() + e0.external.abs());
            let mut alpha = 1.0;
            let mut accepted = false;
            let mut crossed: Option<String> = None;
            for _ in 0..=s.max_backtracks {
                trial.copy_from_slice(x);
                for (k, &d) in free.iter().enumerate() {
                    trial[d] += alpha * step[k];
                }
                let target = e0.total() + 1e-4 * alpha * slope + allowance;
                // in a settling descent no step may pass an element through a degenerate
                // state: the energy barrier of a bar's zero length is finite, and a long
                // step jumps it
                let mut admissible = |x: &[f64], t: &[f64]| match s
                    .negative_curvature
                    .then(|| crossing(model, x, t))
                {
                    Some(Some(what)) => {
                        crossed = Some(what);
                        false
                    }
                    _ => true,
                };
                if let Ok(e) = self.asm.energy(model, &trial) {
                    let e_t = e.total();
                    if e_t.is_finite() && e_t <= target && admissible(x, &trial) {
                        accepted = true;
                        e0 = e;
                        break;
                    }
                }
                if alpha == 1.0 {
                    if let Some(e) = self.restoration(model, &free, &mut trial, target) {
                        if admissible(x, &trial) {
                            accepted = true;
                            e0 = e;
                            break;
                        }
                    }
                }
                alpha *= 0.5;
            }
            last_inc = alpha * step.iter().map(|u| u * u).sum::<f64>().sqrt();
            if !accepted {
                let mut f = fail(
                    "the line search found no energy decrease".into(),
                    it,
                    &residuals,
                    node,
                    last_inc,
                );
                // every decrease passed an element through a degenerate state
                if let Some(what) = crossed {
                    f.reason = what;
                    f.crushed = true;
                }
                return Err(f);
            }
            x.copy_from_slice(&trial);
            self.chord_corrections(model, x, &free, &mut step, &mut trial, &mut e0, allowance);
        }
        Err(fail("no convergence".into(), s.max_iterations, &residuals, node, last_inc))
    }

    /// Restoration of a rejected full step `y = x + p` (a second-order correction, as SQP
    /// methods use against the Maratos effect): Newton steps with the convex tangent at `y`
    /// (fresh factorization), at most `max(chord_steps, 1)`, until the energy meets the
    /// Armijo `target` of the full step. A step along a rotation stretches stiff bars by
    /// `r dphi^2 / 2`, so its energy looks bad although it points the right way; the
    /// restoration pulls the bars back to length along their *current* directions (the
    /// factorization of `K(x)` cannot: its stiff directions are those of `x`), and without
    /// the spurious transverse stiffness of the transient tension. On a stiff-barred panel
    /// fold this takes Newton from 946 to 33 iterations at a bar/hinge ratio of 1e8
    /// (docs/validation.md). The factorization of the last restoration step stays in place
    /// (the chord corrections that follow keep a step only where it lowers the energy).
    pub(super) fn restoration(
        &mut self,
        model: &Model,
        free: &[usize],
        trial: &mut [f64],
        target: f64,
    ) -> Option<EnergyParts> {
        let mut c = vec![0.0; free.len()];
        for _ in 0..self.settings.chord_steps.max(1) {
            self.asm.gradient(model, trial, &mut self.grad).ok()?;
            self.asm.modified_hessian(model, trial, TangentKind::Convex, &mut self.values).ok()?;
            if !self.try_factorize(0.0).ok()? {
                return None;
            }
            for (ci, &d) in c.iter_mut().zip(free) {
                *ci = -self.grad[d];
            }
            self.lin.solve_in_place(&mut c);
            for (ci, &d) in c.iter().zip(free) {
                trial[d] += ci;
            }
            let e = self.asm.energy(model, trial).ok()?;
            if e.total().is_finite() && e.total() <= target {
                return Some(e);
            }
        }
        None
    }

    /// Chord steps `x <- x - K^{-1} r(x)` with the factorization of the last Newton step, kept
    /// while they lower the energy (at most `chord_steps`). A Newton step along a rotation
    /// leaves the circle that stiff bars impose and stretches them quadratically; the chord
    /// step pulls the structure back onto it for the price of one gradient and one solve,
    /// instead of a new factorization (a Shamanskii-type correction).
    #[allow(clippy::too_many_arguments)]
    fn chord_corrections(
        &mut self,
        model: &Model,
        x: &mut [f64],
        free: &[usize],
        step: &mut [f64],
        trial: &mut [f64],
        e0: &mut EnergyParts,
        allowance: f64,
    ) {
        for _ in 0..self.settings.chord_steps {
            if self.asm.gradient(model, x, &mut self.grad).is_err() {
                return;
            }
            for (k, &d) in free.iter().enumerate() {
                step[k] = -self.grad[d];
            }
            if !self.lin.solve_in_place(step) {
                return;
            }
            trial.copy_from_slice(x);
            for (k, &d) in free.iter().enumerate() {
                trial[d] += step[k];
            }
            let guarded = !self.settings.negative_curvature || crossing(model, x, trial).is_none();
            match self.asm.energy(model, trial) {
                Ok(e) if e.total() < e0.total() - allowance && guarded => {
                    *e0 = e;
                    x.copy_from_slice(trial);
                }
                _ => return,
            }
        }
    }

    /// Nodes that move most in the lowest mode, by two steps of shifted inverse iteration.
    fn floppy_nodes(&mut self, dmax: f64) -> Vec<usize> {
        let free = self.asm.dofs().free_dofs().to_vec();
        let mut v: Vec<f64> =
            (0..free.len()).map(|k| 1.0 + ((k * 7919) % 13) as f64 * 0.1).collect();
        let mut shift = 1e-9 * dmax;
        while !matches!(
            self.lin.factorize(&self.asm, &self.values, shift),
            Ok(Factorization::PositiveDefinite)
        ) {
            shift *= 10.0;
            if shift > dmax {
                return Vec::new();
            }
        }
        for _ in 0..3 {
            self.lin.solve_in_place(&mut v);
            let n = v.iter().map(|a| a * a).sum::<f64>().sqrt().max(f64::MIN_POSITIVE);
            v.iter_mut().for_each(|a| *a /= n);
        }
        let mut node_amp: Vec<(usize, f64)> = Vec::new();
        for (k, &d) in free.iter().enumerate() {
            match node_amp.iter_mut().find(|(n, _)| *n == d / 3) {
                Some(e) => e.1 += v[k] * v[k],
                None => node_amp.push((d / 3, v[k] * v[k])),
            }
        }
        node_amp.sort_by(|a, b| b.1.total_cmp(&a.1));
        node_amp.iter().take(6).map(|(n, _)| *n).collect()
    }

    /// `Ok` when `K - ratio max|K_ii| I` is positive definite.
    pub(super) fn check_stable(
        &mut self,
        model: &Model,
        x: &[f64],
        lambda: f64,
    ) -> Result<(), SolveError> {
        self.asm.hessian(model, x, &mut self.values)?;
        let dmax = TangentSolver::max_diagonal(&self.asm, &self.values).max(f64::MIN_POSITIVE);
        let ratio = self.settings.singular_ratio;
        match self.lin.factorize(&self.asm, &self.values, -ratio * dmax)? {
            Factorization::PositiveDefinite => Ok(()),
            Factorization::NotPositiveDefinite { .. } => {
                Err(SolveError::SingularTangent { lambda, ratio, nodes: self.floppy_nodes(dmax) })
            }
        }
    }
}
