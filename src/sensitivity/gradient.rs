//! The exact gradients of a walk's functionals with respect to design parameters: the
//! reverse sweep of the gait model the walk uses, the stick-slip rule ([`super::gait`]) or
//! frictional feet ([`super::friction_gait`]).

use super::design::Parameter;
use super::functional::Functional;
use super::SensitivityError;
use crate::model::HingeLaw;
use crate::robot::{walk, GaitModel, GaitSpec, Robot, Walk};
use crate::solve::NewtonSettings;
use serde::Serialize;

/// Gradients of a walk's functionals (those of the cycles over the orbit's period) with
/// respect to parameters.
#[derive(Debug, Clone, Serialize)]
pub struct GaitGradient {
    /// Parameter names, in column order.
    pub parameters: Vec<String>,
    /// Parameter values at which the gradient is taken.
    pub values: Vec<f64>,
    /// Functionals, in row order.
    pub functionals: Vec<Functional>,
    /// Functional values.
    pub functional_values: Vec<f64>,
    /// `gradient[f][p] = dJ_f / dp_p`.
    pub gradient: Vec<Vec<f64>>,
    /// The orbit the walk settled into.
    pub orbit: crate::gait::Orbit,
    /// Equilibrium states of the walk (loaded, then actuated and relaxed per cycle).
    pub states: usize,
    /// The walk itself (not serialized).
    #[serde(skip)]
    pub walk: Walk,
}

/// Walks `robot` and returns the exact gradients of `functionals` (read over the orbit's
/// period) with respect to `parameters`, by one reverse sweep per functional over every
/// state walked.
pub fn gait_gradient(
    robot: &Robot,
    gait: &GaitSpec,
    newton: &NewtonSettings,
    parameters: &[Parameter],
    functionals: &[Functional],
) -> Result<GaitGradient, SensitivityError> {
    if robot.tray.is_some() {
        return Err(crate::robot::RobotError::Invalid {
            key: "load.tray".into(),
            reason: "the adjoint covers the payload as point loads on the tray nodes; \
                     through the rigid tray's contact it is not implemented"
                .into(),
        }
        .into());
    }
    let body = gait.friction.as_ref().map(|f| f.body_law());
    if body.is_some_and(|law| law != crate::contact::FrictionLaw::Frictionless) {
        return Err(crate::robot::RobotError::Invalid {
            key: "gait.friction.body".into(),
            reason: "the adjoint covers friction at the feet; on the rest of the weave it is \
                     not implemented"
                .into(),
        }
        .into());
    }
    if let Some(h) = robot.model.hinges.iter().position(|h| h.law != HingeLaw::Linear) {
        return Err(SensitivityError::NonlinearHingeLaw { hinge: h });
    }
    let w = walk(robot, gait, newton)?;
    let gradient = match gait.model {
        GaitModel::Rule => super::gait::rule_sweep(robot, gait, &w, parameters, functionals)?,
        GaitModel::Friction => {
            super::friction_gait::sweep(robot, gait, &w, parameters, functionals)?
        }
    };
    Ok(GaitGradient::new(robot, gait, w, parameters, functionals, gradient))
}

impl GaitGradient {
    fn new(
        robot: &Robot,
        gait: &GaitSpec,
        w: Walk,
        parameters: &[Parameter],
        functionals: &[Functional],
        gradient: Vec<Vec<f64>>,
    ) -> Self {
        Self {
            parameters: parameters.iter().map(|p| p.name.clone()).collect(),
            values: parameters.iter().map(|p| p.value(robot)).collect(),
            functionals: functionals.to_vec(),
            functional_values: functionals.iter().map(|f| f.of(robot, gait, &w)).collect(),
            gradient,
            orbit: w.orbit,
            states: w.states(),
            walk: w,
        }
    }
}
