//! The load path with contact and friction: increments of the ramp, and per increment the
//! fixed point on the lagged normal forces.
//!
//! Quasi-static incremental friction (Wriggers 2006, *Computational Contact Mechanics*, 2nd
//! ed., ch. 5; Kanno, Martins & Pinto da Costa 2006, IJNME 65): the increment from the
//! converged state `x_ref` to the parameters at `lambda` minimizes
//!
//! ```text
//! Pi_lambda(x) + sum_j N_j D_j(T_j (x_j - x_ref_j))   s.t.  n_j . x_j >= h_j(lambda)
//! ```
//!
//! with the normal forces `N_j` lagged: the first guess is the previous increment's (or, with
//! none, that of a predictor solve in which the frictional nodes cannot slip), then
//! `N <- N(x)` until `max|N - N_lagged| <= fixed_point_tolerance max N`. The update is made
//! after every Newton step first (fixed point and Newton converge together: 3.0 s instead of
//! 4.4 s for a heating half cycle of the woven corner); if that fails, the plain fixed point
//! of full solves from the increment's start is run. At the fixed point
//! the minimizer satisfies Coulomb's law with maximal dissipation exactly (its optimality
//! conditions are `r = f_c`, `N >= 0`, `N g = 0`, `f_t` in the admissible set, `-f_t . slip
//! = D(slip)`). Friction is path dependent: each increment dissipates from its own start.

use super::error::{ContactDiagnostics, ContactError};
use super::newton::{Attempt, ContactNewton, Converged, FailKind, Failure};
use super::obstacle::Obstacle;
use super::pairs::{build_pairs, ContactStatus, Mode};
use super::settings::ContactSettings;
use super::tray::{Pose, RigidTray, TrayData, TrayState};
use crate::model::assembly::EnergyParts;
use crate::model::{node_position, Assembler, Model, ModelParameters};
use crate::solve::newton::roundoff_floor;
use crate::solve::StaticProblem;
use nalgebra::Vector3;
use serde::Serialize;

/// A static problem with obstacles.
#[derive(Debug, Clone)]
pub struct ContactProblem<'a> {
    /// Model, supports (may be empty when the contacts hold the structure), ramp start and
    /// start configuration.
    pub statics: StaticProblem<'a>,
    /// The obstacles.
    pub obstacles: &'a [Obstacle],
    /// Contacts of a previous solve (matched by obstacle and node): their normal forces are
    /// the first lagged normals (e.g. the previous half of a gait cycle).
    pub previous: Option<&'a [NodeContact]>,
}

/// One node on one obstacle at the equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NodeContact {
    /// Index of the obstacle.
    pub obstacle: usize,
    /// The node.
    pub node: usize,
    /// Unit normal of the obstacle.
    pub normal: [f64; 3],
    /// Gap `n . x - h`, m (negative: penetration).
    pub gap: f64,
    /// Normal reaction `N >= 0` on the node along the obstacle's normal, N.
    pub normal_force: f64,
    /// Friction force on the node (in the obstacle's plane), N.
    pub friction_force: [f64; 3],
    /// Tangential displacement of the node over the solve (from the start configuration), m.
    pub slip: [f64; 3],
    /// Separated, sticking or sliding.
    pub status: ContactStatus,
}

/// Counters of a contact solve.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ContactStats {
    /// Converged increments.
    pub increments: usize,
    /// Newton iterations over all attempts.
    pub iterations: usize,
    /// Interior-point iterations of the conic steps.
    pub program_iterations: usize,
    /// Fixed-point iterations on the lagged normals (solves with friction).
    pub fixed_point_iterations: usize,
    /// Increments whose plain fixed point stopped at its resolution (the change no longer
    /// contracting below `fixed_point_resolution`; [`ContactSettings`]).
    pub fixed_points_at_resolution: usize,
    /// Increments halved after a failure.
    pub step_cuts: usize,
    /// Steps taken with a modified or shifted tangent.
    pub modified_tangent_steps: usize,
    /// Steps polished on the active set of the conic solution ([`super`]'s `polish`).
    pub polished_steps: usize,
    /// Of those, steps polished with the exact tangent where the conic step took a
    /// modified one (the structure's own tangent is indefinite where the contacts hold it).
    pub exact_polished_steps: usize,
    /// Steps solved on the last step's active set, without a conic program
    /// ([`ContactSettings::reuse_active_set`]).
    pub reused_active_sets: usize,
    /// Final `max|r_free - f_contact|`, N.
    pub residual: f64,
    /// Force scale of the tolerance, N.
    pub force_scale: f64,
    /// Final penetration `max(-g)`, m.
    pub penetration: f64,
    /// Model size `L` the length tolerances are relative to, m.
    pub length_scale: f64,
}

/// An equilibrium with contact.
#[derive(Debug, Clone, Serialize)]
pub struct ContactEquilibrium {
    /// Node positions, flattened, m.
    pub positions: Vec<f64>,
    /// Support reactions at the prescribed DOFs (zero elsewhere), N.
    pub reactions: Vec<f64>,
    /// Contact forces (normal plus friction) of the obstacles on the nodes, flattened, N
    /// (the rigid tray's are in [`Self::tray`]).
    pub contact_forces: Vec<f64>,
    /// Every node-obstacle pair.
    pub contacts: Vec<NodeContact>,
    /// Energy split, J.
    pub energy: EnergyParts,
    /// How the solve went.
    pub stats: ContactStats,
    /// The rigid tray at the equilibrium ([`solve_contact_with_tray`]), if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tray: Option<TrayState>,
}

impl ContactEquilibrium {
    /// Sum of the contact forces (normal plus friction) on the nodes from obstacle
    /// `obstacle`, N.
    pub fn total_force(&self, obstacle: usize) -> Vector3<f64> {
        let cs = self.contacts.iter().filter(|c| c.obstacle == obstacle);
        cs.map(|c| Vector3::from(c.friction_force) + Vector3::from(c.normal) * c.normal_force).sum()
    }

    /// The contact of `node` on `obstacle`, if it is a pair.
    pub fn contact(&self, obstacle: usize, node: usize) -> Option<&NodeContact> {
        self.contacts.iter().find(|c| c.obstacle == obstacle && c.node == node)
    }
}

pub use crate::model::model_size;

/// Solves a static problem with contact and friction by incremental Newton.
pub fn solve_contact(
    problem: &ContactProblem,
    settings: &ContactSettings,
) -> Result<ContactEquilibrium, ContactError> {
    solve_contact_with_tray(problem, None, settings)
}

/// [`solve_contact`] with a rigid loading tray resting on the structure: its height and
/// tilts are unknowns of the same programs ([`RigidTray`]); it starts level, touching the
/// highest of its nodes.
pub fn solve_contact_with_tray(
    problem: &ContactProblem,
    tray: Option<&RigidTray>,
    settings: &ContactSettings,
) -> Result<ContactEquilibrium, ContactError> {
    let st = &problem.statics;
    let model = st.model;
    model.validate()?;
    st.supports.validate(model)?;
    settings.validate().map_err(ContactError::Settings)?;
    if st.x0.len() != model.dof_count() {
        return Err(ContactError::StartLength { found: st.x0.len(), expected: model.dof_count() });
    }
    for (index, ob) in problem.obstacles.iter().enumerate() {
        ob.validate(model.node_count()).map_err(|what| ContactError::Obstacle { index, what })?;
    }
    if let Some(t) = tray {
        t.validate(model.node_count()).map_err(ContactError::Tray)?;
    }
    // a tray without weight or payload carries nothing (and would float off)
    let weightless = tray.map(|t| t.weight + t.payload == 0.0).unwrap_or(false);
    let dofs = st.supports.dof_map(model);
    let tray_data = tray.map(|t| TrayData::new(t, &st.x0).with_pairs(&dofs));
    let tray = tray_data.clone().filter(|_| !weightless);
    let mut pose = tray.as_ref().map_or([0.0; 6], |t| t.level_pose(&st.x0));
    let tray_friction = tray.as_ref().is_some_and(|t| t.has_friction());
    let pairs = build_pairs(problem.obstacles, &dofs, model.node_count());
    let length_scale = model_size(&st.x0);
    let asm = Assembler::new(model, dofs);
    let floor = roundoff_floor(model, &st.x0);
    let mut nw = ContactNewton::new(asm, pairs, settings, length_scale, floor)?;
    let mut lagged: Option<Vec<f64>> = problem.previous.map(|prev| {
        nw.pairs
            .iter()
            .map(|p| {
                let same = |c: &&NodeContact| c.obstacle == p.obstacle && c.node == p.node;
                prev.iter().find(same).map_or(0.0, |c| c.normal_force)
            })
            .chain(tray.iter().flat_map(|t| {
                // the tray pairs start from an even share of the tray's loads
                let share = t.load_gradient(1.0)[0] / t.tray.nodes.len() as f64;
                vec![share; t.pairs.len()]
            }))
            .collect()
    });
    let target = model.parameters();
    let mut work = model.clone();
    let mut x = st.x0.clone();
    let mut stats = ContactStats { length_scale, ..Default::default() };
    let (mut lambda, mut step) = (0.0_f64, 1.0 / settings.increments as f64);
    let mut last: Option<Converged> = None;
    while lambda < 1.0 {
        let next = if lambda + step > 1.0 - 1e-12 { 1.0 } else { lambda + step };
        work.set_parameters(&ModelParameters::lerp(&st.start, &target, next));
        let mut trial = x.clone();
        match increment(
            &mut nw,
            &work,
            problem.obstacles,
            next,
            &x,
            &mut trial,
            &lagged,
            &mut stats,
            tray.as_ref().map(|t| (t, pose)),
        ) {
            Ok(conv) => {
                x = trial;
                pose = conv.tray_pose;
                lambda = next;
                stats.increments += 1;
                lagged = Some(conv.lag_normals(tray_friction));
                last = Some(conv);
            }
            Err(IncrementError::Hard(e)) => return Err(e),
            Err(IncrementError::Soft(f)) => {
                stats.step_cuts += 1;
                step *= 0.5;
                if step < settings.min_step {
                    return Err(ContactError::NotConverged(Box::new(ContactDiagnostics {
                        lambda,
                        step,
                        iteration: f.iteration,
                        reason: f.reason,
                        residuals: f.residuals,
                        penetration: f.penetration,
                        worst_node: f.worst_node,
                    })));
                }
            }
        }
    }
    let Some(conv) = last else {
        return Err(ContactError::Settings("the ramp made no increment".into()));
    };
    let tray_state = match (&tray, &tray_data) {
        (Some(t), _) => {
            let tol = settings.contact_distance * length_scale;
            let pose = &conv.tray_pose;
            let fr = t.friction_state(&x, &st.x0, pose, &conv.tray_tangential, tol);
            Some(t.state(&x, pose, &conv.tray_normal, fr))
        }
        (None, Some(t)) => {
            let pose = t.level_pose(&x);
            Some(t.state(&x, &pose, &vec![0.0; t.tray.nodes.len()], None))
        }
        _ => None,
    };
    let mut eq = finish(&mut nw, model, problem, x, conv, stats, tray.as_ref())?;
    eq.tray = tray_state;
    Ok(eq)
}

enum IncrementError {
    Hard(ContactError),
    Soft(Box<Failure>),
}

fn classify(f: Box<Failure>, lambda: f64, limit: f64) -> IncrementError {
    match f.kind.clone() {
        FailKind::Stalled | FailKind::LagCycle => IncrementError::Soft(f),
        FailKind::Unbounded { node, displacement } => {
            IncrementError::Hard(ContactError::Unbounded { lambda, node, displacement, limit })
        }
        FailKind::Infeasible(what) => {
            IncrementError::Hard(ContactError::Infeasible { lambda, what })
        }
        FailKind::Element(e) => IncrementError::Hard(ContactError::Element(e)),
        FailKind::Tipped { slope } => {
            IncrementError::Hard(ContactError::TrayTipped { lambda, slope, limit: f64::NAN })
        }
    }
}

/// One increment of the ramp: a frictionless solve, or the fixed point on the lagged
/// normals (after a stuck predictor when there are no normals yet).
#[allow(clippy::too_many_arguments)]
fn increment(
    nw: &mut ContactNewton,
    model: &Model,
    obstacles: &[Obstacle],
    lambda: f64,
    x_ref: &[f64],
    x: &mut [f64],
    lagged: &Option<Vec<f64>>,
    stats: &mut ContactStats,
    tray: Option<(&TrayData, Pose)>,
) -> Result<Converged, IncrementError> {
    let s = nw.settings;
    let limit = s.max_displacement * nw.length_scale;
    let tray_pairs = tray.map_or(&[][..], |t| &t.0.pairs[..]);
    let tf = !tray_pairs.is_empty();
    let friction = nw.pairs.iter().any(|p| p.mu.is_some()) || tf;
    let mut run = |nw: &mut ContactNewton, stuck: bool, lag: &[f64], x: &mut [f64], joint: bool| {
        let modes: Vec<Mode> = nw.pairs.iter().chain(tray_pairs).map(|p| p.mode(stuck)).collect();
        let at = Attempt {
            model,
            obstacles,
            lambda,
            x_ref,
            lagged: lag,
            modes: &modes,
            update_lagged: joint,
            tray,
        };
        let out = nw.solve(&at, x);
        if let Ok(c) = &out {
            stats.iterations += c.iterations;
            stats.program_iterations += c.program_iterations;
            stats.modified_tangent_steps += c.modified;
            stats.polished_steps += c.polished;
            stats.exact_polished_steps += c.exact_polished;
            stats.reused_active_sets += c.reused;
        }
        out.map_err(|f| match classify(f, lambda, limit) {
            IncrementError::Hard(ContactError::TrayTipped { lambda, slope, .. }) => {
                let limit = tray.map_or(f64::NAN, |t| t.0.tray.max_slope);
                IncrementError::Hard(ContactError::TrayTipped { lambda, slope, limit })
            }
            e => e,
        })
    };
    let np = nw.pairs.len() + tray_pairs.len();
    if !friction {
        return run(nw, false, &vec![0.0; np], x, false);
    }
    let mut lag = match lagged {
        Some(l) => l.clone(),
        None => run(nw, true, &vec![0.0; np], x, false)?.lag_normals(tf),
    };
    // first the joint iteration (normals updated after every Newton step); if it fails, the
    // plain fixed point of full solves from the increment's start
    let start = x.to_vec();
    match run(nw, false, &lag, x, true) {
        Ok(conv) => {
            stats.fixed_point_iterations += 1;
            return Ok(conv);
        }
        Err(IncrementError::Soft(_)) => x.copy_from_slice(&start),
        Err(hard) => return Err(hard),
    }
    let mut change = f64::INFINITY;
    for _ in 0..s.max_fixed_point_iterations {
        stats.fixed_point_iterations += 1;
        let conv = run(nw, false, &lag, x, false)?;
        let normal = conv.lag_normals(tf);
        let nmax = normal.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let before = change;
        change = normal.iter().zip(&lag).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        let scale = nmax.max(s.relative_tolerance * conv.force_scale + s.absolute_tolerance);
        lag.iter_mut().zip(&normal).for_each(|(l, n)| *l = n.max(0.0));
        if change <= s.fixed_point_tolerance * scale {
            return Ok(conv);
        }
        // no longer contracting, at the resolution the stick distance allows
        if change > 0.5 * before && change <= s.fixed_point_resolution * scale {
            stats.fixed_points_at_resolution += 1;
            return Ok(conv);
        }
    }
    Err(IncrementError::Hard(ContactError::FixedPoint {
        lambda,
        iterations: s.max_fixed_point_iterations,
        change,
    }))
}

fn finish(
    nw: &mut ContactNewton,
    model: &Model,
    problem: &ContactProblem,
    x: Vec<f64>,
    conv: Converged,
    mut stats: ContactStats,
    tray: Option<&TrayData>,
) -> Result<ContactEquilibrium, ContactError> {
    let s = nw.settings;
    // the obstacles' forces only (the tray's are in `ContactEquilibrium::tray`)
    let contact_forces = nw.contact_forces(&conv.normal, &conv.tangential);
    let mut grad_tray = vec![0.0; model.dof_count()];
    if let Some(t) = tray {
        t.add_forces(&conv.tray_pose, &conv.tray_normal, &conv.tray_tangential, &mut grad_tray);
    }
    let mut grad = vec![0.0; model.dof_count()];
    nw.asm.gradient(model, &x, &mut grad)?;
    let reactions = (0..model.dof_count())
        .map(|d| {
            if nw.asm.dofs().is_fixed(d) {
                grad[d] - contact_forces[d] - grad_tray[d]
            } else {
                0.0
            }
        })
        .collect();
    let energy = nw.asm.energy(model, &x)?;
    let tol = s.contact_distance * nw.length_scale;
    let x0 = &problem.statics.x0;
    let contacts = nw
        .pairs
        .iter()
        .enumerate()
        .map(|(j, p)| {
            let gap = p.gap(problem.obstacles, &x, 1.0);
            let u = node_position(&x, p.node) - node_position(x0, p.node);
            let slip = u - p.normal * p.normal.dot(&u);
            let status = if gap > tol {
                ContactStatus::Separated
            } else if slip.norm() > tol {
                ContactStatus::Sliding
            } else {
                ContactStatus::Sticking
            };
            NodeContact {
                obstacle: p.obstacle,
                node: p.node,
                normal: p.normal.into(),
                gap,
                normal_force: conv.normal[j],
                friction_force: conv.tangential[j].into(),
                slip: slip.into(),
                status,
            }
        })
        .collect();
    stats.residual = conv.residual;
    stats.force_scale = conv.force_scale;
    stats.penetration = conv.penetration;
    Ok(ContactEquilibrium {
        positions: x,
        reactions,
        contact_forces,
        contacts,
        energy,
        stats,
        tray: None,
    })
}
