//! The robot evaluator: a point's problem (overrides applied) walked as `activeweave run`
//! does, or optimized as `activeweave optimize` does and its best design walked.
//!
//! **Shared rest shapes.** Form-finding depends only on the robot, its SMAs and the
//! form-finding settings; points that differ only in load, gait or equilibrium settings (a
//! payload sweep) share one rest shape, built once (the first point that needs it builds it,
//! others wait) and reloaded with [`Robot::with_load`], as `activeweave sweep` does. Results
//! are the same as fresh assemblies; on the corner this removes the form-finding (about a
//! third of a point's time) from all but one point per design.
//!
//! **Modal keys.** `modes.solver` (`dense`, `partial`, `auto`) and `modes.count` are not
//! problem keys: they set the eigen solver of points with `modes = true`.

use super::output::{PointDesign, PointOutput};
use super::overrides::modal_overrides;
use super::runner::Evaluator;
use super::spec::{EpsilonKind, PointSpec, Study};
use crate::design::{optimize, write_design, RobotDesign};
use crate::modal::{modes, EigenSolver, ModalSettings, StiffModeRule};
use crate::robot::modes::{ALL_MODES_MAX_DOFS, LARGE_MODEL_MODES};
use crate::robot::{payload_direction, walk, Robot};
use crate::scene::Problem;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

type Shared = Arc<OnceLock<Result<Robot, String>>>;

/// Evaluates the points of one study.
pub struct RobotEvaluator<'s> {
    study: &'s Study,
    robots: Mutex<HashMap<String, Shared>>,
    form_findings: AtomicUsize,
    share: bool,
}

impl<'s> RobotEvaluator<'s> {
    /// An evaluator of `study`'s points.
    pub fn new(study: &'s Study) -> Self {
        Self { study, robots: Mutex::default(), form_findings: AtomicUsize::new(0), share: true }
    }

    /// An evaluator that form-finds every point anew (so each point's time is its full
    /// cost, as the fidelity table needs).
    pub fn unshared(study: &'s Study) -> Self {
        Self { share: false, ..Self::new(study) }
    }

    /// Rest shapes form-found so far (the rest were shared).
    pub fn form_findings(&self) -> usize {
        self.form_findings.load(Ordering::Relaxed)
    }

    /// The assembled robot of `problem`, shared between problems with the same robot, SMAs
    /// and form-finding settings.
    fn robot(&self, problem: &Problem) -> Result<Robot, String> {
        if !self.share {
            self.form_findings.fetch_add(1, Ordering::Relaxed);
            return problem.assemble_robot().map_err(|e| e.to_string());
        }
        let mut tree = serde_json::to_value(problem).map_err(|e| e.to_string())?;
        if let serde_json::Value::Object(t) = &mut tree {
            for k in ["title", "load", "gait", "sweep", "path", "optimize"] {
                t.remove(k);
            }
            if let Some(serde_json::Value::Object(s)) = t.get_mut("solver") {
                s.remove("equilibrium");
            }
        }
        let key = serde_json::to_string(&tree).map_err(|e| e.to_string())?;
        let slot = {
            let mut map = self.robots.lock().map_err(|_| "robot cache poisoned".to_string())?;
            map.entry(key).or_default().clone()
        };
        let robot = slot.get_or_init(|| {
            self.form_findings.fetch_add(1, Ordering::Relaxed);
            problem.assemble_robot().map_err(|e| e.to_string())
        });
        robot.as_ref().map_err(Clone::clone)?.with_load(&problem.load).map_err(|e| e.to_string())
    }

    /// Walks `problem` and collects the outputs.
    fn walk_point(
        &self,
        point: &PointSpec,
        problem: &Problem,
        robot: Robot,
    ) -> Result<PointOutput, String> {
        let w =
            walk(&robot, &problem.gait, &problem.solver.equilibrium).map_err(|e| e.to_string())?;
        let apex = robot.weave.node("apex").ok();
        let eigen_ratio = if point.modes { Some(eigen_ratio(point, &robot)?) } else { None };
        Ok(PointOutput {
            step_m: w.motion().step,
            period: w.orbit.period,
            cycle_steps_m: w.cycles.iter().map(|c| c.motion.step).collect(),
            payload_multiple: robot.loads.payload_multiple,
            payload_n: robot.loads.payload,
            loaded_height_m: apex.map(|a| w.loaded.positions[3 * a + 2]),
            eigen_ratio,
            max_wire_stress_pa: robot.actuators.iter().map(|a| a.hot_stress).reduce(f64::max),
            newton_iterations: w.iterations(),
            newton_increments: w.increments(),
            design: PointDesign {
                ends: robot
                    .actuators
                    .iter()
                    .map(|a| [a.ends[0].to_string(), a.ends[1].to_string()])
                    .collect(),
                prestretch: robot
                    .actuators
                    .iter()
                    .zip(&robot.model.actuators)
                    .map(|(a, m)| a.installed_length / m.spring.free_length)
                    .collect(),
                load_centre: robot.load.centre,
            },
            optimization: None,
        })
    }

    /// Optimizes the point's problem (its epsilon bound applied) and walks the best design.
    fn optimize_point(&self, point: &PointSpec, problem: Problem) -> Result<PointOutput, String> {
        let problem = optimization_problem(point, problem)?;
        let design = RobotDesign::new(&problem).map_err(|e| e.to_string())?;
        let method = design.spec.method;
        let report = optimize(&design, method, &|_, _| {}).map_err(|e| e.to_string())?;
        let mut best = write_design(&design, &report).map_err(|e| e.to_string())?;
        if let Some(p) = walked_payload(&design) {
            best.load.payload = p;
        }
        self.form_findings.fetch_add(1, Ordering::Relaxed);
        let robot = best.assemble_robot().map_err(|e| e.to_string())?;
        let mut out = self.walk_point(point, &best, robot)?;
        out.optimization = Some(serde_json::json!({
            "objective": report.best.objective,
            "start_objective": report.start.objective,
            "feasible": report.best.feasible,
            "variables": report.best.variables,
            "constraints": report.best.constraints,
            "evaluations": report.evaluations,
            "solves": report.solves,
            "termination": report.termination,
        }));
        Ok(out)
    }
}

/// The problem a point optimizes: its `[optimize]` section with the point's epsilon bound.
pub(super) fn optimization_problem(
    point: &PointSpec,
    mut problem: Problem,
) -> Result<Problem, String> {
    let spec = problem.optimize.as_mut().ok_or("the problem has no [optimize] section")?;
    if let Some(eps) = point.epsilon {
        match eps.kind {
            EpsilonKind::Payload => spec.payloads = vec![eps.value],
            EpsilonKind::EigenGap => spec.constraints.eigen_gap = eps.value,
            EpsilonKind::WireStress => spec.constraints.max_wire_stress = eps.value,
        }
    }
    Ok(problem)
}

/// The payload an optimized point's best design is walked at: the optimization's one
/// payload, if it has one (else the problem's).
pub(super) fn walked_payload(design: &RobotDesign) -> Option<f64> {
    match design.spec.payloads.as_slice() {
        [p] => Some(*p),
        _ => None,
    }
}

/// The stiff/flexible eigenvalue ratio of the woven structure at the rest shape (as
/// `activeweave modes`, work-conjugate stiff rule), with the point's eigen solver.
fn eigen_ratio(point: &PointSpec, robot: &Robot) -> Result<f64, String> {
    let (solver, count) = modal_overrides(&point.overrides)?;
    let dofs = robot.weave.model.dof_count();
    let dense = solver.resolve(dofs) == EigenSolver::Dense && dofs <= ALL_MODES_MAX_DOFS;
    let count = count.unwrap_or(if dense { dofs } else { LARGE_MODEL_MODES }).min(dofs);
    let settings = ModalSettings {
        count,
        solver,
        stiff_rule: Some(StiffModeRule::work_conjugate(payload_direction(robot))),
        ..Default::default()
    };
    let analysis =
        modes(&robot.weave.model, &robot.rest.positions, &settings).map_err(|e| e.to_string())?;
    Ok(analysis.stiff_to_flexible_ratio)
}

impl Evaluator for RobotEvaluator<'_> {
    fn evaluate(&self, point: &PointSpec) -> Result<PointOutput, String> {
        let problem = self.study.problem_at(point).map_err(|e| e.to_string())?;
        if point.optimize {
            return self.optimize_point(point, problem);
        }
        let robot = self.robot(&problem)?;
        self.walk_point(point, &problem, robot)
    }
}
