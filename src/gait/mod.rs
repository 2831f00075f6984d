//! Gait: one actuation cycle (relaxed -> actuated -> relaxed under load) with the paper's
//! stick-slip rule, its step size and steering parameters (L1, theta1, theta2).

pub mod cycle;
pub mod friction;
pub mod friction_cycle;
pub mod motion;
pub mod supports;

pub use cycle::{
    actuation_cycle, relax_on_ground, CycleResult, GaitError, GaitSettings, StickSlipRule,
};
pub use friction::{
    friction_step, frictional_ground, FootState, FrictionFoot, FrictionHalves, FrictionStep,
};
pub use friction_cycle::{as_equilibrium, friction_cycle};
pub use motion::{FootFrame, PlanarMotion};
pub use supports::{ground_supports, minimum_slip, Foot, Slip};

#[cfg(test)]
mod tests;
