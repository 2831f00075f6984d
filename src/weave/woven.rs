//! The output of every generator: a model, its faces and its named node sets.

use super::error::WeaveError;
use super::face::Face;
use super::grid::Grid;
use super::placement::Placement;
use super::summary::CalibrationSummary;
use crate::model::{node_position, BarKind, HingeKind, Model};
use serde::Serialize;
use std::collections::BTreeMap;

/// Element counts of a generated weave, by kind (what the count formulas of the tests and
/// the report's robot line speak of).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ElementCounts {
    /// Nodes.
    pub nodes: usize,
    /// Bars along the ribbons ([`BarKind::Ribbon`]).
    pub ribbon_bars: usize,
    /// Shear (diagonal) bars ([`BarKind::Shear`]).
    pub shear_bars: usize,
    /// Bending hinges across the ribbons ([`HingeKind::Bending`]).
    pub bending_hinges: usize,
    /// Twisting hinges across the diagonals ([`HingeKind::Twisting`]).
    pub twisting_hinges: usize,
    /// Triangles of the surface mesh.
    pub triangles: usize,
}

/// A generated woven structure.
///
/// `model` is the trivial shape (for the corner: the sharp trirectangular corner) with every
/// hinge rest angle pi (flat ribbons, as the paper assigns) and every bar stress-free at its
/// trivial length; the rest shape follows from a nonlinear solve that ramps the rest angles
/// from [`Weave::trivial_angles`] to pi.
#[derive(Debug, Clone)]
pub struct Weave {
    /// Nodes, bars, hinges and lumped masses.
    pub model: Model,
    /// Named node sets (sorted node indices).
    pub sets: BTreeMap<String, Vec<usize>>,
    /// The faces with their node maps (surface coordinates of every node).
    pub faces: Vec<Face>,
    /// Triangles of the mesh, counter-clockwise about their face normal.
    pub triangles: Vec<[usize; 3]>,
    /// Face index of every triangle.
    pub triangle_faces: Vec<usize>,
    /// The stiffness values in use.
    pub calibration: CalibrationSummary,
    /// The part of each node's lumped mass that is not the ribbons' (the actuation kit), kg:
    /// the rest scales with the ribbon thickness.
    pub fixed_masses: Vec<f64>,
}

impl Weave {
    /// Element counts by kind.
    pub fn element_counts(&self) -> ElementCounts {
        let bars = |k| self.model.bars.iter().filter(|b| b.kind == k).count();
        let hinges = |k| self.model.hinges.iter().filter(|h| h.kind == k).count();
        ElementCounts {
            nodes: self.model.node_count(),
            ribbon_bars: bars(BarKind::Ribbon),
            shear_bars: bars(BarKind::Shear),
            bending_hinges: hinges(HingeKind::Bending),
            twisting_hinges: hinges(HingeKind::Twisting),
            triangles: self.triangles.len(),
        }
    }

    pub(crate) fn from_grid(grid: Grid, calibration: CalibrationSummary) -> Self {
        Self {
            model: grid.model,
            sets: BTreeMap::new(),
            faces: grid.faces,
            triangles: grid.triangles,
            triangle_faces: grid.triangle_faces,
            calibration,
            fixed_masses: grid.fixed_masses,
        }
    }

    /// Adds a node set (indices sorted and deduplicated).
    pub fn insert_set(&mut self, name: &str, mut nodes: Vec<usize>) {
        nodes.sort_unstable();
        nodes.dedup();
        self.sets.insert(name.to_string(), nodes);
    }

    /// A node set by name.
    pub fn set(&self, name: &str) -> Result<&[usize], WeaveError> {
        self.sets.get(name).map(Vec::as_slice).ok_or_else(|| WeaveError::UnknownSet {
            name: name.to_string(),
            available: self.sets.keys().cloned().collect::<Vec<_>>().join(", "),
        })
    }

    /// The single node of a one-node set (the first one otherwise).
    pub fn node(&self, set: &str) -> Result<usize, WeaveError> {
        let nodes = self.set(set)?;
        nodes.first().copied().ok_or_else(|| WeaveError::UnknownSet {
            name: format!("{set} (empty)"),
            available: self.sets.keys().cloned().collect::<Vec<_>>().join(", "),
        })
    }

    /// A face by name.
    pub fn face(&self, name: &str) -> Option<&Face> {
        self.faces.iter().find(|f| f.name == name)
    }

    /// Hinge angles in the reference (trivial) configuration, rad: the start of the rest-angle
    /// ramp to pi.
    pub fn trivial_angles(&self) -> Result<Vec<f64>, WeaveError> {
        let x = self.model.reference_positions();
        self.model
            .hinges
            .iter()
            .enumerate()
            .map(|(e, h)| h.angle(&x).map_err(|err| WeaveError::Element(err.at(e))))
            .collect()
    }

    /// The rigid transform that stands the structure on its feet in configuration `x`
    /// (flattened positions): sets `foot_front`, `foot_back_left`, `foot_back_right` on
    /// `z = 0`, `apex` up, front foot toward `+x`, back feet symmetric about the x-z plane
    /// when the structure is (see [`Placement::from_feet`]).
    pub fn placement(&self, x: &[f64]) -> Result<Placement, WeaveError> {
        if x.len() != self.model.dof_count() {
            return Err(WeaveError::WrongLength {
                found: x.len(),
                expected: self.model.dof_count(),
            });
        }
        let at = |set: &str| self.node(set).map(|n| node_position(x, n));
        Placement::from_feet(
            at("foot_front")?,
            at("foot_back_left")?,
            at("foot_back_right")?,
            at("apex")?,
        )
    }
}
