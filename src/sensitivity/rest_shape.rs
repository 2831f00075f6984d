//! How the placed rest shape moves with a weave parameter, and what follows from it.
//!
//! The rest shape is the form-finding equilibrium `R(X; p) = 0` of the unloaded weave
//! (`crate::robot::form_finding`), stood on its feet by a rigid motion
//! (`crate::robot::placement`) that makes six conditions on the feet hold (sums over the feet
//! `f`, `D_f = X_f - mean`, `F` = mean of the front feet - mean of the back feet):
//!
//! ```text
//! sum_f X_f = 0                                  (3: centroid at the origin, on the plane)
//! sum_f D_fx D_fz = 0,  sum_f D_fy D_fz = 0      (z = 0 is the feet's best-fit plane)
//! F_y = 0                                        (heading along +x)
//! ```
//!
//! Differentiating: `K du = -dR/dp` with a statically determinate support (3-2-1 at the
//! support feet: it removes only the rigid motions), then `dX = du + w x X + t`, the rigid
//! increment `(w, t)` from the six linearized conditions (a 6 x 6 solve).
//!
//! What follows from `dX` in the walk ([`add_rest_terms`]): a cold SMA installed at its
//! attachment distance `L = |x_b - x_a|` changes its stress-free length by
//! `e . (dx_b - dx_a)`; the tray weights of an off-centre payload move with the tray nodes
//! (`crate::robot::loading::tray_weight_motion`); and the first state's feet, prescribed at
//! their rest positions, move by `dX` (the reverse sweep's `bbar_0 . dX`).

use super::design::{ModelDirection, Parameter};
use super::linearization::Linearization;
use super::residual::residual_derivative;
use super::SensitivityError;
use crate::model::{node_position, ActuatorState, Model};
use crate::robot::{support_feet, Robot, RobotError};
use crate::solve::Supports;
use nalgebra::{Matrix6, Vector3, Vector6};

/// `dX/dp` of the placed rest shape (full DOF vector), or `None` where `p` leaves the rest
/// shape where it is.
pub fn rest_motion(robot: &Robot, p: &Parameter) -> Result<Option<Vec<f64>>, SensitivityError> {
    if !p.moves_rest_shape() {
        return Ok(None);
    }
    let x = &robot.rest.positions;
    let mut model = robot.model.clone();
    model.actuators.clear();
    model.clear_forces();
    let anchor = support_feet(&robot.weave, x)?;
    let supports = Supports::minimal_321(x, anchor[0], anchor[1], anchor[2])
        .map_err(|e| RobotError::Solve { stage: "form-finding sensitivity", source: e.into() })?;
    let fixed = supports.fixed_mask(model.node_count());
    let mut linear = Linearization::at(&model, &fixed, x, "form-finding")?;
    // the form-finding carries no load: only the stiffnesses move it
    let stiffness = ModelDirection { forces: Vec::new(), ..p.direction(robot, &model) };
    let dr = residual_derivative(&model, x, &stiffness)?;
    let mut dx: Vec<f64> = linear.solve(&dr).iter().map(|v| -v).collect();
    place(robot, x, &mut dx)?;
    Ok(Some(dx))
}

/// The six placement conditions, linearized at `x`, of the motion `v` (node -> velocity).
fn conditions(robot: &Robot, x: &[f64], v: &dyn Fn(usize) -> Vector3<f64>) -> Vector6<f64> {
    let feet: Vec<usize> = robot.feet.iter().map(|f| f.node).collect();
    let mean = feet.iter().map(|&n| node_position(x, n)).sum::<Vector3<f64>>() / feet.len() as f64;
    let mut c = Vector6::zeros();
    for &n in &feet {
        let (d, dv) = (node_position(x, n) - mean, v(n));
        c[0] += dv.x;
        c[1] += dv.y;
        c[2] += dv.z;
        c[3] += dv.x * d.z + d.x * dv.z;
        c[4] += dv.y * d.z + d.y * dv.z;
    }
    let centre = |nodes: &[usize]| nodes.iter().map(|&n| v(n).y).sum::<f64>() / nodes.len() as f64;
    c[5] = centre(&robot.frame.front) - centre(&robot.frame.back);
    c
}

/// Adds to `du` the rigid increment that keeps the placement conditions.
fn place(robot: &Robot, x: &[f64], du: &mut [f64]) -> Result<(), SensitivityError> {
    let rigid = |j: usize, n: usize| -> Vector3<f64> {
        let e = Vector3::ith(j % 3, 1.0);
        if j < 3 {
            e.cross(&node_position(x, n))
        } else {
            e
        }
    };
    let mut a = Matrix6::zeros();
    for j in 0..6 {
        a.set_column(j, &conditions(robot, x, &|n| rigid(j, n)));
    }
    let b = conditions(robot, x, &|n| node_position(du, n));
    let c = a.lu().solve(&-b).filter(|c| c.iter().all(|v| v.is_finite())).ok_or_else(|| {
        SensitivityError::Parameter {
            name: "rest shape".into(),
            reason: "the placement conditions do not fix the rigid motion (feet collinear?)".into(),
        }
    })?;
    for n in 0..x.len() / 3 {
        let m: Vector3<f64> = (0..6).map(|j| c[j] * rigid(j, n)).sum();
        for k in 0..3 {
            du[3 * n + k] += m[k];
        }
    }
    Ok(())
}

/// Adds to `d` (the direction of `p` in a state `model` of `robot`) what follows from the
/// rest shape moving by `dx`: the stress-free lengths of cold SMAs installed at their
/// attachment distance and the tray weights of an off-centre payload; sets `d.rest`.
pub fn add_rest_terms(
    d: &mut ModelDirection,
    robot: &Robot,
    model: &Model,
    dx: &[f64],
) -> Result<(), SensitivityError> {
    let x = &robot.rest.positions;
    for (i, (a, installed)) in model.actuators.iter().zip(&robot.actuators).enumerate() {
        if installed.installed_at_distance && a.state == ActuatorState::Cold {
            let [xa, xb] = a.end_positions(x);
            let [va, vb] = a.end_positions(dx);
            d.actuator_rest[i] += (xb - xa).normalize().dot(&(vb - va));
        }
    }
    if robot.loads.payload != 0.0 && robot.load.centre != [0.0; 2] {
        let tray = robot.weave.set("tray").map_err(RobotError::from)?;
        let xy = |v: &[f64], t: usize| [v[3 * t], v[3 * t + 1]];
        let q: Vec<[f64; 2]> = tray.iter().map(|&t| xy(x, t)).collect();
        let dq: Vec<[f64; 2]> = tray.iter().map(|&t| xy(dx, t)).collect();
        let dw = crate::robot::loading::tray_weight_motion(&q, &dq, robot.load.centre);
        for (&t, dw) in tray.iter().zip(dw) {
            d.forces[3 * t + 2] -= robot.loads.payload * dw;
        }
    }
    d.rest = dx.to_vec();
    Ok(())
}

/// The parameters of a sweep with their rest-shape motions: every state's directions with
/// what follows from the rest shape moving, and the sweep's last term `bbar_0 . dX`.
pub struct DesignMotion<'a> {
    robot: &'a Robot,
    parameters: &'a [Parameter],
    rest: Vec<Option<Vec<f64>>>,
}

impl<'a> DesignMotion<'a> {
    /// Solves for the rest shape's motion of every parameter that moves it.
    pub fn new(robot: &'a Robot, parameters: &'a [Parameter]) -> Result<Self, SensitivityError> {
        let rest = parameters.iter().map(|p| rest_motion(robot, p)).collect::<Result<_, _>>()?;
        Ok(Self { robot, parameters, rest })
    }

    /// The direction of every parameter in the state `model` ([`Parameter::direction`] and
    /// [`add_rest_terms`]).
    pub fn directions(&self, model: &Model) -> Result<Vec<ModelDirection>, SensitivityError> {
        self.parameters
            .iter()
            .zip(&self.rest)
            .map(|(p, dx)| {
                let mut d = p.direction(self.robot, model);
                if let Some(dx) = dx {
                    add_rest_terms(&mut d, self.robot, model, dx)?;
                }
                Ok(d)
            })
            .collect()
    }

    /// `g_k += bbar . dX_k`, with `bbar` the adjoint of the first state's start (the rest
    /// shape).
    pub fn add_rest_adjoint(&self, bbar: &[f64], g: &mut [f64]) {
        for (gk, dx) in g.iter_mut().zip(&self.rest) {
            *gk += dx.iter().flatten().zip(bbar).map(|(a, b)| a * b).sum::<f64>();
        }
    }
}
