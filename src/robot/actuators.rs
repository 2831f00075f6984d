//! SMA actuators between attachment points on the faces.
//!
//! Ends are addressed by face and face coordinates (`face = "zx", at = [1, 2]`, in grid
//! squares along the face's `u` and `v`), so the same physical point is found at every
//! refinement level. Integer coordinates are the grid-corner holes; any other point of the
//! face is interpolated from the nodes of its sub-square ([`super::attachment`]). An actuator
//! can be mirrored about the x-z plane of the placed robot (the paper's two SMAs are mirror
//! images): the mirror is taken in face coordinates. The installed length is the attachment
//! distance in the rest shape unless given: the paper pre-stretches the coil to exactly the
//! hole distance, so the cold SMA carries no force.

use super::attachment::{check_pad, locate, locate_pad, Located, Mirror};
use super::RobotError;
use crate::model::element::EndWeights;
use crate::model::{ActiveBar, CoilSpring, Model};
use crate::weave::Weave;
use serde::{Deserialize, Serialize};

/// A point on a named face: a hole at integer coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoleRef {
    /// Face name (for the corner: "xy", "yz", "zx").
    pub face: String,
    /// Face coordinates `[u, v]` along the face's `u` and `v` directions, in grid squares
    /// (`[i, j]` integers: the grid-corner hole).
    pub at: [f64; 2],
}

impl HoleRef {
    /// The hole at grid corner `(i, j)` of `face`.
    pub fn grid(face: &str, i: usize, j: usize) -> Self {
        Self { face: face.to_string(), at: [i as f64, j as f64] }
    }
}

/// `xy [0, 3]`, `zx [1.25, 2]`: the face and the shortest exact coordinates.
impl std::fmt::Display for HoleRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [u, v] = self.at.map(crate::check::short);
        write!(f, "{} [{u}, {v}]", self.face)
    }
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
    /// Side of the square bonded pad of each end, m (default 0: a point end). The end is
    /// the pad average of the face's bilinear interpolation over a square centred at the
    /// end's point, aligned with the face's `u`, `v` axes and clipped to the face
    /// ([`super::attachment::locate_pad`]); the mirror image has the same pad.
    #[serde(default)]
    pub pad: f64,
}

impl ActuatorSpec {
    /// The paper's SMA pair on the woven corner (`problems/woven_corner.toml`): from hole
    /// `xy [0, 3]` on the fold between the front face and the back-left face to `zx [1, 2]`,
    /// mirrored, the paper's coil, installed at the hole distance (35.53 mm).
    pub fn paper_corner() -> Self {
        Self {
            from: HoleRef::grid("xy", 0, 3),
            to: HoleRef::grid("zx", 1, 2),
            mirror: true,
            spring: CoilSpring::paper(),
            installed_length: None,
            pad: 0.0,
        }
    }
}

fn yes() -> bool {
    true
}

/// An installed actuator.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InstalledActuator {
    /// The ends on the faces (for a mirror image, the mirrored points).
    pub ends: [HoleRef; 2],
    /// The node of largest weight at each end (the hole's node at integer coordinates).
    pub nodes: [usize; 2],
    /// Installed length, m.
    pub installed_length: f64,
    /// Whether the installed length is the attachment distance in the rest shape (the
    /// default) rather than given.
    pub installed_at_distance: bool,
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
    /// `d at' / d at` of each end with respect to the spec's coordinates of the same end
    /// (identity for the spec's own actuator, the mirror's Jacobian for its image).
    #[serde(skip)]
    pub coordinate_map: [[[f64; 2]; 2]; 2],
    /// Weight rates of each end, `dw/du` and `dw/dv` per grid square (slot by slot of the
    /// end's attachment in the model).
    #[serde(skip)]
    pub weight_rates: [[EndWeights; 2]; 2],
}

/// Node of a hole (a face point at integer coordinates).
pub fn resolve_hole(weave: &Weave, hole: &HoleRef, key: &str) -> Result<usize, RobotError> {
    let at = locate(weave, hole, key)?.attachment;
    match at.weights().iter().position(|&w| w == 1.0) {
        Some(k) => Ok(at.nodes()[k]),
        None => Err(RobotError::Invalid {
            key: format!("{key}.at"),
            reason: format!("{:?} is not a grid corner (a hole): give integers", hole.at),
        }),
    }
}

/// One actuator to install: its two ends, resolved, and whether it is a mirror image.
struct Pair {
    ends: [HoleRef; 2],
    located: [Located; 2],
    map: [[[f64; 2]; 2]; 2],
    mirrored: bool,
}

/// The spec's own pair and, when asked, its mirror image (unless the actuator is its own
/// mirror image).
///
/// The mirror is exact on the lattice; the rest shape (placed, `x_rest`) must have it too, or
/// the image would not be the mirror image of the SMA: that is checked at both ends.
fn pairs(
    weave: &Weave,
    x_rest: &[f64],
    spec: &ActuatorSpec,
    key: &str,
) -> Result<Vec<Pair>, RobotError> {
    let pad_key = format!("{key}.pad");
    check_pad(spec.pad, &pad_key)?;
    let end = |hole: &HoleRef, which: &str| {
        locate_pad(weave, hole, spec.pad, &format!("{key}.{which}"), &pad_key)
    };
    let a = end(&spec.from, "from")?;
    let b = end(&spec.to, "to")?;
    let x = weave.model.reference_positions();
    let [pa, pb] = [&a, &b].map(|l| l.attachment.position(&x));
    let size = weave.faces.iter().map(|f| f.square_side).fold(0.0, f64::max);
    if (pa - pb).norm() <= 1e-9 * size {
        return Err(RobotError::Invalid {
            key: key.to_string(),
            reason: "both ends are the same point".into(),
        });
    }
    let identity = [[1.0, 0.0], [0.0, 1.0]];
    let mut out = vec![Pair {
        ends: [spec.from.clone(), spec.to.clone()],
        located: [a, b],
        map: [identity; 2],
        mirrored: false,
    }];
    if spec.mirror {
        let mirror = Mirror::new(weave)?;
        let (ma, map_a) = mirror.image(weave, &spec.from, &format!("{key}.from"))?;
        let (mb, map_b) = mirror.image(weave, &spec.to, &format!("{key}.to"))?;
        let la = end(&ma, "from")?;
        let lb = end(&mb, "to")?;
        let [qa, qb] = [&la, &lb].map(|l| l.attachment.position(&x));
        let same =
            |p: nalgebra::Vector3<f64>, q: nalgebra::Vector3<f64>| (p - q).norm() <= 1e-9 * size;
        if !((same(qa, pa) && same(qb, pb)) || (same(qa, pb) && same(qb, pa))) {
            check_symmetric_rest(x_rest, [&a, &la], &spec.from, key)?;
            check_symmetric_rest(x_rest, [&b, &lb], &spec.to, key)?;
            out.push(Pair {
                ends: [ma, mb],
                located: [la, lb],
                map: [map_a, map_b],
                mirrored: true,
            });
        }
    }
    Ok(out)
}

/// Whether an end and its mirror image are mirror images about the x-z plane in the placed
/// rest shape (to `1e-6` of the size of the shape).
fn check_symmetric_rest(
    x_rest: &[f64],
    [end, image]: [&Located; 2],
    hole: &HoleRef,
    key: &str,
) -> Result<(), RobotError> {
    let size = x_rest.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let p = end.attachment.position(x_rest);
    let q = image.attachment.position(x_rest);
    if (nalgebra::Vector3::new(p.x, -p.y, p.z) - q).norm() <= 1e-6 * size {
        return Ok(());
    }
    Err(RobotError::Invalid {
        key: format!("{key}.mirror"),
        reason: format!(
            "the rest shape is not mirror-symmetric (about the x-z plane) at {hole} (node {}): \
             the mirror-image SMA would not be its mirror image (a multistable weave can \
             form-find to an asymmetric equilibrium; see docs/validation.md, \"Solver knobs\")",
            end.attachment.main_node()
        ),
    })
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
        for pair in pairs(weave, x_rest, spec, &key)? {
            let ends = pair.located.map(|l| l.attachment);
            let length = (ends[1].position(x_rest) - ends[0].position(x_rest)).norm();
            let nodes = ends.map(|e| e.main_node());
            let installed = spec.installed_length.unwrap_or(length);
            spec.spring.check_installed(installed).map_err(|e| {
                let field = match e.field {
                    "installed_length" => "installed_length".to_string(),
                    f => format!("spring.{f}"),
                };
                let reason = match spec.installed_length {
                    None if e.field == "installed_length" => format!(
                        "the attachment distance in the rest shape (nodes {nodes:?}), {} m, is \
                         the default installed length and is below the spring's free length {} \
                         m: choose ends farther apart or a shorter spring",
                        crate::check::short(installed),
                        crate::check::short(spec.spring.free_length)
                    ),
                    _ => format!("{} {}", crate::check::short(e.value), e.reason),
                };
                RobotError::Invalid { key: format!("{key}.{field}"), reason }
            })?;
            let bar = ActiveBar::attached(ends, spec.spring, installed);
            let pull = spec.spring.pull_at(installed);
            out.push(InstalledActuator {
                ends: pair.ends,
                nodes,
                installed_length: installed,
                installed_at_distance: spec.installed_length.is_none(),
                rate: bar.rate(),
                hot_pull: pull,
                hot_stress: spec.spring.shear_stress(pull),
                spec: s,
                mirrored: pair.mirrored,
                coordinate_map: pair.map,
                weight_rates: pair.located.map(|l| l.weight_rates),
            });
            model.actuators.push(bar);
        }
    }
    Ok(out)
}
