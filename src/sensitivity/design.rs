//! Design parameters: a named, bounded scalar that changes a robot's model, how a value is
//! applied, and the direction in which it moves the model's element parameters and loads.
//!
//! The SMA springs, their attachment and the payload act on the assembled robot (the rest
//! shape is not form-found again): they enter only the loaded and gait states, never the rest
//! shape, since the cold SMAs are installed stress-free at their hole distance. The weave's
//! stiffness parameters ([`Parameter::weave`]) form-find again: the ribbon modulus scales
//! every element, which leaves the unloaded rest shape where it is, while the shear factor
//! moves it ([`super::rest_shape`]).
//!
//! **Coupled coils.** A closed-coil spring's coils touch at its free length, so its free
//! length `L` and coil count `n` move together. We use `n = n0 L / L0`, proportional to the
//! free length from the problem file's spring (`n0`, `L0`), so the file's spring is
//! reproduced exactly at its own free length; for the paper's coil this is the closed-coil
//! rule `n = L / d'` with `d' = 19 mm / 37 = 0.514 mm` (the wire is 0.51 mm: a quarter coil
//! of ends). The rate `K = G d^4 / (8 n D^3)` then falls as `1 / L`: `dK/dL = -K / L`.

use super::SensitivityError;
use crate::model::element::{EndWeights, ATTACHMENT_CAPACITY};
use crate::model::ActiveBar;
use crate::model::{ActuatorState, CoilSpring, Model};
use crate::robot::loading::tray_weights;
use crate::robot::{ActuatorSpec, Robot};
use serde::Serialize;

/// What a parameter is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ParameterKind {
    /// Free length of the springs of actuator spec `spec` (both mirror images), m.
    FreeLength {
        /// Index of the `[[actuators]]` entry.
        spec: usize,
        /// Coil count proportional to the free length (module notes) or fixed.
        coupled_coils: bool,
    },
    /// Installed (cold stress-free) length of actuator spec `spec`, m; pre-stretch is
    /// installed / free length.
    InstalledLength {
        /// Index of the `[[actuators]]` entry.
        spec: usize,
    },
    /// Wire diameter `d` of the springs of actuator spec `spec`, m: rate
    /// `K = G d^4 / (8 n D^3)` and wire stress `K_W 8 F D / (pi d^3)`.
    WireDiameter {
        /// Index of the `[[actuators]]` entry.
        spec: usize,
    },
    /// Mean coil diameter `D` of the springs of actuator spec `spec`, m.
    CoilDiameter {
        /// Index of the `[[actuators]]` entry.
        spec: usize,
    },
    /// Face coordinate `axis` (0 = u, 1 = v), in grid squares, of end `end` (0 = `from`,
    /// 1 = `to`) of actuator spec `spec`; its mirror image follows in mirrored coordinates.
    /// With the default installed length (the attachment distance in the rest shape) the
    /// installed length follows too.
    Attachment {
        /// Index of the `[[actuators]]` entry.
        spec: usize,
        /// 0 = `from`, 1 = `to`.
        end: usize,
        /// 0 = u, 1 = v.
        axis: usize,
    },
    /// Payload on the tray, multiple of the self-weight.
    Payload,
    /// Young's modulus of the ribbon, Pa: every bar and hinge stiffness is proportional to it
    /// (`crate::weave::calibration`), so the rest shape, an equilibrium without load, does not
    /// move: `R(X; c E) = c R(X; E)`.
    YoungsModulus,
    /// Weave shear factor `f`: the shear bars' stiffness is proportional to it; the rest
    /// shape moves ([`super::rest_shape`]).
    WeaveShearFactor,
    /// Ribbon thickness `t`, m: bars `~ t`, hinges `~ t^3` (bending `t^{8/3}` with the
    /// default bending scale), the ribbons' mass `~ t` and with it the self-weight and the
    /// payload (a multiple of it); the rest shape moves ([`super::rest_shape`]).
    RibbonThickness,
    /// Offset of the payload's centre from the tray centre along ground axis `axis`
    /// (0 = x, 1 = y), m (`crate::robot::loading`, the moment-matching kernel).
    LoadCentre {
        /// 0 = x (forward), 1 = y.
        axis: usize,
    },
}

/// From which side a derivative is taken ([`Parameter::side`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Smooth: both sides agree.
    Central,
    /// The derivative from above (`p + h`).
    Forward,
    /// The derivative from below (`p - h`).
    Backward,
}

/// A named design parameter with its reference spring (for coupled coils).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    /// Name in reports, e.g. `free_length[0]`, `payload`.
    pub name: String,
    /// What it is.
    pub kind: ParameterKind,
    /// The spring the coupled-coil rule is relative to (the robot's at creation).
    #[serde(skip)]
    reference: Option<CoilSpring>,
}

/// How one parameter moves a model: derivatives of element stiffnesses, of the actuators'
/// stress-free lengths and rates and of the external forces. An empty vector means no
/// change of that family.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelDirection {
    /// `d k_b / dp` per bar, N/m per unit of `p`.
    pub bar_stiffness: Vec<f64>,
    /// `d k_h / dp` per hinge, N m/rad per unit of `p`.
    pub hinge_stiffness: Vec<f64>,
    /// `d L0_a / dp` per actuator.
    pub actuator_rest: Vec<f64>,
    /// `d K_a / dp` per actuator, N/m per unit of `p`.
    pub actuator_rate: Vec<f64>,
    /// `d w / dp` of the interpolation weights of both ends, per actuator (the ends move on
    /// the mesh).
    pub actuator_ends: Vec<[EndWeights; 2]>,
    /// `d c / dp` per actuator of the wire stress per unit pull `c = K_W 8 D / (pi d^3)`,
    /// Pa/N per unit of `p`.
    pub actuator_stress_factor: Vec<f64>,
    /// `d f / dp` per DOF, N per unit of `p`.
    pub forces: Vec<f64>,
    /// `d X / dp` of the placed rest shape per DOF, m per unit of `p` (empty: it stays).
    pub rest: Vec<f64>,
}

fn spec_actuators(robot: &Robot, spec: usize) -> impl Iterator<Item = usize> + '_ {
    robot.actuators.iter().enumerate().filter(move |(_, a)| a.spec == spec).map(|(i, _)| i)
}

impl Parameter {
    /// The parameter `kind` of `robot`, named by kind and spec.
    pub fn new(robot: &Robot, kind: ParameterKind) -> Result<Self, SensitivityError> {
        let (name, reference) = match kind {
            ParameterKind::FreeLength { spec, .. }
            | ParameterKind::InstalledLength { spec }
            | ParameterKind::WireDiameter { spec }
            | ParameterKind::CoilDiameter { spec }
            | ParameterKind::Attachment { spec, .. } => {
                let first = spec_actuators(robot, spec).next().ok_or_else(|| {
                    SensitivityError::Parameter {
                        name: format!("actuators[{spec}]"),
                        reason: format!(
                            "the robot has {} actuator specs",
                            robot.actuators.iter().map(|a| a.spec + 1).max().unwrap_or(0)
                        ),
                    }
                })?;
                let name = match kind {
                    ParameterKind::FreeLength { coupled_coils: true, .. } => {
                        format!("free_length[{spec}]")
                    }
                    ParameterKind::FreeLength { .. } => format!("free_length_fixed_coils[{spec}]"),
                    ParameterKind::WireDiameter { .. } => format!("wire_diameter[{spec}]"),
                    ParameterKind::CoilDiameter { .. } => format!("coil_diameter[{spec}]"),
                    ParameterKind::Attachment { end, axis, .. } => format!(
                        "{}[{spec}].{}",
                        ["from", "to"][end.min(1)],
                        ["u", "v"][axis.min(1)]
                    ),
                    _ => format!("installed_length[{spec}]"),
                };
                (name, Some(robot.model.actuators[first].spring))
            }
            ParameterKind::Payload => ("payload".to_string(), None),
            ParameterKind::YoungsModulus => ("youngs_modulus".to_string(), None),
            ParameterKind::WeaveShearFactor => ("weave_shear_factor".to_string(), None),
            ParameterKind::RibbonThickness => ("ribbon_thickness".to_string(), None),
            ParameterKind::LoadCentre { axis } => {
                (format!("load_centre[{}]", ["x", "y"][axis.min(1)]), None)
            }
        };
        Ok(Self { name, kind, reference })
    }

    /// Every continuous parameter of the robot: per actuator spec, free length (coils
    /// coupled, and with the coil count fixed) and installed length; the payload and, under a payload, its centre.
    pub fn all(robot: &Robot) -> Vec<Self> {
        let specs = robot.actuators.iter().map(|a| a.spec + 1).max().unwrap_or(0);
        let mut out = Vec::new();
        for spec in 0..specs {
            for kind in [
                ParameterKind::FreeLength { spec, coupled_coils: true },
                ParameterKind::FreeLength { spec, coupled_coils: false },
                ParameterKind::InstalledLength { spec },
                ParameterKind::WireDiameter { spec },
                ParameterKind::CoilDiameter { spec },
            ] {
                out.extend(Self::new(robot, kind));
            }
            for (end, axis) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                out.extend(Self::new(robot, ParameterKind::Attachment { spec, end, axis }));
            }
        }
        out.extend(Self::new(robot, ParameterKind::Payload));
        if robot.loads.payload > 0.0 {
            for axis in 0..2 {
                out.extend(Self::new(robot, ParameterKind::LoadCentre { axis }));
            }
        }
        out
    }

    /// The weave's stiffness parameters: ribbon modulus, weave shear factor and ribbon
    /// thickness. Not among [`Parameter::all`]: they form-find the robot again at every
    /// evaluation.
    pub fn weave(robot: &Robot) -> Vec<Self> {
        [
            ParameterKind::YoungsModulus,
            ParameterKind::WeaveShearFactor,
            ParameterKind::RibbonThickness,
        ]
        .into_iter()
        .filter_map(|kind| Self::new(robot, kind).ok())
        .collect()
    }

    /// Whether a change moves the rest shape ([`super::rest_shape`]).
    pub fn moves_rest_shape(&self) -> bool {
        matches!(self.kind, ParameterKind::WeaveShearFactor | ParameterKind::RibbonThickness)
    }

    /// Smallest admissible value: 0 for the payload and a face coordinate, the floor 0.01
    /// for the weave shear factor, for a length or the modulus the smallest positive number
    /// (the spring checks say more), none for a load centre.
    pub fn lower_bound(&self) -> f64 {
        match self.kind {
            ParameterKind::WeaveShearFactor => crate::weave::calibration::MIN_WEAVE_SHEAR_FACTOR,
            ParameterKind::Payload | ParameterKind::Attachment { .. } => 0.0,
            ParameterKind::LoadCentre { .. } => f64::NEG_INFINITY,
            _ => f64::MIN_POSITIVE,
        }
    }

    /// Largest admissible value: the face's size for a face coordinate, 1 for the weave shear
    /// factor (the isotropic plate), none otherwise.
    pub fn upper_bound(&self, robot: &Robot) -> f64 {
        match self.attachment_face(robot) {
            Some((face, axis)) => face.squares[axis] as f64,
            None if self.kind == ParameterKind::WeaveShearFactor => 1.0,
            None => f64::INFINITY,
        }
    }

    /// The side from which the derivative is taken. Central except at a kink: a face
    /// coordinate on a sub-grid line, where the interpolation weights are continuous but
    /// their slope jumps. The end then lies in the sub-square above the line (below it at the
    /// face's far edge), and the derivative is the one-sided one from that side.
    pub fn side(&self, robot: &Robot) -> Side {
        let Some((face, axis)) = self.attachment_face(robot) else { return Side::Central };
        let c = self.value(robot) * face.refinement as f64;
        match (c == c.round(), self.value(robot) >= face.squares[axis] as f64) {
            (false, _) => Side::Central,
            (true, false) => Side::Forward,
            (true, true) => Side::Backward,
        }
    }

    fn attachment_face<'r>(&self, robot: &'r Robot) -> Option<(&'r crate::weave::Face, usize)> {
        let ParameterKind::Attachment { spec, end, axis } = self.kind else { return None };
        let hole = robot.specs.get(spec).map(|s| [&s.from, &s.to][end.min(1)])?;
        Some((robot.weave.face(&hole.face)?, axis.min(1)))
    }

    /// Size of a typical change: the value's magnitude, or where it is zero the natural
    /// unit (1 x self-weight for the payload, 1 mm for a load centre on a tray of a few
    /// millimetres).
    pub fn scale(&self, robot: &Robot) -> f64 {
        match (self.value(robot).abs(), self.kind) {
            // a grid square: a coordinate's magnitude says nothing of its scale
            (_, ParameterKind::Attachment { .. }) => 1.0,
            (v, _) if v > 0.0 => v,
            (_, ParameterKind::LoadCentre { .. }) => 1e-3,
            _ => 1.0,
        }
    }

    /// Current value in `robot`.
    pub fn value(&self, robot: &Robot) -> f64 {
        let first = |spec| spec_actuators(robot, spec).next().map(|i| &robot.model.actuators[i]);
        match self.kind {
            ParameterKind::FreeLength { spec, .. } => {
                first(spec).map_or(f64::NAN, |a| a.spring.free_length)
            }
            ParameterKind::InstalledLength { spec } => {
                first(spec).map_or(f64::NAN, |a| a.installed_length)
            }
            ParameterKind::WireDiameter { spec } => {
                first(spec).map_or(f64::NAN, |a| a.spring.wire_diameter)
            }
            ParameterKind::CoilDiameter { spec } => {
                first(spec).map_or(f64::NAN, |a| a.spring.coil_diameter)
            }
            ParameterKind::Attachment { spec, end, axis } => robot
                .specs
                .get(spec)
                .map_or(f64::NAN, |s| [&s.from, &s.to][end.min(1)].at[axis.min(1)]),
            ParameterKind::Payload => robot.loads.payload_multiple,
            ParameterKind::LoadCentre { axis } => robot.load.centre[axis],
            ParameterKind::YoungsModulus => robot.weave.calibration.youngs_modulus,
            ParameterKind::WeaveShearFactor => robot.weave.calibration.weave_shear_factor,
            ParameterKind::RibbonThickness => robot.weave.calibration.thickness,
        }
    }

    /// `robot` with this parameter set to `value` (rest shape kept): the problem file's
    /// actuator specs are changed and the actuators installed again.
    pub fn apply(&self, robot: &Robot, value: f64) -> Result<Robot, SensitivityError> {
        let mut r = robot.clone();
        match self.kind {
            ParameterKind::FreeLength { spec, coupled_coils } => {
                let reference = self.reference.unwrap_or_else(CoilSpring::paper);
                let s = spec_of(&mut r.specs, spec)?;
                s.spring.free_length = value;
                if coupled_coils {
                    s.spring.active_coils = reference.active_coils * value / reference.free_length;
                }
            }
            ParameterKind::InstalledLength { spec } => {
                spec_of(&mut r.specs, spec)?.installed_length = Some(value);
            }
            ParameterKind::WireDiameter { spec } => {
                spec_of(&mut r.specs, spec)?.spring.wire_diameter = value;
            }
            ParameterKind::CoilDiameter { spec } => {
                spec_of(&mut r.specs, spec)?.spring.coil_diameter = value;
            }
            ParameterKind::Attachment { spec, end, axis } => {
                let s = spec_of(&mut r.specs, spec)?;
                [&mut s.from, &mut s.to][end.min(1)].at[axis.min(1)] = value;
            }
            ParameterKind::Payload => return Ok(robot.with_payload(value)?),
            ParameterKind::LoadCentre { axis } => {
                let mut load = robot.load.clone();
                load.centre[axis] = value;
                return Ok(robot.with_load(&load)?);
            }
            ParameterKind::YoungsModulus
            | ParameterKind::WeaveShearFactor
            | ParameterKind::RibbonThickness => {
                let weave = match self.kind {
                    ParameterKind::YoungsModulus => robot.weave.with_youngs_modulus(value),
                    ParameterKind::WeaveShearFactor => robot.weave.with_weave_shear_factor(value),
                    _ => robot.weave.with_ribbon_thickness(value),
                };
                return Ok(robot.with_weave(weave.map_err(crate::robot::RobotError::from)?)?);
            }
        }
        r.reinstall_actuators()?;
        Ok(r)
    }

    /// How the parameter moves `model` (a state of `robot`: same actuators, each hot or
    /// cold) per unit of the parameter, at a fixed rest shape: where the parameter moves
    /// the rest shape, [`super::rest_shape::add_rest_terms`] adds what follows from it.
    pub fn direction(&self, robot: &Robot, model: &Model) -> ModelDirection {
        let na = model.actuators.len();
        let mut d = ModelDirection {
            actuator_rest: vec![0.0; na],
            actuator_rate: vec![0.0; na],
            actuator_ends: vec![[[0.0; ATTACHMENT_CAPACITY]; 2]; na],
            actuator_stress_factor: vec![0.0; na],
            forces: vec![0.0; model.dof_count()],
            ..Default::default()
        };
        match self.kind {
            ParameterKind::FreeLength { spec, coupled_coils } => {
                for i in spec_actuators(robot, spec) {
                    let a = &model.actuators[i];
                    if a.state == ActuatorState::Hot {
                        d.actuator_rest[i] = 1.0;
                    }
                    if coupled_coils {
                        d.actuator_rate[i] = -a.rate() / a.spring.free_length;
                    }
                }
            }
            ParameterKind::InstalledLength { spec } => {
                for i in spec_actuators(robot, spec) {
                    if model.actuators[i].state == ActuatorState::Cold {
                        d.actuator_rest[i] = 1.0;
                    }
                }
            }
            ParameterKind::WireDiameter { spec } | ParameterKind::CoilDiameter { spec } => {
                for i in spec_actuators(robot, spec) {
                    let s = &model.actuators[i].spring;
                    let (dc_dd, dc_dcoil) = s.stress_factor_derivatives();
                    // K ~ d^4 D^-3
                    (d.actuator_rate[i], d.actuator_stress_factor[i]) = match self.kind {
                        ParameterKind::WireDiameter { .. } => {
                            (4.0 * s.rate() / s.wire_diameter, dc_dd)
                        }
                        _ => (-3.0 * s.rate() / s.coil_diameter, dc_dcoil),
                    };
                }
            }
            ParameterKind::Attachment { spec, end, axis } => {
                for i in spec_actuators(robot, spec) {
                    let installed = &robot.actuators[i];
                    // the actuator's own coordinates of this end move by J e_axis
                    let map = installed.coordinate_map[end];
                    let rates = installed.weight_rates[end];
                    let dw: EndWeights = std::array::from_fn(|k| {
                        map[0][axis] * rates[0][k] + map[1][axis] * rates[1][k]
                    });
                    d.actuator_ends[i][end] = dw;
                    let a = &model.actuators[i];
                    if installed.installed_at_distance && a.state == ActuatorState::Cold {
                        // L_installed = |x_b - x_a| in the rest shape
                        d.actuator_rest[i] =
                            end_motion_along_axis(a, end, &dw, &robot.rest.positions);
                    }
                }
            }
            ParameterKind::YoungsModulus => {
                let e = robot.weave.calibration.youngs_modulus;
                d.bar_stiffness = model.bars.iter().map(|b| b.stiffness / e).collect();
                d.hinge_stiffness = model.hinges.iter().map(|h| h.stiffness / e).collect();
            }
            ParameterKind::WeaveShearFactor => {
                let f = robot.weave.calibration.weave_shear_factor;
                let shear = |b: &crate::model::Bar| b.kind == crate::model::BarKind::Shear;
                d.bar_stiffness = model
                    .bars
                    .iter()
                    .map(|b| if shear(b) { b.stiffness / f } else { 0.0 })
                    .collect();
            }
            ParameterKind::RibbonThickness => thickness_direction(robot, model, &mut d),
            ParameterKind::Payload | ParameterKind::LoadCentre { .. } => {
                let Ok(tray) = robot.weave.set("tray") else { return d };
                let q: Vec<[f64; 2]> = tray
                    .iter()
                    .map(|&t| [robot.model.nodes[t].x, robot.model.nodes[t].y])
                    .collect();
                let Ok((w, dw)) = tray_weights(&q, robot.load.centre) else { return d };
                for (k, &t) in tray.iter().enumerate() {
                    d.forces[3 * t + 2] -= match self.kind {
                        // P = p W: dF_i/dp = W w_i
                        ParameterKind::Payload => robot.loads.self_weight * w[k],
                        // dF_i/dd_axis = P dw_i/dd_axis
                        ParameterKind::LoadCentre { axis } => robot.loads.payload * dw[k][axis],
                        _ => 0.0,
                    };
                }
            }
        }
        d
    }
}

/// The thickness direction (see [`ParameterKind::RibbonThickness`]): `dk/dt = q k / t` with
/// `q` = 1 (bars), 3 (twisting hinges) or the bending exponent; the ribbons' mass
/// `dm_i/dt = (m_i - m_i^kit) / t` changes the weight `-m_i g` and the payload
/// `P = p g sum m_i` on the tray.
fn thickness_direction(robot: &Robot, model: &Model, d: &mut ModelDirection) {
    use crate::model::{HingeKind, STANDARD_GRAVITY};
    let c = &robot.weave.calibration;
    let t = c.thickness;
    d.bar_stiffness = model.bars.iter().map(|b| b.stiffness / t).collect();
    d.hinge_stiffness = model
        .hinges
        .iter()
        .map(|h| match h.kind {
            HingeKind::Bending => c.bending_thickness_exponent,
            _ => 3.0,
        } * h.stiffness
            / t)
        .collect();
    let fixed = &robot.weave.fixed_masses;
    let dm: Vec<f64> = model.masses.iter().zip(fixed).map(|(m, f)| (m - f) / t).collect();
    if robot.load.gravity {
        for (i, dm) in dm.iter().enumerate() {
            d.forces[3 * i + 2] -= dm * STANDARD_GRAVITY;
        }
    }
    let Ok(tray) = robot.weave.set("tray") else { return };
    let q: Vec<[f64; 2]> =
        tray.iter().map(|&n| [robot.model.nodes[n].x, robot.model.nodes[n].y]).collect();
    let Ok((w, _)) = tray_weights(&q, robot.load.centre) else { return };
    let d_payload = robot.loads.payload_multiple * STANDARD_GRAVITY * dm.iter().sum::<f64>();
    for (&n, w) in tray.iter().zip(w) {
        d.forces[3 * n + 2] -= d_payload * w;
    }
}

/// The change of the distance between the ends of `a` in configuration `x` when the weights
/// of end `end` change by `dw`: `e . (+-) sum_k dw_k x_k` (`+` for the second end).
pub fn end_motion_along_axis(a: &ActiveBar, end: usize, dw: &EndWeights, x: &[f64]) -> f64 {
    let [xa, xb] = a.end_positions(x);
    let e = (xb - xa) / (xb - xa).norm();
    let moved = a.ends[end].with_weights(dw);
    let sign = if end == 0 { -1.0 } else { 1.0 };
    sign * e.dot(&moved.position(x))
}

fn spec_of(specs: &mut [ActuatorSpec], spec: usize) -> Result<&mut ActuatorSpec, SensitivityError> {
    let count = specs.len();
    specs.get_mut(spec).ok_or_else(|| SensitivityError::Parameter {
        name: format!("actuators[{spec}]"),
        reason: format!("the robot has {count} actuator specs"),
    })
}
