//! Problem files (TOML): which robot, its actuators, load, gait, sweeps and solver settings.
//! Unknown keys are errors; every message names the key (with line and column) and why.
//! The paper's woven corner is embedded as the default problem (`problems/woven_corner.toml`).

use super::SceneError;
use crate::robot::{ActuatorSpec, GaitSpec, LoadSpec, PathSpec};
use crate::solve::NewtonSettings;
use crate::weave::{
    build_corner, build_crawler, build_cube, build_dog, build_walker, CornerSpec, CubeSpec,
    LeggedSpec, Weave, WeaveError,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The embedded default problem: the paper's woven corner.
pub const DEFAULT_PROBLEM: &str = include_str!("../../problems/woven_corner.toml");

/// Which generator builds the robot, with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum RobotSpec {
    /// The woven corner (`[robot.corner]`).
    Corner(CornerSpec),
    /// The woven cube (`[robot.cube]`), body-driven.
    Cube(CubeSpec),
    /// The two-legged woven walker (`[robot.walker]`), limb-driven.
    Walker(LeggedSpec),
    /// The three-legged woven crawler (`[robot.crawler]`), limb-driven.
    Crawler(LeggedSpec),
    /// The four-legged woven dog (`[robot.dog]`), limb-driven.
    Dog(LeggedSpec),
}

impl RobotSpec {
    /// Generator name.
    pub fn kind(&self) -> &'static str {
        match self {
            RobotSpec::Corner(_) => "corner",
            RobotSpec::Cube(_) => "cube",
            RobotSpec::Walker(_) => "walker",
            RobotSpec::Crawler(_) => "crawler",
            RobotSpec::Dog(_) => "dog",
        }
    }

    /// The same robot at refinement `m` (each grid square split `m x m`).
    pub fn with_refinement(&self, m: usize) -> Self {
        let mut spec = self.clone();
        match &mut spec {
            RobotSpec::Corner(c) => c.refinement = m,
            RobotSpec::Cube(c) => c.weave.refinement = m,
            RobotSpec::Walker(l) | RobotSpec::Crawler(l) | RobotSpec::Dog(l) => {
                l.weave.refinement = m
            }
        }
        spec
    }

    /// The refinement level `m`.
    pub fn refinement(&self) -> usize {
        match self {
            RobotSpec::Corner(c) => c.refinement,
            RobotSpec::Cube(c) => c.weave.refinement,
            RobotSpec::Walker(l) | RobotSpec::Crawler(l) | RobotSpec::Dog(l) => l.weave.refinement,
        }
    }

    /// Runs the generator.
    pub fn build(&self) -> Result<Weave, WeaveError> {
        match self {
            RobotSpec::Corner(spec) => build_corner(spec),
            RobotSpec::Cube(spec) => build_cube(spec),
            RobotSpec::Walker(spec) => build_walker(spec),
            RobotSpec::Crawler(spec) => build_crawler(spec),
            RobotSpec::Dog(spec) => build_dog(spec),
        }
    }
}

/// Step size against payload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Payload multiples of the self-weight.
    pub payloads: Vec<f64>,
}

impl Default for SweepSpec {
    fn default() -> Self {
        Self { payloads: (0..=7).map(|i| 10.0 * i as f64).collect() }
    }
}

/// Newton settings per stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSpec {
    /// Form-finding (rest-angle ramp to pi).
    pub form_finding: NewtonSettings,
    /// Loading and actuation.
    pub equilibrium: NewtonSettings,
    /// Contact solves (gait model `friction`, the rigid tray); `increments` is set by
    /// `gait.actuation_increments` in the gait's solves.
    pub contact: crate::contact::ContactSettings,
}

impl Default for SolverSpec {
    fn default() -> Self {
        Self {
            form_finding: NewtonSettings { increments: 4, ..Default::default() },
            equilibrium: NewtonSettings::default(),
            contact: crate::contact::ContactSettings::default(),
        }
    }
}

/// Which moment law the hinges follow (`[model] hinge_law`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum HingeLawName {
    /// `M = k (theta - theta0)` (default).
    #[default]
    Linear,
    /// Liu & Paulino's enhanced linear law: stiffening without bound as a fold closes
    /// ([`crate::model::HingeLaw::NearFlat`]).
    NearFlat,
}

/// Model options (`[model]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelSpec {
    /// The hinge law of every hinge (default `linear`).
    pub hinge_law: HingeLawName,
    /// `theta1` of the near-flat law, rad (`0 < theta1 < pi`; default pi/4 = 45 deg): linear
    /// for fold angles in `[theta1, 2 pi - theta1]`.
    pub near_flat_angle: f64,
}

impl Default for ModelSpec {
    fn default() -> Self {
        Self { hinge_law: HingeLawName::Linear, near_flat_angle: std::f64::consts::FRAC_PI_4 }
    }
}

impl ModelSpec {
    /// Whether every key has its default value (then it is not written back).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The law these keys choose.
    pub fn law(&self) -> crate::model::HingeLaw {
        match self.hinge_law {
            HingeLawName::Linear => crate::model::HingeLaw::Linear,
            HingeLawName::NearFlat => {
                crate::model::HingeLaw::NearFlat { theta1: self.near_flat_angle }
            }
        }
    }
}

/// A problem file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Problem {
    /// Title for reports.
    #[serde(default)]
    pub title: String,
    /// The robot generator and its parameters.
    pub robot: RobotSpec,
    /// SMA actuators. Omitted on the corner: the paper's pair
    /// ([`ActuatorSpec::paper_corner`]); the other robots have no default (their problem
    /// files in `problems/` list theirs), and a walk without any is an error.
    #[serde(default)]
    pub actuators: Vec<ActuatorSpec>,
    /// Load case.
    #[serde(default)]
    pub load: LoadSpec,
    /// Gait.
    #[serde(default)]
    pub gait: GaitSpec,
    /// Step-vs-payload sweep.
    #[serde(default)]
    pub sweep: SweepSpec,
    /// Path from a control schedule (`activeweave path`).
    #[serde(default, skip_serializing_if = "PathSpec::is_default")]
    pub path: PathSpec,
    /// Model options (hinge law).
    #[serde(default, skip_serializing_if = "ModelSpec::is_default")]
    pub model: ModelSpec,
    /// Solver settings.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Design optimization (`activeweave optimize`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimize: Option<super::optimize::OptimizeSpec>,
    /// A finer refinement `run` also solves, for the step's discretization error
    /// (`run --verify M`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verify: Option<VerifySpec>,
}

/// The `[verify]` section: the refinement a step is checked at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerifySpec {
    /// The finer refinement `M` (above the robot's own).
    pub refinement: usize,
}

impl Problem {
    /// Parses TOML text; `path` is only used in messages.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, SceneError> {
        let toml_error = |e: toml::de::Error| SceneError::Toml {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut p: Self = toml::from_str(text).map_err(toml_error)?;
        if p.actuators.is_empty() && matches!(p.robot, RobotSpec::Corner(_)) {
            let table: toml::Table = toml::from_str(text).map_err(toml_error)?;
            if !table.contains_key("actuators") {
                p.actuators = vec![ActuatorSpec::paper_corner()];
            }
        }
        p.validate()?;
        Ok(p)
    }

    /// Reads a problem file.
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| SceneError::Read { path: path.to_path_buf(), source })?;
        Self::from_toml(&text, path)
    }

    /// The embedded default (the paper's woven corner).
    pub fn default_corner() -> Self {
        Self::from_toml(DEFAULT_PROBLEM, Path::new("<embedded woven_corner.toml>"))
            .expect("the embedded problem is valid")
    }

    /// Builds the robot this problem describes: generator, form-finding, placement, SMAs and
    /// the load case.
    pub fn assemble_robot(&self) -> Result<crate::robot::Robot, crate::robot::RobotError> {
        let mut weave = self.robot.build()?;
        let law = self.model.law();
        weave.model.hinges.iter_mut().for_each(|h| h.law = law);
        let mut robot = crate::robot::Robot::assemble(
            weave,
            &self.actuators,
            &self.load,
            &self.solver.form_finding,
        )?;
        robot.contact = self.solver.contact.clone();
        Ok(robot)
    }

    /// Range checks that serde cannot express.
    pub fn validate(&self) -> Result<(), SceneError> {
        self.solver
            .form_finding
            .validate_at("solver.form_finding")
            .map_err(SceneError::OutOfRange)?;
        self.solver
            .equilibrium
            .validate_at("solver.equilibrium")
            .map_err(SceneError::OutOfRange)?;
        self.solver
            .contact
            .validate()
            .map_err(|e| SceneError::OutOfRange(format!("solver.{e}")))?;
        crate::robot::loading::validate_tray(&self.load)
            .map_err(|e| SceneError::OutOfRange(e.to_string()))?;
        use crate::robot::loading::PAYLOAD_RANGE;
        for (i, p) in self.sweep.payloads.iter().enumerate() {
            PAYLOAD_RANGE
                .check(&format!("sweep.payloads[{i}]"), *p)
                .map_err(SceneError::OutOfRange)?;
        }
        PAYLOAD_RANGE.check("load.payload", self.load.payload).map_err(SceneError::OutOfRange)?;
        for (i, a) in self.actuators.iter().enumerate() {
            crate::check::Range::NON_NEGATIVE
                .check(&format!("actuators[{i}].pad"), a.pad)
                .map_err(SceneError::OutOfRange)?;
        }
        self.gait.validate_friction()?;
        self.gait.validate().map_err(SceneError::OutOfRange)?;
        self.path.validate().map_err(SceneError::OutOfRange)?;
        let theta1 = crate::check::Range {
            lo: 0.0,
            lo_closed: false,
            hi: std::f64::consts::PI,
            hi_closed: false,
        };
        theta1
            .check("model.near_flat_angle", self.model.near_flat_angle)
            .map_err(SceneError::OutOfRange)?;
        Ok(())
    }
}
