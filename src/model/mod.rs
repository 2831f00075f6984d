//! The bar & hinge model: nodes, elements and their assembly into the total potential energy
//!
//! ```text
//! Pi(x) = sum_bars 1/2 k_b (L_b - L0_b)^2 + sum_hinges 1/2 k_h (theta_h - theta0_h)^2
//!       + sum_active 1/2 K_a (L_a - L0_a)^2 - f . (x - X)
//! ```
//!
//! `X` are the reference node positions and `f` the external nodal forces (work-conjugate
//! sign: a downward load lowers the energy when the structure moves down). References:
//! Filipov et al. (2017) IJSS 124 and Liu & Paulino (2017) Proc. R. Soc. A 473.

pub mod assembly;
pub mod element;
pub mod sample;
mod validate;

pub use assembly::{Assembler, DofMap, TangentKind};
pub use element::{ActiveBar, ActuatorState, Bar, BarKind, CoilSpring, Hinge, HingeKind, HingeLaw};
pub use validate::ModelError;

use nalgebra::Vector3;

/// Standard gravity, m/s^2.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// A bar & hinge model: reference geometry, elements and external loads.
///
/// Plain data: analyses read it and never keep hidden state in it.
#[derive(Debug, Clone, Default)]
pub struct Model {
    /// Reference node positions `X`, m.
    pub nodes: Vec<Vector3<f64>>,
    /// Passive bars (ribbon stretching and shearing).
    pub bars: Vec<Bar>,
    /// Rotational springs (ribbon bending and twisting).
    pub hinges: Vec<Hinge>,
    /// Active bars (SMA coil springs).
    pub actuators: Vec<ActiveBar>,
    /// External nodal forces `f`, N, length `3 * nodes.len()`.
    pub forces: Vec<f64>,
    /// Lumped nodal masses, kg (used for self-weight), length `nodes.len()` or empty.
    pub masses: Vec<f64>,
}

impl Model {
    /// An empty model with the given nodes and zero loads.
    pub fn with_nodes(nodes: Vec<Vector3<f64>>) -> Self {
        let n = nodes.len();
        Self { nodes, forces: vec![0.0; 3 * n], masses: vec![0.0; n], ..Default::default() }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Number of degrees of freedom, `3 * nodes`.
    pub fn dof_count(&self) -> usize {
        3 * self.nodes.len()
    }

    /// Reference positions flattened as `[x0, y0, z0, x1, ...]`.
    pub fn reference_positions(&self) -> Vec<f64> {
        self.nodes.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
    }

    /// Total lumped mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.masses.iter().sum()
    }

    /// Adds a nodal force `f` (N) at `node`.
    pub fn add_force(&mut self, node: usize, f: Vector3<f64>) {
        self.ensure_load_vectors();
        for a in 0..3 {
            self.forces[3 * node + a] += f[a];
        }
    }

    /// Adds the self-weight of the lumped masses under gravity `g` (m/s^2, e.g. `[0, 0, -9.81]`).
    pub fn add_gravity(&mut self, g: Vector3<f64>) {
        self.ensure_load_vectors();
        for i in 0..self.nodes.len() {
            let m = self.masses[i];
            for a in 0..3 {
                self.forces[3 * i + a] += m * g[a];
            }
        }
    }

    /// Sets all external forces to zero.
    pub fn clear_forces(&mut self) {
        self.forces = vec![0.0; self.dof_count()];
    }

    fn ensure_load_vectors(&mut self) {
        let n = self.nodes.len();
        if self.forces.len() != 3 * n {
            self.forces.resize(3 * n, 0.0);
        }
        if self.masses.len() != n {
            self.masses.resize(n, 0.0);
        }
    }

    /// Sets every element's stress-free length/angle to its value in the configuration `x`
    /// (flattened positions): the model is then stress-free at `x`.
    pub fn set_rest_state_to(&mut self, x: &[f64]) -> Result<(), element::ElementError> {
        for b in &mut self.bars {
            b.rest_length = b.length(x);
        }
        for a in &mut self.actuators {
            a.installed_length = a.length(x);
            a.rest_length = match a.state {
                ActuatorState::Cold => a.installed_length,
                ActuatorState::Hot => a.spring.free_length,
            };
        }
        for (e, h) in self.hinges.iter_mut().enumerate() {
            h.rest_angle = h.angle(x).map_err(|err| err.at(e))?;
        }
        Ok(())
    }

    /// The stress-free parameters (rest lengths, rest angles) and the forces, in one vector each.
    pub fn parameters(&self) -> ModelParameters {
        ModelParameters {
            bar_rest: self.bars.iter().map(|b| b.rest_length).collect(),
            hinge_rest: self.hinges.iter().map(|h| h.rest_angle).collect(),
            actuator_rest: self.actuators.iter().map(|a| a.rest_length).collect(),
            forces: self.forces.clone(),
        }
    }

    /// Writes stress-free parameters and forces back into the model.
    pub fn set_parameters(&mut self, p: &ModelParameters) {
        for (b, &r) in self.bars.iter_mut().zip(&p.bar_rest) {
            b.rest_length = r;
        }
        for (h, &r) in self.hinges.iter_mut().zip(&p.hinge_rest) {
            h.rest_angle = r;
        }
        for (a, &r) in self.actuators.iter_mut().zip(&p.actuator_rest) {
            a.rest_length = r;
        }
        self.forces.clone_from(&p.forces);
    }
}

/// The parameters a load path ramps: stress-free lengths and angles, and external forces.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelParameters {
    /// Bar rest lengths, m.
    pub bar_rest: Vec<f64>,
    /// Hinge rest angles, rad.
    pub hinge_rest: Vec<f64>,
    /// Active-bar stress-free lengths, m.
    pub actuator_rest: Vec<f64>,
    /// External nodal forces, N.
    pub forces: Vec<f64>,
}

impl ModelParameters {
    /// Linear interpolation `(1 - t) a + t b`.
    pub fn lerp(a: &Self, b: &Self, t: f64) -> Self {
        let mix = |u: &[f64], v: &[f64]| -> Vec<f64> {
            u.iter().zip(v).map(|(p, q)| p + t * (q - p)).collect()
        };
        Self {
            bar_rest: mix(&a.bar_rest, &b.bar_rest),
            hinge_rest: mix(&a.hinge_rest, &b.hinge_rest),
            actuator_rest: mix(&a.actuator_rest, &b.actuator_rest),
            forces: mix(&a.forces, &b.forces),
        }
    }
}

/// Position of node `i` in a flattened configuration vector.
#[inline]
pub fn node_position(x: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2])
}

/// The model size `L` the length tolerances are relative to: the diagonal of the bounding
/// box of `x` (1 for an empty or degenerate box), m.
pub fn model_size(x: &[f64]) -> f64 {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in x.chunks_exact(3) {
        let v = Vector3::new(p[0], p[1], p[2]);
        lo = lo.inf(&v);
        hi = hi.sup(&v);
    }
    let d = (hi - lo).norm();
    if d.is_finite() && d > 0.0 {
        d
    } else {
        1.0
    }
}
