//! The gait with a rigid loading tray ([`crate::contact::RigidTray`]): the relaxed shape
//! under load and the rule's cycle, each solve a contact solve in which the tray's height
//! and tilts are unknowns (the friction model's are [`super::friction_cycle_with_tray`]).
//!
//! Under the rule the feet are held as in [`super::actuation_cycle`] (sticking feet fixed,
//! sliding feet on frictionless ground: supports, no ground obstacle) and the tray rests
//! on the `tray` nodes by contact; the placement by minimum slip and the read-out of the
//! motion are the rule's.

use super::cycle::{CycleResult, GaitError, StickSlipRule};
use super::motion::FootFrame;
use super::supports::{ground_supports, minimum_slip, Foot, Slip};
use crate::contact::{
    solve_contact_with_tray, ContactEquilibrium, ContactError, ContactProblem, ContactSettings,
    RigidTray,
};
use crate::model::Model;
use crate::solve::{Equilibrium, StaticProblem};

/// A contact equilibrium with supports in the form of the plain solver's (support
/// reactions).
fn supported(eq: &ContactEquilibrium) -> Equilibrium {
    Equilibrium { reactions: eq.reactions.clone(), ..super::as_equilibrium(eq) }
}

/// The relaxed equilibrium of the cold `model` on frictionless ground under its loads and
/// the tray's, both ramped from zero, from `x0`, placed by minimum slip of the feet.
pub fn relax_on_ground_with_tray(
    model: &Model,
    x0: &[f64],
    feet: &[Foot],
    tray: &RigidTray,
    settings: &ContactSettings,
) -> Result<(ContactEquilibrium, Slip), ContactError> {
    let (supports, _) = ground_supports(x0, feet, &[]);
    let mut statics = StaticProblem::loads_from_zero(model, &supports);
    statics.x0 = x0.to_vec();
    let problem = ContactProblem { statics, obstacles: &[], previous: None };
    let ramped = RigidTray { start_fraction: 0.0, ..tray.clone() };
    let mut eq = solve_contact_with_tray(&problem, Some(&ramped), settings)?;
    let slip = minimum_slip(x0, &mut eq.positions, feet, &[]);
    Ok((eq, slip))
}

#[allow(clippy::too_many_arguments)]
fn half(
    half: &'static str,
    target: &Model,
    from: &Model,
    x0: &[f64],
    feet: &[Foot],
    stick: &[usize],
    tray: &RigidTray,
    settings: &ContactSettings,
) -> Result<(Equilibrium, f64, Slip), GaitError> {
    let (supports, gauge) = ground_supports(x0, feet, stick);
    let statics = StaticProblem {
        model: target,
        supports: &supports,
        start: from.parameters(),
        x0: x0.to_vec(),
    };
    let problem = ContactProblem { statics, obstacles: &[], previous: None };
    let eq = solve_contact_with_tray(&problem, Some(tray), settings)
        .map_err(|source| GaitError::Contact { half, source })?;
    let mut eq = supported(&eq);
    let gauge_reaction = gauge.map_or(0.0, |(f, axis)| eq.reactions[3 * feet[f].node + axis].abs());
    let slip = minimum_slip(x0, &mut eq.positions, feet, stick);
    Ok((eq, gauge_reaction, slip))
}

/// [`super::actuation_cycle`] with the payload on a rigid tray: each half a contact solve
/// with the rule's supports (`settings.increments`: the SMA ramp's increments).
#[allow(clippy::too_many_arguments)]
pub fn actuation_cycle_with_tray(
    model: &Model,
    x_relaxed: &[f64],
    feet: &[Foot],
    frame: &FootFrame,
    rule: &StickSlipRule,
    heated: &[usize],
    tray: &RigidTray,
    settings: &ContactSettings,
) -> Result<CycleResult, GaitError> {
    let solve = |stage, target: &Model, from: &Model, x0: &[f64], stick: &[usize]| {
        half(stage, target, from, x0, feet, stick, tray, settings)
    };
    super::cycle::rule_cycle(model, x_relaxed, (feet, frame), rule, heated, &solve)
}

/// [`supported`] for the relaxed shape (support reactions), public for the walk.
pub fn tray_equilibrium(eq: &ContactEquilibrium) -> Equilibrium {
    supported(eq)
}
