//! Active bar: an SMA coil spring between two attachment points whose stress-free length
//! switches with temperature (Tu & Filipov, "Mechanics Modeling").
//!
//! Cold (martensite): stress-free at its installed length, so it carries no force.
//! Hot (austenite): stress-free at the spring's free length with rate `K = G d^4/(8 n D^3)`,
//! so it pulls the attachment points together.
//! This is the one interface the solver sees of an actuator: a rate and a stress-free length.
//! A richer SMA law (martensite fraction) replaces `rate`/`rest_length` here.
//!
//! Each end is an [`Attachment`]: a node, or a point interpolated from the nodes of the
//! sub-square that contains it. The kernel ([`ActiveBar::derivatives`]) works on the two end
//! points (6 coordinates); [`ActiveBar::gather`] and [`ActiveBar::spread`] are the
//! interpolation `W` and its transpose, so the element's gradient is `W^T g` and its
//! Hessian `W^T H W` on its nodes [`ActiveBar::nodes`] (4 per point end, more for a pad).

use super::{axial_spring, Attachment, CoilSpring, Derivatives, ElementError};
use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};

/// Thermal state of an SMA actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorState {
    /// Unheated: no force at the installed length.
    #[default]
    Cold,
    /// Heated: contracts toward the free length.
    Hot,
}

/// An SMA actuator modelled as a bar with a switching stress-free length.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveBar {
    /// The two ends.
    pub ends: [Attachment; 2],
    /// The coil spring.
    pub spring: CoilSpring,
    /// Length at installation (distance between the holes in the mesh), m.
    pub installed_length: f64,
    /// Current stress-free length, m (installed when cold, free length when hot).
    pub rest_length: f64,
    /// Thermal state.
    pub state: ActuatorState,
}

impl ActiveBar {
    /// A cold actuator between nodes `[i, j]`, installed at `installed_length`.
    pub fn new(nodes: [usize; 2], spring: CoilSpring, installed_length: f64) -> Self {
        Self::attached(nodes.map(Attachment::node), spring, installed_length)
    }

    /// A cold actuator between two attachment points, installed at `installed_length`.
    pub fn attached(ends: [Attachment; 2], spring: CoilSpring, installed_length: f64) -> Self {
        Self {
            ends,
            spring,
            installed_length,
            rest_length: installed_length,
            state: ActuatorState::Cold,
        }
    }

    /// Stress-free length in `state`, m.
    pub fn rest_length_when(&self, state: ActuatorState) -> f64 {
        match state {
            ActuatorState::Cold => self.installed_length,
            ActuatorState::Hot => self.spring.free_length,
        }
    }

    /// Switches the state and the stress-free length with it.
    pub fn set_state(&mut self, state: ActuatorState) {
        self.state = state;
        self.rest_length = self.rest_length_when(state);
    }

    /// Spring rate, N/m.
    pub fn rate(&self) -> f64 {
        self.spring.rate()
    }

    /// Number of the element's node slots: those of the first end, then those of the second.
    #[inline]
    pub fn node_count(&self) -> usize {
        self.ends[0].len() + self.ends[1].len()
    }

    /// End (0 or 1) and slot within that end of element slot `k`.
    #[inline]
    pub fn slot(&self, k: usize) -> (usize, usize) {
        let first = self.ends[0].len();
        if k < first {
            (0, k)
        } else {
            (1, k - first)
        }
    }

    /// The element's nodes, slot by slot (allocates: for sparsity patterns and tests).
    pub fn nodes(&self) -> Vec<usize> {
        self.ends[0].nodes().iter().chain(self.ends[1].nodes()).copied().collect()
    }

    /// Node of element slot `k`.
    #[inline]
    pub fn node(&self, k: usize) -> usize {
        let (e, i) = self.slot(k);
        self.ends[e].nodes()[i]
    }

    /// Interpolation weight of element slot `k`.
    #[inline]
    pub fn weight(&self, k: usize) -> f64 {
        let (e, i) = self.slot(k);
        self.ends[e].weights()[i]
    }

    /// The node of largest weight of each end (how messages name the bar).
    pub fn main_nodes(&self) -> [usize; 2] {
        self.ends.map(|e| e.main_node())
    }

    /// Positions of the two ends in configuration `x`.
    #[inline]
    pub fn end_positions(&self, x: &[f64]) -> [Vector3<f64>; 2] {
        [self.ends[0].position(x), self.ends[1].position(x)]
    }

    /// The motion of the two ends, `W v` (6 entries), for a nodal vector `v`.
    #[inline]
    pub fn gather(&self, v: &[f64]) -> SVector<f64, 6> {
        let [a, b] = self.end_positions(v);
        SVector::<f64, 6>::from_iterator(a.iter().chain(b.iter()).copied())
    }

    /// Adds `W^T g` (the end forces `g`, 6 entries, spread on the nodes) to `out`.
    #[inline]
    pub fn spread(&self, g: &SVector<f64, 6>, out: &mut [f64]) {
        self.ends[0].spread(&g.fixed_rows::<3>(0).into_owned(), out);
        self.ends[1].spread(&g.fixed_rows::<3>(3).into_owned(), out);
    }

    /// Current length, m.
    pub fn length(&self, x: &[f64]) -> f64 {
        let [a, b] = self.end_positions(x);
        (b - a).norm()
    }

    /// Pull (tension), N.
    pub fn tension(&self, x: &[f64]) -> f64 {
        self.rate() * (self.length(x) - self.rest_length)
    }

    /// Energy, gradient and (optionally) Hessian with respect to the 6 coordinates of the
    /// two end points (not the nodes: see [`ActiveBar::spread`]).
    pub fn derivatives(
        &self,
        x: &[f64],
        with_hessian: bool,
    ) -> Result<Derivatives<6>, ElementError> {
        let [a, b] = self.end_positions(x);
        axial_spring(a, b, self.rate(), self.rest_length, with_hessian).ok_or(
            ElementError::CollapsedBar {
                kind: "active bar",
                index: None,
                nodes: self.main_nodes(),
            },
        )
    }
}

#[cfg(test)]
#[path = "active_bar_tests.rs"]
mod tests;
