//! Rigid obstacles: planes `n . x_i >= h` acting on a set of nodes, each contact with its
//! friction law.
//!
//! The ground is `z >= 0` (`n = e_z`, `h = 0`); a rigid plate above the structure is
//! `z <= h`, i.e. `-z >= -h`. The plate's position may be ramped with the load (prescribed
//! displacement): `h(lambda) = (1 - lambda) h_start + lambda h`.

use nalgebra::Vector3;

/// The friction law of one contact (node on an obstacle).
///
/// The dissipation of a tangential slip increment `s = (s_f, s_l)` (components along the
/// forward direction and the lateral direction `n x e_f` of the tangent plane) under the
/// normal force `N` is
///
/// ```text
/// D(s) = N sqrt((mu_f s_f^+)^2 + (mu_b s_f^-)^2 + (mu_l s_l)^2),   s^+ = max(s, 0), s^- = max(-s, 0)
/// ```
///
/// the support function `max_{r in R} r . s` of the set `R` of admissible friction
/// resistances (`-` the friction force): the union of the half-ellipse with semi-axes
/// `mu_f N`, `mu_l N` on the forward side and the half-ellipse `mu_b N`, `mu_l N` on the
/// backward side. Both halves share the lateral chord and have parallel tangents at its ends,
/// so `R` is convex and `D` is convex and positively homogeneous: a support function. With
/// `mu_f = mu_b = mu_l = mu` it is isotropic Coulomb friction, `D = mu N |s|`.
/// (Acary & Brogliato 2008, *Numerical Methods for Nonsmooth Dynamical Systems*, ch. 13;
/// Kanno, Martins & Pinto da Costa 2006, IJNME 65, for the second-order cone form.)
#[derive(Debug, Clone, PartialEq)]
pub enum FrictionLaw {
    /// No tangential resistance.
    Frictionless,
    /// Isotropic Coulomb friction with this coefficient.
    Coulomb {
        /// `mu >= 0`.
        coefficient: f64,
    },
    /// Direction-dependent (ratchet-like) friction.
    Directional {
        /// The forward direction (projected onto the tangent plane; must not be normal to it).
        forward: Vector3<f64>,
        /// `mu_f`: resists sliding forward.
        forward_coefficient: f64,
        /// `mu_b`: resists sliding backward.
        backward_coefficient: f64,
        /// `mu_l`: resists sliding sideways.
        lateral_coefficient: f64,
    },
}

impl FrictionLaw {
    /// `[mu_f, mu_b, mu_l]`, or `None` without friction.
    pub fn coefficients(&self) -> Option<[f64; 3]> {
        match *self {
            Self::Frictionless => None,
            Self::Coulomb { coefficient } => Some([coefficient; 3]),
            Self::Directional {
                forward_coefficient,
                backward_coefficient,
                lateral_coefficient,
                ..
            } => Some([forward_coefficient, backward_coefficient, lateral_coefficient]),
        }
    }

    fn check(&self, normal: &Vector3<f64>) -> Result<(), String> {
        if let Some(mu) = self.coefficients() {
            if mu.iter().any(|m| !(m.is_finite() && *m >= 0.0)) {
                return Err(format!("friction coefficients {mu:?} must be finite and >= 0"));
            }
        }
        if let Self::Directional { forward, .. } = self {
            let n = normal.normalize();
            let t = forward - n * n.dot(forward);
            if !(t.norm() > 1e-9 * forward.norm()) {
                return Err(format!(
                    "the forward direction {forward:?} has no component in the contact plane"
                ));
            }
        }
        Ok(())
    }

    /// Unit tangent basis `[e_f, e_l]` of the plane with unit normal `n`: the forward
    /// direction and `n x e_f`; for isotropic laws any orthonormal pair.
    pub(super) fn basis(&self, n: &Vector3<f64>) -> [Vector3<f64>; 2] {
        let seed = match self {
            Self::Directional { forward, .. } => *forward,
            _ => {
                let a = n.iamin();
                Vector3::ith(a, 1.0)
            }
        };
        let e1 = (seed - n * n.dot(&seed)).normalize();
        [e1, n.cross(&e1)]
    }
}

/// A rigid plane obstacle `normal . x_i >= offset` for the selected nodes `i`.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Outward normal `n` (the side the nodes stay on); normalized when used.
    pub normal: Vector3<f64>,
    /// `h` at the end of the ramp (`lambda = 1`), m.
    pub offset: f64,
    /// `h` at the start of the ramp (`lambda = 0`); `None`: fixed at `offset`.
    pub start_offset: Option<f64>,
    /// Nodes that cannot pass the plane; `None`: every node.
    pub nodes: Option<Vec<usize>>,
    /// Friction law of its contacts.
    pub friction: FrictionLaw,
    /// Per-node friction laws that replace `friction` (e.g. one law per foot).
    pub node_friction: Vec<(usize, FrictionLaw)>,
}

impl Obstacle {
    /// The plane `n . x >= h` for every node, frictionless.
    pub fn plane(normal: Vector3<f64>, offset: f64) -> Self {
        Self {
            normal,
            offset,
            start_offset: None,
            nodes: None,
            friction: FrictionLaw::Frictionless,
            node_friction: Vec::new(),
        }
    }

    /// The ground `z >= 0`.
    pub fn ground() -> Self {
        Self::plane(Vector3::z(), 0.0)
    }

    /// A rigid plate `z <= height` above the structure.
    pub fn plate_above(height: f64) -> Self {
        Self::plane(-Vector3::z(), -height)
    }

    /// A plate `z <= h` whose height is ramped from `from` to `to` with the load.
    pub fn moving_plate(from: f64, to: f64) -> Self {
        Self { start_offset: Some(-from), ..Self::plate_above(to) }
    }

    /// Restricts the obstacle to these nodes.
    pub fn on_nodes(mut self, nodes: Vec<usize>) -> Self {
        self.nodes = Some(nodes);
        self
    }

    /// Sets the friction law of all its contacts.
    pub fn with_friction(mut self, law: FrictionLaw) -> Self {
        self.friction = law;
        self
    }

    /// Sets the friction law of one node.
    pub fn with_node_friction(mut self, node: usize, law: FrictionLaw) -> Self {
        self.node_friction.push((node, law));
        self
    }

    /// `h(lambda)`, m.
    pub fn offset_at(&self, lambda: f64) -> f64 {
        let h0 = self.start_offset.unwrap_or(self.offset);
        h0 + lambda * (self.offset - h0)
    }

    /// The friction law of `node`.
    pub fn law_of(&self, node: usize) -> &FrictionLaw {
        self.node_friction.iter().rev().find(|(n, _)| *n == node).map_or(&self.friction, |(_, l)| l)
    }

    /// Checks the plane and the node indices against a model of `node_count` nodes.
    pub fn validate(&self, node_count: usize) -> Result<(), String> {
        if !(self.normal.iter().all(|v| v.is_finite()) && self.normal.norm() > 0.0) {
            return Err(format!("the normal {:?} must be finite and nonzero", self.normal));
        }
        if !self.offset.is_finite() || !self.start_offset.unwrap_or(0.0).is_finite() {
            return Err("the offsets must be finite".into());
        }
        let nodes = self.nodes.iter().flatten().chain(self.node_friction.iter().map(|(n, _)| n));
        if let Some(n) = nodes.copied().find(|&n| n >= node_count) {
            return Err(format!("node {n} is out of range (the model has {node_count} nodes)"));
        }
        self.friction.check(&self.normal)?;
        for (n, law) in &self.node_friction {
            law.check(&self.normal).map_err(|e| format!("node {n}: {e}"))?;
        }
        Ok(())
    }
}
