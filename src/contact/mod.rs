//! Unilateral contact and Coulomb friction in the equilibrium solver.
//!
//! Obstacles are planes `n . x_i >= h` (the ground `z >= 0`, a rigid plate `z <= h` at a
//! prescribed, possibly ramped, height). Each Newton step minimizes the quadratic model of
//! the potential energy plus the friction dissipation of the slip since the start of the
//! load increment, subject to the (exact, linear) gaps: a convex QP without friction, a
//! second-order cone program with it, both solved by Clarabel. Normal forces of the
//! friction term are lagged and iterated to a fixed point. Reactions are the conic
//! program's dual variables, reported per node with the node's state (separated, sticking,
//! sliding). A rigid loading tray ([`RigidTray`]) adds its height and two tilts to the
//! unknowns of the same programs. Theory: `docs/theory.md`, "Contact and friction".

mod attempt;
mod condense;
mod cone_rows;
mod conic_step;
mod constrained;
mod descent_tangent;
mod error;
mod merit;
mod newton;
mod obstacle;
mod pairs;
mod polish;
mod polish_rows;
mod polish_tray;
mod program;
mod saddle;
mod settings;
mod solve;
mod stopping;
mod tray;
mod tray_friction;

pub use error::{ContactDiagnostics, ContactError};
pub use obstacle::{FrictionLaw, Obstacle};
pub use pairs::ContactStatus;
pub use polish_rows::dissipation_derivatives;
pub use settings::ContactSettings;
pub use solve::{
    model_size, solve_contact, solve_contact_with_tray, ContactEquilibrium, ContactProblem,
    ContactStats, NodeContact,
};
pub use tray::{RigidTray, TrayFrictionState, TrayPairState, TrayState};

#[cfg(test)]
pub(crate) mod tests;
