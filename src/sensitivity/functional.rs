//! Functionals of a cycle's planar motion and their exact gradients with respect to the
//! configurations `y` (start of the cycle) and `r` (end), as `crate::gait::PlanarMotion`
//! defines them: `d = c(r) - c(y)` with `c` the centre of all feet, `h0 = unit(v(y))`,
//! `h1 = unit(v(r))` with `v` from the mean of the back feet to the mean of the front feet.
//!
//! ```text
//! step   = d . h0                         L1     = |d|
//! theta1 = atan2(h0 x d, h0 . d)          theta2 = -atan2(h0 x h1, h0 . h1)
//! front_advance = d_f . h0                back_advance = d_b . h0
//! ```
//!
//! with `d_f`, `d_b` the translations of the centres of the front and of the back feet.
//!
//! Each is written through its partials in `d`, `h0`, `h1`, chained with
//! `dh/dv = (I - h h^T) / |v|`.

use super::cluster::cluster_size;
pub(crate) use super::cluster::Grouping;
use super::eigen::StabilityMargin;
use super::tangent_derivative::DerivativeError;
use crate::gait::FootFrame;
use crate::model::{ActiveBar, ActuatorState, DofMap, Model};
use crate::robot::{GaitSpec, Robot, Walk};
use nalgebra::{Matrix2, Vector2};
use serde::Serialize;

/// A scalar read out of a walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Functional {
    /// Step along the initial centreline, m (mean over the orbit's period).
    Step,
    /// Translation of the feet centre, m (mean over the period).
    L1,
    /// Direction of the translation from the centreline, rad (mean over the period).
    Theta1,
    /// Clockwise rotation of the centreline, rad (mean over the period).
    Theta2,
    /// Advance of the centre of the front feet along the initial centreline, m (mean over
    /// the period): with [`Functional::BackAdvance`], how the step splits between the ends.
    FrontAdvance,
    /// Advance of the centre of the back feet along the initial centreline, m (mean).
    BackAdvance,
    /// Height of the apex node in the loaded shape, m.
    ApexHeight,
    /// Pull of the first SMA at the actuated state (hot if heated), N: the largest over the
    /// period's cycles.
    SmaPull,
    /// Wahl-corrected wire shear stress of the first SMA there (the largest over the period),
    /// `tau = K_W 8 F D / (pi d^3)`, Pa.
    SmaStress,
    /// Strain energy stored at the actuated state (bars, hinges and SMAs, the heated ones
    /// hot), J, the mean over the period: the work the SMAs have put into the weave.
    Energy,
    /// Stability margin under load: the lowest elastic eigenvalue of the tangent at the
    /// loaded state on frictionless ground (feet held in z, in-plane rigid motions deflated;
    /// the mean of its cluster where repeated, which is differentiable), N/m. It vanishes
    /// where the weave buckles under the tray.
    StabilityMargin,
    /// The flexible eigenvalue: the lowest elastic eigenvalue of the free-free rest shape
    /// with the cold SMAs installed (their axial rate along their line; the mean of its
    /// cluster where repeated), N/m. It moves with the SMA rate and attachment.
    FlexibleEigenvalue,
}

impl Functional {
    /// All of them.
    pub const ALL: [Functional; 12] = [
        Functional::Step,
        Functional::L1,
        Functional::Theta1,
        Functional::Theta2,
        Functional::FrontAdvance,
        Functional::BackAdvance,
        Functional::ApexHeight,
        Functional::SmaPull,
        Functional::SmaStress,
        Functional::Energy,
        Functional::StabilityMargin,
        Functional::FlexibleEigenvalue,
    ];

    /// All but the eigenvalue functionals (no eigen solve per evaluation).
    pub const STATES: [Functional; 10] = [
        Functional::Step,
        Functional::L1,
        Functional::Theta1,
        Functional::Theta2,
        Functional::FrontAdvance,
        Functional::BackAdvance,
        Functional::ApexHeight,
        Functional::SmaPull,
        Functional::SmaStress,
        Functional::Energy,
    ];

    /// Those of the cycles' foot motion.
    pub const MOTION: [Functional; 6] = [
        Functional::Step,
        Functional::L1,
        Functional::Theta1,
        Functional::Theta2,
        Functional::FrontAdvance,
        Functional::BackAdvance,
    ];

    /// Name in reports.
    pub fn name(&self) -> &'static str {
        match self {
            Functional::Step => "step",
            Functional::L1 => "l1",
            Functional::Theta1 => "theta1",
            Functional::Theta2 => "theta2",
            Functional::FrontAdvance => "front_advance",
            Functional::BackAdvance => "back_advance",
            Functional::ApexHeight => "apex_height",
            Functional::SmaPull => "sma_pull",
            Functional::SmaStress => "sma_stress",
            Functional::Energy => "energy",
            Functional::StabilityMargin => "stability_margin",
            Functional::FlexibleEigenvalue => "flexible_eigenvalue",
        }
    }

    /// Whether it is read from the cycles' planar motion.
    pub fn is_motion(&self) -> bool {
        Self::MOTION.contains(self)
    }

    /// Whether it is an eigenvalue of the loaded or the rest shape.
    pub fn is_eigenvalue(&self) -> bool {
        matches!(self, Self::StabilityMargin | Self::FlexibleEigenvalue)
    }

    /// Value of the functional in a walk of `robot` with `gait` (`NaN` where it does not
    /// apply: an SMA functional on a robot without SMAs). Functionals of the cycles are read
    /// over the orbit's last period ([`Self::cycle_weights`]): the means of the motion and
    /// of the energy, the largest SMA pull and stress.
    pub fn of(&self, robot: &Robot, gait: &GaitSpec, w: &Walk) -> f64 {
        let m = w.motion();
        let weighted = |value: &dyn Fn(usize) -> f64| {
            self.cycle_weights(robot, gait, w).iter().map(|&(c, k)| k * value(c)).sum::<f64>()
        };
        match self {
            Functional::Step => m.step,
            Functional::L1 => m.l1,
            Functional::Theta1 => m.theta1,
            Functional::Theta2 => m.theta2,
            Functional::FrontAdvance | Functional::BackAdvance => weighted(&|c| {
                self.advance(&robot.frame, cycle_start(w, c), &w.cycles[c].relaxed.positions)
            }),
            Functional::ApexHeight => match robot.weave.set("apex") {
                Ok([apex, ..]) => w.loaded.positions[3 * apex + 2],
                _ => f64::NAN,
            },
            Functional::StabilityMargin => {
                let (model, u) = loaded_state(robot, w);
                margin(&model, &u, &robot.feet).map_or(f64::NAN, |m| mean(&m.values))
            }
            Functional::FlexibleEigenvalue => {
                flexible(&robot.model, &robot.rest.positions).map_or(f64::NAN, |m| mean(&m.values))
            }
            Functional::Energy | Functional::SmaPull | Functional::SmaStress => {
                if w.cycles.is_empty() {
                    return f64::NAN;
                }
                weighted(&|c| self.at_heated(robot, gait, &w.cycles[c].actuated.positions))
            }
        }
    }

    /// The value of a heated-state functional (energy, SMA pull, SMA stress) at the
    /// actuated state `x` (`NaN` for the others, or without SMAs).
    fn at_heated(&self, robot: &Robot, gait: &GaitSpec, x: &[f64]) -> f64 {
        match self {
            Functional::Energy => match gait.heated_actuators(robot.model.actuators.len()) {
                Ok(heated) => {
                    let mut model = robot.model.clone();
                    for &i in &heated {
                        model.actuators[i].set_state(ActuatorState::Hot);
                    }
                    strain_energy(&model, x)
                }
                _ => f64::NAN,
            },
            Functional::SmaPull | Functional::SmaStress => match robot.model.actuators.first() {
                Some(cold) => {
                    let heated = gait.heated.as_ref().is_none_or(|h| h.contains(&0));
                    let a = if heated { hot_actuator(cold) } else { cold.clone() };
                    let pull = a.tension(x);
                    if *self == Functional::SmaPull {
                        pull
                    } else {
                        a.spring.shear_stress(pull)
                    }
                }
                None => f64::NAN,
            },
            _ => f64::NAN,
        }
    }

    /// The cycles a cycle functional reads and their weights: `1/p` on each cycle of the
    /// orbit's last period for the motion and the energy (their means), `1` on the cycle of
    /// the largest value for the SMA pull and stress (the worst cycle bounds the wire; its
    /// gradient is that cycle's, exact where the largest is unique). Empty for the others.
    pub fn cycle_weights(&self, robot: &Robot, gait: &GaitSpec, w: &Walk) -> Vec<(usize, f64)> {
        let period = w.orbit.last_period(w.cycles.len());
        let p = period.len().max(1) as f64;
        match self {
            _ if self.is_motion() => period.map(|c| (c, 1.0 / p)).collect(),
            Functional::Energy => period.map(|c| (c, 1.0 / p)).collect(),
            Functional::SmaPull | Functional::SmaStress => {
                let value = |c: usize| self.at_heated(robot, gait, &w.cycles[c].actuated.positions);
                period
                    .max_by(|&a, &b| value(a).total_cmp(&value(b)))
                    .map(|c| vec![(c, 1.0)])
                    .unwrap_or_default()
            }
            _ => Vec::new(),
        }
    }

    /// The feet whose centre's translation `d` the functional reads: the front or the
    /// back feet for the advances, all feet otherwise.
    fn translated_feet(&self, frame: &FootFrame) -> Vec<usize> {
        match self {
            Functional::FrontAdvance => frame.front.clone(),
            Functional::BackAdvance => frame.back.clone(),
            _ => frame.front.iter().chain(&frame.back).copied().collect(),
        }
    }

    /// `d . h0` with `d` the translation of [`Self::translated_feet`]'s centre from `y` to `r`.
    fn advance(&self, frame: &FootFrame, y: &[f64], r: &[f64]) -> f64 {
        translation(&self.translated_feet(frame), y, r).dot(&frame.heading(y))
    }

    /// Gradients `(dJ/dy, dJ/dr)` (full DOF vectors) of a motion functional of the motion
    /// from `y` to `r` (zero for the others).
    pub fn motion_gradient(&self, frame: &FootFrame, y: &[f64], r: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
        // d cross(a, b) / d a = (b_y, -b_x); / d b = (-a_y, a_x)
        let d_first = |b: Vector2<f64>| Vector2::new(b.y, -b.x);
        let d_second = |a: Vector2<f64>| Vector2::new(-a.y, a.x);
        let feet = self.translated_feet(frame);
        let d = translation(&feet, y, r);
        let (h0, h1) = (frame.heading(y), frame.heading(r));
        let zero = Vector2::zeros();
        // partials in d, h0, h1
        let (gd, gh0, gh1) = match self {
            Functional::Step | Functional::FrontAdvance | Functional::BackAdvance => (h0, d, zero),
            Functional::L1 => (d / d.norm().max(f64::MIN_POSITIVE), zero, zero),
            Functional::Theta1 => {
                let (a, b) = (cross(h0, d), h0.dot(&d));
                let q = (a * a + b * b).max(f64::MIN_POSITIVE);
                ((b * d_second(h0) - a * h0) / q, (b * d_first(d) - a * d) / q, zero)
            }
            Functional::Theta2 => {
                let (a, b) = (cross(h0, h1), h0.dot(&h1));
                let q = (a * a + b * b).max(f64::MIN_POSITIVE);
                (zero, -(b * d_first(h1) - a * h1) / q, -(b * d_second(h0) - a * h0) / q)
            }
            _ => (zero, zero, zero),
        };
        let (mut gy, mut gr) = (vec![0.0; y.len()], vec![0.0; r.len()]);
        let add = |g: &mut [f64], n: usize, v: Vector2<f64>| {
            g[3 * n] += v.x;
            g[3 * n + 1] += v.y;
        };
        for &n in &feet {
            add(&mut gy, n, -gd / feet.len() as f64);
            add(&mut gr, n, gd / feet.len() as f64);
        }
        for (g, x, gh) in [(&mut gy, y, gh0), (&mut gr, r, gh1)] {
            let v = heading_vector(frame, x);
            let h = v / v.norm();
            let gv = (Matrix2::identity() - h * h.transpose()) * gh / v.norm();
            for &n in &frame.front {
                add(g, n, gv / frame.front.len() as f64);
            }
            for &n in &frame.back {
                add(g, n, -gv / frame.back.len() as f64);
            }
        }
        (gy, gr)
    }
}

/// The relaxed state cycle `c` (0-based) of `w` starts from: the loaded one, or the end of
/// the cycle before.
pub(crate) fn cycle_start(w: &Walk, c: usize) -> &[f64] {
    match c {
        0 => &w.loaded.positions,
        _ => &w.cycles[c - 1].relaxed.positions,
    }
}

/// Cluster tolerance (relative) of the stability margin.
const MARGIN_CLUSTER: f64 = 1e-6;

/// The loaded state as it was solved (before placement) and its model.
pub(crate) fn loaded_state(robot: &Robot, w: &Walk) -> (Model, Vec<f64>) {
    (robot.model.clone(), super::slip::unplace(&w.loaded_slip, &w.loaded.positions))
}

/// The stability margin of a robot standing on frictionless ground at `u`: the lowest
/// elastic eigenvalue cluster with the feet held in z only and the three in-plane rigid
/// motions (translations x, y, rotation about z) deflated ([`lowest_elastic`]), so that no
/// gauge (the solver's in-plane pins, which change the identity-metric eigenvalues) enters.
pub(crate) fn margin(
    model: &Model,
    u: &[f64],
    feet: &[crate::gait::Foot],
) -> Result<StabilityMargin, DerivativeError> {
    let mut fixed = vec![false; model.dof_count()];
    for f in feet {
        fixed[3 * f.node + 2] = true;
    }
    lowest_elastic(
        model,
        u,
        &fixed,
        &[[1, 0, 0], [0, 1, 0]],
        &[2],
        Grouping::Tolerance(MARGIN_CLUSTER),
    )
}

/// The flexible cluster of a free-free model at `x`: its lowest elastic eigenvalues, the six
/// rigid motions deflated.
pub(crate) fn flexible(model: &Model, x: &[f64]) -> Result<StabilityMargin, DerivativeError> {
    flexible_cluster(model, x, Grouping::Tolerance(MARGIN_CLUSTER))
}

/// [`flexible`] with the cluster grouped by `grouping`: dense up to
/// [`super::partial_flexible::PARTIAL_FLEXIBLE_DOFS`], partial (sparse) above.
pub(crate) fn flexible_cluster(
    model: &Model,
    x: &[f64],
    grouping: Grouping,
) -> Result<StabilityMargin, DerivativeError> {
    if model.dof_count() > super::partial_flexible::PARTIAL_FLEXIBLE_DOFS {
        return super::partial_flexible::flexible_partial(model, x, grouping);
    }
    let fixed = vec![false; model.dof_count()];
    lowest_elastic(model, x, &fixed, &[[1, 0, 0], [0, 1, 0], [0, 0, 1]], &[0, 1, 2], grouping)
}

/// The lowest eigenvalue cluster of the tangent on the free DOFs with the rigid motions
/// deflated: translations along the unit `translations` and rotations about the coordinate
/// axes `rotations` (through the centroid), orthonormalized into `R`, are shifted by a
/// penalty `s R R^T` (`s` = the largest diagonal entry). They are exact null vectors of the
/// tangent where loads and supports are invariant under them, so the elastic eigenpairs are
/// unchanged and orthogonal to `R`, and no gauge enters. `grouping` says which form the
/// cluster. Dense: for models up to a few thousand DOFs.
fn lowest_elastic(
    model: &Model,
    u: &[f64],
    fixed: &[bool],
    translations: &[[usize; 3]],
    rotations: &[usize],
    grouping: Grouping,
) -> Result<StabilityMargin, DerivativeError> {
    let n = model.dof_count();
    let dofs = DofMap::from_fixed(fixed);
    let asm = crate::model::Assembler::new(model, dofs.clone());
    let mut values = asm.new_values();
    asm.hessian(model, u, &mut values)?;
    let mut k = asm.dense(&values);
    let nodes = (n / 3).max(1) as f64;
    let centre: Vec<f64> =
        (0..3).map(|c| u.iter().skip(c).step_by(3).sum::<f64>() / nodes).collect();
    let motion = |d: usize| -> Vec<f64> {
        let (node, c) = (d / 3, d % 3);
        let p = |a: usize| u[3 * node + a] - centre[a];
        let mut m: Vec<f64> = translations.iter().map(|t| t[c] as f64).collect();
        // rotation about axis a: omega x p, component c
        m.extend(rotations.iter().map(|&a| match (a, c) {
            (0, 1) => -p(2),
            (0, 2) => p(1),
            (1, 0) => p(2),
            (1, 2) => -p(0),
            (2, 0) => -p(1),
            (2, 1) => p(0),
            _ => 0.0,
        }));
        m
    };
    let count = translations.len() + rotations.len();
    let by_dof: Vec<Vec<f64>> = dofs.free_dofs().iter().map(|&d| motion(d)).collect();
    let mut rigid: Vec<Vec<f64>> =
        (0..count).map(|m| by_dof.iter().map(|row| row[m]).collect()).collect();
    for a in 0..count {
        for b in 0..a {
            let dot: f64 = rigid[a].iter().zip(&rigid[b]).map(|(p, q)| p * q).sum();
            let rb = rigid[b].clone();
            rigid[a].iter_mut().zip(&rb).for_each(|(p, q)| *p -= dot * q);
        }
        let norm = rigid[a].iter().map(|p| p * p).sum::<f64>().sqrt().max(f64::MIN_POSITIVE);
        rigid[a].iter_mut().for_each(|p| *p /= norm);
    }
    let penalty = (0..k.nrows()).map(|i| k[(i, i)].abs()).fold(0.0_f64, f64::max);
    for r in &rigid {
        for i in 0..r.len() {
            for j in 0..r.len() {
                k[(i, j)] += penalty * r[i] * r[j];
            }
        }
    }
    let (lambda, vectors) = super::eigen::symmetric_eigen(k.as_ref())?;
    let cluster = cluster_size(&lambda, grouping);
    let mut full = faer::Mat::zeros(n, cluster);
    for (i, &d) in dofs.free_dofs().iter().enumerate() {
        for j in 0..cluster {
            full[(d, j)] = vectors[(i, j)];
        }
    }
    Ok(StabilityMargin {
        values: lambda[..cluster].to_vec(),
        vectors: full,
        next: lambda.get(cluster).copied(),
    })
}

pub(crate) fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// The hot copy of an installed (cold) actuator.
/// Strain energy of `model` at `x` (bars, hinges, SMAs), J; NaN at a collapsed hinge.
pub(crate) fn strain_energy(model: &Model, x: &[f64]) -> f64 {
    let bars: f64 = model.bars.iter().map(|b| b.energy(x)).sum();
    let actuators: f64 = model
        .actuators
        .iter()
        .map(|a| 0.5 * a.rate() * (a.length(x) - a.rest_length).powi(2))
        .sum();
    let hinges: f64 = model
        .hinges
        .iter()
        .map(|h| h.angle(x).map_or(f64::NAN, |t| 0.5 * h.stiffness * (t - h.rest_angle).powi(2)))
        .sum();
    bars + actuators + hinges
}

pub(crate) fn hot_actuator(cold: &ActiveBar) -> ActiveBar {
    let mut a = cold.clone();
    a.set_state(ActuatorState::Hot);
    a
}

/// Translation of the centre of `feet` from `y` to `r` in the ground plane.
fn translation(feet: &[usize], y: &[f64], r: &[f64]) -> Vector2<f64> {
    let centre = |x: &[f64]| -> Vector2<f64> {
        feet.iter().map(|&n| Vector2::new(x[3 * n], x[3 * n + 1])).sum::<Vector2<f64>>()
            / feet.len().max(1) as f64
    };
    centre(r) - centre(y)
}

fn heading_vector(frame: &FootFrame, x: &[f64]) -> Vector2<f64> {
    let mean = |nodes: &[usize]| -> Vector2<f64> {
        nodes.iter().map(|&n| Vector2::new(x[3 * n], x[3 * n + 1])).sum::<Vector2<f64>>()
            / nodes.len().max(1) as f64
    };
    mean(&frame.front) - mean(&frame.back)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::PlanarMotion;
    use rand::{Rng, SeedableRng};

    /// Every functional's gradient against central differences of `PlanarMotion::between`
    /// on random foot triangles moved by a random planar motion.
    #[test]
    fn gradients_match_central_differences() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let frame = FootFrame { front: vec![0], back: vec![1, 2] };
        for _ in 0..20 {
            let mut y: Vec<f64> = (0..9).map(|_| rng.gen_range(-0.05..0.05)).collect();
            y[0] += 0.1; // front ahead of the back feet
            let r: Vec<f64> = y.iter().map(|v| v + rng.gen_range(-2e-3..2e-3)).collect();
            let (dy, dr): (Vec<f64>, Vec<f64>) = (
                (0..9).map(|_| rng.gen_range(-1.0..1.0)).collect(),
                (0..9).map(|_| rng.gen_range(-1.0..1.0)).collect(),
            );
            for f in Functional::MOTION {
                let (gy, gr) = f.motion_gradient(&frame, &y, &r);
                let at = |t: f64| {
                    let yt: Vec<f64> = y.iter().zip(&dy).map(|(a, b)| a + t * b).collect();
                    let rt: Vec<f64> = r.iter().zip(&dr).map(|(a, b)| a + t * b).collect();
                    let m = PlanarMotion::between(&frame, &yt, &rt);
                    let h0 = frame.heading(&yt);
                    let front = (frame.front_centre(&rt) - frame.front_centre(&yt)).dot(&h0);
                    let back = (frame.back_centre(&rt) - frame.back_centre(&yt)).dot(&h0);
                    [m.step, m.l1, m.theta1, m.theta2, front, back][f as usize]
                };
                let h = 1e-7;
                let fd = (at(h) - at(-h)) / (2.0 * h);
                let adj: f64 =
                    gy.iter().zip(&dy).chain(gr.iter().zip(&dr)).map(|(a, b)| a * b).sum();
                assert!((fd - adj).abs() <= 1e-6 * fd.abs().max(1e-3), "{f:?}: {adj} vs {fd}");
            }
        }
    }

    /// The partial path gives the dense path's flexible cluster and its derivative (the
    /// corner with its SMAs at m = 2, 1059 DOFs, below the switch so that both run).
    #[test]
    fn partial_flexible_cluster_equals_the_dense_one() {
        let text = crate::scene::DEFAULT_PROBLEM.replacen("refinement = 1 ", "refinement = 2 ", 1);
        let problem =
            crate::scene::Problem::from_toml(&text, std::path::Path::new("m2.toml")).unwrap();
        let robot = problem.assemble_robot().unwrap();
        let (model, x) = (&robot.model, &robot.rest.positions);
        assert!(model.dof_count() < crate::sensitivity::partial_flexible::PARTIAL_FLEXIBLE_DOFS);
        let grouping = super::Grouping::Tolerance(1e-6);
        let dense = super::flexible_cluster(model, x, grouping).unwrap();
        let partial =
            crate::sensitivity::partial_flexible::flexible_partial(model, x, grouping).unwrap();
        assert_eq!(dense.values.len(), partial.values.len());
        for (a, b) in dense.values.iter().zip(&partial.values) {
            assert!((a - b).abs() <= 1e-8 * a.abs(), "{a} vs {b}");
        }
        let (a, b) = (dense.next.unwrap(), partial.next.unwrap());
        assert!((a - b).abs() <= 1e-8 * a, "next {a} vs {b}");
        // a change of every bar's and the SMAs' stiffness, and a state change
        let mut parameters: Vec<(crate::sensitivity::tangent_derivative::Parameter, f64)> = (0
            ..model.bars.len())
            .map(|i| {
                (
                    crate::sensitivity::tangent_derivative::Parameter::BarStiffness(i),
                    1.0 + (i % 3) as f64,
                )
            })
            .collect();
        parameters.push((crate::sensitivity::tangent_derivative::Parameter::ActuatorRate(0), 50.0));
        let du: Vec<f64> = (0..x.len()).map(|i| 1e-3 * ((i * 7919) % 13) as f64 / 13.0).collect();
        let change = crate::sensitivity::eigen::TangentChange::explicit(parameters).with_state(du);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let d_dense = mean(&dense.derivative(model, x, &change).unwrap().values);
        let d_partial = mean(&partial.derivative(model, x, &change).unwrap().values);
        assert!(d_dense.abs() > 0.0);
        assert!((d_dense - d_partial).abs() <= 1e-7 * d_dense.abs(), "{d_dense} vs {d_partial}");
    }
}
