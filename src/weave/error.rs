//! The one error type of the weave generators.
//!
//! Every message names the offending parameter (with its path in a problem file, e.g.
//! `ribbon.width`) and says why it is rejected, so that a user can fix the input without
//! reading the code.

use super::face::Axis;
use crate::model::element::ElementError;
use thiserror::Error;

/// Why a weave could not be generated or used.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum WeaveError {
    /// A real-valued parameter that is NaN, infinite or out of its range.
    #[error("{name} = {} is invalid: {reason}", crate::check::short(*.value))]
    InvalidParameter {
        /// Parameter path, e.g. `ribbon.width`.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// Why it is rejected, e.g. "must be positive".
        reason: &'static str,
    },
    /// A count (ribbons, squares, refinement level) out of its range.
    #[error("{name} = {value} is invalid: {reason}")]
    InvalidCount {
        /// Parameter path, e.g. `ribbons_per_group`.
        name: &'static str,
        /// The rejected value.
        value: usize,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A weave shear factor below [`MIN_WEAVE_SHEAR_FACTOR`](super::MIN_WEAVE_SHEAR_FACTOR).
    #[error(
        "calibration.weave_shear_factor = {} is below the floor {floor}: with almost no \
         shear stiffness the grid squares shear into rhombi and the corner flattens",
        crate::check::short(*.value)
    )]
    ShearFactorBelowFloor {
        /// The rejected factor.
        value: f64,
        /// The smallest accepted factor.
        floor: f64,
    },
    /// A ribbon too short to cover the faces it is woven into.
    #[error(
        "ribbon.length = {} m is too short: each ribbon covers two faces, {} m in all",
        crate::check::short(*.length), crate::check::short(*.needed)
    )]
    RibbonTooShort {
        /// The ribbon length, m.
        length: f64,
        /// The length the faces need, m.
        needed: f64,
    },
    /// A face whose in-plane axes are not perpendicular.
    #[error("face {face}: axes u = {u:?} and v = {v:?} must be perpendicular")]
    ParallelAxes {
        /// Face name.
        face: String,
        /// First in-plane axis.
        u: Axis,
        /// Second in-plane axis.
        v: Axis,
    },
    /// Two faces that cover the same sub-square.
    #[error("face {face} overlaps face {other} at the sub-square centred at {centre:?} m")]
    OverlappingFaces {
        /// The face being added.
        face: String,
        /// The face already there.
        other: String,
        /// Centre of the shared sub-square, m.
        centre: [f64; 3],
    },
    /// An edge shared by more than two triangles (three or more faces meeting at one edge).
    #[error("the edge between nodes {a} and {b} is shared by {count} triangles (at most 2)")]
    NonManifoldEdge {
        /// First node.
        a: usize,
        /// Second node.
        b: usize,
        /// Number of triangles on the edge.
        count: usize,
    },
    /// Two faces joined along an edge with opposite orientations (`u x v` on opposite sides).
    #[error(
        "faces {first} and {second} meet at the edge between nodes {a} and {b} with opposite \
         orientations: choose u and v so that u x v points to the same side of the surface"
    )]
    InconsistentOrientation {
        /// Face of the first triangle.
        first: String,
        /// Face of the second triangle.
        second: String,
        /// First node.
        a: usize,
        /// Second node.
        b: usize,
    },
    /// A node set that the weave does not define.
    #[error("unknown node set \"{name}\" (available: {available})")]
    UnknownSet {
        /// The requested name.
        name: String,
        /// The names that exist, comma separated.
        available: String,
    },
    /// The feet do not define a ground plane.
    #[error("cannot place the weave on the ground: {reason}")]
    Placement {
        /// What is wrong with the feet.
        reason: &'static str,
    },
    /// A configuration vector of the wrong length.
    #[error("configuration has length {found}, expected {expected} (3 per node)")]
    WrongLength {
        /// Its length.
        found: usize,
        /// 3 x nodes.
        expected: usize,
    },
    /// A model above the size limit ([`super::size::MAX_NODES`]), with its estimate.
    #[error(
        "refinement {refinement} of {} grid squares gives about {} nodes ({} DOF, about {} of \
         memory and {} per run): above the limit of {limit} nodes; lower the refinement or the \
         dimensions",
        crate::check::short(*.squares), human(.estimate.nodes), human(3.0 * .estimate.nodes),
        bytes(.estimate.bytes), duration(.estimate.seconds)
    )]
    TooLarge {
        /// Grid squares of the robot's surface.
        squares: f64,
        /// Refinement `m`.
        refinement: usize,
        /// The estimate.
        estimate: super::size::SizeEstimate,
        /// The node limit.
        limit: usize,
    },
    /// A degenerate element in a generated mesh (a bug if it ever happens).
    #[error("generated mesh is degenerate: {0}")]
    Element(#[from] ElementError),
}

/// `Ok` when `value` is finite and positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), WeaveError> {
    if !value.is_finite() {
        Err(WeaveError::InvalidParameter { name, value, reason: "must be a finite number" })
    } else if value <= 0.0 {
        Err(WeaveError::InvalidParameter { name, value, reason: "must be positive" })
    } else {
        Ok(())
    }
}

/// `Ok` when `value` is finite and not negative.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<(), WeaveError> {
    if !value.is_finite() {
        Err(WeaveError::InvalidParameter { name, value, reason: "must be a finite number" })
    } else if value < 0.0 {
        Err(WeaveError::InvalidParameter { name, value, reason: "must not be negative" })
    } else {
        Ok(())
    }
}

/// `Ok` when `value >= 1`.
pub(crate) fn at_least_one(name: &'static str, value: usize) -> Result<(), WeaveError> {
    if value == 0 {
        Err(WeaveError::InvalidCount { name, value, reason: "must be at least 1" })
    } else {
        Ok(())
    }
}

/// A large count in three significant digits (`4.69e4`, `1200`).
fn human(x: f64) -> String {
    if x < 1e4 {
        format!("{x:.0}")
    } else {
        format!("{x:.2e}")
    }
}

fn bytes(b: f64) -> String {
    match b {
        b if b < 1e9 => format!("{:.0} MB", b / 1e6),
        b if b < 1e12 => format!("{:.1} GB", b / 1e9),
        b => format!("{:.1e} GB", b / 1e9),
    }
}

fn duration(s: f64) -> String {
    match s {
        s if s < 120.0 => format!("{s:.0} s"),
        s if s < 7200.0 => format!("{:.0} min", s / 60.0),
        s if s < 3.0e6 => format!("{:.0} h", s / 3600.0),
        s => format!("{:.1e} h", s / 3600.0),
    }
}

/// `Ok` when `1 <= value <= MAX_SIDE` grid squares (a side of a face, a body or a leg).
pub(crate) fn side(name: &'static str, value: usize) -> Result<(), WeaveError> {
    if (1..=super::size::MAX_SIDE).contains(&value) {
        Ok(())
    } else {
        Err(WeaveError::InvalidCount {
            name,
            value,
            reason: "must be between 1 and 40 grid squares (size limits: docs/problem-format.md)",
        })
    }
}

/// `Ok` when `squares` grid squares at refinement `m` stay within
/// [`MAX_NODES`](super::size::MAX_NODES).
pub(crate) fn check_size(
    squares: f64,
    refinement: usize,
) -> Result<super::size::SizeEstimate, WeaveError> {
    use super::size::{estimate, MAX_NODES};
    let e = estimate(squares, refinement);
    if e.nodes <= MAX_NODES as f64 {
        Ok(e)
    } else {
        Err(WeaveError::TooLarge { squares, refinement, estimate: e, limit: MAX_NODES })
    }
}
