//! Finite differences of the walk's functionals, for checking the adjoint
//! (`activeweave check-gradients`, like OpenMDAO's `check_partials`).
//!
//! For each parameter `p` and a sweep of steps `h = s 10^-k` (`s` = [`Parameter::scale`]),
//! central differences `D(h) = (J(p + h) - J(p - h)) / 2h` (one-sided of second order at a
//! bound, and at a kink from the side the derivative is taken, [`Parameter::side`]) at `h`
//! and `h/2` are combined by Richardson extrapolation,
//! `(4 D(h/2) - D(h)) / 3`, which cancels the `h^2` truncation error; the step is chosen
//! where two consecutive estimates agree best (truncation falls with `h`, round-off of the
//! solver grows as `1/h`). Every evaluation walks from the same rest shape along the same
//! load path as the nominal one; where an evaluation fails or the estimates of neighbouring
//! steps disagree by more than 1e-3 relative, the row carries a note (a derivative at the
//! level of the noise, or a branch change).

use super::design::{Parameter, Side};
use super::functional::Functional;
use super::SensitivityError;
use crate::robot::{walk, GaitSpec, Robot, Walk};
use crate::solve::NewtonSettings;
use serde::Serialize;

/// Relative steps of the sweep.
pub const STEPS: [f64; 5] = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6];

/// A derivative that changes `J` by less than this fraction of `|J|` when the parameter
/// changes by its own size is judged against that size, not against itself: such
/// sensitivities are practically zero and differences cannot resolve them (e.g. the apex
/// height under load against the SMA free length, 5e-9 relative for the walker).
pub const NEGLIGIBLE: f64 = 1e-3;

/// One functional's central difference with respect to one parameter.
#[derive(Debug, Clone, Serialize)]
pub struct Difference {
    /// The chosen step, in the parameter's units.
    pub step: f64,
    /// `dJ/dp` at the chosen step.
    pub value: f64,
    /// Relative disagreement of the estimates at the chosen and the next step.
    pub agreement: f64,
    /// Largest difference between any two estimates of the sweep (the differences' noise
    /// where the derivative is not resolved).
    pub spread: f64,
    /// `NEGLIGIBLE |J| / s` (`s` = [`Parameter::scale`]): the size below which a
    /// derivative is judged in absolute terms ([`judge`]).
    pub negligible: f64,
    /// Whether an evaluation of the sweep changed the walk's [`active_set`].
    pub active_set_changed: bool,
    /// Why the estimate may not be trusted, if at all.
    pub note: Option<String>,
}

fn functionals_at(
    robot: &Robot,
    gait: &GaitSpec,
    newton: &NewtonSettings,
    p: &Parameter,
    value: f64,
    functionals: &[Functional],
) -> Result<(Vec<f64>, Vec<String>), SensitivityError> {
    let r = p.apply(robot, value)?;
    let w = walk(&r, gait, newton)?;
    let values = functionals.iter().map(|f| f.of(&r, gait, &w)).collect();
    Ok((values, active_set(&w)))
}

/// The walk's orbit (`orbit: period 1 after 1 transient cycle (2 walked)`: a difference
/// across a change of period or of cycles walked mixes two different functionals), then per
/// cycle of a friction walk the feet's contact states, one entry per half and foot
/// (`cycle 1 cooling back_left: Sliding`), and each half's ramp increments
/// (`cycle 1 heating increments: 1`: friction is path dependent, a cut increment is
/// another path).
pub fn active_set(w: &Walk) -> Vec<String> {
    let mut out = vec![format!("orbit: {}", w.orbit_summary())];
    for (c, cycle) in w.cycles.iter().enumerate() {
        let Some(f) = &cycle.friction else { continue };
        for (half, feet) in [("heating", &f.heating), ("cooling", &f.cooling)] {
            for foot in feet {
                out.push(format!("cycle {} {half} {}: {:?}", c + 1, foot.name, foot.status));
            }
        }
        for (half, eq) in [("heating", &cycle.actuated), ("cooling", &cycle.relaxed)] {
            out.push(format!("cycle {} {half} increments: {}", c + 1, eq.stats.increments));
        }
    }
    out
}

/// The entries of `other` that differ from `nominal`, as `was -> now`.
fn changes(nominal: &[String], other: &[String]) -> Vec<String> {
    nominal
        .iter()
        .zip(other)
        .filter(|(a, b)| a != b)
        .map(|(a, b)| format!("{a} -> {}", b.rsplit(": ").next().unwrap_or(b)))
        .collect()
}

/// Differences of `functionals` with respect to `p` at its value in `robot`: central, or
/// one-sided of second order, `(-3 J(p) + 4 J(p + h) - J(p + 2h)) / 2h`, where `p - h`
/// would leave the parameter's range (a payload of 0). One row per functional.
pub fn central_difference(
    robot: &Robot,
    gait: &GaitSpec,
    newton: &NewtonSettings,
    p: &Parameter,
    functionals: &[Functional],
) -> Vec<Difference> {
    central_difference_with(robot, gait, newton, p, functionals, &STEPS)
}

/// [`central_difference`] over the relative steps `steps` (largest first).
pub fn central_difference_with(
    robot: &Robot,
    gait: &GaitSpec,
    newton: &NewtonSettings,
    p: &Parameter,
    functionals: &[Functional],
    steps: &[f64],
) -> Vec<Difference> {
    let v = p.value(robot);
    let scale = p.scale(robot);
    let evaluate = |value: f64| functionals_at(robot, gait, newton, p, value, functionals);
    let first = evaluate(v);
    let reference: Vec<String> = first.as_ref().map(|n| n.1.clone()).unwrap_or_default();
    let nominal = first.map(|n| n.0);
    // every evaluation's change of the active set against the nominal walk's
    let crossed = std::cell::RefCell::new(Vec::<String>::new());
    let at = |value: f64| {
        evaluate(value).map(|(j, set)| {
            for c in changes(&reference, &set) {
                let mut seen = crossed.borrow_mut();
                let note = format!("at p = {value:.6e}: {c}");
                if !seen.contains(&note) {
                    seen.push(note);
                }
            }
            j
        })
    };
    let mut estimates: Vec<(f64, Vec<f64>)> = Vec::new();
    let mut failures = Vec::new();
    let side = p.side(robot);
    let upper = p.upper_bound(robot);
    // one difference at step h: central, or one-sided of second order at a bound or a kink
    let difference = |h: f64| -> Result<Vec<f64>, SensitivityError> {
        let below = v - h >= p.lower_bound();
        let above = v + h <= upper;
        if side == Side::Central && below && above {
            let (a, b) = (at(v + h)?, at(v - h)?);
            return Ok(a.iter().zip(&b).map(|(x, y)| (x - y) / (2.0 * h)).collect());
        }
        let h = if side == Side::Backward || !above { -h } else { h };
        let n = nominal.as_ref().map_err(|e| SensitivityError::Parameter {
            name: p.name.clone(),
            reason: format!("the nominal walk fails: {e}"),
        })?;
        let (a, b) = (at(v + h)?, at(v + 2.0 * h)?);
        Ok(n.iter()
            .zip(a.iter().zip(&b))
            .map(|(j0, (j1, j2))| (-3.0 * j0 + 4.0 * j1 - j2) / (2.0 * h))
            .collect())
    };
    for &rel in steps {
        let h = rel * scale;
        // Richardson: (4 D(h/2) - D(h)) / 3 cancels the h^2 error of both formulas
        let estimate = difference(h).and_then(|d1| {
            difference(0.5 * h)
                .map(|d2| d1.iter().zip(&d2).map(|(a, b)| (4.0 * b - a) / 3.0).collect())
        });
        match estimate {
            Ok(d) => estimates.push((h, d)),
            Err(e) => failures.push(format!("h = {h:.1e}: {e}")),
        }
    }
    let distance = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
    (0..functionals.len())
        .map(|f| {
            let best = (1..estimates.len()).min_by(|&i, &j| {
                let di = distance(estimates[i - 1].1[f], estimates[i].1[f]);
                let dj = distance(estimates[j - 1].1[f], estimates[j].1[f]);
                di.total_cmp(&dj)
            });
            let Some(i) = best else {
                return Difference {
                    step: f64::NAN,
                    value: f64::NAN,
                    agreement: f64::NAN,
                    spread: f64::NAN,
                    negligible: f64::NAN,
                    active_set_changed: !crossed.borrow().is_empty(),
                    note: Some(format!("fewer than two steps evaluated: {}", failures.join("; "))),
                };
            };
            let agreement = distance(estimates[i - 1].1[f], estimates[i].1[f]);
            let mut notes = failures.clone();
            let crossed = crossed.borrow();
            if !crossed.is_empty() {
                notes.push(format!(
                    "the active set changes within the sweep (the adjoint holds the nominal \
                     one): {}",
                    crossed.join("; ")
                ));
            }
            if agreement > 1e-3 {
                notes.push(format!(
                    "neighbouring steps disagree by {agreement:.1e} relative: a derivative near \
                     zero, or a walk that changes branch within the sweep"
                ));
            }
            let values = estimates.iter().map(|e| e.1[f]);
            let (lo, hi) =
                values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
            Difference {
                step: estimates[i].0,
                value: estimates[i].1[f],
                agreement,
                spread: hi - lo,
                negligible: NEGLIGIBLE * nominal.as_ref().map_or(0.0, |n| n[f].abs()) / scale,
                active_set_changed: !crossed.is_empty(),
                note: (!notes.is_empty()).then(|| notes.join("; ")),
            }
        })
        .collect()
}

/// An adjoint within this many times the differences' own disagreement between neighbouring
/// steps cannot be judged more finely than the differences allow.
pub const UNCERTAINTY: f64 = 10.0;

/// The verdict on one adjoint value against its differences.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Relative error within the tolerance.
    Ok,
    /// The differences do not converge over the sweep (a derivative at the level of their
    /// noise) and the adjoint is no larger than that noise: nothing to judge.
    Unresolved,
    /// A wrong derivative.
    Fail,
}

/// Judges `adjoint` against `fd` with relative tolerance `tolerance`: the error relative to
/// `max(|adjoint|, |differences|, NEGLIGIBLE |J| / |p|)` decides. Above the tolerance, the
/// row is unresolved where the differences cannot tell: their sweep does not converge
/// (`fd.note`: noise of size `max(spread, |value|)`) and the adjoint is within that noise, or
/// the error is within [`UNCERTAINTY`] times their own agreement. Tests judge their rows
/// through [`super::judgement::Judgement`], where an unresolved row fails unless listed.
pub fn judge(adjoint: f64, fd: &Difference, tolerance: f64) -> Status {
    let error = relative_error(adjoint, fd);
    if error <= tolerance {
        Status::Ok
    } else if fd.note.is_some() && adjoint.abs() <= fd.spread.max(fd.value.abs()) {
        Status::Unresolved
    } else if error <= UNCERTAINTY * fd.agreement {
        // within what the differences themselves can tell (an eigenvalue 1e-6 of the
        // largest stiffness carries round-off of 1e-10 relative: its differences agree to
        // 1e-5 at best)
        Status::Unresolved
    } else {
        Status::Fail
    }
}

/// `|adjoint - fd| / max(|adjoint|, |fd|, NEGLIGIBLE |J| / |p|)`.
pub fn relative_error(adjoint: f64, fd: &Difference) -> f64 {
    let size = adjoint.abs().max(fd.value.abs()).max(fd.negligible);
    (adjoint - fd.value).abs() / size.max(f64::MIN_POSITIVE)
}
