//! One actuation cycle under the stick-slip rule (Tu & Filipov, "Fabrication ..."): while
//! the SMAs heat, the `heating` feet stick and the others slide; while they cool, the
//! `cooling` feet stick and the others slide. Each half is a quasi-static equilibrium path
//! (the active bars' stress-free length ramped between installed and free length) solved by
//! incremental Newton from the end of the previous half. The step is the motion of the feet
//! between the relaxed shapes before and after the cycle.

use super::motion::{FootFrame, PlanarMotion};
use super::supports::{ground_supports, minimum_slip, Foot, Slip};
use crate::model::{ActuatorState, Model};
use crate::solve::{
    solve_static, solve_through_limit_points, Equilibrium, NewtonSettings, SolveError,
    StaticProblem,
};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Which feet stick in each half of the cycle, by name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StickSlipRule {
    /// Feet that stick while the SMAs heat (contract).
    pub heating: Vec<String>,
    /// Feet that stick while the SMAs cool (relax).
    pub cooling: Vec<String>,
}

impl StickSlipRule {
    /// The paper's rule for the woven corner: the front foot sticks while heating, the back
    /// feet stick while cooling.
    pub fn corner() -> Self {
        Self {
            heating: vec!["front".into()],
            cooling: vec!["back_left".into(), "back_right".into()],
        }
    }
}

/// Settings of a gait computation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaitSettings {
    /// Newton settings of each half cycle.
    pub newton: NewtonSettings,
    /// Load increments over which the SMA stress-free length is ramped in each half.
    pub actuation_increments: usize,
}

impl Default for GaitSettings {
    fn default() -> Self {
        Self { newton: NewtonSettings::default(), actuation_increments: 1 }
    }
}

/// A gait that cannot be computed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum GaitError {
    /// A foot name in the rule is not a foot of the robot.
    #[error("gait.{half}: unknown foot '{name}' (the robot's feet are {known:?})")]
    UnknownFoot {
        /// "heating" or "cooling".
        half: &'static str,
        /// The name.
        name: String,
        /// Known names.
        known: Vec<String>,
    },
    /// An actuator index out of range.
    #[error("actuator {index} does not exist (the robot has {count})")]
    UnknownActuator {
        /// Index.
        index: usize,
        /// Count.
        count: usize,
    },
    /// A half cycle with contact (the friction model, or the rule with a rigid tray) did not
    /// solve.
    #[error("{half} half of the cycle with contact: {source}")]
    Contact {
        /// "heating" or "cooling".
        half: &'static str,
        /// Contact solver error.
        source: crate::contact::ContactError,
    },
    /// The snap of a half cycle lands with part of the robot below the ground: the rule's
    /// model has no ground contact, so the jump's equilibrium is not one the robot can take.
    #[error(
        "{half} half of the cycle: the snap-through at ramp fraction {lambda:.6} carries node \
         {node} {depth_mm:.2} mm below the ground (this gait model has no ground contact: the \
         weave snaps through the plane of its feet)",
        depth_mm = depth * 1e3
    )]
    SnapThroughGround {
        /// "heating" or "cooling".
        half: &'static str,
        /// Ramp fraction of the (first) snap.
        lambda: f64,
        /// The lowest node of the landing state.
        node: usize,
        /// Its depth below the ground plane `z = 0` of the feet, m.
        depth: f64,
        /// The landing state, m.
        positions: Vec<f64>,
    },
    /// A half cycle did not solve.
    #[error("{half} half of the cycle: {source}")]
    Solve {
        /// "heating" or "cooling".
        half: &'static str,
        /// Solver error.
        source: SolveError,
    },
}

/// Result of one cycle.
#[derive(Debug, Clone, Serialize)]
pub struct CycleResult {
    /// Actuated (hot) equilibrium.
    pub actuated: Equilibrium,
    /// Relaxed equilibrium at the end of the cycle.
    pub relaxed: Equilibrium,
    /// Motion of the feet frame over the whole cycle.
    pub motion: PlanarMotion,
    /// Motion of each foot during heating (x, y), m.
    pub heating_foot_motion: Vec<[f64; 2]>,
    /// Motion of each foot during cooling (x, y), m.
    pub cooling_foot_motion: Vec<[f64; 2]>,
    /// Largest |reaction| of the gauge components that remove the spin about the vertical
    /// (should be round-off: the closure exerts no force), N.
    pub gauge_reaction: f64,
    /// Minimum-slip placement of the actuated and of the relaxed state (none in the
    /// friction model).
    pub slips: [Slip; 2],
    /// Gait model `friction`: the feet's states in each half (which stuck); `None` under the
    /// rule, whose feet stick by name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<super::friction::FrictionHalves>,
}

/// Indices into `feet` of the feet named in `names` (a rule's `half`).
pub(crate) fn resolve(
    half: &'static str,
    names: &[String],
    feet: &[Foot],
) -> Result<Vec<usize>, GaitError> {
    names
        .iter()
        .map(|n| {
            feet.iter().position(|f| &f.name == n).ok_or_else(|| GaitError::UnknownFoot {
                half,
                name: n.clone(),
                known: feet.iter().map(|f| f.name.clone()).collect(),
            })
        })
        .collect()
}

pub(crate) fn foot_motion(feet: &[Foot], x0: &[f64], x1: &[f64]) -> Vec<[f64; 2]> {
    feet.iter()
        .map(|f| [x1[3 * f.node] - x0[3 * f.node], x1[3 * f.node + 1] - x0[3 * f.node + 1]])
        .collect()
}

fn half_cycle(
    half: &'static str,
    target: &Model,
    from: &Model,
    x0: &[f64],
    feet: &[Foot],
    stick: &[usize],
    settings: &GaitSettings,
) -> Result<(Equilibrium, f64, Slip), GaitError> {
    let (supports, gauge) = ground_supports(x0, feet, stick);
    let problem = StaticProblem {
        model: target,
        supports: &supports,
        start: from.parameters(),
        x0: x0.to_vec(),
    };
    let newton = NewtonSettings {
        increments: settings.actuation_increments.max(1),
        ..settings.newton.clone()
    };
    let mut eq =
        solve_ramp(&problem, &newton).map_err(|source| GaitError::Solve { half, source })?;
    above_ground_after_snap(half, x0, &eq)?;
    let gauge_reaction = gauge.map_or(0.0, |(f, axis)| eq.reactions[3 * feet[f].node + axis].abs());
    let slip = minimum_slip(x0, &mut eq.positions, feet, stick);
    Ok((eq, gauge_reaction, slip))
}

/// The relaxed equilibrium of the cold, loaded `model` standing on frictionless ground,
/// reached from `x0` with the loads ramped from zero, placed by minimum slip of the feet.
pub fn relax_on_ground(
    model: &Model,
    x0: &[f64],
    feet: &[Foot],
    settings: &NewtonSettings,
) -> Result<(Equilibrium, Slip), SolveError> {
    let (supports, _) = ground_supports(x0, feet, &[]);
    let mut problem = StaticProblem::loads_from_zero(model, &supports);
    problem.x0 = x0.to_vec();
    let mut eq = solve_ramp(&problem, settings)?;
    let slip = minimum_slip(x0, &mut eq.positions, feet, &[]);
    Ok((eq, slip))
}

/// Depth below the lowest node of the start, as a fraction of the model size, beyond which
/// a snap's landing state is taken to pass through the ground.
const GROUND_ALLOWANCE: f64 = 0.01;

/// After a snap (a limit point or a bifurcation passed): no node deeper below the ground
/// `z = 0` than the lowest one of the start, `x0`, plus [`GROUND_ALLOWANCE`] times the model
/// size. Without ground contact the jump's descent may turn the weave inside out through
/// the plane of its feet (the corner with SMAs xy [5, 5] - zx [1, 2], docs/robustness.md).
fn above_ground_after_snap(
    half: &'static str,
    x0: &[f64],
    eq: &Equilibrium,
) -> Result<(), GaitError> {
    let snaps = eq.stats.limit_points.iter().chain(&eq.stats.bifurcations);
    let Some(&lambda) = snaps.min_by(|a, b| a.total_cmp(b)) else {
        return Ok(());
    };
    let lowest = |x: &[f64]| {
        x.chunks_exact(3).map(|p| p[2]).enumerate().fold((0, f64::INFINITY), |m, (i, z)| {
            if z < m.1 {
                (i, z)
            } else {
                m
            }
        })
    };
    let floor = lowest(x0).1.min(0.0) - GROUND_ALLOWANCE * crate::model::model_size(x0);
    match lowest(&eq.positions) {
        (node, z) if z < floor => Err(GaitError::SnapThroughGround {
            half,
            lambda,
            node,
            depth: -z,
            positions: eq.positions.clone(),
        }),
        _ => Ok(()),
    }
}

/// [`solve_through_limit_points`] with `settings.limit_points`, else [`solve_static`].
fn solve_ramp(
    problem: &StaticProblem,
    settings: &NewtonSettings,
) -> Result<Equilibrium, SolveError> {
    if settings.limit_points {
        solve_through_limit_points(problem, settings)
    } else {
        solve_static(problem, settings)
    }
}

/// `model` with the actuators `heated` hot (the others as they are).
pub fn heated_model(model: &Model, heated: &[usize]) -> Result<Model, GaitError> {
    let mut hot = model.clone();
    for &a in heated {
        let count = hot.actuators.len();
        hot.actuators
            .get_mut(a)
            .ok_or(GaitError::UnknownActuator { index: a, count })?
            .set_state(ActuatorState::Hot);
    }
    Ok(hot)
}

/// Runs one cycle from the relaxed equilibrium `x_relaxed` of the cold, loaded `model`,
/// heating the actuators with indices `heated`.
pub fn actuation_cycle(
    model: &Model,
    x_relaxed: &[f64],
    feet: &[Foot],
    frame: &FootFrame,
    rule: &StickSlipRule,
    heated: &[usize],
    settings: &GaitSettings,
) -> Result<CycleResult, GaitError> {
    let half = |stage, target: &Model, from: &Model, x0: &[f64], stick: &[usize]| {
        half_cycle(stage, target, from, x0, feet, stick, settings)
    };
    rule_cycle(model, x_relaxed, (feet, frame), rule, heated, &half)
}

/// One half cycle's solve: `(stage, target, from, x0, stick)` gives the equilibrium, the
/// gauge reaction and the minimum-slip placement.
pub(crate) type HalfSolve<'a> = dyn Fn(
        &'static str,
        &Model,
        &Model,
        &[f64],
        &[usize],
    ) -> Result<(Equilibrium, f64, Slip), GaitError>
    + 'a;

/// A cycle under the stick-slip rule with the half cycles solved by `half` (point loads or
/// the rigid tray).
pub(crate) fn rule_cycle(
    model: &Model,
    x_relaxed: &[f64],
    (feet, frame): (&[Foot], &FootFrame),
    rule: &StickSlipRule,
    heated: &[usize],
    half: &HalfSolve<'_>,
) -> Result<CycleResult, GaitError> {
    let stick_hot = resolve("heating", &rule.heating, feet)?;
    let stick_cold = resolve("cooling", &rule.cooling, feet)?;
    let hot = heated_model(model, heated)?;
    let (actuated, g1, s1) = half("heating", &hot, model, x_relaxed, &stick_hot)?;
    let (relaxed, g2, s2) = half("cooling", model, &hot, &actuated.positions, &stick_cold)?;
    Ok(CycleResult {
        motion: PlanarMotion::between(frame, x_relaxed, &relaxed.positions),
        heating_foot_motion: foot_motion(feet, x_relaxed, &actuated.positions),
        cooling_foot_motion: foot_motion(feet, &actuated.positions, &relaxed.positions),
        gauge_reaction: g1.max(g2),
        slips: [s1, s2],
        friction: None,
        actuated,
        relaxed,
    })
}
