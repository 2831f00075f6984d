//! Loads of a walking robot: self-weight of the lumped masses and a payload on the tray.
//!
//! Payload `P = p m g` (`p` = multiple of self-weight, `m` = total mass), spread equally over
//! the `tray` node set and pointing down (-z), like a weight on the loading tray.

use super::RobotError;
use crate::model::{Model, STANDARD_GRAVITY};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Load case of a problem file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoadSpec {
    /// Payload as a multiple of the robot's self-weight (paper: 0 to 70).
    pub payload: f64,
    /// Include self-weight (default true).
    pub gravity: bool,
}

impl Default for LoadSpec {
    fn default() -> Self {
        Self { payload: 20.0, gravity: true }
    }
}

/// What was applied.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LoadSummary {
    /// Total mass, kg.
    pub mass: f64,
    /// Self-weight `m g`, N.
    pub self_weight: f64,
    /// Payload multiple.
    pub payload_multiple: f64,
    /// Payload, N.
    pub payload: f64,
}

/// Accepted payloads, multiples of the self-weight (the paper crushes the corner at 1300).
pub const PAYLOAD_RANGE: crate::check::Range = crate::check::Range::closed(0.0, 1e6);

/// Replaces the forces of `model` by self-weight (if asked) and the payload on `tray`.
pub fn apply_loads(
    model: &mut Model,
    tray: &[usize],
    spec: &LoadSpec,
) -> Result<LoadSummary, RobotError> {
    PAYLOAD_RANGE.check("load.payload", spec.payload).map_err(RobotError::OutOfRange)?;
    if tray.is_empty() {
        return Err(RobotError::Invalid {
            key: "load.payload".into(),
            reason: "the robot has no tray nodes".into(),
        });
    }
    model.clear_forces();
    let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
    if spec.gravity {
        model.add_gravity(g);
    }
    let mass = model.total_mass();
    let weight = mass * STANDARD_GRAVITY;
    let payload = spec.payload * weight;
    for &t in tray {
        model.add_force(t, Vector3::new(0.0, 0.0, -payload / tray.len() as f64));
    }
    Ok(LoadSummary { mass, self_weight: weight, payload_multiple: spec.payload, payload })
}
