//! A walking robot built from a generated weave: its rest shape (form-finding), its placement
//! on the ground, its SMA actuators and its loads. The gait analyses (`crate::gait`) start
//! from the [`Robot`] this module assembles.

pub mod actuators;
pub mod attachment;
pub mod clearance;
pub mod compression;
pub mod crush;
pub mod form_finding;
pub mod friction;
pub mod loading;
pub mod modes;
mod pad;
pub mod path;
pub mod plate_step;
pub mod recovery;
pub mod schedule;
pub mod sweep;
pub mod tray;
pub mod walk;
pub mod walk_check;

pub use actuators::{install, resolve_hole, ActuatorSpec, HoleRef, InstalledActuator};
pub use clearance::{
    Clearance, ClearanceError, CollapsedHinge, Crossing, FlatTriangle, FoldedHinge, Inspection,
    ShortSma, DEFAULT_FOLD_TOLERANCE,
};
pub use compression::{
    compress, compress_with_progress, Compression, CompressionError, CompressionSpec, PlateRecord,
    Stroke,
};
pub use crush::{crush, crush_with_progress, Crush, CrushPoint, CrushSettings, CrushStop};
pub use form_finding::{form_find, placement, rest_shape, support_feet, RestShape};
pub use loading::TrayKind;
pub use loading::{apply_loads, LoadSpec, LoadSummary};
pub use modes::{payload_direction, rest_modes, RobotModes, StiffRule};
pub use path::{integrate, steering_pair, Path, PathError, PathRecord, Pose};
pub use recovery::{path_deviation, paths_before_after, steps_before_after, PathDeviation};
pub use schedule::{PathSpec, Schedule, ScheduleError, ScheduleItem, Which};
pub use sweep::{step_vs_payload, SweepPoint};
pub use tray::rigid_tray;
pub use walk::{
    friction_settings, walk, walk_cycles, Cycles, FootFriction, FrictionSpec, FrictionSpecError,
    GaitModel, GaitSpec, Stepper, Walk,
};
pub use walk_check::{inspect_walk, WalkClearance};

use crate::gait::{Foot, FootFrame};
use crate::model::Model;
use crate::solve::{NewtonSettings, SolveError};
use crate::weave::{Weave, WeaveError};
use thiserror::Error;

/// `[a, b]` in m as `a, b` in mm with four decimals.
fn mm_list(v: &[f64]) -> String {
    v.iter().map(|x| format!("{:.4}", x * 1e3)).collect::<Vec<_>>().join(", ")
}

/// Why a robot could not be assembled.
#[derive(Debug, Error)]
pub enum RobotError {
    /// Generator or node-set problem.
    #[error(transparent)]
    Weave(#[from] WeaveError),
    /// Form-finding or loaded rest shape failed.
    #[error("{stage}: {source}")]
    Solve {
        /// Which stage.
        stage: &'static str,
        /// Solver error.
        source: SolveError,
    },
    /// A contact solve with the rigid tray failed.
    #[error("{stage}: {source}")]
    Contact {
        /// Which stage.
        stage: &'static str,
        /// Contact solver error.
        source: crate::contact::ContactError,
    },
    /// A gait that cannot run on this robot (unknown foot, a half cycle that failed).
    #[error(transparent)]
    Gait(#[from] crate::gait::GaitError),
    /// Bad friction input of the gait model `friction`.
    #[error(transparent)]
    Friction(#[from] FrictionSpecError),
    /// A walk that did not settle into a periodic gait: its step is not defined.
    #[error(
        "the gait did not settle: no period of at most {max_period} cycles after {cycles} \
         cycles (last steps {} mm); raise gait.max_cycles or gait.period_tolerance, or look \
         for a snap between branches",
        mm_list(last_steps)
    )]
    NotPeriodic {
        /// Cycles walked.
        cycles: usize,
        /// Longest period sought.
        max_period: usize,
        /// The steps of the last cycles (at most 8), m.
        last_steps: Vec<f64>,
    },
    /// A value out of its range; the message names the key, the value and the range.
    #[error("{0}")]
    OutOfRange(String),
    /// A bad actuator or load specification.
    #[error("{key}: {reason}")]
    Invalid {
        /// Key in the problem file.
        key: String,
        /// Reason.
        reason: String,
    },
}

/// A robot ready for gait analysis.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The generated weave (trivial shape, node sets, faces, calibration).
    pub weave: Weave,
    /// The model: reference = the placed rest shape, actuators installed (cold), loads applied.
    pub model: Model,
    /// Form-finding report and the placed rest positions.
    pub rest: RestShape,
    /// Feet (names without the `foot_` prefix).
    pub feet: Vec<Foot>,
    /// Front/back feet defining the centreline.
    pub frame: FootFrame,
    /// Installed actuators.
    pub actuators: Vec<InstalledActuator>,
    /// The actuator specs they were installed from (the design).
    pub specs: Vec<ActuatorSpec>,
    /// The load case applied.
    pub load: LoadSpec,
    /// Load summary.
    pub loads: LoadSummary,
    /// The settings the rest shape was form-found with (a design change that moves the
    /// rest shape form-finds again with them).
    pub form_finding: NewtonSettings,
    /// The rigid loading tray (`load.tray = "rigid"`), else `None` (point loads).
    pub tray: Option<crate::contact::RigidTray>,
    /// Settings of the contact solves (`[solver.contact]`; the gait's SMA ramp sets
    /// `increments`).
    pub contact: crate::contact::ContactSettings,
}

/// The feet of a weave: every node set named `foot_<name>`; those whose name starts with
/// `front` define the front of the centreline, the others the back.
pub fn feet_of(weave: &Weave) -> Result<(Vec<Foot>, FootFrame), RobotError> {
    let mut feet = Vec::new();
    for (name, nodes) in &weave.sets {
        if let (Some(short), [node]) = (name.strip_prefix("foot_"), nodes.as_slice()) {
            feet.push(Foot { name: short.to_string(), node: *node });
        }
    }
    let front: Vec<usize> =
        feet.iter().filter(|f| f.name.starts_with("front")).map(|f| f.node).collect();
    let back: Vec<usize> =
        feet.iter().filter(|f| !f.name.starts_with("front")).map(|f| f.node).collect();
    if feet.len() < 3 || front.is_empty() || back.is_empty() {
        return Err(RobotError::Invalid {
            key: "robot".into(),
            reason: format!(
                "a walking robot needs at least three feet with a front one; found {:?}",
                feet.iter().map(|f| &f.name).collect::<Vec<_>>()
            ),
        });
    }
    Ok((feet, FootFrame { front, back }))
}

impl Robot {
    /// Form-finds `weave`, stands it on its feet, installs `actuators` (cold, at their hole
    /// distance in the rest shape unless given) and applies `load`. The model's reference
    /// configuration is the placed rest shape.
    pub fn assemble(
        weave: Weave,
        actuators: &[ActuatorSpec],
        load: &LoadSpec,
        form_finding: &NewtonSettings,
    ) -> Result<Self, RobotError> {
        let (feet, frame) = feet_of(&weave)?;
        let rest = rest_shape(&weave, form_finding)?;
        let mut model = weave.model.clone();
        model.nodes =
            rest.positions.chunks(3).map(|p| nalgebra::Vector3::new(p[0], p[1], p[2])).collect();
        let installed = install(&mut model, &weave, &rest.positions, actuators)?;
        let loads = apply_loads(&mut model, weave.set("tray")?, load)?;
        let tray = rigid_tray(weave.set("tray")?, load, loads.payload)?;
        Ok(Self {
            tray,
            contact: crate::contact::ContactSettings::default(),
            weave,
            model,
            rest,
            feet,
            frame,
            actuators: installed,
            specs: actuators.to_vec(),
            load: load.clone(),
            loads,
            form_finding: form_finding.clone(),
        })
    }

    /// Installs the actuators again from [`Robot::specs`] (after a design change), cold,
    /// at the rest shape.
    pub fn reinstall_actuators(&mut self) -> Result<(), RobotError> {
        self.model.actuators.clear();
        self.actuators = install(&mut self.model, &self.weave, &self.rest.positions, &self.specs)?;
        Ok(())
    }

    /// The same robot under another load case (rest shape and actuators unchanged).
    pub fn with_load(&self, load: &LoadSpec) -> Result<Self, RobotError> {
        let mut robot = self.clone();
        robot.loads = apply_loads(&mut robot.model, self.weave.set("tray")?, load)?;
        robot.tray = rigid_tray(self.weave.set("tray")?, load, robot.loads.payload)?;
        robot.load = load.clone();
        Ok(robot)
    }

    /// The same design on another weave (other stiffnesses): form-found again with
    /// [`Robot::form_finding`], the actuators installed again and the load case applied.
    pub fn with_weave(&self, weave: Weave) -> Result<Self, RobotError> {
        let robot = Self::assemble(weave, &self.specs, &self.load, &self.form_finding)?;
        Ok(Self { contact: self.contact.clone(), ..robot })
    }

    /// The same load case with another payload (multiple of the self-weight).
    pub fn with_payload(&self, payload: f64) -> Result<Self, RobotError> {
        self.with_load(&LoadSpec { payload, ..self.load.clone() })
    }
}

#[cfg(test)]
mod tests;
