//! Active bar: an SMA coil spring between two attachment nodes whose stress-free length
//! switches with temperature (Tu & Filipov, "Mechanics Modeling").
//!
//! Cold (martensite): stress-free at its installed length, so it carries no force.
//! Hot (austenite): stress-free at the spring's free length with rate `K = G d^4/(8 n D^3)`,
//! so it pulls the attachment points together.
//! This is the one interface the solver sees of an actuator: a rate and a stress-free length.
//! A richer SMA law (martensite fraction) replaces `rate`/`rest_length` here.

use super::{axial_spring, CoilSpring, Derivatives, ElementError};
use crate::model::node_position;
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
    /// Attachment nodes `[i, j]`.
    pub nodes: [usize; 2],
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
    /// A cold actuator installed at `installed_length`.
    pub fn new(nodes: [usize; 2], spring: CoilSpring, installed_length: f64) -> Self {
        Self {
            nodes,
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

    /// Current length, m.
    pub fn length(&self, x: &[f64]) -> f64 {
        (node_position(x, self.nodes[1]) - node_position(x, self.nodes[0])).norm()
    }

    /// Pull (tension), N.
    pub fn tension(&self, x: &[f64]) -> f64 {
        self.rate() * (self.length(x) - self.rest_length)
    }

    /// Energy, gradient and (optionally) Hessian with respect to the 6 end coordinates.
    pub fn derivatives(
        &self,
        x: &[f64],
        with_hessian: bool,
    ) -> Result<Derivatives<6>, ElementError> {
        let [i, j] = self.nodes;
        axial_spring(
            node_position(x, i),
            node_position(x, j),
            self.rate(),
            self.rest_length,
            with_hessian,
        )
        .ok_or(ElementError::CollapsedBar {
            kind: "active bar",
            index: None,
            nodes: self.nodes,
        })
    }
}

#[cfg(test)]
#[path = "active_bar_tests.rs"]
mod tests;
