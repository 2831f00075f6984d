//! A load ramp that passes limit points: [`solve_static`] first; where its Newton does not
//! converge, the path is followed ([`super::arc_length`], generalized displacement control)
//! to the end of the ramp, and where the path turns back at a limit point the structure
//! snaps: from the state at the first limit point (ramp fraction `f`), the ramp `f -> 1` is
//! solved again by the energy-descent Newton of [`solve_static`] with more iterations, which
//! settles in a stable equilibrium past the snap (the quasi-static end of the dynamic jump;
//! where several exist, the one descent reaches). If neither works the error is
//! [`SolveError::SnapThrough`] with the ramp fraction and the state at the limit point.
//! A path that loses stability with no limit point (a bifurcation of a symmetric
//! structure) ends in [`SolveError::Bifurcation`] ([`super::bifurcation`]), or, where
//! [`NewtonSettings::bifurcation`] chooses a branch, goes on along it
//! ([`super::arc_length::follow_branch`]: to the end of the ramp, or to its limit point and
//! the snap); where the path has a limit point after the bifurcation, the snap's error says
//! so.

use super::arc_length::{follow_path, switch_branch, LoadPath, PathSettings, PathStop};
use super::bifurcation::bifurcation;
use super::equilibrium::{Equilibrium, SolveError, StaticProblem};
use super::path::solve_static;
use super::settings::NewtonSettings;
use crate::model::ModelParameters;

/// [`solve_static`], continued through limit points where its Newton stops.
pub fn solve_through_limit_points(
    problem: &StaticProblem,
    settings: &NewtonSettings,
) -> Result<Equilibrium, SolveError> {
    let diagnostics = match solve_static(problem, settings) {
        Err(SolveError::NotConverged(d)) => d,
        other => return other,
    };
    let model = problem.model;
    let fixed = problem.supports.fixed_mask(model.node_count());
    let worst = 3 * diagnostics.worst_node + 2;
    let monitor = if worst < fixed.len() && !fixed[worst] {
        worst
    } else {
        fixed.iter().position(|f| !f).unwrap_or(0)
    };
    let path_settings = PathSettings {
        max_steps: 400,
        relative_tolerance: settings.path_tolerance.max(settings.relative_tolerance),
        absolute_tolerance: settings.absolute_tolerance,
        singular_ratio: settings.singular_ratio,
        ..PathSettings::generalized(0.02, monitor)
    };
    // the path starts at 90 % of the fraction where the ramp stopped: the load-controlled
    // states up to there are the stable branch (path following from the start may leave it
    // at a bifurcation of a symmetric structure), and the limit point ahead is not too
    // close for the first predictor. Where that ramp fails (the adaptive increments may take
    // another way), the path starts at the last converged state of the first ramp.
    let solve_to = |f: f64| {
        let mut part = model.clone();
        part.set_parameters(&ModelParameters::lerp(&problem.start, &model.parameters(), f));
        let ramp = StaticProblem { model: &part, ..problem.clone() };
        solve_static(&ramp, settings).map(|eq| eq.positions)
    };
    let (reached, x_reached) = match 0.9 * diagnostics.lambda {
        f if f > 0.0 => match solve_to(f) {
            Ok(x) => (f, x),
            Err(_) if diagnostics.positions.len() == problem.x0.len() => {
                (diagnostics.lambda, diagnostics.positions.clone())
            }
            Err(_) => return Err(SolveError::NotConverged(diagnostics)),
        },
        _ => (0.0, problem.x0.clone()),
    };
    let from = ModelParameters::lerp(&problem.start, &model.parameters(), reached);
    let rest = StaticProblem { start: from, x0: x_reached, ..problem.clone() };
    let problem = &rest;
    let fraction = |l: f64| reached + l * (1.0 - reached);
    // the load factor of the ramp's start (fraction 0) on the path's scale
    let fraction_zero = if reached < 1.0 { -reached / (1.0 - reached) } else { 0.0 };
    let path = follow_path(problem, &path_settings);
    let end_state = |p: &LoadPath| {
        let last = p.points.last()?;
        (p.stop == PathStop::LambdaEnd && last.stable).then(|| p.states.last().cloned())?
    };
    let polish = |p: &LoadPath| {
        let end = StaticProblem { start: model.parameters(), x0: end_state(p)?, ..problem.clone() };
        let mut eq = solve_static(&end, settings).ok()?;
        eq.stats.limit_points = limit_lambdas(Some(p)).into_iter().map(fraction).collect();
        Some(eq)
    };
    if let Some(eq) = path.as_ref().ok().and_then(polish) {
        return Ok(eq);
    }
    // at a bifurcation, the chosen branch (where the settings choose one) replaces the path
    let switched = match (settings.bifurcation.sign(), &path) {
        (Some(sign), Ok(p)) => switch_branch(problem, &path_settings, p, sign, fraction_zero),
        _ => None,
    };
    let switch_failure = switched.as_ref().and_then(|r| r.as_ref().err()).map(|e| e.to_string());
    let branch = switched.and_then(Result::ok);
    let bifurcations = || branch.iter().map(|b| fraction(b.lambda)).collect::<Vec<_>>();
    if let Some(mut eq) = branch.as_ref().and_then(|b| b.path.as_ref().ok()).and_then(polish) {
        eq.stats.bifurcations = bifurcations();
        return Ok(eq);
    }
    let patient = NewtonSettings {
        max_iterations: settings.snap_iterations,
        negative_curvature: true,
        ..settings.clone()
    };
    // the jump starts where the followed path turns back, or at the switched state where the
    // chosen branch is unstable from the bifurcation on (subcritical: the structure snaps
    // there, to the side of the chosen sign)
    let first_limit = |p: &LoadPath| {
        let i = *p.limit_points.first()?;
        Some((p.points[i].lambda, p.states[i].clone()))
    };
    let subcritical = branch.as_ref().is_some_and(|b| !b.stable);
    let limit = match &branch {
        Some(b) if !b.stable => Some((b.lambda, b.state.clone())),
        Some(b) => b.path.as_ref().ok().and_then(first_limit),
        None => path.as_ref().ok().and_then(first_limit),
    };
    // the bifurcation of a path that lost stability before any limit point: the error where
    // the path has no limit point, a note in the snap's error where it has one
    let bifurcated = || match path.as_ref().ok().and_then(|p| bifurcation(problem, p)) {
        Some(SolveError::Bifurcation { lambda, eigenvalue, positions, .. }) => {
            Some(SolveError::Bifurcation {
                lambda: fraction(lambda),
                eigenvalue,
                positions,
                switch: switch_failure.clone(),
            })
        }
        other => other,
    };
    let Some((f, x)) = limit else {
        return Err(match &path {
            Err(e) => SolveError::SnapThrough {
                lambda: diagnostics.lambda,
                reason: format!("no limit point found: {e}"),
                positions: Vec::new(),
            },
            Ok(_) => bifurcated().unwrap_or(SolveError::NotConverged(diagnostics)),
        });
    };
    let jump = StaticProblem {
        start: ModelParameters::lerp(&problem.start, &model.parameters(), f),
        x0: x.clone(),
        ..problem.clone()
    };
    match solve_static(&jump, &patient) {
        Ok(mut eq) => {
            eq.stats.limit_points = vec![fraction(f)];
            eq.stats.bifurcations = bifurcations();
            Ok(eq)
        }
        Err(e) if subcritical => Err(SolveError::SubcriticalSnap {
            lambda: fraction(f),
            reason: e.to_string(),
            positions: x,
        }),
        Err(e) => {
            let mut reason = e.to_string();
            if let Some(SolveError::Bifurcation { lambda, eigenvalue, .. }) = bifurcated() {
                reason += &format!(
                    "; before the limit point the path is unstable from ramp fraction \
                     {lambda:.6} on (a bifurcation, critical eigenvalue {eigenvalue:.3e} N/m)"
                );
            }
            Err(SolveError::SnapThrough { lambda: fraction(f), reason, positions: x })
        }
    }
}

fn limit_lambdas(path: Option<&LoadPath>) -> Vec<f64> {
    path.map_or_else(Vec::new, |p| p.limit_points.iter().map(|&i| p.points[i].lambda).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::arc_length::tests::{l0, load_at, truss, H0};

    #[test]
    fn a_ramp_that_stops_at_the_limit_point_is_followed_to_the_inverted_branch() {
        // 100 N on the von Mises truss (limit load 42.9 N); with 2 Newton iterations (no line search) per
        // increment the load ramp cannot jump past the limit point and stops there
        let (m, s) = truss(100.0);
        let problem = StaticProblem::loads_from_zero(&m, &s);
        let settings = NewtonSettings {
            max_iterations: 2,
            max_backtracks: 0,
            chord_steps: 0,
            increments: 10,
            ..Default::default()
        };
        let stopped = solve_static(&problem, &settings).unwrap_err();
        let SolveError::NotConverged(d) = &stopped else { panic!("{stopped}") };
        assert!((0.4..0.43).contains(&d.lambda), "{stopped}");
        let eq = solve_through_limit_points(&problem, &settings).unwrap();
        let z = eq.positions[8];
        assert!(z < -H0, "{z}");
        assert!((load_at(z, l0()) - 100.0).abs() < 1e-6, "{z}");
        // the two limit points of the closed form, as ramp fractions
        let zs = ((l0()).powf(2.0 / 3.0) - 1.0).sqrt();
        let fmax = load_at(zs, l0()) / 100.0;
        assert_eq!(eq.stats.limit_points.len(), 2, "{:?}", eq.stats.limit_points);
        assert!((eq.stats.limit_points[0] - fmax).abs() < 0.01 * fmax);
        assert!((eq.stats.limit_points[1] + fmax).abs() < 0.01 * fmax);
    }
}
