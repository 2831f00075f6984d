//! Problem descriptions as plain serde data: raw bar & hinge models (JSON) and problem files
//! (TOML). Specs are validated here and turned into a [`crate::model::Model`] plus supports;
//! nothing in `scene` iterates or solves.

pub mod error;
pub mod optimize;
pub mod problem;
pub mod raw;

pub use error::SceneError;
pub use problem::{Problem, RobotSpec, SolverSpec, SweepSpec, DEFAULT_PROBLEM};
pub use raw::{RawModel, RawScene};

#[cfg(test)]
mod tests;
