//! The `[load]` keys of the rigid loading tray: `tray = "rigid"` puts the payload on a rigid
//! tray resting on the `tray` nodes by unilateral contact, frictionless or with Coulomb
//! friction `tray_friction`
//! ([`crate::contact::RigidTray`]) instead of point loads on them (`tray = "nodes"`, the
//! default, [`super::loading`]).
//!
//! The tray's reference point is the mean ground-plane position of the `tray` nodes at the
//! start of every solve (the tray is carried along with the robot from one half cycle to the
//! next; within a half it slides freely, or with `tray_friction > 0` its in-plane motion
//! follows from the friction forces); the payload sits at `load.centre` from it, as
//! the nodal kernel's centre; the tray's own weight `tray_mass g` acts at the reference point.

use super::loading::{validate_tray, LoadSpec, TrayKind};
use super::RobotError;
use crate::contact::RigidTray;
use crate::model::STANDARD_GRAVITY;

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
    t.friction = spec.tray_friction.unwrap_or(0.0);
    Ok(Some(t))
}
