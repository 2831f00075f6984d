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
/// `tray = "nodes"`, and for a massless tray without payload, which carries nothing); its
/// loads are constant over a solve (`start_fraction = 1`).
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
    if weight + payload == 0.0 {
        // a massless tray with no payload presses on nothing: not modelled
        return Ok(None);
    }
    let mut t = RigidTray::new(tray.to_vec(), weight, payload, spec.centre);
    t.tilts = spec.tray_tilts.unwrap_or(true);
    t.friction = spec.tray_friction.unwrap_or(0.0);
    Ok(Some(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_massless_tray_without_payload_is_not_modelled() {
        let spec = LoadSpec { tray: TrayKind::Rigid, ..LoadSpec::default() };
        assert!(rigid_tray(&[0, 1], &spec, 0.0).unwrap().is_none());
        let carried = rigid_tray(&[0, 1], &spec, 2.5).unwrap().expect("a tray with payload");
        assert_eq!((carried.payload, carried.weight), (2.5, 0.0));
        let heavy = LoadSpec { tray_mass: Some(0.01), ..spec };
        let t = rigid_tray(&[0, 1], &heavy, 0.0).unwrap().expect("a tray with mass");
        assert!((t.weight - 0.01 * STANDARD_GRAVITY).abs() < 1e-15);
    }
}
