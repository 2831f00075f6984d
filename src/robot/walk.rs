//! Straight locomotion of an assembled robot: the relaxed shape under load, then actuation
//! cycles under the stick-slip rule (`gait.model = "rule"`, the default) or with frictional
//! feet (`"friction"`, [`crate::gait::friction_cycle`]); the step size is the feet frame's
//! motion per cycle, read out the same way in both models.

pub use super::friction::{FootFriction, FrictionSpec, FrictionSpecError, GaitModel};
use super::{Robot, RobotError};
use crate::contact::{ContactSettings, RigidTray};
use crate::gait::{
    actuation_cycle, actuation_cycle_with_tray, friction_cycle_with_tray, relax_on_ground,
    relax_on_ground_with_tray, tray_equilibrium, CycleResult, GaitSettings, Orbit, PeriodSearch,
    PlanarMotion, StickSlipRule,
};
use crate::solve::{Equilibrium, NewtonSettings};
use serde::{Deserialize, Serialize};

/// Gait section of a problem file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaitSpec {
    /// Which model decides the sticking feet: `rule` (default; `heating`, `cooling`) or
    /// `friction` (the coefficients `friction`; `heating`, `cooling` are then only the rule
    /// the result is compared with).
    pub model: GaitModel,
    /// Friction coefficients of the feet (required by, and only allowed with, `friction`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionSpec>,
    /// Feet that stick while heating (default: the paper's rule for the corner, `["front"]`).
    pub heating: Vec<String>,
    /// Feet that stick while cooling (default `["back_left", "back_right"]`).
    pub cooling: Vec<String>,
    /// Indices of the actuators heated in each cycle (default: all; one of a mirror pair steers).
    pub heated: Option<Vec<usize>>,
    /// Fewest cycles walked before the walk looks for its periodic orbit (default 2: the
    /// first starts from the frictionless relaxed shape).
    pub cycles: usize,
    /// Most cycles walked: a gait that has not repeated by then is
    /// [`RobotError::NotPeriodic`], never a step (default 20).
    pub max_cycles: usize,
    /// Longest period sought (default 4): the walk stops at the first cycle whose relaxed
    /// state repeats one of the `max_period` before it ([`crate::gait::periodic`]).
    pub max_period: usize,
    /// Largest mismatch of a repeated state, relative to the period's translation
    /// (default 1e-3).
    pub period_tolerance: f64,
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
            model: GaitModel::Rule,
            friction: None,
            heating: rule.heating,
            cooling: rule.cooling,
            heated: None,
            cycles: 2,
            max_cycles: 20,
            max_period: PeriodSearch::default().max_period,
            period_tolerance: PeriodSearch::default().tolerance,
            actuation_increments: 1,
        }
    }
}

/// Most cycles one walk runs (each keeps its two states: about `100 x nodes` bytes).
pub const MAX_CYCLES: usize = 10_000;

/// Longest period a walk may look for.
pub const MAX_PERIOD: usize = 64;

/// Most increments the SMA ramp of a half cycle may start with.
pub const MAX_ACTUATION_INCREMENTS: usize = 1_000;

impl GaitSpec {
    /// The friction keys: coefficients present exactly with `model = "friction"`, each
    /// finite and `>= 0`.
    pub fn validate_friction(&self) -> Result<(), FrictionSpecError> {
        match (self.model, &self.friction) {
            (GaitModel::Rule, None) => Ok(()),
            (GaitModel::Rule, Some(_)) => Err(FrictionSpecError::Unused),
            (GaitModel::Friction, None) => Err(FrictionSpecError::Missing),
            (GaitModel::Friction, Some(f)) => f.validate(),
        }
    }

    /// Range checks that need no robot: the friction keys ([`Self::validate_friction`]),
    /// counts within their limits, `heated` non-empty and without repeats.
    pub fn validate(&self) -> Result<(), String> {
        self.validate_friction().map_err(|e| e.to_string())?;
        crate::check::count_in("gait.cycles", self.cycles, 1, MAX_CYCLES)?;
        crate::check::count_in("gait.max_cycles", self.max_cycles, self.cycles, MAX_CYCLES)?;
        crate::check::count_in("gait.max_period", self.max_period, 1, MAX_PERIOD)?;
        if !(self.period_tolerance > 0.0 && self.period_tolerance < 1.0) {
            return Err(format!(
                "gait.period_tolerance = {} is out of range: 0 < period_tolerance < 1 (a \
                 fraction of the period's step)",
                self.period_tolerance
            ));
        }
        crate::check::count_in(
            "gait.actuation_increments",
            self.actuation_increments,
            1,
            MAX_ACTUATION_INCREMENTS,
        )?;
        if let Some(h) = &self.heated {
            if h.is_empty() {
                return Err("gait.heated = [] heats no actuator: list at least one actuator \
                            index, or omit the key to heat them all"
                    .into());
            }
            if let Some((k, a)) = h.iter().enumerate().find(|(k, a)| h[..*k].contains(a)) {
                return Err(format!("gait.heated[{k}] = {a} repeats an actuator index"));
            }
        }
        Ok(())
    }

    /// How the walk looks for its periodic orbit.
    pub fn period_search(&self) -> PeriodSearch {
        PeriodSearch { max_period: self.max_period, tolerance: self.period_tolerance }
    }

    /// The actuators heated each cycle on a robot with `count` actuators (all by default).
    pub fn heated_actuators(&self, count: usize) -> Result<Vec<usize>, String> {
        if count == 0 {
            return Err("the robot has no SMA actuators, so it cannot step: add an \
                        [[actuators]] section (see problems/)"
                .into());
        }
        match &self.heated {
            None => Ok((0..count).collect()),
            Some(h) => match h.iter().enumerate().find(|(_, &a)| a >= count) {
                Some((k, a)) => Err(format!(
                    "gait.heated[{k}] = {a} is out of range: the robot has {count} actuators \
                     (0 to {})",
                    count - 1
                )),
                None => Ok(h.clone()),
            },
        }
    }
}

/// The outcome of walking.
#[derive(Debug, Clone, Serialize)]
pub struct Walk {
    /// Relaxed equilibrium under load before the first cycle.
    pub loaded: Equilibrium,
    /// Its minimum-slip placement.
    pub loaded_slip: crate::gait::Slip,
    /// Every cycle walked, the transient ones first.
    pub cycles: Vec<CycleResult>,
    /// The periodic orbit the walk settled into.
    pub orbit: Orbit,
}

impl Walk {
    /// The gait's motion per cycle: the mean over one period of the orbit (step, L1,
    /// theta1, theta2).
    pub fn motion(&self) -> PlanarMotion {
        self.orbit.mean
    }

    /// The cycles of the last period walked.
    pub fn period_cycles(&self) -> &[CycleResult] {
        &self.cycles[self.orbit.last_period(self.cycles.len())]
    }

    /// One line on the orbit: `period 2 after 1 transient cycle (4 walked)`.
    pub fn orbit_summary(&self) -> String {
        let o = &self.orbit;
        let s = |n: usize| if n == 1 { "" } else { "s" };
        format!(
            "period {} after {} transient cycle{} ({} walked)",
            o.period,
            o.transient,
            s(o.transient),
            self.cycles.len()
        )
    }

    /// Equilibrium states solved: the loaded one, then the actuated and the relaxed one of
    /// each cycle.
    pub fn states(&self) -> usize {
        1 + 2 * self.cycles.len()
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

/// A robot's gait ready to run cycles one at a time: the stick-slip rule (or the feet's
/// friction) and the settings of a [`GaitSpec`]. [`walk`] and
/// [`crate::robot::path::integrate`] chain its cycles.
#[derive(Debug, Clone)]
pub struct Stepper<'r> {
    robot: &'r Robot,
    rule: StickSlipRule,
    friction: Option<FrictionSpec>,
    contact: ContactSettings,
    settings: GaitSettings,
    newton: NewtonSettings,
    tray: Option<RigidTray>,
}

/// Settings of the contact solves of a friction cycle: the robot's (`[solver.contact]`),
/// with the SMA ramp of each half in `actuation_increments` increments.
pub fn friction_settings(robot: &Robot, gait: &GaitSpec) -> ContactSettings {
    ContactSettings { increments: gait.actuation_increments.max(1), ..robot.contact.clone() }
}

impl<'r> Stepper<'r> {
    /// The gait `gait` of `robot` with the Newton settings `newton` (checked: see
    /// [`GaitSpec::validate`]).
    pub fn new(
        robot: &'r Robot,
        gait: &GaitSpec,
        newton: &NewtonSettings,
    ) -> Result<Self, RobotError> {
        gait.validate_friction()?;
        gait.validate().map_err(RobotError::OutOfRange)?;
        let friction = match gait.model {
            GaitModel::Rule => None,
            GaitModel::Friction => gait.friction.clone(),
        };
        if let Some(f) = &friction {
            f.check_feet(&robot.feet)?;
        }
        Ok(Self {
            robot,
            rule: StickSlipRule { heating: gait.heating.clone(), cooling: gait.cooling.clone() },
            friction,
            contact: friction_settings(robot, gait),
            tray: robot.tray.clone(),
            settings: GaitSettings {
                newton: newton.clone(),
                actuation_increments: gait.actuation_increments,
            },
            newton: newton.clone(),
        })
    }

    /// The relaxed equilibrium under load on frictionless ground, from the rest shape, and its
    /// minimum-slip placement: where the first cycle starts.
    pub fn loaded(&self) -> Result<(Equilibrium, crate::gait::Slip), RobotError> {
        let r = self.robot;
        let stage = "relaxed shape under load";
        if let Some(tray) = &self.tray {
            let settings = ContactSettings { increments: 1, ..self.contact.clone() };
            let (eq, slip) =
                relax_on_ground_with_tray(&r.model, &r.rest.positions, &r.feet, tray, &settings)
                    .map_err(|source| RobotError::Contact { stage, source })?;
            return Ok((tray_equilibrium(&eq), slip));
        }
        relax_on_ground(&r.model, &r.rest.positions, &r.feet, &self.newton)
            .map_err(|source| RobotError::Solve { stage, source })
    }

    /// The gait model of the stepper.
    pub fn model(&self) -> GaitModel {
        if self.friction.is_some() {
            GaitModel::Friction
        } else {
            GaitModel::Rule
        }
    }

    /// One actuation cycle from the relaxed positions `start`, heating the actuators
    /// `heated` (indices into the robot's actuators). Friction model: the feet's forward
    /// direction is the centreline at `start`, and the lagged normals start from a predictor
    /// solve ([`Self::cycle_after`] passes the previous cycle's).
    pub fn cycle(&self, start: &[f64], heated: &[usize]) -> Result<CycleResult, RobotError> {
        self.cycle_after(start, heated, None)
    }

    /// [`Self::cycle`] after the cycle `previous` (its end contacts start the friction
    /// model's lagged normals; the rule ignores it).
    pub fn cycle_after(
        &self,
        start: &[f64],
        heated: &[usize],
        previous: Option<&CycleResult>,
    ) -> Result<CycleResult, RobotError> {
        let r = self.robot;
        let Some(friction) = &self.friction else {
            if let Some(tray) = &self.tray {
                return Ok(actuation_cycle_with_tray(
                    &r.model,
                    start,
                    &r.feet,
                    &r.frame,
                    &self.rule,
                    heated,
                    tray,
                    &self.contact,
                )?);
            }
            return Ok(actuation_cycle(
                &r.model,
                start,
                &r.feet,
                &r.frame,
                &self.rule,
                heated,
                &self.settings,
            )?);
        };
        let h = r.frame.heading(start);
        let ground = friction.ground(&r.feet, [h.x, h.y]);
        let contacts = previous.and_then(|c| c.friction.as_ref()).map(|f| &f.end_contacts[..]);
        Ok(friction_cycle_with_tray(
            &r.model,
            start,
            &ground,
            &r.frame,
            heated,
            contacts,
            self.tray.as_ref(),
            &self.contact,
        )?)
    }
}

/// Relaxes `robot` under its load and runs the gait to its periodic orbit: at least
/// `gait.cycles` cycles, at most `gait.max_cycles`, stopping at the first cycle whose relaxed
/// state repeats one of the `gait.max_period` before it ([`crate::gait::periodic`]). A gait
/// that does not repeat is [`RobotError::NotPeriodic`].
pub fn walk(robot: &Robot, gait: &GaitSpec, newton: &NewtonSettings) -> Result<Walk, RobotError> {
    let search = gait.period_search();
    let mut orbit = None;
    let transient = walk_while(robot, gait, newton, &mut |loaded, cycles| {
        if cycles.len() < gait.cycles {
            return true;
        }
        let states: Vec<&[f64]> = std::iter::once(loaded)
            .chain(cycles.iter().map(|c| c.relaxed.positions.as_slice()))
            .collect();
        let motions: Vec<PlanarMotion> = cycles.iter().map(|c| c.motion).collect();
        orbit = search.orbit(&states, &motions, crate::model::model_size(loaded));
        orbit.is_none() && cycles.len() < gait.max_cycles
    })?;
    match orbit {
        Some(orbit) => Ok(Walk {
            loaded: transient.loaded,
            loaded_slip: transient.loaded_slip,
            cycles: transient.cycles,
            orbit,
        }),
        None => Err(RobotError::NotPeriodic {
            cycles: transient.cycles.len(),
            max_period: gait.max_period,
            last_steps: transient
                .cycles
                .iter()
                .rev()
                .take(8)
                .rev()
                .map(|c| c.motion.step)
                .collect(),
        }),
    }
}

/// The loaded state and the cycles of a walk that is not asked for its orbit.
#[derive(Debug, Clone, Serialize)]
pub struct Cycles {
    /// Relaxed equilibrium under load before the first cycle.
    pub loaded: Equilibrium,
    /// Its minimum-slip placement.
    pub loaded_slip: crate::gait::Slip,
    /// The cycles walked.
    pub cycles: Vec<CycleResult>,
}

/// The first `count` cycles of the gait, periodic or not: for comparing single cycles of two
/// gait models, or for looking at a transient. A step read from them is not the gait's step
/// ([`walk`] is).
pub fn walk_cycles(
    robot: &Robot,
    gait: &GaitSpec,
    newton: &NewtonSettings,
    count: usize,
) -> Result<Cycles, RobotError> {
    crate::check::count_in("cycles", count, 1, MAX_CYCLES).map_err(RobotError::OutOfRange)?;
    walk_while(robot, gait, newton, &mut |_, cycles| cycles.len() < count)
}

/// Relaxes `robot` under its load and runs cycles while `more(loaded, cycles)` says so.
fn walk_while(
    robot: &Robot,
    gait: &GaitSpec,
    newton: &NewtonSettings,
    more: &mut dyn FnMut(&[f64], &[CycleResult]) -> bool,
) -> Result<Cycles, RobotError> {
    let stepper = Stepper::new(robot, gait, newton)?;
    let heated =
        gait.heated_actuators(robot.model.actuators.len()).map_err(RobotError::OutOfRange)?;
    let (loaded, loaded_slip) = stepper.loaded()?;
    let mut cycles: Vec<CycleResult> = Vec::new();
    loop {
        let start = cycles.last().map_or(&loaded.positions, |c| &c.relaxed.positions);
        let c = stepper.cycle_after(start, &heated, cycles.last())?;
        cycles.push(c);
        if !more(&loaded.positions, &cycles) {
            return Ok(Cycles { loaded, loaded_slip, cycles });
        }
    }
}
