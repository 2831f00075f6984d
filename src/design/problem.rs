//! A robot design as a smooth optimization problem: the `[optimize]` variables mapped onto
//! [`Parameter`]s, the objective and the constraints evaluated by walks and their adjoint
//! gradients ([`gait_gradient`]).
//!
//! ```text
//! maximize   J = agg_P f(d, P)            (mm; worst: an epigraph variable t, f_P - t >= 0)
//! subject to 1 - tau(d, P) / tau_max >= 0           per payload (hot Wahl wire stress)
//!            rho(d) - rho_min >= 0,  rho_max - rho(d) >= 0    per spec (pre-stretch)
//!            |x_b - x_a|_rest / d_min - 1 >= 0                 per spec (end distance)
//!            lower <= d <= upper
//! ```
//!
//! The pre-stretch `rho = L_installed / L_free` and the end distance are closed forms of the
//! design (`d rho = dL_i / L_f - rho dL_f / L_f`, with `dL_i` the change of the attachment
//! distance where the installed length follows it).

use super::DesignError;
use crate::optimize::{ClusterConstraint, Sym2};
use crate::optimize::{EvalFailure, Evaluation, SmoothProblem, Values};
use crate::robot::Robot;
use crate::scene::optimize::{Aggregate, OptimizeSpec};
use crate::scene::Problem;
use crate::sensitivity::design::end_motion_along_axis;
use crate::sensitivity::{eigen_gap, gait_gradient, Functional, Parameter, ParameterKind};

/// Objective scale: the functional in millimetres (steps are a few mm) or as is (angles).
fn objective_scale(f: Functional) -> f64 {
    match f {
        Functional::Theta1 | Functional::Theta2 => 1.0,
        _ => 1e3,
    }
}

/// The robot design problem.
#[derive(Debug, Clone)]
pub struct RobotDesign {
    /// The problem file (gait, solver, constraints).
    pub problem: Problem,
    /// The weave's surface for the self-contact checks of every walk.
    pub clearance: crate::robot::clearance::Clearance,
    /// The starting robot.
    pub base: Robot,
    /// The design parameters, one per variable (the epigraph variable, if any, comes last).
    pub parameters: Vec<Parameter>,
    /// Bounds of the design parameters.
    pub bounds: Vec<[f64; 2]>,
    /// The objective functional.
    pub objective: Functional,
    /// Payloads, multiples of the self-weight.
    pub payloads: Vec<f64>,
    /// The `[optimize]` section.
    pub spec: OptimizeSpec,
    /// The stiff mode of the starting design (tracked by MAC across designs) and the
    /// stiff eigenvalue there (the scale of the eigenvalue-gap constraint), when the
    /// constraint is on.
    pub stiff_reference: Option<(Vec<f64>, f64)>,
    /// The starting design's stability margin without payload, N/m, when the stability
    /// constraint is on.
    pub unloaded_margin: Option<f64>,
    /// Model the worst case over several payloads by an epigraph variable (SQP); without
    /// it the objective is the plain minimum (for enumeration and derivative-free search).
    pub epigraph_variable: bool,
}

/// Bounds of the epigraph variable `t` (mm), wide against any step.
const EPIGRAPH_BOUND: f64 = 100.0;

impl RobotDesign {
    /// The design problem of `problem` (which must have an `[optimize]` section).
    pub fn new(problem: &Problem) -> Result<Self, DesignError> {
        let spec = problem.optimize.clone().ok_or(DesignError::NoSection)?;
        let base = problem.assemble_robot()?;
        let all = Parameter::all(&base);
        let objective = Functional::ALL
            .iter()
            .copied()
            .filter(|f| Functional::STATES.contains(f))
            .find(|f| f.name() == spec.objective)
            .ok_or_else(|| DesignError::Invalid {
                key: "optimize.objective".into(),
                reason: format!(
                    "unknown functional '{}' (functionals: {})",
                    spec.objective,
                    Functional::STATES.iter().map(|f| f.name()).collect::<Vec<_>>().join(", ")
                ),
            })?;
        if spec.variables.is_empty() {
            return Err(DesignError::Invalid {
                key: "optimize.variables".into(),
                reason: "is empty".into(),
            });
        }
        let mut parameters = Vec::new();
        let mut bounds = Vec::new();
        for (k, v) in spec.variables.iter().enumerate() {
            let key = format!("optimize.variables[{k}]");
            let p = all.iter().find(|p| p.name == v.name).cloned().ok_or_else(|| {
                DesignError::Invalid {
                    key: format!("{key}.name"),
                    reason: format!(
                        "unknown parameter '{}' (parameters: {})",
                        v.name,
                        all.iter()
                            .filter(|p| p.kind != ParameterKind::Payload)
                            .map(|p| p.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                }
            })?;
            if p.kind == ParameterKind::Payload
                || parameters.iter().any(|q: &Parameter| q.name == p.name)
            {
                return Err(DesignError::Invalid {
                    key: format!("{key}.name"),
                    reason: format!(
                        "'{}' cannot be a variable (the payload) or is repeated",
                        p.name
                    ),
                });
            }
            let edge = spec.constraints.edge_distance;
            let (lo, hi) = match p.kind {
                ParameterKind::Attachment { .. } => (edge, p.upper_bound(&base) - edge),
                _ => (f64::NAN, f64::NAN),
            };
            let lower = v.lower.unwrap_or(lo);
            let upper = v.upper.unwrap_or(hi);
            let value = p.value(&base);
            if !(lower.is_finite() && upper.is_finite() && lower < upper) {
                return Err(DesignError::Invalid {
                    key,
                    reason: format!("needs finite bounds lower < upper (got {lower}, {upper})"),
                });
            }
            if !(lower <= value && value <= upper) {
                return Err(DesignError::Invalid {
                    key,
                    reason: format!(
                        "the problem file's value {} lies outside the bounds [{lower}, {upper}]",
                        crate::check::short(value)
                    ),
                });
            }
            bounds.push([lower.max(p.lower_bound()), upper.min(p.upper_bound(&base))]);
            parameters.push(p);
        }
        let payloads =
            if spec.payloads.is_empty() { vec![base.load.payload] } else { spec.payloads.clone() };
        let clearance = crate::robot::clearance::Clearance::new(&base.weave);
        Ok(Self {
            problem: problem.clone(),
            clearance,
            base,
            parameters,
            bounds,
            objective,
            payloads,
            spec,
            stiff_reference: None,
            unloaded_margin: None,
            epigraph_variable: true,
        })
        .and_then(|mut d: Self| {
            if d.spec.constraints.eigen_gap > 0.0 {
                let gap = eigen_gap(&d.base, &[], None)?;
                d.stiff_reference = Some((gap.stiff_mode, gap.stiff));
            }
            if d.spec.constraints.min_stability > 0.0 {
                let unloaded = d.base.with_payload(0.0)?;
                let (gait, newton) = (&d.problem.gait, &d.newton());
                let w = crate::robot::walk(&unloaded, gait, newton)?;
                d.unloaded_margin = Some(Functional::StabilityMargin.of(&unloaded, gait, &w));
            }
            Ok(d)
        })
    }

    /// The Newton settings of the design's walks: the problem's, following limit points only
    /// with `[optimize] follow_limit_points`.
    pub fn newton(&self) -> crate::solve::NewtonSettings {
        crate::solve::NewtonSettings {
            limit_points: self.spec.follow_limit_points,
            ..self.problem.solver.equilibrium.clone()
        }
    }

    /// `Err` with the named reason where the walk `w` of `robot` takes a state a prototype
    /// cannot, or comes nearer to itself than `min_clearance` (`[optimize.constraints]
    /// self_contact`).
    fn check_clearance(&self, robot: &Robot, w: &crate::robot::Walk) -> Result<(), String> {
        let c = &self.spec.constraints;
        if !c.self_contact {
            return Ok(());
        }
        let found =
            crate::robot::inspect_walk(robot, w, &self.clearance).map_err(|e| e.to_string())?;
        if let Some(v) = found.violations.first() {
            return Err(format!("the walk is not a state a prototype can take: {v}"));
        }
        if found.min_clearance < c.min_clearance {
            return Err(format!(
                "the walk comes within {} m of itself ({}), below min_clearance = {} m",
                crate::check::short(found.min_clearance),
                found.closest_state,
                crate::check::short(c.min_clearance)
            ));
        }
        Ok(())
    }

    /// Whether the objective has an epigraph variable (worst over several payloads).
    pub fn epigraph(&self) -> bool {
        self.epigraph_variable && self.spec.aggregate == Aggregate::Worst && self.payloads.len() > 1
    }

    /// The aggregate of per-payload values `(f, df)`: the mean, or the worst (its gradient
    /// the worst payload's).
    fn aggregate(&self, per_payload: &[(f64, Vec<f64>)]) -> (f64, Vec<f64>) {
        let m = per_payload.len() as f64;
        match self.spec.aggregate {
            Aggregate::Worst => {
                let worst =
                    per_payload.iter().min_by(|a, b| a.0.total_cmp(&b.0)).expect("a payload");
                worst.clone()
            }
            Aggregate::Mean => {
                let n = per_payload[0].1.len();
                let value = per_payload.iter().map(|o| o.0).sum::<f64>() / m;
                (
                    value,
                    (0..n).map(|k| per_payload.iter().map(|o| o.1[k]).sum::<f64>() / m).collect(),
                )
            }
        }
    }

    /// The starting design (the problem file's values; the epigraph variable at its lower
    /// bound).
    pub fn start(&self) -> Vec<f64> {
        let mut x: Vec<f64> = self.parameters.iter().map(|p| p.value(&self.base)).collect();
        if self.epigraph() {
            x.push(-EPIGRAPH_BOUND);
        }
        x
    }

    /// The robot at design `x` (design parameters only).
    pub fn robot_at(&self, x: &[f64]) -> Result<Robot, crate::sensitivity::SensitivityError> {
        let mut r = self.base.clone();
        for (p, &v) in self.parameters.iter().zip(x) {
            r = p.apply(&r, v)?;
        }
        Ok(r)
    }

    /// The heaviest payload.
    fn heaviest(&self) -> Option<f64> {
        self.payloads.iter().copied().reduce(f64::max)
    }

    /// The reference margin when the stability constraint applies at `payload` (the
    /// heaviest), else `None`.
    fn stability_at(&self, payload: f64) -> Option<f64> {
        self.unloaded_margin.filter(|_| Some(payload) == self.heaviest())
    }

    /// Pre-stretch and end distance of every actuator spec, with their gradients.
    fn geometry(&self, robot: &Robot) -> Vec<(f64, Vec<f64>, f64, Vec<f64>)> {
        let specs = robot.actuators.iter().map(|a| a.spec + 1).max().unwrap_or(0);
        let x = &robot.rest.positions;
        (0..specs)
            .filter_map(|s| {
                let i = robot.actuators.iter().position(|a| a.spec == s)?;
                let (a, installed) = (&robot.model.actuators[i], &robot.actuators[i]);
                let (li, lf) = (installed.installed_length, a.spring.free_length);
                let rho = li / lf;
                let distance = a.length(x);
                let mut d_rho = Vec::new();
                let mut d_dist = Vec::new();
                for p in &self.parameters {
                    let dir = p.direction(robot, &robot.model);
                    let dl = dir.actuator_rest[i];
                    let moved: f64 = (0..2)
                        .map(|end| end_motion_along_axis(a, end, &dir.actuator_ends[i][end], x))
                        .sum();
                    let df = match p.kind {
                        ParameterKind::FreeLength { spec, .. } if spec == s => 1.0,
                        _ => 0.0,
                    };
                    d_rho.push(dl / lf - rho * df / lf);
                    d_dist.push(moved);
                }
                Some((rho, d_rho, distance, d_dist))
            })
            .collect()
    }

    /// Constraint names, in the order of [`Evaluation::constraints`].
    pub fn names(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.epigraph() {
            out.extend(
                self.payloads
                    .iter()
                    .map(|p| format!("objective at {} x above t", crate::check::short(*p))),
            );
        }
        out.extend(
            self.payloads.iter().map(|p| format!("wire stress at {} x", crate::check::short(*p))),
        );
        if let Some(p) = self.heaviest().filter(|_| self.unloaded_margin.is_some()) {
            out.push(format!("stability margin at {} x", crate::check::short(p)));
        }
        let specs = self.base.actuators.iter().map(|a| a.spec + 1).max().unwrap_or(0);
        for s in 0..specs {
            out.push(format!("pre-stretch[{s}] >= min"));
            out.push(format!("pre-stretch[{s}] <= max"));
            out.push(format!("end distance[{s}]"));
        }
        out
    }

    fn evaluate_all(&self, x: &[f64]) -> Result<Evaluation, EvalFailure> {
        let n = self.parameters.len();
        let fail =
            |e: &dyn std::fmt::Display, solves| EvalFailure::with_solves(e.to_string(), solves);
        let robot = self.robot_at(&x[..n]).map_err(|e| fail(&e, 0))?;
        let (gait, newton) = (&self.problem.gait, &self.newton());
        let scale = objective_scale(self.objective);
        let c = &self.spec.constraints;
        let mut solves = 0;
        let mut objectives = Vec::new();
        let mut stresses = Vec::new();
        let mut margins = Vec::new();
        for &payload in &self.payloads {
            let r = robot.with_payload(payload).map_err(|e| fail(&e, solves))?;
            let stability = self.stability_at(payload);
            let functionals: &[Functional] = if stability.is_some() {
                &[self.objective, Functional::SmaStress, Functional::StabilityMargin]
            } else {
                &[self.objective, Functional::SmaStress]
            };
            let g = gait_gradient(&r, gait, newton, &self.parameters, functionals)
                .map_err(|e| fail(&e, solves))?;
            self.check_clearance(&r, &g.walk).map_err(|e| fail(&e, solves))?;
            if let Some(reference) = stability {
                margins.push((
                    g.functional_values[2] / reference - self.spec.constraints.min_stability,
                    g.gradient[2].iter().map(|v| v / reference).collect::<Vec<_>>(),
                ));
            }
            solves += g.states;
            objectives.push((
                scale * g.functional_values[0],
                g.gradient[0].iter().map(|v| scale * v).collect::<Vec<_>>(),
            ));
            let tau = g.functional_values[1] / c.max_wire_stress;
            stresses.push((
                1.0 - tau,
                g.gradient[1].iter().map(|v| -v / c.max_wire_stress).collect::<Vec<_>>(),
            ));
        }
        let width = x.len();
        let pad = |mut g: Vec<f64>| {
            g.resize(width, 0.0);
            g
        };
        let (objective, gradient) = if self.epigraph() {
            let mut g = vec![0.0; width];
            g[n] = 1.0;
            (x[n], g)
        } else {
            let (value, grad) = self.aggregate(&objectives);
            (value, pad(grad))
        };
        let mut constraints = Vec::new();
        let mut jacobian = Vec::new();
        if self.epigraph() {
            for (f, g) in &objectives {
                constraints.push(f - x[n]);
                let mut row = pad(g.clone());
                row[n] = -1.0;
                jacobian.push(row);
            }
        }
        for (v, g) in stresses.into_iter().chain(margins) {
            constraints.push(v);
            jacobian.push(pad(g));
        }
        for (rho, d_rho, distance, d_dist) in self.geometry(&robot) {
            constraints.push(rho - c.min_prestretch);
            jacobian.push(pad(d_rho.clone()));
            constraints.push(c.max_prestretch - rho);
            jacobian.push(pad(d_rho.iter().map(|v| -v).collect()));
            constraints.push(distance / c.min_end_distance - 1.0);
            jacobian.push(pad(d_dist.iter().map(|v| v / c.min_end_distance).collect()));
        }
        let clusters =
            self.cluster(&robot, width).map_err(|e| fail(&e, solves))?.into_iter().collect();
        Ok(Evaluation { objective, gradient, constraints, jacobian, clusters, solves })
    }

    /// The eigenvalue-gap constraint `lambda_s I - r M_flex ⪰ 0`, divided by the starting
    /// design's `lambda_s` (so that it is of order 1), with its derivatives.
    fn cluster(
        &self,
        robot: &Robot,
        width: usize,
    ) -> Result<Option<ClusterConstraint>, crate::sensitivity::SensitivityError> {
        let Some((reference, scale)) = &self.stiff_reference else { return Ok(None) };
        let gap = eigen_gap(robot, &self.parameters, Some(reference))?;
        let r = self.spec.constraints.eigen_gap / scale;
        let sym =
            |m: &faer::Mat<f64>| Sym2 { a: r * m[(0, 0)], b: r * m[(0, 1)], c: r * m[(1, 1)] };
        let mut shift_gradient: Vec<f64> = gap.stiff_gradient.iter().map(|g| g / scale).collect();
        shift_gradient.resize(width, 0.0);
        let mut matrix_derivatives: Vec<Sym2> = gap.flexible_matrices.iter().map(sym).collect();
        matrix_derivatives.resize(width, Sym2 { a: 0.0, b: 0.0, c: 0.0 });
        Ok(Some(ClusterConstraint {
            shift: gap.stiff / scale,
            shift_gradient,
            matrix: sym(&gap.cluster_matrix()),
            matrix_derivatives,
        }))
    }
}

impl SmoothProblem for RobotDesign {
    fn num_variables(&self) -> usize {
        self.parameters.len() + usize::from(self.epigraph())
    }

    fn lower_bounds(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self.bounds.iter().map(|b| b[0]).collect();
        if self.epigraph() {
            b.push(-EPIGRAPH_BOUND);
        }
        b
    }

    fn upper_bounds(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self.bounds.iter().map(|b| b[1]).collect();
        if self.epigraph() {
            b.push(EPIGRAPH_BOUND);
        }
        b
    }

    fn variable_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.parameters.iter().map(|p| p.name.clone()).collect();
        if self.epigraph() {
            names.push("t (worst objective)".into());
        }
        names
    }

    fn constraint_names(&self) -> Vec<String> {
        self.names()
    }

    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, EvalFailure> {
        self.evaluate_all(x)
    }

    /// Walks only (no adjoint), for enumeration and derivative-free search.
    fn evaluate_values(&self, x: &[f64]) -> Result<Values, EvalFailure> {
        if self.epigraph() {
            let e = self.evaluate_all(x)?;
            return Ok(Values {
                objective: e.objective,
                constraints: e.constraints,
                cluster_margins: Vec::new(),
                solves: e.solves,
            });
        }
        let n = self.parameters.len();
        let fail =
            |e: &dyn std::fmt::Display, solves| EvalFailure::with_solves(e.to_string(), solves);
        let robot = self.robot_at(&x[..n]).map_err(|e| fail(&e, 0))?;
        let (gait, newton) = (&self.problem.gait, &self.newton());
        let c = &self.spec.constraints;
        let mut solves = 0;
        let mut objectives = Vec::new();
        let mut constraints = Vec::new();
        let mut margins = Vec::new();
        for &payload in &self.payloads {
            let r = robot.with_payload(payload).map_err(|e| fail(&e, solves))?;
            let w = crate::robot::walk(&r, gait, newton).map_err(|e| fail(&e, solves))?;
            self.check_clearance(&r, &w).map_err(|e| fail(&e, solves))?;
            solves += w.states();
            objectives.push((
                objective_scale(self.objective) * self.objective.of(&r, gait, &w),
                Vec::<f64>::new(),
            ));
            constraints.push(1.0 - Functional::SmaStress.of(&r, gait, &w) / c.max_wire_stress);
            if let Some(reference) = self.stability_at(payload) {
                margins.push(
                    Functional::StabilityMargin.of(&r, gait, &w) / reference - c.min_stability,
                );
            }
        }
        constraints.extend(margins);
        for (rho, _, distance, _) in self.geometry(&robot) {
            constraints.extend([
                rho - c.min_prestretch,
                c.max_prestretch - rho,
                distance / c.min_end_distance - 1.0,
            ]);
        }
        let objective = match self.spec.aggregate {
            Aggregate::Worst => objectives.iter().map(|o| o.0).fold(f64::INFINITY, f64::min),
            Aggregate::Mean => {
                objectives.iter().map(|o| o.0).sum::<f64>() / objectives.len() as f64
            }
        };
        let cluster_margins = self
            .cluster(&robot, 0)
            .map_err(|e| fail(&e, solves))?
            .map(|c| c.margin())
            .into_iter()
            .collect();
        Ok(Values { objective, constraints, cluster_margins, solves })
    }

    fn cluster_names(&self) -> Vec<String> {
        match self.stiff_reference {
            Some(_) => vec![format!(
                "eigen gap (stiff >= {} x flexible)",
                crate::check::short(self.spec.constraints.eigen_gap)
            )],
            None => Vec::new(),
        }
    }
}
