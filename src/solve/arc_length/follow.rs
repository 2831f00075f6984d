//! The path-following loop: predictor, constrained Newton corrector, adaptive steps, limit
//! points and the landing on `lambda_end` (formulas in the module above).

use super::{LoadPath, PathControl, PathDiagnostics, PathError, PathPoint, PathSettings, PathStop};
use crate::model::{Assembler, Model, ModelParameters};
use crate::solve::degenerate::crossing;
use crate::solve::equilibrium::StaticProblem;
use crate::solve::linear::{Factorization, TangentSolver};
use crate::solve::newton::roundoff_floor;
use crate::solve::path::validate_problem;
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::{Conj, MatMut};

/// Traces the equilibrium path of `problem` (parameters ramped from `problem.start` at
/// `lambda = 0` to the model's own at `lambda = 1`, and beyond) from `problem.x0`, which is
/// first corrected to the equilibrium at `lambda = 0`.
pub fn follow_path(
    problem: &StaticProblem,
    settings: &PathSettings,
) -> Result<LoadPath, PathError> {
    validate_problem(problem)?;
    settings.validate().map_err(PathError::Settings)?;
    let mut t = Tracer::new(problem, settings)?;
    let mut x = problem.x0.clone();
    let start = t.correct_fixed(&mut x, 0.0).map_err(|f| t.failure(f, 0.0, 0.0, 0, 0.0))?;
    t.trace(x, 0.0, start, settings.step.signum())
}

impl Tracer<'_> {
    /// The path from the equilibrium `(x, lambda)` (found in `iterations`), its first load
    /// increment of sign `direction`.
    pub(super) fn trace(
        &mut self,
        mut x: Vec<f64>,
        mut lambda: f64,
        iterations: usize,
        direction: f64,
    ) -> Result<LoadPath, PathError> {
        let settings = self.settings;
        let displacement = x[settings.monitor] - self.x0[settings.monitor];
        let mut path = LoadPath {
            points: vec![PathPoint {
                lambda,
                displacement,
                iterations,
                stable: self.stable(&x, lambda),
                gsp: 1.0,
            }],
            states: vec![x.clone()],
            limit_points: Vec::new(),
            stop: PathStop::MaxSteps,
        };
        let nominal = settings.step.abs();
        let mut size = nominal;
        let mut memory = Memory { direction, first: None, previous: None, last_norm: None };
        let mut last_dlambda = 0.0;
        while path.points.len() <= settings.max_steps {
            let (ok, x_new, lambda_new, iterations, landing) =
                match self.attempt(&x, lambda, size, &memory) {
                    Ok(accepted) => accepted,
                    Err(f) => {
                        size *= 0.5;
                        if size < settings.min_step_ratio * nominal {
                            let u = path.points.last().map_or(0.0, |p| p.displacement);
                            return Err(self.failure(f, lambda, u, path.points.len(), size));
                        }
                        continue;
                    }
                };
            let dlambda = ok.lambda - lambda;
            if dlambda * last_dlambda < 0.0 {
                path.limit_points.push(path.points.len() - 1);
            }
            memory.direction = ok.direction;
            memory.first.get_or_insert_with(|| ok.hat.iter().map(|h| h * h).sum());
            memory.previous = Some(ok.hat);
            memory.last_norm = Some(distance(&x_new, &x));
            last_dlambda = dlambda;
            let u = x_new[settings.monitor] - self.x0[settings.monitor];
            path.points.push(PathPoint {
                lambda: lambda_new,
                displacement: u,
                iterations,
                stable: self.stable(&x_new, lambda_new),
                gsp: ok.gsp,
            });
            path.states.push(x_new.clone());
            x = x_new;
            lambda = lambda_new;
            if landing {
                path.stop = PathStop::LambdaEnd;
                return Ok(path);
            }
            if u.abs() > settings.control_limit {
                path.stop = PathStop::ControlLimit;
                return Ok(path);
            }
            if ok.iterations <= settings.easy_iterations {
                size = (size * settings.growth).min(settings.max_step_ratio * nominal);
            }
        }
        Ok(path)
    }
}

/// What the generalized displacement control remembers between steps.
struct Memory {
    /// Sign of the load increment of the last predictor.
    direction: f64,
    /// `du_hat_1^1 . du_hat_1^1` of the first step.
    first: Option<f64>,
    /// `du_hat_1^(k-1)`, the tangent displacement of the last predictor (free DOFs).
    previous: Option<Vec<f64>>,
    /// Norm of the last accepted increment `|x_k - x_(k-1)|`, m.
    last_norm: Option<f64>,
}

/// A predictor may move the free DOFs at most this many times as far as the last accepted
/// step: near a limit point `du_hat` grows without bound and the MGDCM predictor could jump
/// over a whole branch.
const MAX_PREDICTOR_GROWTH: f64 = 2.0;

/// A converged step.
struct StepOk {
    x: Vec<f64>,
    lambda: f64,
    iterations: usize,
    /// Predictor tangent displacement `du_hat_1^k` (free DOFs).
    hat: Vec<f64>,
    direction: f64,
    gsp: f64,
}

/// A failed attempt.
pub(super) struct Failure {
    reason: String,
    residuals: Vec<f64>,
    crushed: bool,
}

impl Failure {
    pub(super) fn new(reason: impl Into<String>, residuals: &[f64]) -> Self {
        Self { reason: reason.into(), residuals: residuals.to_vec(), crushed: false }
    }
}

/// Workspaces of one path: the ramped model, the assembler and the factorizations.
pub(super) struct Tracer<'a> {
    model: &'a Model,
    /// The problem's start positions (displacements are measured from them).
    x0: Vec<f64>,
    work: Model,
    start: ModelParameters,
    end: ModelParameters,
    /// `q = f_end - f_start` on the free DOFs when only the forces are ramped.
    exact_load: Option<Vec<f64>>,
    asm: Assembler,
    pub(super) free: Vec<usize>,
    symbolic: SymbolicLu<usize>,
    cholesky: TangentSolver,
    values: Vec<f64>,
    grad: Vec<f64>,
    pub(super) settings: &'a PathSettings,
    floor: f64,
    control: Option<usize>,
}

/// An accepted step: the step, the new point (landed on `lambda_end` when `landing`) and
/// its iterations.
type Accepted = (StepOk, Vec<f64>, f64, usize, bool);

impl<'a> Tracer<'a> {
    /// One step, checked for crushed elements, and landed on `lambda_end` when it passes it
    /// (by Newton at fixed `lambda_end` from the interpolated state, accepted only within
    /// the step's own length of `x`: farther is another branch).
    fn attempt(
        &mut self,
        x: &[f64],
        lambda: f64,
        size: f64,
        memory: &Memory,
    ) -> Result<Accepted, Failure> {
        let ok = self.step(x, lambda, size, memory)?;
        if let Some(what) = crossing(self.model, x, &ok.x) {
            return Err(Failure { reason: what, residuals: Vec::new(), crushed: true });
        }
        let end = self.settings.lambda_end;
        if !(lambda < end && ok.lambda >= end) {
            let (y, l, it) = (ok.x.clone(), ok.lambda, ok.iterations);
            return Ok((ok, y, l, it, false));
        }
        let s = (end - lambda) / (ok.lambda - lambda);
        let mut y: Vec<f64> = x.iter().zip(&ok.x).map(|(a, b)| a + s * (b - a)).collect();
        let it = self.correct_fixed(&mut y, end)?;
        let (far, chord) = (distance(&y, x), distance(&ok.x, x));
        if far > 1.5 * chord {
            let reason = format!(
                "the landing on lambda = {end} left the branch ({far:.3e} m from a {chord:.3e} m step)"
            );
            return Err(Failure::new(reason, &[]));
        }
        let iterations = ok.iterations + it;
        Ok((ok, y, end, iterations, true))
    }

    pub(super) fn new(
        problem: &'a StaticProblem,
        settings: &'a PathSettings,
    ) -> Result<Self, PathError> {
        let model = problem.model;
        let asm = Assembler::new(model, problem.supports.dof_map(model));
        let free = asm.dofs().free_dofs().to_vec();
        let index = |what: &'static str, dof: usize| {
            (dof < model.dof_count())
                .then(|| asm.dofs().free_index(dof))
                .flatten()
                .ok_or(PathError::Dof { what, dof })
        };
        index("monitor", settings.monitor)?;
        let control = match settings.control {
            PathControl::Displacement { dof } => Some(index("control", dof)?),
            PathControl::GeneralizedDisplacement => None,
        };
        let start = problem.start.clone();
        let end = model.parameters();
        if start == end {
            return Err(PathError::NoLoad);
        }
        let same_rest = start.bar_rest == end.bar_rest
            && start.hinge_rest == end.hinge_rest
            && start.actuator_rest == end.actuator_rest;
        let exact_load =
            same_rest.then(|| free.iter().map(|&d| end.forces[d] - start.forces[d]).collect());
        let symbolic = SymbolicLu::try_new(asm.symbolic()).map_err(|e| {
            PathError::Problem(crate::solve::linear::FactorizationError(format!("{e:?}")).into())
        })?;
        let cholesky = TangentSolver::new(&asm).map_err(|e| PathError::Problem(e.into()))?;
        let mut work = model.clone();
        work.set_parameters(&start);
        Ok(Self {
            model,
            x0: problem.x0.clone(),
            work,
            floor: roundoff_floor(model, &problem.x0),
            exact_load,
            values: asm.new_values(),
            grad: vec![0.0; model.dof_count()],
            start,
            end,
            free,
            symbolic,
            cholesky,
            asm,
            settings,
            control,
        })
    }

    fn set_lambda(&mut self, lambda: f64) {
        self.work.set_parameters(&ModelParameters::lerp(&self.start, &self.end, lambda));
    }

    /// The reference load `q = -dr/dlambda` on the free DOFs: exact for a pure load ramp,
    /// else a central difference of the gradient with `h = 1e-6 max(1, |lambda|)`.
    pub(super) fn reference_load(&mut self, x: &[f64], lambda: f64) -> Result<Vec<f64>, String> {
        if let Some(q) = &self.exact_load {
            return Ok(q.clone());
        }
        let h = 1e-6 * lambda.abs().max(1.0);
        let mut g = [Vec::new(), Vec::new()];
        for (gi, l) in g.iter_mut().zip([lambda + h, lambda - h]) {
            self.set_lambda(l);
            self.asm.gradient(&self.work, x, &mut self.grad).map_err(|e| e.to_string())?;
            *gi = self.free.iter().map(|&d| self.grad[d]).collect();
        }
        self.set_lambda(lambda);
        Ok(g[0].iter().zip(&g[1]).map(|(p, m)| -(p - m) / (2.0 * h)).collect())
    }

    /// Residual on the free DOFs, its max norm and the convergence tolerance, with the exact
    /// tangent assembled into `values`.
    pub(super) fn residual(
        &mut self,
        x: &[f64],
        lambda: f64,
    ) -> Result<(Vec<f64>, f64, f64), String> {
        self.set_lambda(lambda);
        let scale = self
            .asm
            .tangent(&self.work, x, &mut self.values, &mut self.grad)
            .map_err(|e| e.to_string())?;
        let r: Vec<f64> = self.free.iter().map(|&d| self.grad[d]).collect();
        let max =
            r.iter().fold(0.0_f64, |m, v| if v.abs() > m || v.is_nan() { v.abs() } else { m });
        let s = self.settings;
        Ok((r, max, s.relative_tolerance * scale + s.absolute_tolerance + self.floor))
    }

    /// Solves `K [du_hat, du_bar] = [q, -r]` with an LU of the tangent in `values`.
    pub(super) fn solve_pair(&self, q: &[f64], r: &[f64]) -> Result<(Vec<f64>, Vec<f64>), String> {
        let n = self.free.len();
        let lu = Lu::try_new_with_symbolic(self.symbolic.clone(), self.asm.matrix(&self.values))
            .map_err(|e| format!("the LU factorization of the tangent failed: {e:?}"))?;
        let mut rhs: Vec<f64> = q.iter().copied().chain(r.iter().map(|v| -v)).collect();
        lu.solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(&mut rhs, n, 2));
        if rhs.iter().any(|v| !v.is_finite()) {
            return Err("the tangent is singular (a limit or bifurcation point)".into());
        }
        let bar = rhs.split_off(n);
        Ok((rhs, bar))
    }

    pub(super) fn add(&self, x: &mut [f64], dlambda: f64, hat: &[f64], bar: &[f64]) {
        for (k, &d) in self.free.iter().enumerate() {
            x[d] += dlambda * hat[k] + bar[k];
        }
    }

    /// Newton at fixed `lambda` from `x` (LU of the exact tangent); the iterations.
    pub(super) fn correct_fixed(&mut self, x: &mut [f64], lambda: f64) -> Result<usize, Failure> {
        let mut residuals = Vec::new();
        for it in 0..=self.settings.max_iterations {
            let (r, res, tol) =
                self.residual(x, lambda).map_err(|e| Failure::new(e, &residuals))?;
            residuals.push(res);
            if res <= tol {
                return Ok(it);
            }
            if !res.is_finite() {
                return Err(Failure::new("the residual is not finite", &residuals));
            }
            let zero = vec![0.0; r.len()];
            let (_, bar) = self.solve_pair(&zero, &r).map_err(|e| Failure::new(e, &residuals))?;
            self.add(x, 0.0, &zero, &bar);
        }
        let n = self.settings.max_iterations;
        Err(Failure::new(format!("no convergence in {n} iterations"), &residuals))
    }

    /// One step of size `size` (> 0) from the equilibrium `(x, lambda)`.
    fn step(
        &mut self,
        x: &[f64],
        lambda: f64,
        size: f64,
        memory: &Memory,
    ) -> Result<StepOk, Failure> {
        let fail = |e: String, res: &[f64]| Failure::new(e, res);
        let (r, _, _) = self.residual(x, lambda).map_err(|e| fail(e, &[]))?;
        let q = self.reference_load(x, lambda).map_err(|e| fail(e, &[]))?;
        let (hat, _) = self.solve_pair(&q, &r).map_err(|e| fail(e, &[]))?;
        let (mut direction, mut gsp) = (memory.direction, 1.0);
        let dlambda = match self.control {
            Some(c) => size * self.settings.step.signum() / hat[c],
            None => {
                if let (Some(first), Some(prev)) = (memory.first, &memory.previous) {
                    gsp = first / dot(prev, &hat);
                    if gsp < 0.0 {
                        direction = -direction;
                    }
                }
                direction * size * gsp.abs().sqrt()
            }
        };
        let dlambda = match memory.last_norm {
            Some(n) if dlambda.abs() * norm(&hat) > MAX_PREDICTOR_GROWTH * n => {
                dlambda.signum() * MAX_PREDICTOR_GROWTH * n / norm(&hat)
            }
            _ => dlambda,
        };
        if !dlambda.is_finite() {
            return Err(fail(
                "the predictor is not finite (tangent parallel to the constraint)".into(),
                &[],
            ));
        }
        let constraint = memory.previous.clone().unwrap_or_else(|| hat.clone());
        let mut y = x.to_vec();
        let zero = vec![0.0; hat.len()];
        self.add(&mut y, dlambda, &hat, &zero);
        let mut l = lambda + dlambda;
        let mut residuals = Vec::new();
        for it in 0..=self.settings.max_iterations {
            let (r, res, tol) = self.residual(&y, l).map_err(|e| fail(e, &residuals))?;
            residuals.push(res);
            if res <= tol {
                // a corrector that travels farther than the predictor has left the branch
                // (it may converge on a disconnected one): cut the step
                let predicted = dlambda.abs() * norm(&hat);
                let moved: f64 = self
                    .free
                    .iter()
                    .zip(&hat)
                    .map(|(&d, h)| {
                        let e = y[d] - x[d] - dlambda * h;
                        e * e
                    })
                    .sum::<f64>()
                    .sqrt();
                if moved > predicted {
                    return Err(fail(format!("the corrector left the branch ({moved:.3e} m from a {predicted:.3e} m predictor)"), &residuals));
                }
                return Ok(StepOk { x: y, lambda: l, iterations: it, hat, direction, gsp });
            }
            if !res.is_finite() || it == self.settings.max_iterations {
                break;
            }
            let q = self.reference_load(&y, l).map_err(|e| fail(e, &residuals))?;
            let (h, b) = self.solve_pair(&q, &r).map_err(|e| fail(e, &residuals))?;
            let d = match self.control {
                Some(c) => -b[c] / h[c],
                None => -dot(&constraint, &b) / dot(&constraint, &h),
            };
            if !d.is_finite() {
                return Err(fail("the corrector is not finite".into(), &residuals));
            }
            self.add(&mut y, d, &h, &b);
            l += d;
        }
        let n = self.settings.max_iterations;
        Err(fail(format!("no convergence in {n} iterations"), &residuals))
    }

    /// Whether `K - singular_ratio max|K_ii| I` is positive definite at `(x, lambda)`.
    pub(super) fn stable(&mut self, x: &[f64], lambda: f64) -> bool {
        self.set_lambda(lambda);
        if self.asm.hessian(&self.work, x, &mut self.values).is_err() {
            return false;
        }
        let dmax = TangentSolver::max_diagonal(&self.asm, &self.values);
        let shift = -self.settings.singular_ratio * dmax;
        matches!(
            self.cholesky.factorize(&self.asm, &self.values, shift),
            Ok(Factorization::PositiveDefinite)
        )
    }

    pub(super) fn failure(
        &self,
        f: Failure,
        lambda: f64,
        displacement: f64,
        points: usize,
        step: f64,
    ) -> PathError {
        if f.crushed {
            return PathError::Crushed { lambda, what: f.reason };
        }
        PathError::NotConverged(Box::new(PathDiagnostics {
            lambda,
            displacement,
            points,
            step,
            reason: f.reason,
            residuals: f.residuals,
        }))
    }
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum::<f64>().sqrt()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}
