//! The crush (issue 13, item 3): the payload on a rigid tray ramped to `to` x self-weight
//! with ground contact `z >= 0` for every node, by load control over payload levels.
//!
//! Levels are geometric, `w_k = from (to / from)^(k / levels)`; each level is one contact
//! solve ([`crate::contact::solve_contact_with_tray`]) from the previous level's state with
//! the tray's load ramped from `w_(k-1)` to `w_k` (`start_fraction = w_(k-1) / w_k`); a
//! level that fails is halved down to `min_fraction` of its planned increment. Then the
//! tray is replaced by a level plate lowered under **displacement control** from the last
//! equilibrium ([`probe`]): the plate force `F(h)` is the load the structure carries at the
//! plate height `h`. If `F` falls while `h` falls, a limit point was passed (collapse at
//! `max F`, Crisfield 1991, *Non-linear Finite Element Analysis of Solids and Structures*,
//! vol. 1, ch. 9: under load control the structure jumps there); lowering on until `F`
//! reaches the target load finds the crushed equilibrium (the ground stops the fall), from
//! which load control goes on. A level that converges but sinks the apex more than
//! `jump_ratio` times per unit load than the level before is probed the same way (load
//! control may jump over a limit point inside a level). The ramp ends at `to` or in a typed
//! [`CrushStop`]; every recorded number is finite.

mod probe;

use super::{Robot, RobotError};
use crate::contact::{
    solve_contact_with_tray, ContactEquilibrium, ContactError, ContactProblem, ContactSettings,
    ContactStatus, Obstacle, RigidTray,
};
use crate::gait::ground_supports;
use crate::solve::{StaticProblem, Supports};
use serde::Serialize;

/// Settings of [`crush`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrushSettings {
    /// Final payload, multiple of the self-weight.
    pub to: f64,
    /// First level, multiple of the self-weight (a single level at `to` when `to <= from`).
    pub from: f64,
    /// Number of geometric levels from `from` to `to`.
    pub levels: usize,
    /// Whether the tray may tilt (`false`: a level, guided tray; on the corner's apex a
    /// tilting tray tips).
    pub tilts: bool,
    /// Smallest level increment, as a fraction of the planned one, before the plate probe.
    pub min_fraction: f64,
    /// Plate lowering per probe step, as a fraction of the rest height of the tray.
    pub plate_step: f64,
    /// A converged level whose apex sink per unit load exceeds this multiple of the
    /// previous level's is probed for a limit point passed inside it.
    pub jump_ratio: f64,
}

impl Default for CrushSettings {
    fn default() -> Self {
        Self {
            to: 1300.0,
            from: 1.0,
            levels: 40,
            tilts: false,
            min_fraction: 1.0 / 16.0,
            plate_step: 0.01,
            jump_ratio: 10.0,
        }
    }
}

impl CrushSettings {
    /// Checks the ranges; the message names the setting.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [("to", self.to), ("from", self.from)];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0 && v <= 1e6) {
                return Err(format!("crush.{name} = {v}: must be in (0, 1e6] x self-weight"));
            }
        }
        if !(1..=10_000).contains(&self.levels) {
            return Err(format!("crush.levels = {}: must be in 1..=10000", self.levels));
        }
        let fractions = [("min_fraction", self.min_fraction), ("plate_step", self.plate_step)];
        for (name, v) in fractions {
            if !(v > 1e-9 && v <= 0.5) {
                return Err(format!("crush.{name} = {v}: must be in (1e-9, 0.5]"));
            }
        }
        if !(self.jump_ratio > 1.0 && self.jump_ratio.is_finite()) {
            return Err(format!("crush.jump_ratio = {}: must be finite and > 1", self.jump_ratio));
        }
        Ok(())
    }

    /// The planned levels, multiples of the self-weight, increasing, ending at `to`.
    pub fn planned(&self) -> Vec<f64> {
        if self.to <= self.from {
            return vec![self.to];
        }
        let r = self.to / self.from;
        let n = self.levels;
        (1..=n)
            .map(|k| if k == n { self.to } else { self.from * r.powf(k as f64 / n as f64) })
            .collect()
    }
}

/// How a recorded point was controlled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Control {
    /// The tray's payload prescribed (a level).
    Load,
    /// The plate height prescribed (the probe); the load is the plate force.
    Displacement,
}

/// One equilibrium on the way.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrushPoint {
    /// Load on the tray (or plate force), multiple of the self-weight.
    pub multiple: f64,
    /// Height of the tray's underside (or of the plate) at its reference point, m.
    pub tray_height: f64,
    /// Height of the apex (the `apex` node, else the highest tray node at rest), m.
    pub apex_height: f64,
    /// Smallest height above the ground of the nodes that are not feet, m.
    pub min_gap: f64,
    /// Nodes other than the feet touching the ground.
    pub ground_contacts: usize,
    /// Tray nodes touching the tray.
    pub tray_contacts: usize,
    /// Load or displacement control.
    pub control: Control,
}

/// A limit point passed and the crushed equilibrium after it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Collapse {
    /// Largest load carried before the limit point, multiple of the self-weight.
    pub limit: f64,
    /// Apex height at the limit point, m.
    pub limit_apex: f64,
    /// The load at which the crushed equilibrium was found, multiple.
    pub crushed_at: f64,
    /// Apex height of the crushed equilibrium, m.
    pub crushed_apex: f64,
}

/// Why the ramp stopped before `to`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum CrushStop {
    /// The last level converged at `to`.
    Reached,
    /// A limit point passed (the plate force fell), and lowering the plate to `height` found
    /// no equilibrium carrying the target load.
    LimitPoint {
        /// Largest load carried, multiple.
        limit: f64,
        /// Target load of the failed level, multiple.
        target: f64,
        /// Lowest plate height reached, m.
        height: f64,
        /// Why the lowering stopped.
        detail: String,
    },
    /// An element collapsed (a hinge's wing on its axis, a bar through zero length).
    Collapsed {
        /// Last load carried, multiple.
        at: f64,
        /// The element error.
        detail: String,
    },
    /// The tray tipped off the structure.
    Tipped {
        /// Last load carried, multiple.
        at: f64,
        /// The contact error.
        detail: String,
    },
    /// The contact Newton did not converge under load or displacement control; `chatter`
    /// when its last residuals oscillate instead of falling (contacts opening and closing).
    NotConverged {
        /// Last load carried, multiple.
        at: f64,
        /// Contact chatter (oscillating residuals).
        chatter: bool,
        /// The contact error.
        detail: String,
    },
}

impl CrushStop {
    /// One-line description.
    pub fn describe(&self) -> String {
        match self {
            Self::Reached => "equilibrium at the final load".into(),
            Self::LimitPoint { limit, target, height, detail } => format!(
                "limit point passed at {limit:.4} x self-weight (the plate force falls); no \
                 equilibrium carrying {target:.4} x down to plate height {:.3} mm: {detail}",
                height * 1e3
            ),
            Self::Collapsed { at, detail } => {
                format!("an element collapsed after {at:.4} x self-weight: {detail}")
            }
            Self::Tipped { at, detail } => format!("the tray tipped after {at:.4} x: {detail}"),
            Self::NotConverged { at, chatter, detail } => format!(
                "no convergence after {at:.4} x self-weight{}: {detail}",
                if *chatter { " (contact chatter: the residual oscillates)" } else { "" }
            ),
        }
    }
}

/// The result of [`crush`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Crush {
    /// Self-weight, N.
    pub self_weight: f64,
    /// Apex height at rest, m.
    pub rest_apex: f64,
    /// The equilibria in order (load-controlled levels and probe points).
    pub points: Vec<CrushPoint>,
    /// Limit points passed, each with its crushed equilibrium.
    pub collapses: Vec<Collapse>,
    /// How the ramp ended.
    pub stop: CrushStop,
    /// Contact solves made.
    pub solves: usize,
}

impl Crush {
    /// Columns of [`Crush::rows`].
    pub const COLUMNS: [&'static str; 7] = [
        "payload_multiple",
        "tray_height_m",
        "apex_height_m",
        "apex_drop_m",
        "min_gap_m",
        "ground_contacts",
        "tray_contacts",
    ];

    /// One row per point (the last column pair as counts).
    pub fn rows(&self) -> Vec<Vec<f64>> {
        self.points
            .iter()
            .map(|p| {
                vec![
                    p.multiple,
                    p.tray_height,
                    p.apex_height,
                    self.rest_apex - p.apex_height,
                    p.min_gap,
                    p.ground_contacts as f64,
                    p.tray_contacts as f64,
                ]
            })
            .collect()
    }

    /// The load carried at the end (the last load-controlled point), multiple.
    pub fn carried(&self) -> f64 {
        self.points.iter().rev().find(|p| p.control == Control::Load).map_or(0.0, |p| p.multiple)
    }
}

/// The fixed data of one crush: model, supports, tray, obstacles.
struct Setup<'a> {
    robot: &'a Robot,
    supports: Supports,
    tray: RigidTray,
    ground: [Obstacle; 1],
    apex: usize,
    feet: Vec<usize>,
    self_weight: f64,
    solves: usize,
    /// The robot's contact settings, one Newton attempt per level: the ramp halves a
    /// failed level itself and keeps what converged, so the solver's own halving would
    /// only repeat the attempts it throws away.
    level_settings: ContactSettings,
}

impl Setup<'_> {
    /// A load-controlled solve from `x` (at load `from` multiples, `None`: from rest with
    /// the self-weight ramped too) to `to` multiples.
    fn level(
        &mut self,
        x: &[f64],
        from: Option<f64>,
        to: f64,
    ) -> Result<ContactEquilibrium, ContactError> {
        self.solves += 1;
        let model = &self.robot.model;
        let mut statics = StaticProblem::loads_from_zero(model, &self.supports);
        statics.x0 = x.to_vec();
        if from.is_some() {
            statics.start = model.parameters();
        }
        let tray = RigidTray {
            payload: to * self.self_weight,
            start_fraction: from.map_or(0.0, |f| (f / to).min(1.0)),
            ..self.tray.clone()
        };
        let problem = ContactProblem { statics, obstacles: &self.ground, previous: None };
        solve_contact_with_tray(&problem, Some(&tray), &self.level_settings)
    }

    fn point(
        &self,
        eq: &ContactEquilibrium,
        multiple: f64,
        height: f64,
        control: Control,
    ) -> CrushPoint {
        let x = &eq.positions;
        let l = eq.stats.length_scale * self.robot.contact.contact_distance;
        let min_gap = (0..x.len() / 3)
            .filter(|i| !self.feet.contains(i))
            .map(|i| x[3 * i + 2])
            .fold(f64::INFINITY, f64::min);
        let ground_contacts = eq
            .contacts
            .iter()
            .filter(|c| c.obstacle == 0 && c.status != ContactStatus::Separated)
            .count();
        let on_plate = eq.contacts.iter().filter(|c| c.obstacle == 1 && c.gap <= l).count();
        let tray_contacts =
            eq.tray.as_ref().map_or(on_plate, |t| t.contacts.iter().filter(|c| c.1 <= l).count());
        CrushPoint {
            multiple,
            tray_height: height,
            apex_height: x[3 * self.apex + 2],
            min_gap,
            ground_contacts,
            tray_contacts,
            control,
        }
    }
}

/// Ramps the payload of `robot` on a rigid tray (its `tray` nodes, the robot's load centre
/// and tray mass) with ground contact for every node, as the module notes describe.
pub fn crush(robot: &Robot, settings: &CrushSettings) -> Result<Crush, RobotError> {
    crush_with_progress(robot, settings, &mut |_| {})
}

/// [`crush`], calling `on_point` with every equilibrium as it is found.
pub fn crush_with_progress(
    robot: &Robot,
    settings: &CrushSettings,
    on_point: &mut dyn FnMut(&CrushPoint),
) -> Result<Crush, RobotError> {
    settings.validate().map_err(RobotError::OutOfRange)?;
    let nodes = robot.weave.set("tray")?.to_vec();
    let x0 = robot.rest.positions.clone();
    let apex = robot.weave.node("apex").unwrap_or_else(|_| {
        let z = |i: &usize| x0[3 * i + 2];
        *nodes.iter().max_by(|a, b| z(a).total_cmp(&z(b))).unwrap_or(&0)
    });
    let base = robot
        .tray
        .clone()
        .unwrap_or_else(|| RigidTray::new(nodes.clone(), 0.0, 0.0, robot.load.centre));
    let tray = RigidTray { tilts: settings.tilts, ..base };
    let (supports, _) = ground_supports(&x0, &robot.feet, &[]);
    let feet: Vec<usize> = robot.feet.iter().map(|f| f.node).collect();
    // the feet are held at z = 0 by their supports; a ground contact on them would be a
    // constraint without a free variable
    let others = (0..robot.model.node_count()).filter(|i| !feet.contains(i)).collect();
    let mut setup = Setup {
        robot,
        supports,
        tray,
        ground: [Obstacle::ground().on_nodes(others)],
        apex,
        feet,
        self_weight: robot.loads.self_weight,
        solves: 0,
        level_settings: ContactSettings { min_step: 1.0, ..robot.contact.clone() },
    };
    let rest_apex = x0[3 * apex + 2];
    let mut run = Run {
        points: Vec::new(),
        collapses: Vec::new(),
        x: x0,
        carried: None,
        sink_rate: None,
        on_point,
    };
    let stop = run.levels(&mut setup, settings);
    Ok(Crush {
        self_weight: setup.self_weight,
        rest_apex,
        points: run.points,
        collapses: run.collapses,
        stop,
        solves: setup.solves,
    })
}

/// The state of the ramp.
struct Run<'a> {
    points: Vec<CrushPoint>,
    collapses: Vec<Collapse>,
    /// The last equilibrium.
    x: Vec<f64>,
    /// Load of the last equilibrium (`None`: the rest shape, unloaded).
    carried: Option<f64>,
    /// Apex sink per unit load multiple of the last level, m.
    sink_rate: Option<f64>,
    /// Called with every point recorded.
    on_point: &'a mut dyn FnMut(&CrushPoint),
}

impl Run<'_> {
    fn record(&mut self, p: CrushPoint) {
        (self.on_point)(&p);
        self.points.push(p);
    }

    fn apex(&self, s: &Setup) -> f64 {
        self.x[3 * s.apex + 2]
    }

    fn accept(&mut self, s: &Setup, eq: ContactEquilibrium, multiple: f64) {
        let h = eq.tray.as_ref().map_or(f64::NAN, |t| t.pose[0]);
        let before = self.apex(s);
        let p = s.point(&eq, multiple, h, Control::Load);
        if let Some(c) = self.carried {
            self.sink_rate = Some((before - p.apex_height) / (multiple - c));
        }
        self.record(p);
        self.x = eq.positions;
        self.carried = Some(multiple);
    }

    fn levels(&mut self, s: &mut Setup, settings: &CrushSettings) -> CrushStop {
        for target in settings.planned() {
            while self.carried.is_none_or(|c| c < target) {
                let c = self.carried.unwrap_or(0.0);
                let mut next = target;
                let outcome = loop {
                    match s.level(&self.x, self.carried, next) {
                        Ok(eq) => break Ok((eq, next)),
                        Err(ContactError::NotConverged(_))
                            if (next - c) > settings.min_fraction * (target - c) =>
                        {
                            next = c + 0.5 * (next - c);
                        }
                        Err(e) => break Err(e),
                    }
                };
                match outcome {
                    Ok((eq, w)) => {
                        if let Some(stop) = self.check_jump(s, settings, eq, w) {
                            return stop;
                        }
                    }
                    Err(ContactError::NotConverged(_)) if self.carried.is_some() => {
                        if let Err(stop) = probe::lower(self, s, settings, target) {
                            return stop;
                        }
                    }
                    Err(e) => return stop_of(e, c),
                }
            }
        }
        CrushStop::Reached
    }

    /// Accepts a converged level; one that sank `jump_ratio` times faster than the one
    /// before is probed again from the previous state under displacement control.
    fn check_jump(
        &mut self,
        s: &mut Setup,
        settings: &CrushSettings,
        eq: ContactEquilibrium,
        w: f64,
    ) -> Option<CrushStop> {
        let (Some(c), Some(rate)) = (self.carried, self.sink_rate) else {
            self.accept(s, eq, w);
            return None;
        };
        let rate_now = (self.apex(s) - eq.positions[3 * s.apex + 2]) / (w - c);
        if rate_now <= settings.jump_ratio * rate.max(0.0) || rate <= 0.0 {
            self.accept(s, eq, w);
            return None;
        }
        probe::lower(self, s, settings, w).err()
    }
}

/// The stop of a contact error after `at` multiples carried.
fn stop_of(e: ContactError, at: f64) -> CrushStop {
    let detail = e.to_string();
    match e {
        ContactError::Element(_) => CrushStop::Collapsed { at, detail },
        ContactError::TrayTipped { .. } => CrushStop::Tipped { at, detail },
        ContactError::NotConverged(d) => {
            CrushStop::NotConverged { at, chatter: oscillates(&d.residuals), detail }
        }
        _ => CrushStop::NotConverged { at, chatter: false, detail },
    }
}

/// Whether the last residuals oscillate: over the last ten iterations the residual rose
/// at least three times and did not fall by a factor 10.
fn oscillates(r: &[f64]) -> bool {
    let tail = &r[r.len().saturating_sub(10)..];
    if tail.len() < 10 {
        return false;
    }
    let rises = tail.windows(2).filter(|w| w[1] > w[0]).count();
    rises >= 3 && tail[tail.len() - 1] > 0.1 * tail[0]
}
