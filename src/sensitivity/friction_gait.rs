//! The reverse sweep over a walk of the gait model `friction`: the loaded state (on
//! frictionless ground, placed by minimum slip, as under the rule), then per cycle the
//! heating and cooling halves, each a contact equilibrium linearized with its active set
//! held ([`super::contact`]). A half starts where the one before ended (no placement), and
//! its friction laws' forward direction is the centreline `h = v / |v|` (`v` = front minus
//! back feet) at the cycle's start, whose angle `psi` moves with that state:
//! `dpsi = (v_x dv_y - v_y dv_x) / |v|^2`. For each functional, from the last half back:
//!
//! ```text
//! (mu, xbar_ref, psibar) = adjoint of the half at xbar_s
//! dJ/dp -= mu . dR_s/dp,   xbar_{s-1} += xbar_ref,   xbar_start += psibar dpsi/dx
//! ```
//!
//! and the loaded state as under the rule ([`super::gait`]).

use super::contact::HalfLinearization;
use super::design::Parameter;
use super::functional::Functional;
use super::gait::{
    dot, eigen_gradient, loaded_state, placed_states, residuals, rule_adjoint, seeds,
};
use super::linearization::Linearization;
use super::rest_shape::DesignMotion;
use super::SensitivityError;
use crate::contact::ContactStatus;
use crate::gait::cycle::heated_model;
use crate::gait::{FootFrame, FootState};
use crate::model::Model;
use crate::robot::{friction_settings, GaitSpec, Robot, RobotError, Walk};

fn invalid(stage: &str, reason: String) -> SensitivityError {
    SensitivityError::FrictionGait { stage: stage.to_string(), reason }
}

/// `xbar += psibar dpsi/dx` of the heading angle of `frame` at `x`.
pub fn heading_transpose(frame: &FootFrame, x: &[f64], psibar: f64, xbar: &mut [f64]) {
    let h = frame.heading(x);
    let mean = |nodes: &[usize]| {
        let s: nalgebra::Vector2<f64> =
            nodes.iter().map(|&n| nalgebra::Vector2::new(x[3 * n], x[3 * n + 1])).sum();
        s / nodes.len().max(1) as f64
    };
    let v = (mean(&frame.front) - mean(&frame.back)).norm();
    // dpsi/dv = (-h_y, h_x) / |v|
    let d = nalgebra::Vector2::new(-h.y, h.x) * (psibar / v);
    for (nodes, sign) in [(&frame.front, 1.0), (&frame.back, -1.0)] {
        let w = sign / nodes.len().max(1) as f64;
        for &n in nodes.iter() {
            xbar[3 * n] += w * d.x;
            xbar[3 * n + 1] += w * d.y;
        }
    }
}

/// Checks that the feet's recorded states are the held active set's.
fn same_states(
    stage: &str,
    lin: &HalfLinearization,
    recorded: &[FootState],
) -> Result<(), SensitivityError> {
    for f in recorded {
        let held = lin.nodes().iter().find(|g| g.node == f.node);
        let status = held.map_or(ContactStatus::Separated, |g| g.status);
        if status != f.status {
            let why =
                format!("foot {} was {:?} in the walk, {status:?} at its state", f.name, f.status);
            return Err(invalid(stage, why));
        }
    }
    Ok(())
}

/// The gradients of `functionals` (rows) with respect to `parameters` (columns) of the
/// friction walk `w` of `robot`.
pub(super) fn sweep(
    robot: &Robot,
    gait: &GaitSpec,
    w: &Walk,
    parameters: &[Parameter],
    functionals: &[Functional],
) -> Result<Vec<Vec<f64>>, SensitivityError> {
    let spec = gait
        .friction
        .as_ref()
        .ok_or(RobotError::Friction(crate::robot::FrictionSpecError::Missing))?;
    let settings = friction_settings(robot, gait);
    let heated =
        gait.heated_actuators(robot.model.actuators.len()).map_err(RobotError::OutOfRange)?;
    let hot = heated_model(&robot.model, &heated).map_err(RobotError::Gait)?;
    let placed = placed_states(w);
    let loaded = loaded_state(robot, w);
    let mut loaded_lin =
        Linearization::at(&loaded.model, &loaded.fixed, &loaded.solved, &loaded.name)?;
    let motion = DesignMotion::new(robot, parameters)?;
    let mut dirs = vec![motion.directions(&loaded.model)?];
    let loaded_dr = residuals(&loaded.model, &loaded.solved, &dirs[0])?;
    let mut halves = Vec::new();
    let mut half_dr = Vec::new();
    let mut models: Vec<&Model> = vec![&robot.model];
    for (c, cycle) in w.cycles.iter().enumerate() {
        let Some(record) = &cycle.friction else {
            return Err(invalid(&format!("cycle {}", c + 1), "no friction record".into()));
        };
        let h = robot.frame.heading(placed[2 * c]);
        let feet = spec.laws(&robot.feet, [h.x, h.y]);
        let parts = [
            ("heating", &hot, &cycle.actuated, &record.heating),
            ("cooling", &robot.model, &cycle.relaxed, &record.cooling),
        ];
        for (k, (half, model, eq, recorded)) in parts.into_iter().enumerate() {
            let stage = format!("cycle {} {half}", c + 1);
            if eq.stats.increments != 1 {
                let why = format!(
                    "{} ramp increments: the adjoint follows one increment per half (friction is \
                     path dependent; set gait.actuation_increments = 1)",
                    eq.stats.increments
                );
                return Err(invalid(&stage, why));
            }
            let (x, x_ref) = (placed[2 * c + 1 + k], placed[2 * c + k]);
            let lin = HalfLinearization::at(model, x, x_ref, &feet, &settings, &stage)?;
            same_states(&stage, &lin, recorded)?;
            halves.push(lin);
            let d = motion.directions(model)?;
            half_dr.push(residuals(model, x, &d)?);
            dirs.push(d);
            models.push(model);
        }
    }
    let mut gradient = Vec::with_capacity(functionals.len());
    for f in functionals {
        if f.is_eigenvalue() {
            let g = eigen_gradient(*f, robot, &dirs[0], &loaded, &mut loaded_lin, &loaded_dr);
            gradient.push(g?);
            continue;
        }
        let weights = f.cycle_weights(robot, gait, w);
        let (mut xbar, mut g) = seeds(f, robot, (&dirs, &models), &placed, &weights);
        for s in (1..placed.len()).rev() {
            let adjoint = halves[s - 1].adjoint(&xbar[s]);
            for (gk, dr) in g.iter_mut().zip(&half_dr[s - 1]) {
                *gk -= dot(&adjoint.multiplier, dr);
            }
            xbar[s - 1].iter_mut().zip(&adjoint.reference).for_each(|(a, b)| *a += b);
            let start = 2 * ((s - 1) / 2);
            heading_transpose(&robot.frame, placed[start], adjoint.heading, &mut xbar[start]);
        }
        let at = (robot.rest.positions.as_slice(), robot.feet.as_slice());
        let bbar = rule_adjoint(&loaded, &mut loaded_lin, &loaded_dr, at, &xbar[0], &mut g);
        motion.add_rest_adjoint(&bbar, &mut g);
        gradient.push(g);
    }
    Ok(gradient)
}
