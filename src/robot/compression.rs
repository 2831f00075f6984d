//! Compression between a rigid plate and the ground, and the recovery after it (issue 13,
//! item 2; the paper compresses each robot to 1/4 of its height ten times).
//!
//! The robot stands on the ground `z >= 0` (its feet held on it, every other node in
//! contact) under its self-weight (gravity as the problem says; the payload is left off: the
//! plate takes the tray's place). A rigid
//! plate `z <= h` (every node) is lowered from the top of the rest shape `H = max z` to
//! `to H` in `increments` equal steps and raised back to `H`, `cycles` times. Each step is
//! taken in adaptive sub-steps of the plate ([`super::plate_step`]: halved on a failure,
//! down to `min_step` of the step); the plate force is the sum of the plate's normal
//! reactions, `P = sum_i N_i >= 0`.
//!
//! **Snaps under the plate.** Where the weave under the plate turns unstable (the tangent
//! reduced to the active contacts is indefinite), no equilibrium continues the branch at the
//! next plate height and the contact Newton stalls at the saddle. As for a snap under load
//! control ([`crate::solve::snap`]), the sub-step is then solved again as the snap's jump
//! (`[solver.contact] snap_iterations` energy-descent iterations from the last converged sub-step), which
//! settles in a stable equilibrium past the snap at the same plate height (the quasi-static
//! end of the dynamic jump; where several exist, the one descent reaches), and the record
//! says `snapped`.
//!
//! **Rigid-body modes.** The ground and the plate are frictionless unless the gait is
//! `model = "friction"` (then the feet carry the gait's friction laws on the ground). A
//! frictionless ground holds `z` and the two tilts only; the horizontal translations and
//! the rotation about `z` are held by a minimal set of horizontal supports at the feet:
//! `x`, `y` of the first foot and the tangential axis of the farthest foot
//! ([`ground_supports`] without its vertical components). The set is statically
//! determinate in the ground plane and every other force (gravity, frictionless contact)
//! is vertical, so its reactions vanish: it removes the modes without carrying load. We do
//! not rely on friction for this because a foot that lifts off loses it.
//!
//! **Recovery.** After the last cycle (plate back at `H`, above the self-weight
//! equilibrium, so it carries nothing) the loads are removed and the free-standing shape is
//! solved from there (3-2-1 support at the feet, as form-finding) and placed on its feet
//! ([`placement`]); the recovery distance is the largest node distance between that shape
//! and the rest shape before. [`super::recovery`] walks the robot from both shapes. The
//! model is elastic (no plasticity, no damage): it recovers exactly unless the compression
//! sends it to another equilibrium branch (docs/robustness.md).

use super::form_finding::{placement, support_feet};
use super::plate_step::{PlateSteps, StepFailure};
use super::{Robot, RobotError};
use crate::check::{count_in, Range};
use crate::contact::{
    solve_contact, ContactEquilibrium, ContactError, ContactProblem, ContactSettings, Obstacle,
};
use crate::gait::ground_supports;
use crate::model::node_position;
use crate::solve::{solve_static, NewtonSettings, SolveError, StaticProblem, Supports};
use serde::Serialize;
use thiserror::Error;

/// Most compression cycles of one run.
pub const MAX_CYCLES: usize = 1000;

/// Most plate increments per stroke.
pub const MAX_INCREMENTS: usize = 10_000;

/// How far, how often and in how many steps the plate moves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompressionSpec {
    /// Lowest plate height as a fraction of the rest height `H` (`0 < to < 1`; the paper:
    /// 0.25).
    pub to: f64,
    /// Down-and-up cycles (the paper: 10).
    pub cycles: usize,
    /// Plate increments per stroke (down or up).
    pub increments: usize,
    /// Settings of the contact solves (`increments` is 1 per plate sub-step; `min_step` is
    /// the smallest fraction of a plate step the adaptive sub-steps try).
    pub contact: ContactSettings,
}

impl Default for CompressionSpec {
    fn default() -> Self {
        Self { to: 0.25, cycles: 1, increments: 20, contact: ContactSettings::default() }
    }
}

impl CompressionSpec {
    /// Range checks: `0 < to < 1`, `1 <= cycles <= 1000`, `1 <= increments <= 10000`, the
    /// contact settings.
    pub fn validate(&self) -> Result<(), String> {
        let to = Range { lo: 0.0, lo_closed: false, hi: 1.0, hi_closed: false };
        to.check("compress.to", self.to)?;
        count_in("compress.cycles", self.cycles, 1, MAX_CYCLES)?;
        count_in("compress.increments", self.increments, 1, MAX_INCREMENTS)?;
        self.contact.validate().map_err(|e| format!("compress.{e}"))
    }
}

/// Which way the plate moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stroke {
    /// Lowered toward `to H`.
    Down,
    /// Raised back to `H`.
    Up,
}

impl Stroke {
    /// `down` or `up`.
    pub fn word(self) -> &'static str {
        match self {
            Stroke::Down => "down",
            Stroke::Up => "up",
        }
    }
}

/// The plate after one increment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlateRecord {
    /// Cycle, from 1.
    pub cycle: usize,
    /// Down or up.
    pub stroke: Stroke,
    /// Plate height `h`, m.
    pub height: f64,
    /// Plate displacement `H - h`, m.
    pub displacement: f64,
    /// Plate force `sum N_i` (pushing the robot down), N.
    pub force: f64,
    /// Lowest node height `min z_i`, m (`>= -penetration_tolerance L`).
    pub lowest_node: f64,
    /// Smallest vertical reaction of the ground on a foot, N (`>= 0`: no foot is pulled
    /// down, so holding the feet on the ground is consistent).
    pub least_foot_reaction: f64,
    /// Newton iterations of the increment's converged sub-steps (with its snap's jump if it
    /// snapped).
    pub iterations: usize,
    /// The weave snapped under the plate in this increment: a sub-step's contact Newton did
    /// not converge in `max_iterations` and the jump's `snap_iterations` found the
    /// equilibrium.
    pub snapped: bool,
    /// Of [`Self::iterations`], those of the snap's jumps (0 without a snap).
    pub jump_iterations: usize,
}

/// The outcome of [`compress`].
#[derive(Debug, Clone, Serialize)]
pub struct Compression {
    /// Rest height `H` (the plate's top), m.
    pub height: f64,
    /// Lowest plate height `to H`, m.
    pub bottom: f64,
    /// The run's settings.
    pub spec: CompressionSpec,
    /// Every increment, in order (the first is the robot on the ground, plate at `H`).
    pub records: Vec<PlateRecord>,
    /// Largest plate force, N.
    pub peak_force: f64,
    /// Self-weight equilibrium on the ground before the first cycle, m.
    #[serde(skip)]
    pub before: Vec<f64>,
    /// The same after the last cycle (plate back at `H`), m.
    #[serde(skip)]
    pub after: Vec<f64>,
    /// The free-standing (unloaded) shape after the last cycle, placed on its feet, m.
    #[serde(skip)]
    pub recovered_rest: Vec<f64>,
    /// `max_i |x_i(after) - x_i(before)|` of the self-weight equilibria, each placed on its
    /// feet ([`placement`]: the horizontal supports hold the rotation about `z` only to first
    /// order, and a cycle can bring the robot back turned by 180 degrees about its first
    /// foot), m.
    pub loaded_recovery: f64,
    /// `max_i |x_i(recovered rest) - x_i(rest)|`, m.
    pub recovery: f64,
    /// Newton iterations over all contact solves.
    pub iterations: usize,
}

/// Why a compression stopped.
#[derive(Debug, Error)]
pub enum CompressionError {
    /// A setting out of its range.
    #[error("{0}")]
    OutOfRange(String),
    /// The robot (its self-weight load case, its feet) cannot be set up.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// A contact solve failed (never a NaN state: the last converged plate height and the
    /// last residual are kept).
    #[error(
        "compression stopped in cycle {cycle} ({stroke}) with the plate between {from:.6e} m \
         and {to:.6e} m (last converged {from:.6e} m, last residual {residual}): {source}",
        stroke = .stroke.word(),
        residual = .residual.map_or_else(|| "n/a".to_string(), |r| format!("{r:.3e} N"))
    )]
    Contact {
        /// Cycle, from 1 (0: the robot placed on the ground).
        cycle: usize,
        /// Down or up.
        stroke: Stroke,
        /// Plate height of the last converged increment, m.
        from: f64,
        /// Plate height the failed increment aimed for, m.
        to: f64,
        /// Last residual of the failed Newton attempt, N (when the solver reports one).
        residual: Option<f64>,
        /// The contact solver's error.
        source: ContactError,
    },
    /// The free-standing shape after the cycles could not be solved.
    #[error("the unloaded shape after compression: {0}")]
    Recovery(#[from] SolveError),
}

/// The plate heights of one stroke after its start: `increments` equal steps to `end`.
fn stroke_heights(start: f64, end: f64, increments: usize) -> impl Iterator<Item = f64> {
    (1..=increments).map(move |i| {
        if i == increments {
            end
        } else {
            start + (end - start) * i as f64 / increments as f64
        }
    })
}

/// The supports at the feet (module documentation): `z` of every foot, `x`, `y` of the
/// first and the tangential axis of the farthest ([`ground_supports`] with no foot sticking).
fn feet_supports(robot: &Robot, x: &[f64]) -> Supports {
    ground_supports(x, &robot.feet, &[]).0
}

/// The frictionless ground `z >= 0` under every node but the (supported) feet.
fn ground(robot: &Robot, nodes: usize) -> Obstacle {
    let is_foot = |n: &usize| robot.feet.iter().any(|f| f.node == *n);
    Obstacle::ground().on_nodes((0..nodes).filter(|n| !is_foot(n)).collect())
}

fn max_distance(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() / 3;
    (0..n).map(|i| (node_position(a, i) - node_position(b, i)).norm()).fold(0.0, f64::max)
}

fn lowest(x: &[f64]) -> f64 {
    x.iter().skip(2).step_by(3).copied().fold(f64::INFINITY, f64::min)
}

/// Compresses `robot` (self-weight only) between the ground and a plate (module
/// documentation) and solves its free-standing shape afterwards with `newton`.
pub fn compress(
    robot: &Robot,
    spec: &CompressionSpec,
    newton: &NewtonSettings,
) -> Result<Compression, CompressionError> {
    compress_with_progress(robot, spec, newton, &mut |_| {})
}

/// [`compress`], calling `on_step` with every plate step's record as it is found (long runs:
/// the quarter height at m = 4).
pub fn compress_with_progress(
    robot: &Robot,
    spec: &CompressionSpec,
    newton: &NewtonSettings,
    on_step: &mut dyn FnMut(&PlateRecord),
) -> Result<Compression, CompressionError> {
    spec.validate().map_err(CompressionError::OutOfRange)?;
    let unloaded = robot.with_payload(0.0)?;
    let model = &unloaded.model;
    let rest = &robot.rest.positions;
    let top = rest.iter().skip(2).step_by(3).copied().fold(f64::NEG_INFINITY, f64::max);
    let bottom = spec.to * top;
    let supports = feet_supports(robot, rest);
    let ground = ground(robot, model.node_count());
    let failed = |cycle, stroke, from, to, source: ContactError| {
        let residual = match &source {
            ContactError::NotConverged(d) => d.residuals.last().copied(),
            _ => None,
        };
        CompressionError::Contact { cycle, stroke, from, to, residual, source }
    };
    let record = |eq: &ContactEquilibrium, cycle, stroke, height, iterations, jump_iterations| {
        let feet = robot.feet.iter().map(|f| eq.reactions[3 * f.node + 2]);
        PlateRecord {
            cycle,
            stroke,
            height,
            displacement: top - height,
            force: eq.contacts.iter().filter(|c| c.obstacle == 1).map(|c| c.normal_force).sum(),
            lowest_node: lowest(&eq.positions),
            least_foot_reaction: feet.fold(f64::INFINITY, f64::min),
            iterations,
            snapped: jump_iterations > 0,
            jump_iterations,
        }
    };
    // the robot put on the ground under the plate at the top, its self-weight ramped from
    // zero
    let mut statics = StaticProblem::loads_from_zero(model, &supports);
    statics.x0 = rest.to_vec();
    let obstacles = [ground.clone(), Obstacle::moving_plate(top, top)];
    let problem = ContactProblem { statics, obstacles: &obstacles, previous: None };
    let settings = ContactSettings { increments: 1, ..spec.contact.clone() };
    let mut eq = solve_contact(&problem, &settings)
        .map_err(|source| failed(0, Stroke::Down, top, top, source))?;
    let mut iterations = eq.stats.iterations;
    let mut records = vec![record(&eq, 0, Stroke::Down, top, iterations, 0)];
    let before = eq.positions.clone();
    let steps = PlateSteps {
        model,
        supports: &supports,
        ground: &ground,
        plate_nodes: None,
        settings: &spec.contact,
    };
    for cycle in 1..=spec.cycles {
        for (stroke, from, to) in [(Stroke::Down, top, bottom), (Stroke::Up, bottom, top)] {
            let mut h = from;
            for next in stroke_heights(from, to, spec.increments) {
                let start = (&eq.positions[..], Some(&eq.contacts[..]));
                let s =
                    steps.take(start, h, next).map_err(|StepFailure { converged, source }| {
                        failed(cycle, stroke, converged, next, source)
                    })?;
                iterations += s.iterations;
                records.push(record(&s.eq, cycle, stroke, next, s.iterations, s.jump_iterations));
                on_step(&records[records.len() - 1]);
                (eq, h) = (s.eq, next);
            }
        }
    }
    let after = eq.positions.clone();
    let recovered_rest = free_standing(robot, &after, newton)?;
    let peak_force = records.iter().map(|r| r.force).fold(0.0, f64::max);
    Ok(Compression {
        height: top,
        bottom,
        spec: spec.clone(),
        peak_force,
        loaded_recovery: max_distance(&placed(robot, &after)?, &placed(robot, &before)?),
        recovery: max_distance(&recovered_rest, rest),
        before,
        after,
        recovered_rest,
        records,
        iterations,
    })
}

/// `x` placed on its feet ([`placement`]).
fn placed(robot: &Robot, x: &[f64]) -> Result<Vec<f64>, CompressionError> {
    let mut p = x.to_vec();
    placement(&robot.weave, x)?.apply_to_positions(&mut p);
    Ok(p)
}

/// The unloaded, free-standing equilibrium of `robot`'s model reached from `x` (3-2-1
/// support at the feet of form-finding, so it is the same support as the rest shape's),
/// placed on its feet.
fn free_standing(
    robot: &Robot,
    x: &[f64],
    newton: &NewtonSettings,
) -> Result<Vec<f64>, CompressionError> {
    let mut model = robot.model.clone();
    model.clear_forces();
    let anchor = support_feet(&robot.weave, x)?;
    let supports = Supports::minimal_321(x, anchor[0], anchor[1], anchor[2])
        .map_err(|e| CompressionError::Recovery(e.into()))?;
    let problem = StaticProblem {
        model: &model,
        supports: &supports,
        start: model.parameters(),
        x0: x.to_vec(),
    };
    placed(robot, &solve_static(&problem, newton)?.positions)
}
