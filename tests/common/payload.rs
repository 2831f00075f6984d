//! The payload question (docs/validation.md, issue 12 item 5): one row of the step against
//! payload for a robot, in four load and gait models: the rule with nodal payload, the rule
//! with the payload on a rigid tray resting by contact, and both again with Coulomb feet
//! (gait model `friction`, feet `forward, backward, lateral`). Shared by the test that reads
//! the doc's tables and by `examples/payload_question.rs`, which prints them.

use activeweave::contact::ContactError;
use activeweave::gait::GaitError;
use activeweave::robot::{walk, FrictionSpec, GaitModel, GaitSpec, LoadSpec, RobotError, TrayKind};
use activeweave::scene::Problem;
use activeweave::solve::SolveError;
use std::path::Path;

/// The feet's friction coefficients `(forward, backward, lateral)` of the tables: under these
/// the corner's rule holds unloaded (docs/friction.md).
pub const MU: [f64; 3] = [0.2, 0.8, 8.0];

/// How a row is set up: the robot `problems/woven_<robot>.toml` at refinement `m`, a level
/// (not tilting) tray, the feet's coefficients and the other nodes' Coulomb friction.
#[derive(Debug, Clone)]
pub struct Setup {
    /// Robot name.
    pub robot: String,
    /// Refinement m.
    pub m: usize,
    /// A level tray (`load.tray_tilts = false`).
    pub level: bool,
    /// Feet coefficients.
    pub mu: [f64; 3],
    /// Friction of every other node on the ground (`gait.friction.body`).
    pub body: Option<f64>,
}

/// The four cells of the row at `payload` x self-weight, in the doc's format: the periodic
/// step in mm to four decimals, or the failure's short form ([`failure`]).
pub fn cells(setup: &Setup, payload: f64) -> [String; 4] {
    let path = format!("problems/woven_{}.toml", setup.robot);
    let mut p = Problem::read(Path::new(&path)).expect("problem file");
    p.robot = p.robot.with_refinement(setup.m);
    let nodal = p.assemble_robot().expect("robot");
    let tray = LoadSpec { tray: TrayKind::Rigid, tray_tilts: Some(!setup.level), ..p.load.clone() };
    let rigid = nodal.with_load(&tray).expect("rigid tray");
    let [f, b, l] = setup.mu;
    let friction = GaitSpec {
        model: GaitModel::Friction,
        friction: Some(FrictionSpec { body: setup.body, ..FrictionSpec::uniform(f, b, l) }),
        ..p.gait.clone()
    };
    let cell = |robot: &activeweave::robot::Robot, gait: &GaitSpec| {
        let r = robot.with_payload(payload).expect("payload");
        match walk(&r, gait, &p.solver.equilibrium) {
            Ok(w) => step_cell(w.motion().step),
            Err(e) => failure(&e),
        }
    };
    [cell(&nodal, &p.gait), cell(&rigid, &p.gait), cell(&nodal, &friction), cell(&rigid, &friction)]
}

/// A step in mm to four decimals. A step within the stick distance (`contact_distance`,
/// 1e-7 of the model size: 1e-8 m on these robots) is `0.0000` whatever its sign: every foot
/// stuck, the digits below are the stick tolerance's; one above it that would print as zero
/// shows its digits.
pub fn step_cell(step: f64) -> String {
    let mm = step * 1e3;
    match mm.abs() {
        a if a < 1e-5 => "0.0000".into(),
        a if a < 5e-5 => format!("{mm:.1e}"),
        _ => format!("{mm:.4}"),
    }
}

/// The short form of a failed walk that the tables print at the start of a cell (prose may
/// follow it in the doc): the kind, and where it stopped.
/// - `NotPeriodic (20 cycles, last step 0.7306 mm`
/// - `NotConverged (heating, lambda = 0.020`, the half of the cycle and the ramp reached
/// - `SnapThrough (relaxed shape under load, lambda = 0.080`
pub fn failure(e: &RobotError) -> String {
    let half = |stage: &str| stage.split(' ').next().unwrap_or(stage).to_string();
    match e {
        RobotError::NotPeriodic { cycles, last_steps, .. } => {
            let last = last_steps.last().copied().unwrap_or(f64::NAN);
            format!("NotPeriodic ({cycles} cycles, last step {:.4} mm", last * 1e3)
        }
        RobotError::Contact { stage, source: ContactError::NotConverged(d) } => {
            format!("NotConverged ({}, lambda = {:.3}", half(stage), d.lambda)
        }
        RobotError::Gait(GaitError::Contact { half, source: ContactError::NotConverged(d) }) => {
            format!("NotConverged ({half}, lambda = {:.3}", d.lambda)
        }
        RobotError::Solve { stage, source: SolveError::SnapThrough { lambda, .. } } => {
            format!("SnapThrough ({stage}, lambda = {lambda:.3}")
        }
        other => format!("failed: {other}"),
    }
}
