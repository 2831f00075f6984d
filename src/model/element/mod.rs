//! Element kernels: each element knows its energy, gradient and Hessian in the current
//! configuration. Kernels work on flattened positions `x = [x0, y0, z0, x1, ...]`.

mod active_bar;
mod attachment;
mod bar;
mod coil_spring;
mod hinge;

pub use active_bar::{ActiveBar, ActuatorState};
pub use attachment::{
    bilinear_weight_derivatives, bilinear_weights, Attachment, EndWeights, ATTACHMENT_CAPACITY,
};
pub use bar::{axial_spring, Bar, BarKind};
pub use coil_spring::{CoilSpring, SpringError, MIN_SPRING_INDEX};
pub use hinge::{fold_angle, fold_angle_derivatives, FoldAngle, Hinge, HingeKind, HingeLaw};

use nalgebra::{SMatrix, SVector};
use thiserror::Error;

/// Energy, gradient and (when asked) Hessian of an element with `D` coordinates.
pub type Derivatives<const D: usize> = (f64, SVector<f64, D>, Option<SMatrix<f64, D, D>>);

/// A configuration in which an element's kinematics are undefined.
///
/// An element kernel does not know its place in the model: it reports `index: None`, and the
/// caller that does names the element with [`ElementError::at`] ("hinge 4 (nodes ...)").
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ElementError {
    /// A bar (or active bar) whose end nodes coincide.
    #[error("{kind}{} (nodes {nodes:?}) has zero length", numbered(.index))]
    CollapsedBar {
        /// "bar" or "active bar".
        kind: &'static str,
        /// Element index in its list, when the caller has named it.
        index: Option<usize>,
        /// End nodes.
        nodes: [usize; 2],
    },
    /// A hinge whose axis has zero length or whose wing lies on the axis line.
    #[error("hinge{} (nodes {nodes:?}) is collapsed: {what}", numbered(.index))]
    CollapsedHinge {
        /// Element index in the hinge list, when the caller has named it.
        index: Option<usize>,
        /// Nodes `[i, j, k, l]` (axis `j`-`k`).
        nodes: [usize; 4],
        /// Which part collapsed.
        what: &'static str,
    },
}

/// `" 4"` for `Some(4)`, nothing for `None`.
fn numbered(index: &Option<usize>) -> String {
    index.map_or_else(String::new, |i| format!(" {i}"))
}

impl ElementError {
    /// The same error attributed to element `index`.
    pub fn at(mut self, i: usize) -> Self {
        match &mut self {
            ElementError::CollapsedBar { index, .. }
            | ElementError::CollapsedHinge { index, .. } => *index = Some(i),
        }
        self
    }
}
