//! The reverse sweep over a walk: exact gradients of the periodic mean of the planar motion
//! (step, L1, theta1, theta2) and of state functionals (apex height under load, SMA pull and
//! wire stress when actuated) with respect to design parameters. The sweep runs through
//! every cycle walked (the transient ones too): the mean over the orbit's last period is a
//! function of the whole chain, and unrolling it is exact for the cycles walked (the
//! alternative, the adjoint of the orbit's fixed point, Christianson 1994, agrees with it
//! to the orbit's mismatch).
//!
//! States, in order: the loaded shape (no foot sticking), then per cycle heating (the
//! `heating` feet stick) and cooling (the `cooling` feet stick). State `s` solves
//! `R_s(u_s) = 0` with its prescribed DOFs (feet) at the values of the placed state
//! before it, `b = x_{s-1}` (the rest shape for the first), and is placed by minimum slip,
//! `x_s = M(u_s, b)`. For `J = sum_c w_c J(y_c, r_c)` over the cycles of the period (`y_c`
//! a cycle's start, `r_c` its end) the sweep runs from the last state back to the first:
//!
//! ```text
//! (ubar, bbar) = M^T xbar_s             (crate::sensitivity::slip)
//! K_ff lambda = ubar_f                  (exact tangent at u_s)
//! dJ/dp -= lambda . dR_s/dp             (crate::sensitivity::residual)
//! bbar_c += ubar_c - (K lambda)_c,      xbar_{s-1} += bbar
//! ```

use super::design::{ModelDirection, Parameter};
use super::functional::Functional;
use super::linearization::Linearization;
use super::residual::residual_derivative;
use super::rest_shape::DesignMotion;
use super::slip::{placement_transpose, unplace};
use super::SensitivityError;
use crate::gait::cycle::{heated_model, resolve};
use crate::gait::{ground_supports, Slip};
use crate::model::{Assembler, DofMap, Model};
use crate::robot::{GaitSpec, Robot, Walk};

/// One converged state of the chain.
pub(super) struct State {
    pub(super) name: String,
    pub(super) model: Model,
    pub(super) stick: Vec<usize>,
    pub(super) slip: Slip,
    /// Solved (before placement) configuration.
    pub(super) solved: Vec<f64>,
    pub(super) fixed: Vec<bool>,
}

/// The state `x` solved from `before` with the feet `stick` pinned, placed by `slip`.
pub(super) fn state(
    robot: &Robot,
    name: String,
    model: &Model,
    (stick, slip): (&[usize], Slip),
    before: &[f64],
    x: &[f64],
) -> State {
    let (supports, _) = ground_supports(before, &robot.feet, stick);
    State {
        name,
        model: model.clone(),
        stick: stick.to_vec(),
        slip,
        solved: unplace(&slip, x),
        fixed: supports.fixed_mask(model.node_count()),
    }
}

/// The loaded state of a walk (the rule's and the friction gait's alike).
pub(super) fn loaded_state(robot: &Robot, w: &Walk) -> State {
    let (rest, x) = (&robot.rest.positions, &w.loaded.positions);
    state(robot, "loaded".into(), &robot.model, (&[], w.loaded_slip), rest, x)
}

fn states(robot: &Robot, gait: &GaitSpec, w: &Walk) -> Result<Vec<State>, SensitivityError> {
    let hot_heated = gait.heated_actuators(robot.model.actuators.len());
    let heated = hot_heated.map_err(crate::robot::RobotError::OutOfRange)?;
    let gait_error = |e| SensitivityError::Robot(crate::robot::RobotError::Gait(e));
    let stick_hot = resolve("heating", &gait.heating, &robot.feet).map_err(gait_error)?;
    let stick_cold = resolve("cooling", &gait.cooling, &robot.feet).map_err(gait_error)?;
    let hot = heated_model(&robot.model, &heated).map_err(gait_error)?;
    let mut out = vec![loaded_state(robot, w)];
    let mut before = &w.loaded.positions;
    for (c, cycle) in w.cycles.iter().enumerate() {
        let x = &cycle.actuated.positions;
        let heat = (stick_hot.as_slice(), cycle.slips[0]);
        out.push(state(robot, format!("cycle {} heating", c + 1), &hot, heat, before, x));
        let r = &cycle.relaxed.positions;
        let cool = (stick_cold.as_slice(), cycle.slips[1]);
        out.push(state(robot, format!("cycle {} cooling", c + 1), &robot.model, cool, x, r));
        before = r;
    }
    Ok(out)
}

/// `dR/dp` of every parameter (its direction `dirs`) at the solved state `x` of `model`.
pub(super) fn residuals(
    model: &Model,
    x: &[f64],
    dirs: &[ModelDirection],
) -> Result<Vec<Vec<f64>>, SensitivityError> {
    let dr = |d: &ModelDirection| residual_derivative(model, x, d);
    Ok(dirs.iter().map(dr).collect::<Result<Vec<_>, _>>()?)
}

/// One state of the reverse sweep under the rule: the placement's transpose, the adjoint
/// solve, `g -= lambda . dR/dp`; returns the adjoint passed to the state before (`bbar`).
pub(super) fn rule_adjoint(
    st: &State,
    linear: &mut Linearization,
    residuals: &[Vec<f64>],
    (before, feet): (&[f64], &[crate::gait::Foot]),
    xbar: &[f64],
    g: &mut [f64],
) -> Vec<f64> {
    let (ubar, mut bbar) = placement_transpose(&st.slip, &st.solved, before, feet, &st.stick, xbar);
    let lambda = linear.solve(&ubar);
    for (gk, dr) in g.iter_mut().zip(residuals) {
        *gk -= dot(&lambda, dr);
    }
    let k_lambda = linear.multiply(&lambda);
    for (d, &fixed) in st.fixed.iter().enumerate() {
        if fixed {
            bbar[d] += ubar[d] - k_lambda[d];
        }
    }
    bbar
}

/// `a . b`.
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The rule walk `w`'s gradients of `functionals` (rows) with respect to `parameters`.
pub(super) fn rule_sweep(
    robot: &Robot,
    gait: &GaitSpec,
    w: &Walk,
    parameters: &[Parameter],
    functionals: &[Functional],
) -> Result<Vec<Vec<f64>>, SensitivityError> {
    let states = states(robot, gait, w)?;
    let placed = placed_states(w);
    let before = |s: usize| if s == 0 { robot.rest.positions.as_slice() } else { placed[s - 1] };
    let motion = DesignMotion::new(robot, parameters)?;
    let mut linear = Vec::with_capacity(states.len());
    let mut residuals_of = Vec::with_capacity(states.len());
    let mut dirs = Vec::with_capacity(states.len());
    for st in &states {
        linear.push(Linearization::at(&st.model, &st.fixed, &st.solved, &st.name)?);
        let d = motion.directions(&st.model)?;
        residuals_of.push(residuals(&st.model, &st.solved, &d)?);
        dirs.push(d);
    }
    let models: Vec<&Model> = states.iter().map(|s| &s.model).collect();
    let mut gradient = Vec::with_capacity(functionals.len());
    for f in functionals {
        if f.is_eigenvalue() {
            let (lin, dr) = (&mut linear[0], &residuals_of[0]);
            gradient.push(eigen_gradient(*f, robot, &dirs[0], &states[0], lin, dr)?);
            continue;
        }
        let weights = f.cycle_weights(robot, gait, w);
        let (mut xbar, mut g) = seeds(f, robot, (&dirs, &models), &placed, &weights);
        for s in (0..states.len()).rev() {
            let at = (before(s), robot.feet.as_slice());
            let bbar =
                rule_adjoint(&states[s], &mut linear[s], &residuals_of[s], at, &xbar[s], &mut g);
            if s > 0 {
                xbar[s - 1].iter_mut().zip(&bbar).for_each(|(a, b)| *a += b);
            } else {
                // the first state starts from the rest shape, which may move
                motion.add_rest_adjoint(&bbar, &mut g);
            }
        }
        gradient.push(g);
    }
    Ok(gradient)
}

/// The placed states of a walk: loaded, then per cycle actuated and relaxed.
pub(super) fn placed_states(w: &Walk) -> Vec<&[f64]> {
    std::iter::once(w.loaded.positions.as_slice())
        .chain(
            w.cycles
                .iter()
                .flat_map(|c| [c.actuated.positions.as_slice(), c.relaxed.positions.as_slice()]),
        )
        .collect()
}

/// The adjoint seeds of `f`: `dJ/dx_s` per state and the explicit `dJ/dp` per parameter
/// (`dirs[s]`: the parameters' directions in state `s`). `weights` are the cycles `f` reads
/// and their weights ([`Functional::cycle_weights`]): cycle `c` runs from state `2c` to
/// `2c + 2` through its heated state `2c + 1`.
pub(super) fn seeds(
    f: &Functional,
    robot: &Robot,
    (dirs, models): (&[Vec<ModelDirection>], &[&Model]),
    placed: &[&[f64]],
    weights: &[(usize, f64)],
) -> (Vec<Vec<f64>>, Vec<f64>) {
    let n = placed[0].len();
    let mut xbar = vec![vec![0.0; n]; models.len()];
    let mut explicit = vec![0.0; dirs[0].len()];
    let axpy =
        |y: &mut [f64], k: f64, x: &[f64]| y.iter_mut().zip(x).for_each(|(a, b)| *a += k * b);
    if f.is_motion() {
        for &(c, k) in weights {
            let (gy, gr) = f.motion_gradient(&robot.frame, placed[2 * c], placed[2 * c + 2]);
            axpy(&mut xbar[2 * c], k, &gy);
            axpy(&mut xbar[2 * c + 2], k, &gr);
        }
        return (xbar, explicit);
    }
    if *f == Functional::ApexHeight {
        if let Ok([apex, ..]) = robot.weave.set("apex") {
            xbar[0][3 * apex + 2] = 1.0;
        }
        return (xbar, explicit);
    }
    for &(c, k) in weights {
        let s = 2 * c + 1;
        let (seed, change) = heated_seed(f, models[s], placed[s], &dirs[s]);
        axpy(&mut xbar[s], k, &seed);
        axpy(&mut explicit, k, &change);
    }
    (xbar, explicit)
}

/// `(dJ/dx, dJ/dp at fixed x)` of a heated-state functional (energy, SMA pull or stress) at
/// the heated state `x` of `model`, the parameters' directions `dirs` there.
fn heated_seed(
    f: &Functional,
    model: &Model,
    x: &[f64],
    dirs: &[ModelDirection],
) -> (Vec<f64>, Vec<f64>) {
    let mut xbar = vec![0.0; x.len()];
    let mut explicit = vec![0.0; dirs.len()];
    match f {
        Functional::Energy => {
            // dE/dx is the internal force; at fixed x, dE = 1/2 (L - L0)^2 dk for bars,
            // 1/2 (theta - theta0)^2 dk for hinges, and K (L - L0) (dL - dL0) + 1/2 (L - L0)^2 dK
            // for the SMAs (dL: ends moving)
            let asm = Assembler::new(model, DofMap::all_free(model.dof_count()));
            // a collapsed element fails the walk before it gets here
            let _ = asm.internal_force(model, x, &mut xbar);
            for (g, d) in explicit.iter_mut().zip(dirs) {
                *g += energy_change(model, x, d);
            }
        }
        Functional::SmaPull | Functional::SmaStress => {
            // F = K (L - L0) of actuator 0; tau = c F with c = K_W 8 D / (pi d^3), which
            // the wire and coil diameters change
            let Some(a) = model.actuators.first() else { return (xbar, explicit) };
            let stress = matches!(f, Functional::SmaStress);
            let c = if stress { a.spring.shear_stress(1.0) } else { 1.0 };
            let [xa, xb] = a.end_positions(x);
            let d = xb - xa;
            let force = c * a.rate() / d.norm() * d;
            a.ends[1].spread(&force, &mut xbar);
            a.ends[0].spread(&-force, &mut xbar);
            for (g, dir) in explicit.iter_mut().zip(dirs) {
                let (dl0, dk) = (dir.actuator_rest[0], dir.actuator_rate[0]);
                // the length changes at fixed x where the ends move on the mesh
                let dl: f64 = (0..2)
                    .map(|end| {
                        dir.actuator_ends.first().map_or(0.0, |dw| {
                            super::design::end_motion_along_axis(a, end, &dw[end], x)
                        })
                    })
                    .sum();
                *g += c * (dk * (d.norm() - a.rest_length) + a.rate() * (dl - dl0));
                if stress {
                    let dc = dir.actuator_stress_factor.first().copied().unwrap_or(0.0);
                    *g += dc * a.rate() * (d.norm() - a.rest_length);
                }
            }
        }
        _ => {}
    }
    (xbar, explicit)
}

/// The gradient of an eigenvalue functional: `d lambda = mean of eig(Phi^T K' Phi)` over its
/// cluster (its trace over `r`, smooth where the cluster does not split from the rest; the
/// deflation penalty adds nothing, its modes being orthogonal to `Phi`), with
/// `K' = dK/dp + dK[du/dp]`. The stability margin lives at the loaded state, whose
/// `K_ff du_f = -dR_f/dp - K_fc dX_c` (its feet are prescribed at the rest shape, which moves
/// by `dX` with a weave parameter: [`super::rest_shape`]); the flexible eigenvalue at the
/// rest shape (`du = dX`). `dirs`: the parameters' directions at the loaded state.
pub(super) fn eigen_gradient(
    f: Functional,
    robot: &Robot,
    dirs: &[ModelDirection],
    loaded: &State,
    linear: &mut Linearization,
    residuals: &[Vec<f64>],
) -> Result<Vec<f64>, SensitivityError> {
    let model = &loaded.model;
    let (x, cluster) = match f {
        Functional::StabilityMargin => {
            (&loaded.solved, super::functional::margin(model, &loaded.solved, &robot.feet)?)
        }
        _ => (&robot.rest.positions, super::functional::flexible(model, &robot.rest.positions)?),
    };
    dirs.iter()
        .zip(residuals)
        .map(|(d, dr)| {
            let mut change = super::eigen_gap::explicit_change(d);
            if f == Functional::StabilityMargin {
                // the feet are prescribed at the rest shape: du_c = dX_c
                let prescribed = |i: usize| loaded.fixed[i] && !d.rest.is_empty();
                let db: Vec<f64> =
                    (0..dr.len()).map(|i| if prescribed(i) { d.rest[i] } else { 0.0 }).collect();
                let rhs: Vec<f64> =
                    dr.iter().zip(linear.multiply(&db)).map(|(a, b)| a + b).collect();
                let du = linear.solve(&rhs).iter().zip(&db).map(|(v, b)| b - v).collect();
                change = change.with_state(du);
            } else if !d.rest.is_empty() {
                change = change.with_state(d.rest.clone());
            }
            let derivative = cluster.derivative(model, x, &change)?;
            Ok(super::functional::mean(&derivative.values))
        })
        .collect()
}

/// `dE/dp` at fixed `x` of the strain energy of `model` along `d` (see [`seeds`]).
fn energy_change(model: &Model, x: &[f64], d: &super::design::ModelDirection) -> f64 {
    let mut out = 0.0;
    for (b, &dk) in model.bars.iter().zip(&d.bar_stiffness) {
        out += 0.5 * (b.length(x) - b.rest_length).powi(2) * dk;
    }
    for (h, &dk) in model.hinges.iter().zip(&d.hinge_stiffness) {
        out += h.angle(x).map_or(0.0, |t| 0.5 * (t - h.rest_angle).powi(2) * dk);
    }
    for (i, a) in model.actuators.iter().enumerate() {
        let stretch = a.length(x) - a.rest_length;
        let dl: f64 = d.actuator_ends.get(i).map_or(0.0, |dw| {
            (0..2).map(|end| super::design::end_motion_along_axis(a, end, &dw[end], x)).sum()
        });
        let dl0 = d.actuator_rest.get(i).copied().unwrap_or(0.0);
        let dk = d.actuator_rate.get(i).copied().unwrap_or(0.0);
        out += a.rate() * stretch * (dl - dl0) + 0.5 * stretch * stretch * dk;
    }
    out
}
