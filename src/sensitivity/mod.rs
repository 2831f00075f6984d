//! Design sensitivities: exact derivatives of what the gait and the equilibria report with
//! respect to design parameters, by the adjoint method.
//!
//! A step size comes from a chain of equilibria `R_s(u_s; p, x_{s-1}) = 0` (loaded, heating,
//! cooling, ...), each placed by minimum slip, `x_s = M(u_s, x_{s-1})`. On a fixed branch the
//! chain is smooth, and for a functional `J(x)` one reverse sweep with one adjoint solve per
//! state gives every parameter's derivative at once:
//!
//! ```text
//! K_s lambda_s = dJ/du_s (free DOFs),   dJ/dp = dJ/dp|explicit - sum_s lambda_s^T dR_s/dp
//! ```
//!
//! with the exact tangent `K_s` at each converged state, the coupling block `K_cf` through
//! which the prescribed DOFs (pinned feet at their previous positions) pass the adjoint to
//! the previous state, and the minimum-slip placement differentiated exactly. The residual
//! derivatives `dR/dp` come from element kernels, never from finite differences.
//!
//! - [`design`]: named design parameters, how they change a model, and applying values;
//! - [`equilibrium`]: state derivative and adjoint of one equilibrium;
//! - [`residual`]: `dR/dp` from the element kernels;
//! - [`linearization`]: the exact linearization of a converged state;
//! - [`slip`]: the minimum-slip placement and its transpose Jacobian;
//! - [`functional`]: step, L1, theta1, theta2 and their gradients;
//! - [`gradient`]: [`gait_gradient`], the sweep of the walk's gait model;
//! - [`gait`]: the reverse sweep over a walk of the stick-slip rule;
//! - [`contact`]: the linearization of a friction half cycle with its active set held
//!   (sticking, sliding, separated) and its adjoint;
//! - [`friction_gait`]: the reverse sweep over a walk of the friction gait;
//! - [`check`]: central finite differences with a step sweep, for `check-gradients`;
//! - [`judgement`]: the verdict of a check over many rows, with an allow-list of
//!   unresolved rows and their reasons, for tests;
//! - [`tangent_derivative`]: exact derivatives of the assembled tangent along a motion,
//!   `dK[v]` (third derivative of the energy; closed form for bars, dual numbers for
//!   hinges), and with respect to element parameters;
//! - [`eigen`]: eigenvalue sensitivities on top of them: `dlambda = phi^T K' phi` for a
//!   simple eigenvalue, the cluster matrix `Phi^T K' Phi` of a repeated one, the stability
//!   margin under load (lowest eigenvalue of the supported tangent), mode tracking by MAC,
//!   with `K' = dK/dp + dK[du/dp]`;
//! - [`eigen_gap`]: the quantities of the eigenvalue-gap constraint: the stiff eigenvalue
//!   tracked by MAC and the flexible cluster with its cluster matrices `dM/dp = Phi^T K' Phi`.

pub mod check;
mod cluster;
pub mod contact;
pub mod design;
pub mod eigen;
pub mod eigen_gap;
pub mod equilibrium;
pub mod friction_gait;
pub mod functional;
pub mod gait;
pub mod gradient;
pub mod judgement;
pub mod linearization;
mod partial_flexible;
pub mod residual;
pub mod rest_shape;
pub mod slip;
pub mod tangent_derivative;

pub use design::{Parameter, ParameterKind};
pub use eigen_gap::{eigen_gap, eigen_gap_with, EigenGap, EigenGapSettings};
pub use functional::Functional;
pub use gradient::{gait_gradient, GaitGradient};

use thiserror::Error;

/// Why a sensitivity could not be computed.
#[derive(Debug, Error)]
pub enum SensitivityError {
    /// Building or walking the robot failed.
    #[error(transparent)]
    Robot(#[from] crate::robot::RobotError),
    /// The exact tangent at a converged state is not positive definite: the state is not a
    /// stable equilibrium and has no derivative on its branch.
    #[error("{stage}: the exact tangent at the converged state is not positive definite")]
    Unstable {
        /// Which state of the chain.
        stage: String,
    },
    /// The tangent derivatives assume the linear hinge law `M = k (theta - theta0)`.
    #[error(
        "hinge {hinge} has the near-flat law ([model] hinge_law = \"near_flat\"): the adjoint \
         gradients and the optimizer assume the linear law; use hinge_law = \"linear\" there"
    )]
    NonlinearHingeLaw {
        /// First hinge with another law.
        hinge: usize,
    },
    /// The linear algebra failed.
    #[error(transparent)]
    Factorization(#[from] crate::solve::linear::FactorizationError),
    /// An element kernel failed (collapsed element).
    #[error(transparent)]
    Element(#[from] crate::model::element::ElementError),
    /// A tangent derivative or eigen solve failed.
    #[error(transparent)]
    Derivative(#[from] tangent_derivative::DerivativeError),
    /// The modal classification (stiff mode identification) failed.
    #[error(transparent)]
    Modal(#[from] crate::modal::ModalError),
    /// The stiff mode tracked by MAC is no longer recognizable: it crossed or mixed with
    /// another mode.
    #[error(
        "stiff mode lost: the best MAC with the reference mode is {mac:.3} (next {runner_up:.3}), below {min}"
    )]
    StiffModeLost {
        /// Best MAC found.
        mac: f64,
        /// Second best.
        runner_up: f64,
        /// Smallest accepted.
        min: f64,
    },
    /// A reference mode of the wrong length or without direction.
    #[error("reference mode: {found} entries of norm {norm:e}, expected {expected} with a non-zero finite norm")]
    Reference {
        /// Its length.
        found: usize,
        /// The model's DOF count.
        expected: usize,
        /// Its norm.
        norm: f64,
    },
    /// The active set of a contact equilibrium is at a change (the derivative does not
    /// exist there: one-sided derivatives differ).
    #[error(
        "{stage}: node {node}: {reason}: the contact active set is degenerate, no gradient \
         (relative margin {margin:e})",
        margin = contact::DEGENERACY
    )]
    DegenerateContact {
        /// Which state of the chain.
        stage: String,
        /// The node at the change.
        node: usize,
        /// What is at its threshold.
        reason: String,
    },
    /// A friction walk the adjoint cannot follow.
    #[error("{stage}: {reason}")]
    FrictionGait {
        /// Which state of the chain.
        stage: String,
        /// Why.
        reason: String,
    },
    /// A parameter that does not apply to this robot.
    #[error("parameter {name}: {reason}")]
    Parameter {
        /// Parameter name.
        name: String,
        /// Why.
        reason: String,
    },
}
