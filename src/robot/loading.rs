//! Loads of a walking robot: self-weight of the lumped masses and a payload on the tray.
//!
//! Payload `P = p m g` (`p` = multiple of self-weight, `m` = total mass), pointing down (-z)
//! on the `tray` node set, like a weight on the loading tray, spread by the **linear
//! moment-matching kernel**: with `q_i` the tray nodes' ground-plane positions in the rest
//! shape, `q` their mean, `S = (1/n) sum (q_i - q)(q_i - q)^T` and the load centre
//! `c = q + d` (`d` = [`LoadSpec::centre`]),
//!
//! ```text
//! w_i = (1 + (q_i - q)^T S^-1 d) / n,   sum_i w_i = 1,   sum_i w_i q_i = c
//! ```
//!
//! so the node loads sum exactly to the payload, their centre of pressure is exactly `c`,
//! they are linear (smooth) in `c`, and `d = 0` is the even spread. A centre that would make
//! a weight negative (a node pulled up) is rejected.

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
    /// Offset of the payload's centre from the tray nodes' centre in the ground plane
    /// (x, y), m (default 0: spread evenly; module notes). With `tray = "rigid"`: the
    /// payload's position on the tray from its reference point.
    pub centre: [f64; 2],
    /// `"nodes"` (default): point loads on the tray nodes; `"rigid"`: a rigid tray on them
    /// by unilateral contact ([`super::tray::rigid_tray`]).
    pub tray: TrayKind,
    /// Mass of the rigid tray itself, kg (default 0: the corner's tray mass is already
    /// lumped on its `tray` nodes by the generator). Only with `tray = "rigid"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tray_mass: Option<f64>,
    /// Whether the rigid tray may tilt (default true; false: a level, guided plate).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tray_tilts: Option<bool>,
    /// Coulomb coefficient between the rigid tray and its nodes (default 0: frictionless;
    /// `> 0`: the tray's in-plane motion is an unknown and each tray node sticks or slides
    /// on it). Only with `tray = "rigid"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tray_friction: Option<f64>,
}

impl Default for LoadSpec {
    fn default() -> Self {
        Self {
            payload: 20.0,
            gravity: true,
            centre: [0.0; 2],
            tray: TrayKind::Nodes,
            tray_mass: None,
            tray_tilts: None,
            tray_friction: None,
        }
    }
}

/// The tray weights `w_i` of the payload centred at offset `d` (module notes) and their
/// derivatives `dw_i/dd` (per axis), for tray nodes at ground-plane positions `q`.
pub fn tray_weights(q: &[[f64; 2]], d: [f64; 2]) -> Result<(Vec<f64>, Vec<[f64; 2]>), String> {
    let n = q.len() as f64;
    let mean = q.iter().fold([0.0; 2], |m, p| [m[0] + p[0] / n, m[1] + p[1] / n]);
    let r: Vec<[f64; 2]> = q.iter().map(|p| [p[0] - mean[0], p[1] - mean[1]]).collect();
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in &r {
        sxx += p[0] * p[0] / n;
        sxy += p[0] * p[1] / n;
        syy += p[1] * p[1] / n;
    }
    let det = sxx * syy - sxy * sxy;
    if !(det > 1e-12 * (sxx + syy).powi(2)) {
        if d == [0.0; 2] {
            // a tray on a line or a point: the even spread, and no centre to move
            return Ok((vec![1.0 / n; q.len()], vec![[0.0; 2]; q.len()]));
        }
        return Err("the tray nodes lie on a line or a point: the payload cannot be moved off \
                    their centre"
            .into());
    }
    // S^-1 r_i per node: dw_i/dd = S^-1 r_i / n
    let grads: Vec<[f64; 2]> = r
        .iter()
        .map(|p| [(syy * p[0] - sxy * p[1]) / (det * n), (sxx * p[1] - sxy * p[0]) / (det * n)])
        .collect();
    let w: Vec<f64> = grads.iter().map(|g| 1.0 / n + g[0] * d[0] + g[1] * d[1]).collect();
    if let Some(k) = w.iter().position(|&wi| wi < 0.0) {
        return Err(format!(
            "centre [{}, {}] m pulls tray node {k} up (weight {}): keep the centre within the \
             tray",
            crate::check::short(d[0]),
            crate::check::short(d[1]),
            crate::check::sci(w[k], 2)
        ));
    }
    Ok((w, grads))
}

/// `dw_i` of [`tray_weights`] when the tray nodes move by `dq` (centre offset `d` fixed):
/// with `r_i = q_i - q`, `w_i = 1/n + (S^-1 r_i . d) / n` gives
/// `dw_i = (S^-1 dr_i - S^-1 dS S^-1 r_i) . d / n`, `dS = (1/n) sum (dr r^T + r dr^T)`.
/// Zero for the even spread (`d = 0`) or a degenerate tray (where `tray_weights` needs `d = 0`).
pub fn tray_weight_motion(q: &[[f64; 2]], dq: &[[f64; 2]], d: [f64; 2]) -> Vec<f64> {
    use nalgebra::{Matrix2, Vector2};
    let n = q.len() as f64;
    let v = |p: &[f64; 2]| Vector2::new(p[0], p[1]);
    let mean = |p: &[[f64; 2]]| p.iter().map(v).sum::<Vector2<f64>>() / n;
    let (qm, dqm) = (mean(q), mean(dq));
    let r: Vec<Vector2<f64>> = q.iter().map(|p| v(p) - qm).collect();
    let dr: Vec<Vector2<f64>> = dq.iter().map(|p| v(p) - dqm).collect();
    let s = r.iter().map(|r| r * r.transpose()).sum::<Matrix2<f64>>() / n;
    let ds = r
        .iter()
        .zip(&dr)
        .map(|(r, dr)| dr * r.transpose() + r * dr.transpose())
        .sum::<Matrix2<f64>>()
        / n;
    let (Some(inv), true) = (s.try_inverse(), d != [0.0; 2]) else { return vec![0.0; q.len()] };
    r.iter().zip(&dr).map(|(r, dr)| (inv * dr - inv * ds * inv * r).dot(&v(&d)) / n).collect()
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

/// Replaces the forces of `model` by self-weight (if asked) and the payload on `tray` (with
/// `spec.tray = "rigid"` the payload is left to the rigid tray: [`super::tray::rigid_tray`]).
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
    validate_tray(spec)?;
    model.clear_forces();
    let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
    if spec.gravity {
        model.add_gravity(g);
    }
    let mass = model.total_mass();
    let weight = mass * STANDARD_GRAVITY;
    let payload = spec.payload * weight;
    for (a, &c) in spec.centre.iter().enumerate() {
        crate::check::Range::closed(-1.0, 1.0)
            .check(&format!("load.centre[{a}]"), c)
            .map_err(RobotError::OutOfRange)?;
    }
    if spec.tray == TrayKind::Rigid {
        return Ok(LoadSummary {
            mass,
            self_weight: weight,
            payload_multiple: spec.payload,
            payload,
        });
    }
    let q: Vec<[f64; 2]> = tray.iter().map(|&t| [model.nodes[t].x, model.nodes[t].y]).collect();
    let (w, _) = tray_weights(&q, spec.centre)
        .map_err(|reason| RobotError::Invalid { key: "load.centre".into(), reason })?;
    for (&t, wt) in tray.iter().zip(w) {
        // the even spread as P / n exactly (the same bits as before the kernel)
        let f = if spec.centre == [0.0; 2] { payload / tray.len() as f64 } else { payload * wt };
        model.add_force(t, Vector3::new(0.0, 0.0, -f));
    }
    Ok(LoadSummary { mass, self_weight: weight, payload_multiple: spec.payload, payload })
}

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

/// Checks the tray keys: `tray_mass`, `tray_tilts` and `tray_friction` only with
/// `tray = "rigid"`, the mass finite, `>= 0` and at most [`MAX_TRAY_MASS`], the friction
/// coefficient finite and `>= 0`.
pub fn validate_tray(spec: &LoadSpec) -> Result<(), RobotError> {
    let invalid =
        |key: &str, reason: &str| RobotError::Invalid { key: key.into(), reason: reason.into() };
    if spec.tray == TrayKind::Nodes {
        for (key, given) in [
            ("load.tray_mass", spec.tray_mass.is_some()),
            ("load.tray_tilts", spec.tray_tilts.is_some()),
            ("load.tray_friction", spec.tray_friction.is_some()),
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
    if let Some(mu) = spec.tray_friction {
        crate::check::Range::NON_NEGATIVE
            .check("load.tray_friction", mu)
            .map_err(RobotError::OutOfRange)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{tray_weight_motion, tray_weights};

    /// The weights' motion against central differences of the kernel on an irregular tray.
    #[test]
    fn tray_weight_motion_matches_central_differences() {
        let q = [[0.0, 0.0], [0.011, 0.001], [0.012, 0.01], [-0.001, 0.009], [0.005, 0.004]];
        let dq = [[0.3, -0.2], [0.1, 0.4], [-0.5, 0.2], [0.2, 0.1], [-0.1, -0.3]];
        let d = [0.0013, -0.0008];
        let at = |h: f64| {
            let moved: Vec<[f64; 2]> =
                q.iter().zip(&dq).map(|(p, v)| [p[0] + h * v[0], p[1] + h * v[1]]).collect();
            tray_weights(&moved, d).unwrap().0
        };
        let h = 1e-6;
        let (plus, minus) = (at(h), at(-h));
        let exact = tray_weight_motion(&q, &dq, d);
        for i in 0..q.len() {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            assert!((exact[i] - fd).abs() <= 1e-7 * fd.abs().max(1.0), "{i}: {} vs {fd}", exact[i]);
        }
        assert!(exact.iter().any(|w| w.abs() > 1e-3), "a motion that moves the weights");
        assert!(exact.iter().sum::<f64>().abs() < 1e-12, "the weights keep summing to one");
        assert_eq!(tray_weight_motion(&q, &dq, [0.0; 2]), vec![0.0; q.len()]);
    }
}
