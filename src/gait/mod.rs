//! Gait: one actuation cycle (relaxed -> actuated -> relaxed under load) with the paper's
//! stick-slip rule, its step size and steering parameters (L1, theta1, theta2).

pub mod cycle;
pub mod friction;
pub mod friction_cycle;
pub mod motion;
pub mod periodic;
pub mod supports;
pub mod tray;

pub use cycle::{
    actuation_cycle, relax_on_ground, CycleResult, GaitError, GaitSettings, StickSlipRule,
};
pub use friction::{
    friction_step, friction_step_with_tray, FootState, FrictionFoot, FrictionHalves, FrictionStep,
    GroundFriction,
};
pub use friction_cycle::{as_equilibrium, friction_cycle, friction_cycle_with_tray};
pub use motion::{FootFrame, PlanarMotion};
pub use periodic::{Orbit, PeriodSearch};
pub use supports::{ground_supports, minimum_slip, Foot, Slip};
pub use tray::{actuation_cycle_with_tray, relax_on_ground_with_tray, tray_equilibrium};

#[cfg(test)]
mod tests;
