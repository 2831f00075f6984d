//! Straight locomotion of an assembled robot: the relaxed shape under load, then actuation
//! cycles under the stick-slip rule; the step size is the feet frame's motion per cycle.

use super::{Robot, RobotError};
use crate::gait::{
    actuation_cycle, relax_on_ground, CycleResult, GaitSettings, PlanarMotion, StickSlipRule,
};
use crate::solve::{Equilibrium, NewtonSettings};
use serde::{Deserialize, Serialize};

/// Gait section of a problem file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaitSpec {
    /// Feet that stick while heating (default: the paper's rule for the corner, `["front"]`).
    pub heating: Vec<String>,
    /// Feet that stick while cooling (default `["back_left", "back_right"]`).
    pub cooling: Vec<String>,
    /// Indices of the actuators heated in each cycle (default: all; one of a mirror pair steers).
    pub heated: Option<Vec<usize>>,
    /// Number of cycles (default 2: the first starts from the frictionless relaxed shape, the
    /// second is periodic).
    pub cycles: usize,
    /// Load increments the SMA ramp of each half cycle starts with (default 1: the whole
    /// ramp in one Newton solve, halved adaptively where that fails). 1 and 4 give the same
    /// steps to 1e-9 for the five robots from 0 to 70 x self-weight (docs/validation.md), 1
    /// in half the Newton iterations; more increments follow the path more closely, which
    /// only matters where the actuated shape is not unique.
    pub actuation_increments: usize,
}

impl Default for GaitSpec {
    fn default() -> Self {
        let rule = StickSlipRule::corner();
        Self {
            heating: rule.heating,
            cooling: rule.cooling,
            heated: None,
            cycles: 2,
            actuation_increments: 1,
        }
    }
}

/// The outcome of walking.
#[derive(Debug, Clone, Serialize)]
pub struct Walk {
    /// Relaxed equilibrium under load before the first cycle.
    pub loaded: Equilibrium,
    /// Every cycle.
    pub cycles: Vec<CycleResult>,
}

impl Walk {
    /// Motion of the last (periodic) cycle.
    pub fn motion(&self) -> PlanarMotion {
        self.cycles.last().map(|c| c.motion).unwrap_or(PlanarMotion {
            step: 0.0,
            l1: 0.0,
            theta1: 0.0,
            theta2: 0.0,
        })
    }

    /// Newton iterations over all solves.
    pub fn iterations(&self) -> usize {
        self.loaded.stats.iterations
            + self
                .cycles
                .iter()
                .map(|c| c.actuated.stats.iterations + c.relaxed.stats.iterations)
                .sum::<usize>()
    }

    /// Converged load increments over all solves.
    pub fn increments(&self) -> usize {
        self.loaded.stats.increments
            + self
                .cycles
                .iter()
                .map(|c| c.actuated.stats.increments + c.relaxed.stats.increments)
                .sum::<usize>()
    }
}

/// Relaxes `robot` under its load and runs the gait.
pub fn walk(robot: &Robot, gait: &GaitSpec, newton: &NewtonSettings) -> Result<Walk, RobotError> {
    if gait.cycles == 0 {
        return Err(RobotError::Invalid {
            key: "gait.cycles".into(),
            reason: "must be at least 1".into(),
        });
    }
    let loaded = relax_on_ground(&robot.model, &robot.rest.positions, &robot.feet, newton)
        .map_err(|source| RobotError::Solve { stage: "relaxed shape under load", source })?;
    let heated: Vec<usize> =
        gait.heated.clone().unwrap_or_else(|| (0..robot.model.actuators.len()).collect());
    let rule = StickSlipRule { heating: gait.heating.clone(), cooling: gait.cooling.clone() };
    let settings =
        GaitSettings { newton: newton.clone(), actuation_increments: gait.actuation_increments };
    let mut cycles: Vec<CycleResult> = Vec::with_capacity(gait.cycles);
    for _ in 0..gait.cycles {
        let start = cycles.last().map_or(&loaded.positions, |c| &c.relaxed.positions);
        let c = actuation_cycle(
            &robot.model,
            start,
            &robot.feet,
            &robot.frame,
            &rule,
            &heated,
            &settings,
        )
        .map_err(|e| RobotError::Invalid { key: "gait".into(), reason: e.to_string() })?;
        cycles.push(c);
    }
    Ok(Walk { loaded, cycles })
}
