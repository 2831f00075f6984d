//! SMA actuators between attachment holes.
//!
//! Holes are addressed by face and grid-corner coordinates (`face = "zx", at = [i, j]`, in
//! grid squares), so the same physical hole is found at every refinement level. An actuator
//! can be mirrored about the x-z plane of the placed robot (the paper's two SMAs are mirror
//! images). The installed length is the hole distance in the rest shape unless given: the
//! paper pre-stretches the coil to exactly the hole distance, so the cold SMA carries no force.

use super::RobotError;
use crate::model::{node_position, ActiveBar, CoilSpring, Model};
use crate::weave::Weave;
use serde::{Deserialize, Serialize};

/// A hole: a grid corner of a named face.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoleRef {
    /// Face name (for the corner: "xy", "yz", "zx").
    pub face: String,
    /// Grid-corner coordinates `[i, j]` along the face's `u` and `v` directions, in squares.
    pub at: [usize; 2],
}

/// One SMA (and optionally its mirror image) in a problem file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// First hole.
    pub from: HoleRef,
    /// Second hole.
    pub to: HoleRef,
    /// Also install the mirror image about the x-z plane (default true).
    #[serde(default = "yes")]
    pub mirror: bool,
    /// The coil (default: the paper's Flexinol coil, D as mean diameter).
    #[serde(default = "CoilSpring::paper")]
    pub spring: CoilSpring,
    /// Installed length, m (default: hole distance in the rest shape).
    #[serde(default)]
    pub installed_length: Option<f64>,
}

impl ActuatorSpec {
    /// The paper's SMA pair on the woven corner (`problems/woven_corner.toml`): from hole
    /// `xy [0, 3]` on the fold between the front face and the back-left face to `zx [1, 2]`,
    /// mirrored, the paper's coil, installed at the hole distance (35.53 mm).
    pub fn paper_corner() -> Self {
        Self {
            from: HoleRef { face: "xy".into(), at: [0, 3] },
            to: HoleRef { face: "zx".into(), at: [1, 2] },
            mirror: true,
            spring: CoilSpring::paper(),
            installed_length: None,
        }
    }
}

fn yes() -> bool {
    true
}

/// An installed actuator.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InstalledActuator {
    /// Attachment nodes.
    pub nodes: [usize; 2],
    /// Installed length, m.
    pub installed_length: f64,
    /// Spring rate, N/m.
    pub rate: f64,
    /// Pull when hot at the installed length, N.
    pub hot_pull: f64,
    /// Wire shear stress at that pull (Wahl-corrected), Pa.
    pub hot_stress: f64,
    /// Index of the spec in the problem file.
    pub spec: usize,
    /// Whether this is the mirror image.
    pub mirrored: bool,
}

/// Node of a hole.
pub fn resolve_hole(weave: &Weave, hole: &HoleRef, key: &str) -> Result<usize, RobotError> {
    let face = weave.face(&hole.face).ok_or_else(|| RobotError::Invalid {
        key: format!("{key}.face"),
        reason: format!(
            "unknown face '{}' (faces: {})",
            hole.face,
            weave.faces.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ")
        ),
    })?;
    face.grid_node(hole.at[0], hole.at[1]).ok_or_else(|| RobotError::Invalid {
        key: format!("{key}.at"),
        reason: format!("grid corner {:?} is outside face '{}'", hole.at, hole.face),
    })
}

/// The node at the mirror image (y -> -y) of `node` in the placed configuration `x`.
fn mirror_node(x: &[f64], node: usize) -> Option<usize> {
    let p = node_position(x, node);
    let target = nalgebra::Vector3::new(p.x, -p.y, p.z);
    let size = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    (0..x.len() / 3).find(|&n| (node_position(x, n) - target).norm() <= 1e-6 * size)
}

/// Installs the actuators of `specs` into `model` at the placed rest shape `x_rest`.
pub fn install(
    model: &mut Model,
    weave: &Weave,
    x_rest: &[f64],
    specs: &[ActuatorSpec],
) -> Result<Vec<InstalledActuator>, RobotError> {
    let mut out = Vec::new();
    for (s, spec) in specs.iter().enumerate() {
        let key = format!("actuators[{s}]");
        let a = resolve_hole(weave, &spec.from, &format!("{key}.from"))?;
        let b = resolve_hole(weave, &spec.to, &format!("{key}.to"))?;
        if a == b {
            return Err(RobotError::Invalid { key, reason: "both ends are the same hole".into() });
        }
        let mut pairs = vec![([a, b], false)];
        if spec.mirror {
            let ma = mirror_node(x_rest, a);
            let mb = mirror_node(x_rest, b);
            match (ma, mb) {
                (Some(ma), Some(mb)) if [ma, mb] != [a, b] && [mb, ma] != [a, b] => {
                    pairs.push(([ma, mb], true))
                }
                (Some(_), Some(_)) => {}
                _ => {
                    let node = if ma.is_none() { a } else { b };
                    return Err(RobotError::Invalid {
                        key: format!("{key}.mirror"),
                        reason: format!(
                            "no node of the rest shape lies at the mirror image (about the x-z \
                             plane) of hole node {node}: the rest shape is not mirror-symmetric \
                             (a multistable weave can form-find to an asymmetric equilibrium; \
                             see docs/validation.md, \"Solver knobs\")"
                        ),
                    });
                }
            }
        }
        for (nodes, mirrored) in pairs {
            let length = (node_position(x_rest, nodes[1]) - node_position(x_rest, nodes[0])).norm();
            let installed = spec.installed_length.unwrap_or(length);
            spec.spring.check_installed(installed).map_err(|e| {
                let field = match e.field {
                    "installed_length" => "installed_length".to_string(),
                    f => format!("spring.{f}"),
                };
                let reason = match spec.installed_length {
                    None if e.field == "installed_length" => format!(
                        "the hole distance in the rest shape (nodes {nodes:?}), {} m, is the \
                         default installed length and is below the spring's free length {} m: \
                         choose holes farther apart or a shorter spring",
                        crate::check::short(installed),
                        crate::check::short(spec.spring.free_length)
                    ),
                    _ => format!("{} {}", crate::check::short(e.value), e.reason),
                };
                RobotError::Invalid { key: format!("{key}.{field}"), reason }
            })?;
            let bar = ActiveBar::new(nodes, spec.spring, installed);
            let pull = spec.spring.pull_at(installed);
            out.push(InstalledActuator {
                nodes,
                installed_length: installed,
                rate: bar.rate(),
                hot_pull: pull,
                hot_stress: spec.spring.shear_stress(pull),
                spec: s,
                mirrored,
            });
            model.actuators.push(bar);
        }
    }
    Ok(out)
}
