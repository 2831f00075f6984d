//! A rigid loading tray resting on the structure by unilateral, frictionless contact.
//!
//! The tray's underside is the plane `z = h + a (Y_i - y_c) - b (X_i - x_c)` over its
//! reference point `(x_c, y_c)`: three unknowns `t = (h, a, b)`, the height at the reference
//! point and the two tilts (**small rotations** by `a`, `-b` about the x and y axes). Small
//! rotation and small sliding: the lever arms are the tray nodes' ground-plane positions
//! `(X_i, Y_i)` at the start of the solve, and the contact normal is vertical. Each tray node
//! `i` stays below the plane:
//!
//! ```text
//! g_i(x, t) = h + a (Y_i - y_c) - b (X_i - x_c) - z_i >= 0
//! ```
//!
//! which is linear in `(x, t)`. Why vertical normals: a frictionless rigid tray that is free
//! to slide has a horizontal equilibrium only if the resultant of the normal forces of its
//! plane is vertical, i.e. it is level; the tilt of a loaded tray on a compliant top is of
//! the order of the structure's strains, and the horizontal force `N_i slope` that a tilted
//! frictionless plane would add (and that only a guide holding the tray could balance) is
//! dropped with the `O(slope)` change of the lever arms. The payload keeps its ground-plane
//! position `(x_c + u, y_c + v)`.
//!
//! The tray's weight `W_t` acts at the reference point and the payload `W_p` at `(u, v)`, so
//! their potential is `Pi_t = (W_t + W_p) h + W_p (a v - b u)` (linear: the tray has no
//! stiffness, only the contacts hold it). At an equilibrium with normal forces `N_i >= 0`,
//! `N_i g_i = 0`, the tray's stationarity is statics of a rigid body on frictionless
//! supports:
//!
//! ```text
//! sum N_i = W_t + W_p,   sum N_i (y_i - y_c) = W_p v,   sum N_i (x_i - x_c) = W_p u
//! ```
//!
//! and node `i` is pushed down by `N_i` (`dg_i/dx_i = (0, 0, -1)`). The gap being linear, the
//! linearized gaps of each Newton step are the true ones, and the iterate is projected back
//! by lowering penetrating nodes. A tray whose slope exceeds `max_slope`
//! has tipped off the structure (it rests on too few nodes for the payload's moment):
//! [`super::ContactError::TrayTipped`].
//!
//! **Friction** (`friction = mu > 0`, [`super::tray_friction`]): the tray also gets its
//! in-plane rigid motion `(x_t, y_t, phi)` (horizontal translation and a small rotation
//! about z), so the pose is `t = (h, a, b, x_t, y_t, phi)`, and each tray node is a Coulomb pair whose
//! slip is the node's horizontal motion relative to the tray point above it.

use super::pairs::{ContactStatus, Pair};
use crate::model::node_position;
use serde::Serialize;

/// The tray's pose `t = (h, a, b, x_t, y_t, phi)`: height, tilts, in-plane translation and
/// rotation about z (the last three stay zero without friction).
pub(super) type Pose = [f64; 6];

/// Whether pose component `j` is a length (`h`, `x_t`, `y_t`; the others are slopes or angles).
pub(super) fn is_length(j: usize) -> bool {
    matches!(j, 0 | 3 | 4)
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// A rigid tray on the nodes `nodes`, loaded by its weight and a payload.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RigidTray {
    /// Nodes that stay below the tray's underside (the top of the structure).
    pub nodes: Vec<usize>,
    /// Reference point `(x_c, y_c)` in the ground plane, m; `None`: the mean of the tray
    /// nodes' ground-plane positions in the start configuration of each solve (the tray is
    /// carried with the structure from one solve to the next).
    pub centre: Option<[f64; 2]>,
    /// Weight of the tray itself `W_t`, at the reference point, N.
    pub weight: f64,
    /// Weight of the payload `W_p`, N.
    pub payload: f64,
    /// Payload position `(u, v)` relative to the reference point, m.
    pub offset: [f64; 2],
    /// Whether the tray may tilt (`false`: only its height is free, a guided plate).
    pub tilts: bool,
    /// Fraction of the tray's loads at the start of the ramp (`0`: ramped from zero with the
    /// model's loads, `1`: constant).
    pub start_fraction: f64,
    /// Largest slope `max(|a|, |b|)` before the tray counts as tipped.
    pub max_slope: f64,
    /// Coulomb coefficient `mu` between the tray and its nodes (`0`: frictionless, the tray
    /// slides freely).
    #[serde(skip_serializing_if = "is_zero")]
    pub friction: f64,
}

impl RigidTray {
    /// A level tray on `nodes` with these loads, centred on the nodes, tilting, loads
    /// constant over the ramp, tipped beyond slope 0.25 (14 degrees).
    pub fn new(nodes: Vec<usize>, weight: f64, payload: f64, offset: [f64; 2]) -> Self {
        Self {
            nodes,
            centre: None,
            weight,
            payload,
            offset,
            tilts: true,
            start_fraction: 1.0,
            max_slope: 0.25,
            friction: 0.0,
        }
    }

    /// Checks the tray against a model of `node_count` nodes.
    pub fn validate(&self, node_count: usize) -> Result<(), String> {
        if self.nodes.is_empty() {
            return Err("the tray rests on no nodes".into());
        }
        if let Some(n) = self.nodes.iter().find(|&&n| n >= node_count) {
            return Err(format!(
                "tray node {n} is out of range (the model has {node_count} nodes)"
            ));
        }
        let finite = [self.weight, self.payload, self.offset[0], self.offset[1]];
        if !finite.iter().chain(self.centre.iter().flatten()).all(|v| v.is_finite()) {
            return Err("the tray's centre, weights and payload offset must be finite".into());
        }
        if self.weight < 0.0 || self.payload < 0.0 {
            return Err(format!(
                "the tray's weight {} N and payload {} N must be >= 0",
                self.weight, self.payload
            ));
        }
        if !(0.0..=1.0).contains(&self.start_fraction) {
            return Err(format!("start_fraction {} must be in [0, 1]", self.start_fraction));
        }
        if !(self.max_slope > 0.0 && self.max_slope <= 1.0) {
            return Err(format!("max_slope {} must be in (0, 1]", self.max_slope));
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(format!(
                "the tray's friction coefficient {} must be finite and >= 0",
                self.friction
            ));
        }
        Ok(())
    }
}

/// The tray at an equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrayState {
    /// Reference point `(x_c, y_c)` used, m.
    pub centre: [f64; 2],
    /// `[h, a, b]`: height of the underside at the reference point (m) and the slopes.
    pub pose: [f64; 3],
    /// Per tray node: `(node, gap g_i in m, normal force N_i in N)`.
    pub contacts: Vec<(usize, f64, f64)>,
    /// `sum N_i`, N (equals `W_t + W_p` at equilibrium).
    pub total_force: f64,
    /// With friction: the tray's in-plane motion and each pair's state.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<TrayFrictionState>,
}

/// The tray inside one solve: reference point, current loads.
#[derive(Debug, Clone)]
pub(super) struct TrayData {
    pub tray: RigidTray,
    pub centre: [f64; 2],
    /// Lever arm `(X_i - x_c, Y_i - y_c)` of every node (`None`: not a tray node).
    arms: Vec<Option<[f64; 2]>>,
    /// The Coulomb pairs of the tray nodes, in the order of `tray.nodes` (empty without
    /// friction; made by [`Self::with_pairs`]).
    pub pairs: Vec<Pair>,
}

impl TrayData {
    /// The tray of a solve that starts at `x0`.
    pub fn new(tray: &RigidTray, x0: &[f64]) -> Self {
        let centre = tray.centre.unwrap_or_else(|| {
            let n = tray.nodes.len() as f64;
            tray.nodes.iter().fold([0.0; 2], |c, &i| {
                let p = node_position(x0, i);
                [c[0] + p.x / n, c[1] + p.y / n]
            })
        });
        let mut arms = vec![None; x0.len() / 3];
        for &i in &tray.nodes {
            let p = node_position(x0, i);
            arms[i] = Some([p.x - centre[0], p.y - centre[1]]);
        }
        Self { tray: tray.clone(), centre, arms, pairs: Vec::new() }
    }

    pub(super) fn arm(&self, node: usize) -> [f64; 2] {
        self.arms[node].unwrap_or([0.0; 2])
    }

    /// The level pose touching the highest tray node at `x`.
    pub fn level_pose(&self, x: &[f64]) -> Pose {
        let h = self.tray.nodes.iter().map(|&i| x[3 * i + 2]).fold(f64::NEG_INFINITY, f64::max);
        [h, 0.0, 0.0, 0.0, 0.0, 0.0]
    }

    /// Load scale at ramp parameter `lambda`.
    fn scale(&self, lambda: f64) -> f64 {
        let s0 = self.tray.start_fraction;
        s0 + lambda * (1.0 - s0)
    }

    /// `dPi_t/dt = [W_t + W_p, W_p v, -W_p u, 0, 0, 0]` at `lambda` (the loads are vertical).
    pub fn load_gradient(&self, lambda: f64) -> Pose {
        let s = self.scale(lambda);
        let (wt, wp) = (s * self.tray.weight, s * self.tray.payload);
        let [u, v] = self.tray.offset;
        [wt + wp, wp * v, -wp * u, 0.0, 0.0, 0.0]
    }

    /// `Pi_t(t)` at `lambda`, J.
    pub fn potential(&self, lambda: f64, t: &Pose) -> f64 {
        let g = self.load_gradient(lambda);
        g[0] * t[0] + g[1] * t[1] + g[2] * t[2]
    }

    /// Gap `g_i` of `node` at `(x, t)`, m.
    pub fn gap(&self, x: &[f64], t: &Pose, node: usize) -> f64 {
        let [ax, ay] = self.arm(node);
        t[0] + t[1] * ay - t[2] * ax - x[3 * node + 2]
    }

    /// `dg_i/dx_i = (0, 0, -1)` (vertical normals, module notes).
    pub fn node_gradient(_t: &Pose) -> [f64; 3] {
        [0.0, 0.0, -1.0]
    }

    /// `dg_i/dt = (1, Y_i - y_c, -(X_i - x_c))` (zero tilt columns when the tray cannot tilt).
    pub fn tray_gradient(&self, _x: &[f64], node: usize) -> [f64; 3] {
        let [ax, ay] = self.arm(node);
        if self.tray.tilts {
            [1.0, ay, -ax]
        } else {
            [1.0, 0.0, 0.0]
        }
    }

    /// The tray's residual `dPi_t/dt - sum_i N_i dg_i/dt` (and, with friction, the in-plane
    /// part `sum_i W_i^T f_i` of the friction forces `f_i` on the nodes), with the moments
    /// divided by the length scale `l` (so all are forces), N.
    pub fn residual(
        &self,
        lambda: f64,
        x: &[f64],
        normal: &[f64],
        tangential: &[nalgebra::Vector3<f64>],
        l: f64,
    ) -> Pose {
        let mut r = self.load_gradient(lambda);
        for (&i, n) in self.tray.nodes.iter().zip(normal) {
            let g = self.tray_gradient(x, i);
            (0..3).for_each(|k| r[k] -= n * g[k]);
        }
        if !self.tray.tilts {
            r[1] = 0.0;
            r[2] = 0.0;
        }
        for (&i, f) in self.tray.nodes.iter().zip(tangential) {
            let w = self.carried_gradient(i, f);
            (0..3).for_each(|k| r[3 + k] += w[k]);
        }
        [r[0], r[1] / l, r[2] / l, r[3], r[4], r[5] / l]
    }

    /// Lowers every tray node above the plane (`g_i < 0`) onto it; returns the largest
    /// penetration left (nodes whose z is prescribed), m.
    pub fn project(&self, x: &mut [f64], t: &Pose, z_free: &dyn Fn(usize) -> bool) -> f64 {
        let mut worst = 0.0_f64;
        for &i in &self.tray.nodes {
            let g = self.gap(x, t, i);
            if g < 0.0 {
                if z_free(i) {
                    x[3 * i + 2] += g;
                } else {
                    worst = worst.max(-g);
                }
            }
        }
        worst
    }

    /// Adds the tray's forces on the nodes, `N_i (0, 0, -1)` plus the friction forces
    /// `tangential` (empty without friction), to the full vector `f`.
    pub fn add_forces(
        &self,
        t: &Pose,
        normal: &[f64],
        tangential: &[nalgebra::Vector3<f64>],
        f: &mut [f64],
    ) {
        let g = Self::node_gradient(t);
        for (&i, n) in self.tray.nodes.iter().zip(normal) {
            (0..3).for_each(|c| f[3 * i + c] += n * g[c]);
        }
        for (&i, ft) in self.tray.nodes.iter().zip(tangential) {
            (0..3).for_each(|c| f[3 * i + c] += ft[c]);
        }
    }

    /// Largest slope `max(|a|, |b|)`.
    pub fn slope(t: &Pose) -> f64 {
        t[1].abs().max(t[2].abs())
    }

    /// The tray's state for the report (`friction`: the pairs' states, with friction).
    pub fn state(
        &self,
        x: &[f64],
        t: &Pose,
        normal: &[f64],
        friction: Option<TrayFrictionState>,
    ) -> TrayState {
        let contacts: Vec<(usize, f64, f64)> =
            self.tray.nodes.iter().zip(normal).map(|(&i, &n)| (i, self.gap(x, t, i), n)).collect();
        let pose = [t[0], t[1], t[2]];
        TrayState {
            centre: self.centre,
            pose,
            total_force: normal.iter().sum(),
            contacts,
            friction,
        }
    }
}

/// One tray node's friction at the equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrayPairState {
    /// The node.
    pub node: usize,
    /// Separated (gap beyond `contact_distance L`), sticking or sliding on the tray.
    pub status: ContactStatus,
    /// Friction force of the tray on the node (horizontal), N.
    pub friction_force: [f64; 3],
    /// Slip of the node relative to the tray over the solve, m.
    pub slip: [f64; 3],
}

/// The tray's friction at the equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrayFrictionState {
    /// `mu`.
    pub coefficient: f64,
    /// In-plane motion `(x_t, y_t, phi)` over the solve (m, m, rad).
    pub motion: [f64; 3],
    /// Sum of the friction forces on the nodes (zero at equilibrium), N.
    pub total_force: [f64; 3],
    /// Per tray node, in the order of the tray's nodes.
    pub contacts: Vec<TrayPairState>,
}
