//! Coulomb friction between the rigid tray and its nodes (`RigidTray::friction = mu > 0`).
//!
//! The tray's in-plane rigid motion since the start of the solve is `(x_t, y_t, phi)`
//! (pose components 3 to 5, small rotation as the tilts): the tray point above node `i`
//! (lever arm `(X_i, Y_i)` from the reference point) moves horizontally by
//!
//! ```text
//! W_i (x_t, y_t, phi) = (x_t - phi Y_i, y_t + phi X_i)
//! ```
//!
//! and the slip of pair `i` over a load increment is the node's horizontal motion relative
//! to it, `s_i = P (x_i - x_ref_i) - W_i (t - t_ref)` (`P`: the horizontal projection). Its
//! dissipation is isotropic Coulomb's, `N_i mu |s_i|` with `N_i` the lagged normal force,
//! entered in the step programs exactly as the feet's ([`super::program`]: the same cone
//! rows, with the tray's columns `-W_i^T e` added to each slip row). Stationarity in the
//! tray's in-plane unknowns is its horizontal equilibrium: the friction forces `f_i` on the
//! nodes sum to zero with their moment about z, `sum_i W_i^T f_i = 0`.

use super::obstacle::FrictionLaw;
use super::pairs::{ContactStatus, Pair};
use super::tray::{Pose, TrayData, TrayFrictionState, TrayPairState};
use crate::model::{node_position, DofMap};
use nalgebra::Vector3;

impl TrayData {
    /// With friction, the Coulomb pairs of the tray nodes on the DOFs `dofs`.
    pub fn with_pairs(mut self, dofs: &DofMap) -> Self {
        let mu = self.tray.friction;
        if mu > 0.0 {
            let n = -Vector3::z();
            let law = FrictionLaw::Coulomb { coefficient: mu };
            self.pairs = self
                .tray
                .nodes
                .iter()
                .map(|&node| Pair {
                    obstacle: usize::MAX,
                    node,
                    normal: n,
                    basis: law.basis(&n),
                    mu: law.coefficients(),
                    free: [0, 1, 2].map(|c| dofs.free_index(3 * node + c)),
                })
                .collect();
        }
        self
    }

    /// Whether the tray has friction (and its in-plane unknowns).
    pub fn has_friction(&self) -> bool {
        !self.pairs.is_empty()
    }

    /// `W_i (dt_3, dt_4, dt_5)`: the horizontal motion of the tray point above `node`.
    pub fn carried(&self, node: usize, dt: &Pose) -> Vector3<f64> {
        let [ax, ay] = self.arm(node);
        Vector3::new(dt[3] - dt[5] * ay, dt[4] + dt[5] * ax, 0.0)
    }

    /// `W_i^T f`: the in-plane generalized force of `f` at `node` (force x, force y,
    /// moment about z).
    pub fn carried_gradient(&self, node: usize, f: &Vector3<f64>) -> [f64; 3] {
        let [ax, ay] = self.arm(node);
        [f.x, f.y, ax * f.y - ay * f.x]
    }

    /// Motion of tray pair `k`'s node relative to the tray since `(x_ref, t_ref)`.
    pub fn relative_motion(
        &self,
        k: usize,
        x: &[f64],
        x_ref: &[f64],
        t: &Pose,
        t_ref: &Pose,
    ) -> Vector3<f64> {
        let node = self.pairs[k].node;
        let dt: Pose = std::array::from_fn(|j| t[j] - t_ref[j]);
        node_position(x, node) - node_position(x_ref, node) - self.carried(node, &dt)
    }

    /// Tangential slip `[e_1 . s, e_2 . s]` of tray pair `k`, m.
    pub fn slip(&self, k: usize, x: &[f64], x_ref: &[f64], t: &Pose, t_ref: &Pose) -> [f64; 2] {
        let u = self.relative_motion(k, x, x_ref, t, t_ref);
        let [e1, e2] = self.pairs[k].basis;
        [e1.dot(&u), e2.dot(&u)]
    }

    /// `sum_k N_k mu |s_k|` with the lagged normals `lagged` (one per tray pair), J.
    pub fn dissipation(&self, lagged: &[f64], x: &[f64], x_ref: &[f64], t: &Pose, r: &Pose) -> f64 {
        let d = |(k, p): (usize, &Pair)| p.dissipation(self.slip(k, x, x_ref, t, r));
        self.pairs.iter().enumerate().zip(lagged).map(|(kp, n)| n * d(kp)).sum()
    }

    /// The entries of a slip row `e . (d_i - W_i dt)` in the tray's in-plane unknowns:
    /// `(pose component, coefficient)`, i.e. `-W_i^T e`.
    pub fn slip_columns(&self, node: usize, e: &Vector3<f64>) -> [(usize, f64); 3] {
        let w = self.carried_gradient(node, e);
        [(3, -w[0]), (4, -w[1]), (5, -w[2])]
    }

    /// The friction part of the report: statuses over the solve from `x0` (tray pose 0 in
    /// the plane) to `x` at pose `t`.
    pub fn friction_state(
        &self,
        x: &[f64],
        x0: &[f64],
        t: &Pose,
        tangential: &[Vector3<f64>],
        tolerance: f64,
    ) -> Option<TrayFrictionState> {
        if !self.has_friction() {
            return None;
        }
        let start = [t[0], t[1], t[2], 0.0, 0.0, 0.0];
        let contacts: Vec<TrayPairState> = self
            .pairs
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let mut slip = self.relative_motion(k, x, x0, t, &start);
                slip.z = 0.0;
                let f = tangential.get(k).copied().unwrap_or_else(Vector3::zeros);
                let status = if self.gap(x, t, p.node) > tolerance {
                    ContactStatus::Separated
                } else if slip.norm() > tolerance {
                    ContactStatus::Sliding
                } else {
                    ContactStatus::Sticking
                };
                TrayPairState { node: p.node, status, friction_force: f.into(), slip: slip.into() }
            })
            .collect();
        let total: Vector3<f64> = tangential.iter().sum();
        Some(TrayFrictionState {
            coefficient: self.tray.friction,
            motion: [t[3], t[4], t[5]],
            total_force: total.into(),
            contacts,
        })
    }
}
