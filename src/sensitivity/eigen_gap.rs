//! The eigenvalue gap the optimizer constrains, with its exact design derivatives.
//!
//! Both eigenvalues belong to the free-free tangent `K` (mass matrix = identity, as in
//! `crate::modal`) of the robot's rest shape **with the cold SMAs installed** (their axial rate
//! along their line), so that they depend on the SMA spring, its installed length and its
//! attachment points:
//!
//! * **The flexible cluster**: the lowest elastic eigenvalues, the six rigid motions deflated by
//!   a penalty (as for [`Functional::FlexibleEigenvalue`](super::Functional::FlexibleEigenvalue)),
//!   the lowest [`EigenGapSettings::flexible_count`] of them (default 2); double by the corner's
//!   three-fold symmetry, which the SMAs break slightly. With its orthonormal basis `Phi` (`3 n x r`) the cluster matrix is
//!   `M(p) = Phi^T K(p) Phi`, at the nominal design `M = diag(lambda_1, ..., lambda_r)`, and
//!   `dM/dp_k = Phi^T K'_k Phi` (`r x r`, symmetric). The eigenvalues of the cluster are not
//!   differentiable where they coincide, only directionally: along `d`, `lambda_i(p + t d) =
//!   eig_i(M + t sum_k d_k dM/dp_k) + O(t^2)` for `t > 0` (Seyranian, Lund & Olhoff, "Multiple
//!   eigenvalues in structural optimization problems", Struct. Optim. 8, 1994, 207-227), so the
//!   optimizer constrains the matrix as a whole.
//! * **The stiff eigenvalue**: the load-bearing mode, identified at a reference design by
//!   [`StiffRule`] (default: the work-conjugate rule of `crate::robot::modes`, the mode cluster
//!   beyond the 15th with the largest projection on the payload direction `f`, i.e. the
//!   largest `|Phi_c^T f| / |f|`) and tracked across designs by the modal assurance criterion
//!   against the reference mode vector `phi_ref` (Allemang, "The modal assurance criterion -
//!   twenty years of use and abuse", Sound and Vibration 37(8), 2003, 14-21): among the
//!   clusters `c` of the new spectrum the one with the largest
//!   `MAC_c = |Phi_c^T phi_ref|^2 / |phi_ref|^2` (the plain `MAC(phi_ref, phi)` for a simple
//!   eigenvalue; for a cluster the MAC with the reference's projection on its span). Its
//!   derivative is `phi^T K'_p phi` (Haftka & Gurdal 1992, ch. 7), smooth as long as the mode
//!   does not cross another; where the tracked cluster is repeated, its mean and the mean
//!   `tr(Phi^T K' Phi) / r` are used. A MAC below [`EigenGapSettings::min_mac`] is
//!   [`SensitivityError::StiffModeLost`].
//!
//! **No state derivative.** The rest shape does not move with any current design parameter:
//! the SMAs are installed cold and stress-free at their attachment distance and the payload
//! acts only on the loaded states, so `du/dp = 0` at the rest shape and only the explicit
//! change of the tangent enters, `K'_p = sum_i (dq_i/dp) dK/dq_i` over the element parameters
//! `q_i` that [`Parameter::direction`] moves (actuator rate, rest length and end weights). The
//! payload moves none of them: its derivatives are zero.
//!
//! **The constraint.** The eigenvalue-gap constraint `lambda_s >= r lambda_i` for every
//! eigenvalue of the cluster reads `lambda_s I - r M ⪰ 0`; for a double cluster,
//! `[[a, b], [b, c]] ⪰ 0` iff `a + c >= ||(a - c, 2 b)||`, one second-order cone
//! ([`EigenGap::soc_margin`]), linearized with `dlambda_s/dp_k` and `dM/dp_k`.

use super::design::{ModelDirection, Parameter};
use super::eigen::{cluster_matrix, supported_eigenpairs, TangentChange};
use super::functional::{flexible_cluster, Grouping};
use super::tangent_derivative::Parameter as Element;
use super::SensitivityError;
use crate::modal::{clusters, stiff_mode, StiffModeRule};
use crate::model::element::ATTACHMENT_CAPACITY;
use crate::model::DofMap;
use crate::robot::modes::{payload_direction, StiffRule};
use crate::robot::Robot;
use faer::{Mat, MatRef};

/// Settings of [`eigen_gap_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EigenGapSettings {
    /// Rule that identifies the stiff mode at the reference design (no reference given).
    pub rule: StiffRule,
    /// Smallest MAC with the reference mode accepted for the tracked stiff mode, in `(0, 1]`.
    pub min_mac: f64,
    /// Relative tolerance under which neighbouring eigenvalues of the spectrum form one
    /// cluster when the stiff mode is tracked (`crate::modal::same_cluster`).
    pub cluster_tolerance: f64,
    /// How many of the lowest elastic eigenvalues form the flexible cluster; `None`: the
    /// neighbours within `flexible_tolerance` (relative) of each other. Default 2: the
    /// corner's double mode (three-fold symmetry of the bare weave), which the SMAs split
    /// slightly (0.5 % at the paper's holes, 4 % at `from [0.4, 3.3]`, `to [1.3, 2.4]`). A
    /// fixed count keeps the constraint's dimension fixed across designs, and the cluster
    /// matrix is exact to first order whether or not the pair is split.
    pub flexible_count: Option<usize>,
    /// Relative gap of the flexible cluster when `flexible_count` is `None`.
    pub flexible_tolerance: f64,
}

impl Default for EigenGapSettings {
    fn default() -> Self {
        Self {
            rule: StiffRule::WorkConjugate,
            min_mac: 0.8,
            cluster_tolerance: 1e-6,
            flexible_count: Some(2),
            flexible_tolerance: 1e-6,
        }
    }
}

/// The eigenvalue gap of a design and its derivatives with respect to a list of parameters
/// (module documentation). Eigenvalues in N/m, derivatives in N/m per unit of each parameter.
#[derive(Debug, Clone)]
pub struct EigenGap {
    /// Parameter names, in the order of every per-parameter vector.
    pub parameters: Vec<String>,
    /// The tracked stiff eigenvalue `lambda_s` (the mean of its cluster if repeated).
    pub stiff: f64,
    /// `dlambda_s/dp_k = phi^T K'_k phi`.
    pub stiff_gradient: Vec<f64>,
    /// The stiff mode, unit norm, `3 n`, its sign agreeing with the reference's: pass it as
    /// the reference at the next design to keep tracking the same mode.
    pub stiff_mode: Vec<f64>,
    /// 1-based number of the stiff mode's first eigenvalue in the free-free spectrum.
    pub stiff_mode_number: usize,
    /// Multiplicity of the tracked stiff cluster (1 where it is smooth).
    pub stiff_multiplicity: usize,
    /// MAC of the tracked stiff mode with the reference mode, in `[0, 1]`.
    pub stiff_mac: f64,
    /// Best MAC among the other clusters: a crossing comes near when it approaches `stiff_mac`.
    pub stiff_runner_up: f64,
    /// The flexible cluster's eigenvalues, ascending (`M = diag(flexible)` in `flexible_modes`).
    pub flexible: Vec<f64>,
    /// Orthonormal basis `Phi` of the flexible cluster (`3 n x r`).
    pub flexible_modes: Mat<f64>,
    /// `dM/dp_k = Phi^T K'_k Phi` per parameter (`r x r`, symmetric).
    pub flexible_matrices: Vec<Mat<f64>>,
    /// The lowest elastic eigenvalue above the flexible cluster.
    pub flexible_next: Option<f64>,
    /// `lambda_s / max_i lambda_i` over the flexible cluster: the largest `r` for which
    /// `lambda_s I - r M ⪰ 0` (the ratio of the cluster means where the cluster is exact).
    pub ratio: f64,
}

impl EigenGap {
    /// The cluster matrix `M = diag(flexible)`.
    pub fn cluster_matrix(&self) -> Mat<f64> {
        let r = self.flexible.len();
        Mat::from_fn(r, r, |i, j| if i == j { self.flexible[i] } else { 0.0 })
    }

    /// The linearized cluster matrix `M + sum_k dp_k dM/dp_k` at a step `dp` (one entry per
    /// parameter); its eigenvalues are the cluster's to first order in `dp`.
    pub fn cluster_matrix_at(&self, dp: &[f64]) -> Result<Mat<f64>, SensitivityError> {
        self.check_step(dp)?;
        let mut m = self.cluster_matrix();
        for (d, dm) in dp.iter().zip(&self.flexible_matrices) {
            m += *d * dm;
        }
        Ok(m)
    }

    /// The gradient of the flexible cluster's mean, `tr(dM/dp_k) / r` (the gradient of
    /// [`Functional::FlexibleEigenvalue`](super::Functional::FlexibleEigenvalue)).
    pub fn flexible_mean_gradient(&self) -> Vec<f64> {
        let r = self.flexible.len().max(1) as f64;
        self.flexible_matrices
            .iter()
            .map(|m| (0..m.nrows()).map(|i| m[(i, i)]).sum::<f64>() / r)
            .collect()
    }

    /// The second-order-cone margin of `lambda_s I - ratio M ⪰ 0` for a double cluster,
    /// linearized at a step `dp`: with `G = (lambda_s + dlambda_s . dp) I - ratio (M + dM dp)
    /// = [[a, b], [b, c]]`, `a + c - ||(a - c, 2 b)||` (twice the smallest eigenvalue of `G`:
    /// non-negative iff the constraint holds). Errors for a cluster that is not double.
    pub fn soc_margin(&self, ratio: f64, dp: &[f64]) -> Result<f64, SensitivityError> {
        if self.flexible.len() != 2 {
            return Err(SensitivityError::Parameter {
                name: "flexible cluster".to_string(),
                reason: format!(
                    "is {}-fold, the cone form needs a double one",
                    self.flexible.len()
                ),
            });
        }
        let m = self.cluster_matrix_at(dp)?;
        let s = self.stiff + self.stiff_gradient.iter().zip(dp).map(|(g, d)| g * d).sum::<f64>();
        let (a, b, c) =
            (s - ratio * m[(0, 0)], -ratio * 0.5 * (m[(0, 1)] + m[(1, 0)]), s - ratio * m[(1, 1)]);
        Ok(a + c - (a - c).hypot(2.0 * b))
    }

    fn check_step(&self, dp: &[f64]) -> Result<(), SensitivityError> {
        if dp.len() != self.parameters.len() || dp.iter().any(|v| !v.is_finite()) {
            return Err(SensitivityError::Parameter {
                name: "step".to_string(),
                reason: format!(
                    "needs {} finite entries, one per parameter (found {})",
                    self.parameters.len(),
                    dp.len()
                ),
            });
        }
        Ok(())
    }
}

/// The explicit tangent change `K'` of a model direction: the actuators' rest lengths, rates
/// and end weights, bar and hinge stiffnesses, each with its rate (forces do not enter `K`).
pub fn explicit_change(d: &ModelDirection) -> TangentChange {
    let mut explicit = Vec::new();
    for (i, (&dl0, &dk)) in d.actuator_rest.iter().zip(&d.actuator_rate).enumerate() {
        explicit.push((Element::ActuatorRestLength(i), dl0));
        explicit.push((Element::ActuatorRate(i), dk));
    }
    for (actuator, dw) in d.actuator_ends.iter().enumerate() {
        for (end, node) in (0..2).flat_map(|e| (0..ATTACHMENT_CAPACITY).map(move |k| (e, k))) {
            explicit.push((Element::ActuatorEndWeight { actuator, end, node }, dw[end][node]));
        }
    }
    let bars = d.bar_stiffness.iter().enumerate().map(|(i, &c)| (Element::BarStiffness(i), c));
    let hinges =
        d.hinge_stiffness.iter().enumerate().map(|(i, &c)| (Element::HingeStiffness(i), c));
    explicit.extend(bars.chain(hinges));
    explicit.retain(|(_, c)| *c != 0.0);
    TangentChange::explicit(explicit)
}

/// [`eigen_gap_with`] and the default settings.
pub fn eigen_gap(
    robot: &Robot,
    parameters: &[Parameter],
    reference: Option<&[f64]>,
) -> Result<EigenGap, SensitivityError> {
    eigen_gap_with(robot, parameters, reference, &EigenGapSettings::default())
}

/// The eigenvalue gap of `robot` at its rest shape with the cold SMAs installed and its
/// derivatives with respect to `parameters` (module documentation). `reference` is the stiff
/// mode of the starting design (`3 n`, e.g. [`EigenGap::stiff_mode`] of an earlier call); with
/// `None` the stiff mode is identified here by `settings.rule`. Dense eigen solves: for models
/// up to a few thousand DOFs.
pub fn eigen_gap_with(
    robot: &Robot,
    parameters: &[Parameter],
    reference: Option<&[f64]>,
    settings: &EigenGapSettings,
) -> Result<EigenGap, SensitivityError> {
    if let Some(p) = parameters.iter().find(|p| p.moves_rest_shape()) {
        return Err(SensitivityError::Parameter {
            name: p.name.clone(),
            reason: "it moves the rest shape, which the eigen gap does not follow yet                      (the gait gradient's flexible_eigenvalue and stability_margin do)"
                .into(),
        });
    }
    let model = &robot.model;
    let x = &robot.rest.positions;
    let n = model.dof_count();
    let unit = |v: f64| (0.0..1.0).contains(&v);
    let valid = settings.min_mac > 0.0
        && settings.min_mac <= 1.0
        && unit(settings.cluster_tolerance)
        && unit(settings.flexible_tolerance)
        && settings.flexible_count != Some(0);
    if !valid {
        return Err(SensitivityError::Parameter {
            name: "eigen gap settings".to_string(),
            reason: format!(
                "min_mac {} must lie in (0, 1], cluster_tolerance {} and flexible_tolerance {} \
                 in [0, 1), flexible_count {:?} be positive",
                settings.min_mac,
                settings.cluster_tolerance,
                settings.flexible_tolerance,
                settings.flexible_count
            ),
        });
    }
    if let Some(r) = reference {
        let norm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if r.len() != n || !(norm.is_finite() && norm > 0.0) {
            return Err(SensitivityError::Reference { found: r.len(), expected: n, norm });
        }
    }
    // the full free-free spectrum (the stiff mode lies far up)
    let (values, vectors) = supported_eigenpairs(model, x, &DofMap::all_free(n))?;
    let scale = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let floor = 1e-9 * scale;
    let spectrum = clusters(&values, settings.cluster_tolerance, floor);
    let identified;
    let reference = match reference {
        Some(r) => r,
        None => {
            let rule = match settings.rule {
                StiffRule::WorkConjugate => StiffModeRule::work_conjugate(payload_direction(robot)),
                StiffRule::Paper => StiffModeRule::paper(),
            };
            identified = stiff_mode(vectors.as_ref(), &spectrum, floor, &rule)?.direction;
            &identified
        }
    };
    let tracked = track(reference, vectors.as_ref(), &spectrum)?;
    if tracked.mac < settings.min_mac {
        return Err(SensitivityError::StiffModeLost {
            mac: tracked.mac,
            runner_up: tracked.runner_up,
            min: settings.min_mac,
        });
    }
    let c = tracked.cluster;
    let stiff_modes = vectors.subcols(c.first_mode - 1, c.multiplicity);
    let grouping = match settings.flexible_count {
        Some(c) => Grouping::Count(c),
        None => Grouping::Tolerance(settings.flexible_tolerance),
    };
    let flex = flexible_cluster(model, x, grouping)?;
    let r = flex.values.len();
    let mut stiff_gradient = Vec::with_capacity(parameters.len());
    let mut flexible_matrices = Vec::with_capacity(parameters.len());
    for p in parameters {
        let change = explicit_change(&p.direction(robot, model));
        let ms = cluster_matrix(model, x, stiff_modes, &change)?;
        let trace: f64 = (0..ms.nrows()).map(|i| ms[(i, i)]).sum();
        stiff_gradient.push(trace / c.multiplicity as f64);
        let mf = cluster_matrix(model, x, flex.vectors.as_ref(), &change)?;
        flexible_matrices.push(Mat::from_fn(r, r, |i, j| 0.5 * (mf[(i, j)] + mf[(j, i)])));
    }
    let top = flex.values.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v));
    Ok(EigenGap {
        parameters: parameters.iter().map(|p| p.name.clone()).collect(),
        stiff: c.mean,
        stiff_gradient,
        stiff_mode: tracked.mode,
        stiff_mode_number: c.first_mode,
        stiff_multiplicity: c.multiplicity,
        stiff_mac: tracked.mac,
        stiff_runner_up: tracked.runner_up,
        flexible: flex.values,
        flexible_modes: flex.vectors,
        flexible_matrices,
        flexible_next: flex.next,
        ratio: c.mean / top,
    })
}

/// The cluster a reference mode became.
struct Tracked {
    cluster: crate::modal::Cluster,
    mac: f64,
    runner_up: f64,
    /// The reference projected on the cluster's span, unit, signed like the reference.
    mode: Vec<f64>,
}

/// Among the clusters of `vectors` (orthonormal columns), the one with the largest share
/// `|Phi_c^T a|^2 / |a|^2` of the reference `a`.
fn track(
    a: &[f64],
    vectors: MatRef<'_, f64>,
    spectrum: &[crate::modal::Cluster],
) -> Result<Tracked, SensitivityError> {
    let a2: f64 = a.iter().map(|v| v * v).sum();
    let coefficients = |c: &crate::modal::Cluster| -> Vec<f64> {
        c.indices().map(|j| (0..a.len()).map(|i| vectors[(i, j)] * a[i]).sum::<f64>()).collect()
    };
    let mut scored: Vec<(f64, crate::modal::Cluster)> = spectrum
        .iter()
        .filter(|c| c.indices().end <= vectors.ncols())
        .map(|c| (coefficients(c).iter().map(|v| v * v).sum::<f64>() / a2, *c))
        .collect();
    scored.sort_by(|p, q| q.0.total_cmp(&p.0));
    let &(mac, cluster) = scored.first().ok_or_else(|| {
        SensitivityError::Derivative(super::tangent_derivative::DerivativeError::Eigen(
            "no eigenpair to track the stiff mode in".to_string(),
        ))
    })?;
    let y = coefficients(&cluster);
    let mut mode: Vec<f64> = (0..a.len())
        .map(|i| cluster.indices().zip(&y).map(|(j, c)| vectors[(i, j)] * c).sum())
        .collect();
    let norm = mode.iter().map(|v| v * v).sum::<f64>().sqrt().max(f64::MIN_POSITIVE);
    mode.iter_mut().for_each(|v| *v /= norm);
    Ok(Tracked { cluster, mac, runner_up: scored.get(1).map_or(0.0, |s| s.0), mode })
}

#[cfg(test)]
mod tests;
