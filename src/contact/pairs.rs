//! Contact pairs (one node on one obstacle): gaps, slips, dissipation and the projection of
//! a configuration onto the admissible set.

use super::obstacle::Obstacle;
use crate::model::{node_position, DofMap};
use nalgebra::Vector3;
use serde::Serialize;

/// How a pair's tangential behaviour enters a conic step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Mode {
    /// Normal contact only.
    Frictionless,
    /// No tangential slip (bonded tangentially): the predictor of the first normal forces.
    Stuck,
    /// Coulomb dissipation with the lagged normal force.
    Friction,
}

/// One node on one obstacle.
#[derive(Debug, Clone)]
pub(super) struct Pair {
    /// Index of the obstacle.
    pub obstacle: usize,
    /// The node.
    pub node: usize,
    /// Unit normal.
    pub normal: Vector3<f64>,
    /// Tangent basis `[e_f, e_l]`.
    pub basis: [Vector3<f64>; 2],
    /// `[mu_f, mu_b, mu_l]`, `None` when frictionless.
    pub mu: Option<[f64; 3]>,
    /// Free-DOF index of each component of the node (`None`: prescribed).
    pub free: [Option<usize>; 3],
}

impl Pair {
    /// Gap `n . x - h(lambda)`, m.
    pub fn gap(&self, obstacles: &[Obstacle], x: &[f64], lambda: f64) -> f64 {
        self.normal.dot(&node_position(x, self.node)) - obstacles[self.obstacle].offset_at(lambda)
    }

    /// Tangential slip `[e_f . (x - x_ref), e_l . (x - x_ref)]` of the node, m.
    pub fn slip(&self, x: &[f64], x_ref: &[f64]) -> [f64; 2] {
        let u = node_position(x, self.node) - node_position(x_ref, self.node);
        [self.basis[0].dot(&u), self.basis[1].dot(&u)]
    }

    /// Dissipation per unit normal force, `D(s) / N` (see [`super::FrictionLaw`]), m.
    pub fn dissipation(&self, s: [f64; 2]) -> f64 {
        match self.mu {
            None => 0.0,
            Some([f, b, l]) => {
                let fwd = if s[0] >= 0.0 { f * s[0] } else { -b * s[0] };
                fwd.hypot(l * s[1])
            }
        }
    }

    /// The tangential mode of this pair in a phase of the solve.
    pub fn mode(&self, stuck_phase: bool) -> Mode {
        match (self.mu, stuck_phase) {
            (None, _) => Mode::Frictionless,
            (Some(_), true) => Mode::Stuck,
            (Some(_), false) => Mode::Friction,
        }
    }
}

/// Every (node, obstacle) pair, in obstacle order, each node once per obstacle.
pub(super) fn build_pairs(obstacles: &[Obstacle], dofs: &DofMap, node_count: usize) -> Vec<Pair> {
    let mut pairs = Vec::new();
    let mut seen = vec![usize::MAX; node_count];
    for (o, ob) in obstacles.iter().enumerate() {
        let n = ob.normal.normalize();
        let all: Vec<usize>;
        let nodes = match &ob.nodes {
            Some(list) => list.as_slice(),
            None => {
                all = (0..node_count).collect();
                &all
            }
        };
        for &node in nodes {
            if seen[node] == o {
                continue;
            }
            seen[node] = o;
            let law = ob.law_of(node);
            pairs.push(Pair {
                obstacle: o,
                node,
                normal: n,
                basis: law.basis(&n),
                mu: law.coefficients(),
                free: [0, 1, 2].map(|c| dofs.free_index(3 * node + c)),
            });
        }
    }
    pairs
}

/// Moves every penetrating node onto its obstacle along the free components of the
/// normal (two sweeps, for nodes on two obstacles). Returns the largest penetration left
/// (a node with its normal components prescribed cannot be moved), m.
pub(super) fn project(pairs: &[Pair], obstacles: &[Obstacle], x: &mut [f64], lambda: f64) -> f64 {
    for _ in 0..2 {
        for p in pairs {
            let g = p.gap(obstacles, x, lambda);
            if g >= 0.0 {
                continue;
            }
            let mut nf = Vector3::zeros();
            for c in 0..3 {
                if p.free[c].is_some() {
                    nf[c] = p.normal[c];
                }
            }
            let nn = nf.dot(&p.normal);
            if nn > 1e-12 {
                for c in 0..3 {
                    x[3 * p.node + c] += -g / nn * nf[c];
                }
            }
        }
    }
    penetration(pairs, obstacles, x, lambda)
}

/// Largest penetration `max(0, max_j -g_j)`, m.
pub(super) fn penetration(pairs: &[Pair], obstacles: &[Obstacle], x: &[f64], lambda: f64) -> f64 {
    pairs.iter().map(|p| -p.gap(obstacles, x, lambda)).fold(0.0, f64::max)
}

/// The state of one contact at the equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ContactStatus {
    /// Farther than `contact_distance L` from the obstacle.
    Separated,
    /// In contact and slipped at most `contact_distance L` over the solve.
    Sticking,
    /// In contact and slipped more than that.
    Sliding,
}
