//! Raw bar & hinge model input (JSON), so a user can bring a mesh from elsewhere.
//!
//! Schema (zero-based indices, SI units; see `docs/model-format.md`):
//! ```json
//! { "nodes": [[x, y, z], ...],
//!   "bars": [{"nodes": [i, j], "k": 1e4, "rest_length": 0.01}],
//!   "hinges": [{"nodes": [i, j, k, l], "k": 1e-3, "rest_angle": 3.14159}],
//!   "actuators": [{"nodes": [i, j], "spring": {...}, "installed_length": 0.0356, "state": "hot"}],
//!   "masses": [{"node": i, "mass": 1e-3}], "gravity": [0, 0, -9.80665],
//!   "supports": [{"node": i, "dofs": "xyz"}],
//!   "loads": [{"node": i, "force": [fx, fy, fz]}] }
//! ```
//! `rest_length` defaults to the initial length, `rest_angle` to the initial angle.

use super::SceneError;
use crate::model::{ActiveBar, ActuatorState, Bar, BarKind, CoilSpring, Hinge, HingeKind, Model};
use crate::solve::{parse_dofs, NewtonSettings, Support, Supports};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A bar in the raw format.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBar {
    /// End nodes.
    pub nodes: [usize; 2],
    /// Axial stiffness, N/m.
    pub k: f64,
    /// Stress-free length, m (default: initial length).
    #[serde(default)]
    pub rest_length: Option<f64>,
    /// What the bar models (default generic).
    #[serde(default)]
    pub kind: BarKind,
}

/// A hinge in the raw format.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawHinge {
    /// `[i, j, k, l]`, axis `j`-`k`.
    pub nodes: [usize; 4],
    /// Rotational stiffness, N m/rad.
    pub k: f64,
    /// Stress-free angle, rad (default: initial angle; flat = pi).
    #[serde(default)]
    pub rest_angle: Option<f64>,
    /// What the hinge models (default generic).
    #[serde(default)]
    pub kind: HingeKind,
}

/// An SMA actuator in the raw format.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawActuator {
    /// Attachment nodes.
    pub nodes: [usize; 2],
    /// Coil spring (default: the paper's Flexinol coil).
    #[serde(default = "CoilSpring::paper")]
    pub spring: CoilSpring,
    /// Installed length, m (default: initial distance of the nodes).
    #[serde(default)]
    pub installed_length: Option<f64>,
    /// Thermal state (default cold).
    #[serde(default)]
    pub state: ActuatorState,
}

/// A lumped mass.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMass {
    /// Node.
    pub node: usize,
    /// Mass, kg.
    pub mass: f64,
}

/// A support.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSupport {
    /// Node.
    pub node: usize,
    /// Fixed components, e.g. `"xyz"` or `"z"`.
    pub dofs: String,
}

/// A nodal load.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLoad {
    /// Node.
    pub node: usize,
    /// Force, N.
    pub force: [f64; 3],
}

/// The raw model file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawModel {
    /// Node positions, m.
    pub nodes: Vec<[f64; 3]>,
    /// Bars.
    #[serde(default)]
    pub bars: Vec<RawBar>,
    /// Hinges.
    #[serde(default)]
    pub hinges: Vec<RawHinge>,
    /// SMA actuators.
    #[serde(default)]
    pub actuators: Vec<RawActuator>,
    /// Lumped masses.
    #[serde(default)]
    pub masses: Vec<RawMass>,
    /// Gravity acceleration applied to the masses, m/s^2.
    #[serde(default)]
    pub gravity: Option<[f64; 3]>,
    /// Supports.
    #[serde(default)]
    pub supports: Vec<RawSupport>,
    /// Nodal loads.
    #[serde(default)]
    pub loads: Vec<RawLoad>,
    /// Newton settings.
    #[serde(default)]
    pub solver: NewtonSettings,
}

/// A raw model turned into a model, supports and settings.
#[derive(Debug, Clone)]
pub struct RawScene {
    /// The model (reference = the given node positions).
    pub model: Model,
    /// Supports.
    pub supports: Supports,
    /// Solver settings.
    pub settings: NewtonSettings,
}

fn check_index(key: String, node: usize, count: usize) -> Result<(), SceneError> {
    if node >= count {
        return Err(SceneError::invalid(
            key,
            format!("node index {node} is out of range (the model has {count} nodes)"),
        ));
    }
    Ok(())
}

impl RawModel {
    /// Parses JSON text; `path` is only used in messages.
    pub fn from_json(text: &str, path: &Path) -> Result<Self, SceneError> {
        serde_json::from_str(text)
            .map_err(|e| SceneError::Json { path: path.to_path_buf(), message: e.to_string() })
    }

    /// Reads a JSON file.
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| SceneError::Read { path: path.to_path_buf(), source })?;
        Self::from_json(&text, path)
    }

    /// Builds the model: defaults filled from the initial geometry, then validated.
    pub fn build(&self) -> Result<RawScene, SceneError> {
        let nodes: Vec<Vector3<f64>> =
            self.nodes.iter().map(|p| Vector3::new(p[0], p[1], p[2])).collect();
        let count = nodes.len();
        let mut model = Model::with_nodes(nodes);
        let x = model.reference_positions();
        for (e, b) in self.bars.iter().enumerate() {
            for &n in &b.nodes {
                check_index(format!("bars[{e}].nodes"), n, count)?;
            }
            let mut bar = Bar { nodes: b.nodes, stiffness: b.k, rest_length: 0.0, kind: b.kind };
            bar.rest_length = b.rest_length.unwrap_or_else(|| bar.length(&x));
            model.bars.push(bar);
        }
        for (e, h) in self.hinges.iter().enumerate() {
            for &n in &h.nodes {
                check_index(format!("hinges[{e}].nodes"), n, count)?;
            }
            let mut hinge = Hinge {
                nodes: h.nodes,
                stiffness: h.k,
                rest_angle: 0.0,
                kind: h.kind,
                law: crate::model::HingeLaw::Linear,
            };
            hinge.rest_angle = match h.rest_angle {
                Some(a) => a,
                None => hinge.angle(&x).map_err(|err| {
                    SceneError::invalid(format!("hinges[{e}]"), err.at(e).to_string())
                })?,
            };
            model.hinges.push(hinge);
        }
        for (e, a) in self.actuators.iter().enumerate() {
            for &n in &a.nodes {
                check_index(format!("actuators[{e}].nodes"), n, count)?;
            }
            let mut act = ActiveBar::new(a.nodes, a.spring, 0.0);
            act.installed_length = a.installed_length.unwrap_or_else(|| act.length(&x));
            act.set_state(a.state);
            model.actuators.push(act);
        }
        for (e, m) in self.masses.iter().enumerate() {
            check_index(format!("masses[{e}].node"), m.node, count)?;
            if !(m.mass.is_finite() && m.mass >= 0.0) {
                return Err(SceneError::invalid(
                    format!("masses[{e}].mass"),
                    format!("{} must be a non-negative number", m.mass),
                ));
            }
            model.masses[m.node] += m.mass;
        }
        if let Some(g) = self.gravity {
            model.add_gravity(Vector3::new(g[0], g[1], g[2]));
        }
        for (e, l) in self.loads.iter().enumerate() {
            check_index(format!("loads[{e}].node"), l.node, count)?;
            model.add_force(l.node, Vector3::new(l.force[0], l.force[1], l.force[2]));
        }
        let mut supports = Supports::none();
        for (e, s) in self.supports.iter().enumerate() {
            check_index(format!("supports[{e}].node"), s.node, count)?;
            let fixed = parse_dofs(&s.dofs).map_err(|source| SceneError::Support {
                key: format!("supports[{e}].dofs"),
                source,
            })?;
            supports.list.push(Support { node: s.node, fixed });
        }
        self.solver.validate_at("solver").map_err(SceneError::OutOfRange)?;
        model.validate()?;
        Ok(RawScene { model, supports, settings: self.solver.clone() })
    }
}
