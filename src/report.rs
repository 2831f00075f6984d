//! Plain result structs of analyses, ready for printing and for JSON (scripts read these).

use crate::model::assembly::EnergyParts;
use crate::model::{node_position, Model};
use crate::solve::{Equilibrium, SolveStats};
use serde::Serialize;

/// Force and state of one bar-like element.
#[derive(Debug, Clone, Serialize)]
pub struct BarResult {
    /// Element index.
    pub index: usize,
    /// Nodes.
    pub nodes: [usize; 2],
    /// Current length, m.
    pub length: f64,
    /// Axial tension (negative = compression), N.
    pub tension: f64,
    /// Strain energy, J.
    pub energy: f64,
}

/// Moment and state of one hinge.
#[derive(Debug, Clone, Serialize)]
pub struct HingeResult {
    /// Element index.
    pub index: usize,
    /// Nodes `[i, j, k, l]`.
    pub nodes: [usize; 4],
    /// Fold angle, rad.
    pub angle: f64,
    /// Moment `k (theta - theta0)`, N m.
    pub moment: f64,
    /// Strain energy, J.
    pub energy: f64,
}

/// A support reaction.
#[derive(Debug, Clone, Serialize)]
pub struct Reaction {
    /// Node.
    pub node: usize,
    /// Reaction force on the structure, N (zero in free components).
    pub force: [f64; 3],
}

/// Everything `activeweave solve` reports.
#[derive(Debug, Clone, Serialize)]
pub struct SolveReport {
    /// Deformed positions, m.
    pub positions: Vec<[f64; 3]>,
    /// Displacements from the reference positions, m.
    pub displacements: Vec<[f64; 3]>,
    /// Reactions at supported nodes.
    pub reactions: Vec<Reaction>,
    /// Passive bars.
    pub bars: Vec<BarResult>,
    /// Active bars.
    pub actuators: Vec<BarResult>,
    /// Hinges.
    pub hinges: Vec<HingeResult>,
    /// Energy split, J.
    pub energy: EnergyParts,
    /// Solver counters.
    pub stats: SolveStats,
}

impl SolveReport {
    /// Collects element results of `model` at the equilibrium `eq`.
    pub fn new(model: &Model, eq: &Equilibrium, supported: &[usize]) -> Self {
        let x = &eq.positions;
        let triple = |v: &[f64], i: usize| [v[3 * i], v[3 * i + 1], v[3 * i + 2]];
        let positions = (0..model.node_count()).map(|i| triple(x, i)).collect();
        let displacements = (0..model.node_count())
            .map(|i| {
                let d = node_position(x, i) - model.nodes[i];
                [d.x, d.y, d.z]
            })
            .collect();
        let mut nodes: Vec<usize> = supported.to_vec();
        nodes.sort_unstable();
        nodes.dedup();
        let reactions =
            nodes.iter().map(|&n| Reaction { node: n, force: triple(&eq.reactions, n) }).collect();
        let bars = model
            .bars
            .iter()
            .enumerate()
            .map(|(index, b)| BarResult {
                index,
                nodes: b.nodes,
                length: b.length(x),
                tension: b.tension(x),
                energy: b.energy(x),
            })
            .collect();
        let actuators = model
            .actuators
            .iter()
            .enumerate()
            .map(|(index, a)| {
                let t = a.tension(x);
                BarResult {
                    index,
                    nodes: a.main_nodes(),
                    length: a.length(x),
                    tension: t,
                    energy: 0.5 * t * t / a.rate(),
                }
            })
            .collect();
        let hinges = model
            .hinges
            .iter()
            .enumerate()
            .map(|(index, h)| {
                let angle = h.angle(x).unwrap_or(f64::NAN);
                let (energy, moment, _) = h.values(angle);
                HingeResult { index, nodes: h.nodes, angle, moment, energy }
            })
            .collect();
        Self {
            positions,
            displacements,
            reactions,
            bars,
            actuators,
            hinges,
            energy: eq.energy,
            stats: eq.stats.clone(),
        }
    }
}
