//! One actuation cycle of the gait model `friction`: heating then cooling with frictional
//! feet ([`friction_step`]), the forces deciding which feet stick.
//!
//! The cycle starts from a relaxed state of the cold, loaded robot (the frictionless relaxed
//! shape [`super::relax_on_ground`] before the first cycle, the previous cycle's end after
//! it): the SMAs' stress-free lengths are ramped cold -> hot (heating), then hot -> cold
//! (cooling), each a quasi-static path of incremental Coulomb friction. No gauge and no
//! minimum-slip placement is needed: the friction forces fix the in-plane position.
//!
//! The motion is read out exactly as under the rule ([`PlanarMotion::between`] of the two
//! relaxed states), so `step`, `L1`, `theta1`, `theta2` mean the same in both models.
//!
//! **Why the step differs from the rule's where the rule holds.** The rule lets the sliding
//! feet slide freely; here they slide against the friction force `f_j = -dD_j/ds_j` (e.g.
//! `mu_f N_j` against a foot sliding forward). With one SMA-ramp increment per half the
//! dissipation is measured from the half's start, so `f_j` is constant over its half, and
//! where the same feet stick the friction cycle *is* the rule's cycle with the dead loads
//! `f_j` on the sliding feet: the step differs from the rule's by the elastic response to
//! them, `Delta_friction - Delta_rule = d Delta / d f . f` to first order (the friction
//! work). For the two-mass spring walker of [`super::friction`] that is `-mu_f (N_1 + N_2)
//! / k`; on the corner it is tested to 1e-7 relative (`tests/test_friction_gait.rs`,
//! docs/friction.md).

use super::cycle::{heated_model, CycleResult, GaitError};
use super::friction::{
    friction_step_with_tray, FrictionFoot, FrictionHalves, FrictionStep, GroundFriction,
};
use super::motion::{FootFrame, PlanarMotion};
use super::supports::{Foot, Slip};
use crate::contact::{ContactEquilibrium, ContactSettings, NodeContact, RigidTray};
use crate::model::Model;
use crate::solve::{Equilibrium, SolveStats};

/// A contact equilibrium in the form of the plain solver's (reactions: the ground's contact
/// forces on the nodes), so that the walk's state and statistics read the same in both
/// gait models.
pub fn as_equilibrium(eq: &ContactEquilibrium) -> Equilibrium {
    Equilibrium {
        positions: eq.positions.clone(),
        reactions: eq.contact_forces.clone(),
        energy: eq.energy,
        stats: SolveStats {
            increments: eq.stats.increments,
            iterations: eq.stats.iterations,
            step_cuts: eq.stats.step_cuts,
            modified_tangent_steps: eq.stats.modified_tangent_steps,
            residual: eq.stats.residual,
            force_scale: eq.stats.force_scale,
            bar_softening: 1.0,
            ..SolveStats::default()
        },
    }
}

fn foot_motion(feet: &[Foot], x0: &[f64], x1: &[f64]) -> Vec<[f64; 2]> {
    feet.iter()
        .map(|f| [x1[3 * f.node] - x0[3 * f.node], x1[3 * f.node + 1] - x0[3 * f.node + 1]])
        .collect()
}

/// Runs one friction cycle from the relaxed state `x_relaxed` of the cold, loaded `model`,
/// heating the actuators `heated`; `previous` are contacts whose normal forces start the
/// lagged-normal iteration (none: a predictor solve finds them).
pub fn friction_cycle(
    model: &Model,
    x_relaxed: &[f64],
    feet: &[FrictionFoot],
    frame: &FootFrame,
    heated: &[usize],
    previous: Option<&[NodeContact]>,
    settings: &ContactSettings,
) -> Result<CycleResult, GaitError> {
    let ground = GroundFriction::feet_only(feet);
    friction_cycle_with_tray(model, x_relaxed, &ground, frame, heated, previous, None, settings)
}

/// [`friction_cycle`] on the ground `ground` (the body's law too), with a rigid loading tray
/// on the robot if any.
#[allow(clippy::too_many_arguments)]
pub fn friction_cycle_with_tray(
    model: &Model,
    x_relaxed: &[f64],
    ground: &GroundFriction,
    frame: &FootFrame,
    heated: &[usize],
    previous: Option<&[NodeContact]>,
    tray: Option<&RigidTray>,
    settings: &ContactSettings,
) -> Result<CycleResult, GaitError> {
    let hot = heated_model(model, heated)?;
    let contact = |half| move |source| GaitError::Contact { half, source };
    let heat: FrictionStep =
        friction_step_with_tray(model, &hot, x_relaxed, ground, previous, tray, settings)
            .map_err(contact("heating"))?;
    let x_hot = &heat.equilibrium.positions;
    let cool =
        friction_step_with_tray(&hot, model, x_hot, ground, Some(heat.contacts()), tray, settings)
            .map_err(contact("cooling"))?;
    let x_cold = &cool.equilibrium.positions;
    let plain: Vec<Foot> = ground.feet.iter().map(|f| f.foot.clone()).collect();
    let halves = FrictionHalves {
        heating: heat.feet.clone(),
        cooling: cool.feet.clone(),
        end_contacts: cool.contacts().to_vec(),
    };
    Ok(CycleResult {
        motion: PlanarMotion::between(frame, x_relaxed, x_cold),
        heating_foot_motion: foot_motion(&plain, x_relaxed, x_hot),
        cooling_foot_motion: foot_motion(&plain, x_hot, x_cold),
        gauge_reaction: 0.0,
        slips: [Slip::NONE; 2],
        actuated: as_equilibrium(&heat.equilibrium),
        relaxed: as_equilibrium(&cool.equilibrium),
        friction: Some(halves),
    })
}
