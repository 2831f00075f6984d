//! The `[load]` keys of the rigid loading tray: `tray = "rigid"` puts the payload on a rigid
//! tray resting on the `tray` nodes by unilateral, frictionless contact
//! ([`crate::contact::RigidTray`]) instead of point loads on them (`tray = "nodes"`, the
//! default, [`super::loading`]).
//!
//! The tray's reference point is the mean ground-plane position of the `tray` nodes at the
//! start of every solve (the tray is carried along with the robot from one half cycle to the
//! next; within a half it is frictionless); the payload sits at `load.centre` from it, as
//! the nodal kernel's centre; the tray's own weight `tray_mass g` acts at the reference point.

use super::loading::LoadSpec;
use super::RobotError;
use crate::contact::RigidTray;
use crate::model::STANDARD_GRAVITY;
use serde::{Deserialize, Serialize};

/// How the payload reaches the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrayKind {
    /// Point loads on the `tray` nodes, spread by the moment-matching kernel (default).
    #[default]
    Nodes,
    /// A rigid tray on the `tray` nodes by unilateral contact (height and two tilts).
    Rigid,
}

/// Largest tray mass accepted, kg.
pub const MAX_TRAY_MASS: f64 = 1e3;

/// Checks the tray keys: `tray_mass` and `tray_tilts` only with `tray = "rigid"`, the mass
/// finite, `>= 0` and at most [`MAX_TRAY_MASS`].
pub fn validate_tray(spec: &LoadSpec) -> Result<(), RobotError> {
    let invalid =
        |key: &str, reason: &str| RobotError::Invalid { key: key.into(), reason: reason.into() };
    if spec.tray == TrayKind::Nodes {
        for (key, given) in [
            ("load.tray_mass", spec.tray_mass.is_some()),
            ("load.tray_tilts", spec.tray_tilts.is_some()),
        ] {
            if given {
                return Err(invalid(
                    key,
                    "only a rigid tray has this key: set load.tray = \"rigid\" or remove it",
                ));
            }
        }
    }
    if let Some(m) = spec.tray_mass {
        crate::check::Range::closed(0.0, MAX_TRAY_MASS)
            .check("load.tray_mass", m)
            .map_err(RobotError::OutOfRange)?;
    }
    Ok(())
}

/// The rigid tray of `spec` on the nodes `tray` carrying `payload` N (`None` for
/// `tray = "nodes"`); its loads are constant over a solve (`start_fraction = 1`).
pub fn rigid_tray(
    tray: &[usize],
    spec: &LoadSpec,
    payload: f64,
) -> Result<Option<RigidTray>, RobotError> {
    validate_tray(spec)?;
    if spec.tray == TrayKind::Nodes {
        return Ok(None);
    }
    let weight = spec.tray_mass.unwrap_or(0.0) * STANDARD_GRAVITY;
    let mut t = RigidTray::new(tray.to_vec(), weight, payload, spec.centre);
    t.tilts = spec.tray_tilts.unwrap_or(true);
    Ok(Some(t))
}
