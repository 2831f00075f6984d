//! Checks that a model is well formed before any analysis touches it.

use super::element::Attachment;
use super::Model;
use thiserror::Error;

/// A model that cannot be analysed, with the offending element or node.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// A coordinate is NaN or infinite.
    #[error("node {node}: coordinate {axis} is not finite ({})", crate::check::short(*.value))]
    NonFiniteCoordinate {
        /// Node index.
        node: usize,
        /// "x", "y" or "z".
        axis: &'static str,
        /// The value.
        value: f64,
    },
    /// Two nodes at the same place.
    #[error("nodes {first} and {second} coincide (distance {distance:e} m)")]
    DuplicateNode {
        /// Lower node index.
        first: usize,
        /// Higher node index.
        second: usize,
        /// Their distance, m.
        distance: f64,
    },
    /// An element refers to a node that does not exist.
    #[error("{kind} {index}: node index {node} is out of range (the model has {count} nodes)")]
    NodeOutOfRange {
        /// Element family.
        kind: &'static str,
        /// Element index.
        index: usize,
        /// The bad node index.
        node: usize,
        /// Number of nodes.
        count: usize,
    },
    /// An element lists the same node twice.
    #[error("{kind} {index}: node {node} appears more than once in {nodes:?}")]
    RepeatedNode {
        /// Element family.
        kind: &'static str,
        /// Element index.
        index: usize,
        /// The repeated node.
        node: usize,
        /// The element's nodes.
        nodes: Vec<usize>,
    },
    /// A stiffness, length or angle that is NaN, infinite, negative or zero where it must not be.
    #[error("{kind} {index}: {field} = {} is invalid ({reason})", crate::check::short(*.value))]
    InvalidValue {
        /// Element family.
        kind: &'static str,
        /// Element index.
        index: usize,
        /// Field name.
        field: &'static str,
        /// The value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A bar whose end nodes coincide in the reference configuration.
    #[error("{kind} {index} (nodes {nodes:?}) has zero length in the reference configuration")]
    ZeroLengthBar {
        /// Element family.
        kind: &'static str,
        /// Element index.
        index: usize,
        /// End nodes.
        nodes: [usize; 2],
    },
    /// A hinge whose wing lies on its axis in the reference configuration.
    #[error("hinge {index}: {source}")]
    DegenerateHinge {
        /// Hinge index.
        index: usize,
        /// The kinematic failure.
        source: super::element::ElementError,
    },
    /// A model without nodes, or without any element.
    #[error("the model is empty: it has no {0}")]
    Empty(&'static str),
    /// An SMA coil spring that is not physical.
    #[error("active bar {index}: spring {error}")]
    InvalidSpring {
        /// Active bar index.
        index: usize,
        /// The field and why.
        error: super::element::SpringError,
    },
    /// The load or mass vector has the wrong length.
    #[error("{what} has length {found}, expected {expected}")]
    WrongLength {
        /// "forces" or "masses".
        what: &'static str,
        /// Its length.
        found: usize,
        /// What it must be.
        expected: usize,
    },
}

/// `Ok` for a finite, non-negative value.
fn non_negative(
    kind: &'static str,
    index: usize,
    field: &'static str,
    value: f64,
) -> Result<(), ModelError> {
    let reason = match value {
        v if !v.is_finite() => "not a finite number",
        v if v < 0.0 => "must not be negative",
        _ => return Ok(()),
    };
    Err(ModelError::InvalidValue { kind, index, field, value, reason })
}

/// An active bar's end: nodes in range, distinct where weighted, finite non-negative
/// weights that sum to 1.
fn check_attachment(index: usize, end: &Attachment, count: usize) -> Result<(), ModelError> {
    let used: Vec<usize> = (end.nodes().iter().zip(end.weights()))
        .filter(|(_, &w)| w != 0.0)
        .map(|(&n, _)| n)
        .collect();
    check_nodes("active bar", index, &used, count)?;
    let sum: f64 = end.weights().iter().sum();
    let bad = end.weights().iter().find(|w| !(w.is_finite() && **w >= 0.0)).copied();
    if let Some(value) = bad.or(((sum - 1.0).abs() > 1e-12).then_some(sum)) {
        return Err(ModelError::InvalidValue {
            kind: "active bar",
            index,
            field: "attachment weights",
            value,
            reason: "must be non-negative and sum to 1",
        });
    }
    Ok(())
}

fn check_nodes(
    kind: &'static str,
    index: usize,
    nodes: &[usize],
    count: usize,
) -> Result<(), ModelError> {
    for (a, &n) in nodes.iter().enumerate() {
        if n >= count {
            return Err(ModelError::NodeOutOfRange { kind, index, node: n, count });
        }
        if nodes[..a].contains(&n) {
            return Err(ModelError::RepeatedNode { kind, index, node: n, nodes: nodes.to_vec() });
        }
    }
    Ok(())
}

/// Relative distance below which two nodes count as duplicates (times the model size).
pub const DUPLICATE_TOLERANCE: f64 = 1e-9;

impl Model {
    /// Validates topology, parameters and reference geometry.
    pub fn validate(&self) -> Result<(), ModelError> {
        let count = self.nodes.len();
        if count == 0 {
            return Err(ModelError::Empty("nodes"));
        }
        if self.bars.is_empty() && self.hinges.is_empty() && self.actuators.is_empty() {
            return Err(ModelError::Empty("elements (bars, hinges or active bars)"));
        }
        let axes = ["x", "y", "z"];
        for (node, p) in self.nodes.iter().enumerate() {
            for (a, axis) in axes.iter().enumerate() {
                if !p[a].is_finite() {
                    return Err(ModelError::NonFiniteCoordinate { node, axis, value: p[a] });
                }
            }
        }
        self.check_duplicates()?;
        let x = self.reference_positions();
        for (i, b) in self.bars.iter().enumerate() {
            check_nodes("bar", i, &b.nodes, count)?;
            non_negative("bar", i, "stiffness", b.stiffness)?;
            non_negative("bar", i, "rest_length", b.rest_length)?;
            if b.length(&x) <= 0.0 {
                return Err(ModelError::ZeroLengthBar { kind: "bar", index: i, nodes: b.nodes });
            }
        }
        for (i, a) in self.actuators.iter().enumerate() {
            for end in &a.ends {
                check_attachment(i, end, count)?;
            }
            a.spring
                .check_installed(a.installed_length)
                .map_err(|error| ModelError::InvalidSpring { index: i, error })?;
            if a.length(&x) <= 0.0 {
                return Err(ModelError::ZeroLengthBar {
                    kind: "active bar",
                    index: i,
                    nodes: a.main_nodes(),
                });
            }
        }
        for (i, h) in self.hinges.iter().enumerate() {
            check_nodes("hinge", i, &h.nodes, count)?;
            non_negative("hinge", i, "stiffness", h.stiffness)?;
            if !(0.0..std::f64::consts::TAU).contains(&h.rest_angle) {
                return Err(ModelError::InvalidValue {
                    kind: "hinge",
                    index: i,
                    field: "rest_angle",
                    value: h.rest_angle,
                    reason: "must be in [0, 2 pi) rad; flat is pi",
                });
            }
            h.angle(&x).map_err(|e| ModelError::DegenerateHinge { index: i, source: e.at(i) })?;
        }
        if self.forces.len() != 3 * count {
            return Err(ModelError::WrongLength {
                what: "forces",
                found: self.forces.len(),
                expected: 3 * count,
            });
        }
        if !self.masses.is_empty() && self.masses.len() != count {
            return Err(ModelError::WrongLength {
                what: "masses",
                found: self.masses.len(),
                expected: count,
            });
        }
        for (i, f) in self.forces.iter().enumerate() {
            if !f.is_finite() {
                return Err(ModelError::InvalidValue {
                    kind: "load",
                    index: i / 3,
                    field: ["fx", "fy", "fz"][i % 3],
                    value: *f,
                    reason: "not a finite number",
                });
            }
        }
        for (i, &m) in self.masses.iter().enumerate() {
            non_negative("node", i, "mass", m)?;
        }
        Ok(())
    }

    /// Finds coincident nodes by sorting along x (O(n log n) for spread-out meshes).
    fn check_duplicates(&self) -> Result<(), ModelError> {
        let size = self
            .nodes
            .iter()
            .flat_map(|p| p.iter().map(|c| c.abs()))
            .fold(0.0_f64, f64::max)
            .max(f64::MIN_POSITIVE);
        let tol = DUPLICATE_TOLERANCE * size;
        let mut order: Vec<usize> = (0..self.nodes.len()).collect();
        order.sort_by(|&a, &b| self.nodes[a].x.total_cmp(&self.nodes[b].x));
        for (s, &a) in order.iter().enumerate() {
            for &b in &order[s + 1..] {
                if self.nodes[b].x - self.nodes[a].x > tol {
                    break;
                }
                let distance = (self.nodes[b] - self.nodes[a]).norm();
                if distance <= tol {
                    return Err(ModelError::DuplicateNode {
                        first: a.min(b),
                        second: a.max(b),
                        distance,
                    });
                }
            }
        }
        Ok(())
    }
}
