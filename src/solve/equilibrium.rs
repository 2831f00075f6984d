//! What a static solve takes and returns: the problem, the equilibrium with its counters,
//! and the typed errors with their diagnostics.

use super::linear::FactorizationError;
use super::supports::{SupportError, Supports};
use crate::model::assembly::EnergyParts;
use crate::model::element::ElementError;
use crate::model::{Model, ModelError, ModelParameters};
use serde::Serialize;
use thiserror::Error;

/// A converged equilibrium.
#[derive(Debug, Clone, Serialize)]
pub struct Equilibrium {
    /// Node positions, flattened, m.
    pub positions: Vec<f64>,
    /// Support reactions (internal minus external force at fixed DOFs, zero elsewhere), N.
    pub reactions: Vec<f64>,
    /// Energy split at the equilibrium, J.
    pub energy: EnergyParts,
    /// How the solve went.
    pub stats: SolveStats,
}

/// Counters and residuals of a solve.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SolveStats {
    /// Converged increments.
    pub increments: usize,
    /// Newton iterations over all attempts.
    pub iterations: usize,
    /// Increments that failed and were retried with a smaller step.
    pub step_cuts: usize,
    /// Newton iterations whose exact tangent was indefinite and that stepped with a
    /// modified tangent ([`crate::model::TangentKind`]).
    pub modified_tangent_steps: usize,
    /// Newton iterations whose convex tangent still needed a diagonal shift.
    pub shifted_factorizations: usize,
    /// Numeric factorizations in all (including shift trials and the final stability check).
    pub factorizations: usize,
    /// Steps along a direction of negative curvature out of a saddle
    /// ([`crate::solve::NewtonSettings::negative_curvature`]).
    pub negative_curvature_steps: usize,
    /// Final `max|r_free|`, N.
    pub residual: f64,
    /// Residual level of coordinate round-off, added to the tolerance, N.
    pub roundoff_floor: f64,
    /// Force scale the tolerance is relative to, N.
    pub force_scale: f64,
    /// `max|r|` per iteration of the last increment (shows the convergence rate).
    pub last_residuals: Vec<f64>,
    /// `(lambda, iterations)` of every converged increment (with bar softening: those of the
    /// softened ramp, then `(1, iterations)` of the solve of the true model).
    pub increment_log: Vec<(f64, usize)>,
    /// Bar-stiffness factor of the continuation stage that produced the result
    /// ([`crate::solve::NewtonSettings::bar_softening`]; 1 when none was used or it fell back to the plain
    /// ramp).
    pub bar_softening: f64,
    /// Ramp fractions of the limit points passed by path following or snap-through
    /// ([`crate::solve::solve_through_limit_points`]; empty for a plain ramp).
    pub limit_points: Vec<f64>,
    /// Ramp fractions of the bifurcations where the path switched onto the chosen branch
    /// ([`crate::solve::NewtonSettings::bifurcation`]).
    pub bifurcations: Vec<f64>,
}

/// Where and how Newton failed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnostics {
    /// Load factor reached (last converged), 0..1.
    pub lambda: f64,
    /// Smallest step tried.
    pub step: f64,
    /// Iterations of the last attempt.
    pub iteration: usize,
    /// Why the last attempt stopped.
    pub reason: String,
    /// `max|r|` per iteration of the last attempt, N.
    pub residuals: Vec<f64>,
    /// Node with the largest residual at the last iterate.
    pub worst_node: usize,
    /// Norm of the last Newton increment, m.
    pub last_increment: f64,
    /// Node positions of the last converged state (at `lambda`), flattened.
    #[serde(skip)]
    pub positions: Vec<f64>,
}

/// Why an equilibrium could not be found.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SolveError {
    /// The model is malformed.
    #[error("invalid model: {0}")]
    Model(#[from] ModelError),
    /// A support is malformed.
    #[error("invalid support: {0}")]
    Support(#[from] SupportError),
    /// Settings out of range.
    #[error("invalid solver settings: {0}")]
    Settings(String),
    /// The start configuration has a collapsed element.
    #[error("the start configuration is invalid: {0}")]
    Element(#[from] ElementError),
    /// Start vector of the wrong length.
    #[error("start configuration has length {found}, expected {expected}")]
    StartLength {
        /// Length given.
        found: usize,
        /// `3 * nodes`.
        expected: usize,
    },
    /// Sparse factorization machinery failed.
    #[error(transparent)]
    Factorization(#[from] FactorizationError),
    /// Newton did not converge even with the smallest step.
    #[error(
        "Newton did not converge: reached lambda = {:.6} of the load path, step {:.2e}; {} after {} \
         iterations, last residual {:.3e} N at node {}, last increment {:.3e} m",
        .0.lambda, .0.step, .0.reason, .0.iteration,
        .0.residuals.last().copied().unwrap_or(f64::NAN), .0.worst_node, .0.last_increment
    )]
    NotConverged(Box<Diagnostics>),
    /// The load path crushes the structure: an element passes through a degenerate state.
    #[error("the load crushes the structure at lambda = {lambda:.6}: {what}")]
    Crushed {
        /// Load factor of the last admissible equilibrium.
        lambda: f64,
        /// Which element and how.
        what: String,
    },
    /// No support at all: the rigid-body motions are free.
    #[error(
        "the model has no supports: a static solve needs supports that remove the six \
         rigid-body motions (e.g. a 3-2-1 support: one node xyz, a second two components, a \
         third one)"
    )]
    NoSupports,
    /// The residual meets the tolerance of the internal force scale but stalls above
    /// [`super::LOAD_ACCURACY`] times the load: round-off of stiff elements swamps the load.
    #[error(
        "the load cannot be resolved in double precision: the residual stalls at {} N, more \
         than {} x the largest external force on a free DOF ({} N); round-off of the \
         coordinates alone makes forces of about {} N (8 eps max|x| max k): soften the \
         stiffest elements or scale the load",
        crate::check::sci(*.residual, 3), crate::check::short(*.accuracy),
        crate::check::sci(*.load, 3), crate::check::sci(*.floor, 3)
    )]
    IllConditioned {
        /// Last residual, N.
        residual: f64,
        /// Largest external force component on a free DOF, N.
        load: f64,
        /// Round-off floor estimate of the residual, N.
        floor: f64,
        /// The accepted fraction of the load ([`super::LOAD_ACCURACY`]).
        accuracy: f64,
    },
    /// The reactions of a converged state do not balance the applied loads.
    #[error(
        "the reactions do not balance the applied loads: sum of reactions plus loads = \
         [{}, {}, {}] N, tolerance {} N (the internal forces are dominated by round-off)",
        crate::check::short(.imbalance[0]), crate::check::short(.imbalance[1]),
        crate::check::short(.imbalance[2]), crate::check::short(*.tolerance)
    )]
    Unbalanced {
        /// `sum_fixed r + sum f` per axis, N (zero in exact statics).
        imbalance: [f64; 3],
        /// The accepted imbalance, N.
        tolerance: f64,
    },
    /// The ramp passes a limit point and no stable state past it was found.
    #[error(
        "snap-through at ramp fraction {lambda:.6}: the equilibrium path turns back at a limit \
         point and no stable state past it was found ({reason})"
    )]
    SnapThrough {
        /// Ramp fraction (load factor) of the limit point.
        lambda: f64,
        /// Why the jump past it failed.
        reason: String,
        /// Node positions at the limit point, flattened (empty when none was reached).
        positions: Vec<f64>,
    },
    /// The branch chosen at a bifurcation ([`crate::solve::NewtonSettings::bifurcation`]) is
    /// unstable from the bifurcation on (subcritical: the load falls along it), so the
    /// structure snaps there, and no stable state past the jump was found.
    #[error(
        "snap-through at the bifurcation at ramp fraction {lambda:.6}: the chosen branch is \
         unstable from there on (a subcritical bifurcation) and no stable state past it was \
         found ({reason})"
    )]
    SubcriticalSnap {
        /// Ramp fraction (load factor) of the bifurcation (of the switched state).
        lambda: f64,
        /// Why the jump failed.
        reason: String,
        /// Node positions at the switched state, flattened.
        positions: Vec<f64>,
    },
    /// The ramp loses stability at a bifurcation: the tangent turns indefinite while the
    /// load keeps rising, with no limit point before it ([`crate::solve::bifurcation`]).
    #[error(
        "bifurcation: the equilibrium path is unstable from ramp fraction {lambda:.6} on, \
         with no limit point before (critical eigenvalue {eigenvalue:.3e} N/m): the \
         structure buckles onto another branch, which the solver does not follow{}",
        .switch.as_ref().map(|s| format!(" (the switch onto the chosen branch failed: {s})")).unwrap_or_default()
    )]
    Bifurcation {
        /// Ramp fraction (load factor) of the first unstable state on the path (the
        /// bifurcation lies at or before it).
        lambda: f64,
        /// Lowest eigenvalue of the tangent there, N/m (negative).
        eigenvalue: f64,
        /// Node positions at the first unstable state, flattened.
        positions: Vec<f64>,
        /// Why the switch onto the chosen branch failed, where one was chosen.
        switch: Option<String>,
    },
    /// The tangent at the equilibrium is singular or indefinite.
    #[error(
        "the stiffness at the equilibrium (lambda = {lambda:.6}) is singular or indefinite \
         (an eigenvalue below {ratio:e} x max diagonal): a mechanism, too few supports, or an \
         unstable state{}", floppy(.nodes)
    )]
    SingularTangent {
        /// Load factor.
        lambda: f64,
        /// Threshold ratio used.
        ratio: f64,
        /// Nodes that move most in the floppy mode.
        nodes: Vec<usize>,
    },
}

/// A static problem: a model (its parameters are the lambda = 1 end of the ramp), supports,
/// the ramp start and the start configuration.
#[derive(Debug, Clone)]
pub struct StaticProblem<'a> {
    /// Target model.
    pub model: &'a Model,
    /// Supports (fixed components keep their start values).
    pub supports: &'a Supports,
    /// Parameters at lambda = 0.
    pub start: ModelParameters,
    /// Start configuration, flattened.
    pub x0: Vec<f64>,
}

impl<'a> StaticProblem<'a> {
    /// Loads ramped from zero on the reference configuration, stress-free values fixed.
    pub fn loads_from_zero(model: &'a Model, supports: &'a Supports) -> Self {
        let mut start = model.parameters();
        start.forces.iter_mut().for_each(|f| *f = 0.0);
        Self { model, supports, start, x0: model.reference_positions() }
    }
}

fn floppy(nodes: &[usize]) -> String {
    match nodes {
        [] => String::new(),
        n => format!("; the floppy mode moves nodes {n:?} most"),
    }
}
