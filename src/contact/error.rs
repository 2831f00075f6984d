//! Why a contact solve failed, with its diagnostics.

use crate::model::element::ElementError;
use crate::model::ModelError;
use crate::solve::linear::FactorizationError;
use crate::solve::SupportError;
use serde::Serialize;
use thiserror::Error;

/// Where and how the Newton iterations with contact stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactDiagnostics {
    /// Ramp parameter of the last converged increment, 0..1.
    pub lambda: f64,
    /// Smallest increment tried.
    pub step: f64,
    /// Newton iterations of the last attempt.
    pub iteration: usize,
    /// Why the last attempt stopped.
    pub reason: String,
    /// `max|r_free - f_contact|` per iteration of the last attempt, N.
    pub residuals: Vec<f64>,
    /// Largest penetration at the last iterate, m.
    pub penetration: f64,
    /// Node with the largest residual at the last iterate.
    pub worst_node: usize,
}

/// A contact solve that cannot be set up or does not converge.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ContactError {
    /// The model is malformed.
    #[error("invalid model: {0}")]
    Model(#[from] ModelError),
    /// A support is malformed.
    #[error("invalid support: {0}")]
    Support(#[from] SupportError),
    /// Settings out of range.
    #[error("invalid contact settings: {0}")]
    Settings(String),
    /// An obstacle is malformed.
    #[error("obstacle {index}: {what}")]
    Obstacle {
        /// Position in the obstacle list.
        index: usize,
        /// What is wrong.
        what: String,
    },
    /// Start vector of the wrong length.
    #[error("start configuration has length {found}, expected {expected}")]
    StartLength {
        /// Length given.
        found: usize,
        /// `3 * nodes`.
        expected: usize,
    },
    /// A collapsed element in an iterate.
    #[error("an element collapsed: {0}")]
    Element(#[from] ElementError),
    /// The sparse factorization machinery failed.
    #[error(transparent)]
    Factorization(#[from] FactorizationError),
    /// The obstacles leave no admissible position (e.g. a plate below the ground on the same
    /// node, or a prescribed node inside an obstacle).
    #[error("no admissible configuration at lambda = {lambda:.6}: {what}")]
    Infeasible {
        /// Ramp parameter of the increment.
        lambda: f64,
        /// Which node and obstacle, or the conic solver's verdict.
        what: String,
    },
    /// The loads push the structure away without bound: nothing (no support, no contact,
    /// no friction) holds it in some direction.
    #[error(
        "no equilibrium at lambda = {lambda:.6}: node {node} moves {displacement:.3e} m in one \
         Newton step (more than the allowed {limit:.3e} m): the supports, contacts and friction \
         cannot hold the loads (a block on an incline steeper than its friction angle slides away)"
    )]
    Unbounded {
        /// Ramp parameter of the increment.
        lambda: f64,
        /// Node that moves most.
        node: usize,
        /// Its step, m.
        displacement: f64,
        /// The limit, m.
        limit: f64,
    },
    /// The rigid tray is malformed.
    #[error("invalid tray: {0}")]
    Tray(String),
    /// The rigid tray tilted beyond its slope limit: it rests on too few nodes to hold the
    /// payload's moment (a flat tray on a single apex node) and falls off.
    #[error(
        "the tray tipped at lambda = {lambda:.6}: slope {slope:.3} exceeds {limit} (it rests on \
         too few nodes to hold the payload's moment)"
    )]
    TrayTipped {
        /// Ramp parameter of the increment.
        lambda: f64,
        /// Its slope `max(|a|, |b|)`.
        slope: f64,
        /// The limit.
        limit: f64,
    },
    /// The conic step failed for another reason.
    #[error("the conic step (Clarabel) failed: {0}")]
    Program(String),
    /// Newton did not converge even with the smallest increment.
    #[error(
        "Newton with contact did not converge: reached lambda = {:.6}, step {:.2e}; {} after {} \
         iterations, last residual {:.3e} N at node {}, penetration {:.3e} m",
        .0.lambda, .0.step, .0.reason, .0.iteration,
        .0.residuals.last().copied().unwrap_or(f64::NAN), .0.worst_node, .0.penetration
    )]
    NotConverged(Box<ContactDiagnostics>),
    /// The lagged normal forces do not settle.
    #[error(
        "the lagged normal forces did not reach a fixed point at lambda = {lambda:.6} in \
         {iterations} iterations (last change {change:.3e} N)"
    )]
    FixedPoint {
        /// Ramp parameter of the increment.
        lambda: f64,
        /// Iterations made.
        iterations: usize,
        /// Last `max|N - N_lagged|`, N.
        change: f64,
    },
}
