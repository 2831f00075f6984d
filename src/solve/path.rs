//! The load path: the parameters (stress-free lengths and angles, external forces) are
//! ramped linearly from `start` (lambda = 0) to the model's own values (lambda = 1), and the
//! equilibrium is followed by incremental Newton-Raphson ([`super::newton`]) with
//! * adaptive increments: halve on failure, grow after easy increments;
//! * a secant predictor `x + (dlambda / dlambda_prev) (x - x_prev)` starts each increment
//!   (falling back to the last equilibrium if Newton fails from the prediction);
//! * a check that no element passes through a degenerate state between increments.
//!
//! **Continuation in the bar stiffness** ([`NewtonSettings::bar_softening`] `= s < 1`): the
//! ramp is first followed with every bar's stiffness multiplied by `s`, then the true model
//! is solved by Newton from that shape. A flat, stress-free sheet loaded out of its plane is
//! in the membrane (von Karman) regime: its deflection grows like `lambda^(1/3)` and linear
//! Newton steps overshoot by orders of magnitude (the woven corner's form-finding took 28
//! iterations for its first quarter). Soft bars make the same path bending-dominated, and
//! the stiff solve from the soft shape converges in a few iterations (docs/performance.md).
//! If either stage fails, the plain ramp is run, so the knob never loses a solution the
//! plain ramp finds; it may find another equilibrium only where the path has several.

use super::degenerate::crossing;
use super::equilibrium::{Diagnostics, Equilibrium, SolveError, SolveStats, StaticProblem};
use super::newton::{load_cap, roundoff_floor, Failure, Newton};
use super::settings::{NewtonSettings, LOAD_ACCURACY};
use crate::model::{Assembler, Model, ModelParameters};

/// Checks the model, the supports (at least one) and the length of the start vector.
pub(super) fn validate_problem(problem: &StaticProblem) -> Result<(), SolveError> {
    let model = problem.model;
    model.validate()?;
    problem.supports.validate(model)?;
    if problem.x0.len() != model.dof_count() {
        return Err(SolveError::StartLength {
            found: problem.x0.len(),
            expected: model.dof_count(),
        });
    }
    if problem.supports.list.is_empty() {
        return Err(SolveError::NoSupports);
    }
    Ok(())
}

/// Solves a static problem by incremental Newton-Raphson (with the bar-stiffness
/// continuation when `settings.bar_softening < 1`).
pub fn solve_static(
    problem: &StaticProblem,
    settings: &NewtonSettings,
) -> Result<Equilibrium, SolveError> {
    let model = problem.model;
    validate_problem(problem)?;
    settings.validate().map_err(SolveError::Settings)?;
    let asm = Assembler::new(model, problem.supports.dof_map(model));
    let mut nw = Newton::new(asm, settings, roundoff_floor(model, &problem.x0))?;
    let mut work = model.clone();
    work.set_parameters(&problem.start);
    nw.asm.energy(&work, &problem.x0)?;
    let mut stats = SolveStats { bar_softening: 1.0, ..SolveStats::default() };
    let softened = match settings.bar_softening {
        s if s < 1.0 => softened_path(&mut nw, problem, s, &mut stats),
        _ => None,
    };
    let x = match softened {
        Some(x) => x,
        None => {
            let end = model.parameters();
            let (x0, rtol) = (problem.x0.clone(), settings.relative_tolerance);
            ramp(&mut nw, &mut work, &problem.start, &end, x0, rtol, &mut stats)?
        }
    };
    finish(&mut nw, model, x, stats)
}

/// The two stages of the bar-stiffness continuation; `None` (with the counters of the
/// attempt kept and the path log cleared) when either fails.
fn softened_path(
    nw: &mut Newton,
    problem: &StaticProblem,
    s: f64,
    stats: &mut SolveStats,
) -> Option<Vec<f64>> {
    let settings = nw.settings;
    let mut soft = problem.model.clone();
    soft.bars.iter_mut().for_each(|b| b.stiffness *= s);
    let end = problem.model.parameters();
    let rtol = settings.path_tolerance.max(settings.relative_tolerance);
    let x0 = problem.x0.clone();
    let shape = ramp(nw, &mut soft, &problem.start, &end, x0, rtol, stats);
    let stiff = shape.ok().and_then(|shape| {
        let mut x = shape.clone();
        let (iters, residuals) =
            nw.solve(problem.model, &mut x, settings.relative_tolerance, true).ok()?;
        crossing(problem.model, &shape, &x).is_none().then_some((x, iters, residuals))
    });
    match stiff {
        Some((x, iters, residuals)) => {
            stats.increments += 1;
            stats.increment_log.push((1.0, iters));
            stats.last_residuals = residuals;
            stats.bar_softening = s;
            Some(x)
        }
        None => {
            stats.increments = 0;
            stats.increment_log.clear();
            None
        }
    }
}

/// Follows the equilibrium of `work` from `x` while its parameters go from `start` to
/// `end`; the last increment converges to `final_rtol`, the others to the path tolerance.
fn ramp(
    nw: &mut Newton,
    work: &mut Model,
    start: &ModelParameters,
    end: &ModelParameters,
    mut x: Vec<f64>,
    final_rtol: f64,
    stats: &mut SolveStats,
) -> Result<Vec<f64>, SolveError> {
    let settings = nw.settings;
    let mut lambda = 0.0;
    let mut step = (1.0 / settings.increments as f64).min(settings.max_step);
    let mut trial = x.clone();
    // previous converged state, for the secant predictor x + (dl / dl_prev) (x - x_prev)
    let mut previous: Option<(f64, Vec<f64>)> = None;
    while lambda < 1.0 {
        let target = if lambda + step >= 1.0 - 1e-12 { 1.0 } else { lambda + step };
        work.set_parameters(&ModelParameters::lerp(start, end, target));
        let mut outcome = Err(None);
        for predict in [true, false] {
            trial.copy_from_slice(&x);
            match (&previous, predict) {
                (Some((l0, x_prev)), true) => {
                    let r = (target - lambda) / (lambda - l0);
                    for ((t, xi), xp) in trial.iter_mut().zip(&x).zip(x_prev) {
                        *t += r * (xi - xp);
                    }
                }
                (None, true) => continue,
                _ => {}
            }
            let rtol = if target < 1.0 {
                settings.path_tolerance.max(settings.relative_tolerance)
            } else {
                final_rtol
            };
            // the load accuracy binds the end of the path only (the softened stage of the
            // bar-stiffness continuation ends at the path tolerance: not an end)
            let final_increment = target >= 1.0 && final_rtol <= settings.relative_tolerance;
            outcome =
                nw.solve(work, &mut trial, rtol, final_increment).map_err(Some).and_then(|ok| {
                    // a settling descent guards each of its steps instead: across a snap an
                    // element may rotate by more than a right angle without degenerating
                    let checked = !settings.negative_curvature;
                    match checked.then(|| crossing(work, &x, &trial)).flatten() {
                        None => Ok(ok),
                        Some(what) => Err(Some(Failure {
                            reason: what,
                            crushed: true,
                            ill_conditioned: false,
                            iteration: ok.0,
                            residuals: ok.1,
                            worst_node: 0,
                            last_increment: 0.0,
                        })),
                    }
                });
            if outcome.is_ok() {
                break;
            }
        }
        let outcome = outcome.map_err(|f| f.expect("at least one start was tried"));
        match outcome {
            Ok((iters, residuals)) => {
                stats.last_residuals = residuals;
                previous = Some((lambda, x.clone()));
                x.copy_from_slice(&trial);
                lambda = target;
                stats.increments += 1;
                stats.increment_log.push((lambda, iters));
                if settings.check_every_increment {
                    nw.check_stable(work, &x, lambda)?;
                }
                if iters <= settings.easy_iterations {
                    step = (step * settings.growth).min(settings.max_step);
                }
            }
            Err(f) if f.ill_conditioned => {
                let residual = f.residuals.last().copied().unwrap_or(f64::NAN);
                let cap = load_cap(work, nw.asm.dofs().free_dofs());
                return Err(SolveError::IllConditioned {
                    residual,
                    load: cap / LOAD_ACCURACY,
                    floor: nw.roundoff_floor,
                    accuracy: LOAD_ACCURACY,
                });
            }
            Err(f) => {
                stats.step_cuts += 1;
                step *= 0.5;
                if step < settings.min_step {
                    if f.crushed {
                        return Err(SolveError::Crushed { lambda, what: f.reason });
                    }
                    return Err(SolveError::NotConverged(Box::new(Diagnostics {
                        lambda,
                        step,
                        iteration: f.iteration,
                        reason: f.reason,
                        residuals: f.residuals,
                        worst_node: f.worst_node,
                        last_increment: f.last_increment,
                        positions: x,
                    })));
                }
            }
        }
    }
    Ok(x)
}

/// Stability check, reactions, residual, energy and counters of the final state.
fn finish(
    nw: &mut Newton,
    model: &Model,
    x: Vec<f64>,
    mut stats: SolveStats,
) -> Result<Equilibrium, SolveError> {
    nw.check_stable(model, &x, 1.0)?;
    let (res, _, scale) = nw.residual(model, &x)?;
    let mut reactions = vec![0.0; model.dof_count()];
    for (d, r) in reactions.iter_mut().enumerate() {
        if nw.asm.dofs().is_fixed(d) {
            *r = nw.grad[d];
        }
    }
    let free = nw.asm.dofs().free_dofs();
    let accepted = (res.max(nw.roundoff_floor)).min(load_cap(model, free));
    check_balance(model, &reactions, free.len() as f64 * accepted)?;
    stats.iterations = nw.iterations;
    stats.modified_tangent_steps = nw.modified;
    stats.shifted_factorizations = nw.shifted;
    stats.factorizations = nw.factorizations + 1;
    stats.negative_curvature_steps = nw.escapes;
    stats.residual = res;
    stats.roundoff_floor = nw.roundoff_floor;
    stats.force_scale = scale;
    let energy = nw.asm.energy(model, &x)?;
    Ok(Equilibrium { positions: x, reactions, energy, stats })
}

/// Statics of the result: the reactions balance the applied loads,
/// `|sum_fixed r_a + sum f_a| <= LOAD_ACCURACY sum |f_a| + tolerance` per axis `a`, where
/// `tolerance` covers the residual left on the free DOFs (`n_free` times the accepted
/// residual). The internal forces sum to zero exactly only in exact arithmetic, so this
/// catches states whose internal forces are round-off.
fn check_balance(model: &Model, reactions: &[f64], tolerance: f64) -> Result<(), SolveError> {
    let mut imbalance = [0.0; 3];
    let mut load = [0.0; 3];
    for (d, (r, f)) in reactions.iter().zip(&model.forces).enumerate() {
        imbalance[d % 3] += r + f;
        load[d % 3] += f.abs();
    }
    let tolerance = LOAD_ACCURACY * load.iter().fold(0.0_f64, |m, l| m.max(*l)) + tolerance;
    if imbalance.iter().all(|i| i.abs() <= tolerance) {
        Ok(())
    } else {
        Err(SolveError::Unbalanced { imbalance, tolerance })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn reactions_must_balance_the_loads() {
        let mut m = Model::with_nodes(vec![Vector3::zeros(), Vector3::x()]);
        m.add_force(1, Vector3::new(0.0, 0.0, -40.0));
        // reactions as reported (internal minus external force at the fixed DOFs): +40 N
        // under a 40 N load pointing down
        let mut r = vec![0.0; 6];
        r[2] = 40.0;
        assert!(check_balance(&m, &r, 0.0).is_ok());
        r[2] = 47.7; // the k = 1e16 truss of issue 9 reported 47.7 N for 40 N
        match check_balance(&m, &r, 1e-9) {
            Err(SolveError::Unbalanced { imbalance, tolerance }) => {
                assert_eq!(imbalance[0], 0.0);
                assert!((imbalance[2] - 7.7).abs() < 1e-12, "{imbalance:?}");
                assert!((tolerance - (40.0 * LOAD_ACCURACY + 1e-9)).abs() < 1e-15);
            }
            other => panic!("expected Unbalanced, got {other:?}"),
        }
        // within LOAD_ACCURACY of the load passes
        r[2] = 40.0 + 0.5 * LOAD_ACCURACY * 40.0;
        assert!(check_balance(&m, &r, 0.0).is_ok());
    }
}
