//! The data and outcomes of one Newton attempt with contact ([`super::newton`]).

use super::obstacle::Obstacle;
use super::pairs::Mode;
use super::tray::{Pose, TrayData};
use crate::model::element::ElementError;
use crate::model::Model;
use nalgebra::Vector3;

/// Why an attempt failed.
#[derive(Debug, Clone)]
pub(super) enum FailKind {
    /// No convergence (or no descent): retry with a smaller increment.
    Stalled,
    /// The joint iteration's forces balance but its lagged normals do not settle: the plain
    /// fixed point takes over (the full programs would not help).
    LagCycle,
    Unbounded {
        node: usize,
        displacement: f64,
    },
    Infeasible(String),
    Element(ElementError),
    /// The tray's slope exceeds its limit.
    Tipped {
        slope: f64,
    },
}

/// A failed attempt.
#[derive(Debug, Clone)]
pub(super) struct Failure {
    pub kind: FailKind,
    pub reason: String,
    pub iteration: usize,
    pub residuals: Vec<f64>,
    pub penetration: f64,
    pub worst_node: usize,
}

/// A converged attempt.
#[derive(Debug, Clone)]
pub(super) struct Converged {
    pub iterations: usize,
    pub normal: Vec<f64>,
    pub tangential: Vec<Vector3<f64>>,
    pub residual: f64,
    pub force_scale: f64,
    pub penetration: f64,
    pub program_iterations: usize,
    pub modified: usize,
    /// Steps whose interior-point solution was polished on its active set.
    pub polished: usize,
    /// Of those, polished with the exact tangent (the conic step took a modified one).
    pub exact_polished: usize,
    /// Steps taken on the last step's active set without a conic program.
    pub reused: usize,
    /// Tray pose and tray nodes' normal forces (empty without a tray), and the tray's
    /// friction forces on its nodes (empty without tray friction).
    pub tray_pose: Pose,
    pub tray_normal: Vec<f64>,
    pub tray_tangential: Vec<Vector3<f64>>,
}

impl Converged {
    /// The normal forces to lag in the next solve: the pairs', then (with tray friction)
    /// the tray pairs'.
    pub fn lag_normals(&self, tray_friction: bool) -> Vec<f64> {
        let tray = if tray_friction { &self.tray_normal[..] } else { &[] };
        self.normal.iter().chain(tray).copied().collect()
    }
}

/// The fixed data of one attempt.
pub(super) struct Attempt<'a> {
    pub model: &'a Model,
    pub obstacles: &'a [Obstacle],
    pub lambda: f64,
    pub x_ref: &'a [f64],
    /// Lagged normals of the pairs, then of the tray pairs.
    pub lagged: &'a [f64],
    pub modes: &'a [Mode],
    /// Update the lagged normals after every step (the fixed point and Newton converge
    /// together; the stopping test then also asks `max|N - N_lagged| <= fixed_point_tolerance
    /// max N`).
    pub update_lagged: bool,
    /// The rigid tray and its start pose (the slip reference of its pairs), if any.
    pub tray: Option<(&'a TrayData, Pose)>,
}
