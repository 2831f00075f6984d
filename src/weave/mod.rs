//! Generators of woven robots: the woven corner (and, built from the same faces, the robots
//! made of corner units) as bar & hinge models.
//!
//! A generator turns a serde spec (ribbon, counts, refinement, [`Calibration`]) into a
//! [`Weave`]: a [`Model`](crate::model::Model) in the trivial shape with hinge rest angles pi
//! and stress-free bars, its [`Face`]s and named node sets. Faces are rectangular woven patches
//! on a cubic lattice ([`GridBuilder`]), so neighbouring faces share nodes exactly; stiffnesses
//! come from the ribbon through the documented formulas of [`calibration`], which
//! [`CalibrationSummary`] reports. [`build_strip`] makes the one-ribbon specimen on which the
//! calibration is tested.

pub mod calibration;
mod corner;
mod cube;
mod error;
mod face;
mod grid;
mod legged;
mod placement;
mod rescale;
mod ribbon;
mod shared;
pub mod size;
mod strip;
mod summary;
mod woven;

pub use calibration::{
    BendingModulus, BendingScale, Calibration, ShearBasis, DEFAULT_WEAVE_SHEAR_FACTOR,
    MIN_WEAVE_SHEAR_FACTOR,
};
pub use corner::{build_corner, CornerSpec, PAPER_CORNER_MASS};
pub use cube::{build_cube, CubeSpec};
pub use error::WeaveError;
pub use face::{
    Axis, Diagonals, Face, FaceEdge, FaceSpec, SideHinges, SquareStiffness,
    MAX_SUB_SQUARES_PER_FACE,
};
pub use grid::{Grid, GridBuilder};
pub use legged::{
    build_crawler, build_dog, build_legged, build_walker, EndLegs, LegLayout, LeggedSpec, Tray,
};
pub use placement::Placement;
pub use ribbon::RibbonSpec;
pub use shared::{
    actuation_kit_mass, grid_corner_nodes, interior_nodes, lump_ribbon_ends, spread_mass, WeaveSpec,
};
pub use strip::{build_strip, StripSpec};
pub use summary::CalibrationSummary;
pub use woven::{ElementCounts, Weave};

#[cfg(test)]
mod tests;
