//! The extreme designs of a Pareto front in one picture (`pareto_designs.png`): the robots
//! of the front's first and last points (the best in each objective) rebuilt from the study
//! file and drawn over each other with their SMAs and payload marks
//! ([`crate::design::design_views`]).
//!
//! A walked point is its problem (overrides applied); an optimized point is its problem's
//! `[optimize]` design (with the point's epsilon bound) at the stored best variables and the
//! payload it was walked at, as the study's evaluator walks it. Only the study file knows the problem, so the picture
//! is drawn by `activeweave study`, not by `merge` (which has only the stores).

use super::evaluate::{optimization_problem, walked_payload};
use super::export::{Front, FrontPoint};
use super::spec::Study;
use crate::design::{design_views, RobotDesign};
use crate::robot::Robot;
use std::path::Path;

/// The robot of front point `p`: its walked problem, or its optimized design.
pub fn front_robot(study: &Study, p: &FrontPoint) -> Result<Robot, String> {
    let problem = study.problem_at(&p.point).map_err(|e| e.to_string())?;
    if !p.point.optimize {
        return problem.assemble_robot().map_err(|e| e.to_string());
    }
    let variables = p
        .outputs
        .optimization
        .as_ref()
        .and_then(|o| o.get("variables"))
        .and_then(|v| serde_json::from_value::<Vec<(String, f64)>>(v.clone()).ok())
        .ok_or_else(|| format!("point {}: no stored design variables", p.index))?;
    let design =
        RobotDesign::new(&optimization_problem(&p.point, problem)?).map_err(|e| e.to_string())?;
    let x: Vec<f64> = variables.iter().map(|v| v.1).collect();
    let robot = design.robot_at(&x).map_err(|e| e.to_string())?;
    match walked_payload(&design) {
        Some(p) => robot.with_payload(p).map_err(|e| e.to_string()),
        None => Ok(robot),
    }
}

/// Draws the front's extreme designs into the PNG `path`: the first point (best in the
/// second objective) and the last (best in the first), or the one point of a front of one.
pub fn draw_extremes(study: &Study, front: &Front, path: &Path) -> Result<(), String> {
    let ends: Vec<&FrontPoint> = match front.points.as_slice() {
        [] => return Err("the front is empty".into()),
        [one] => vec![one],
        [first, .., last] => vec![first, last],
    };
    let robots: Vec<Robot> =
        ends.iter().map(|p| front_robot(study, p)).collect::<Result<_, _>>()?;
    let names: Vec<String> = ends
        .iter()
        .zip(["A", "B"])
        .map(|(p, l)| {
            format!(
                "{l}: point {}, {} {}, {} {}",
                p.index,
                front.objectives[0],
                significant(p.objectives[0]),
                front.objectives[1],
                significant(p.objectives[1])
            )
        })
        .collect();
    let designs: Vec<(&str, &Robot)> = names.iter().map(String::as_str).zip(&robots).collect();
    let title = format!("{}: extreme designs of the Pareto front", study.name());
    design_views(path, &title, &designs).map_err(|e| e.to_string())
}

/// `x` with four significant digits (`0` as `0`).
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}
