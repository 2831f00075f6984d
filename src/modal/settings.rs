//! Settings of the modal analysis: how many modes, which solver, and the tolerances that
//! decide what counts as rigid, repeated and converged.

use super::ModalError;
use serde::{Deserialize, Serialize};

/// Models with at most this many degrees of freedom use the dense solver under
/// [`EigenSolver::Auto`]. Measured for 30 modes of the perturbed test sheets on the 2-core
/// development machine (release build, noisy shared load): dense 41 ms / partial 23 ms at
/// 507 DOF, 151 / 20 ms at 867, 514 / 31 ms at 1323, 1.9 s / 72 ms at 2187, 6-12 s / 0.1 s at
/// 4107 (partial 0.26-0.4 s at 10092 DOF). Below about 800 DOF both take well under 0.2 s and
/// the dense solver, which needs no convergence and handles any spectrum, is kept; above, the
/// `O(n^3)` dense cost loses by a factor growing like `n^2`.
pub const AUTO_DENSE_MAX_DOFS: usize = 800;

/// Under [`EigenSolver::Auto`], a partial solve that does not converge is redone densely when
/// the model has at most this many DOFs (dense takes about 10 s there); larger models report
/// [`ModalError::NotConverged`].
pub const AUTO_DENSE_FALLBACK_MAX_DOFS: usize = 5000;

/// Rigid-body modes of a free body in 3D (three translations, three rotations).
pub const EXPECTED_RIGID_MODES: usize = 6;

/// First mode number (1-based) of the paper's stiff-mode window: "among all high-order modes
/// beyond the 15th, as a significant eigenvalue gap from the 7th emerges after the 15th"
/// (Tu & Filipov, section "Stiff mode-enabled load bearing and flexible mode-enabled locomotion").
pub const PAPER_FIRST_STIFF_MODE: usize = 16;

/// Which eigen solver computes the lowest modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EigenSolver {
    /// All eigenpairs of the dense matrix (faer `self_adjoint_eigen`); exact reference, `O(n^3)`.
    Dense,
    /// Shift-invert thick-restart block Lanczos (symmetric Krylov-Schur) on `(K - sigma I)^-1`
    /// with a sparse Cholesky factorization, `lambda = sigma + 1/theta`, followed by a subspace-iteration
    /// polish and a Rayleigh-Ritz projection with `K` itself.
    Partial,
    /// Dense up to [`AUTO_DENSE_MAX_DOFS`] degrees of freedom, partial above (falling back to
    /// dense up to [`AUTO_DENSE_FALLBACK_MAX_DOFS`] if the partial solve does not converge).
    #[default]
    Auto,
}

impl EigenSolver {
    /// The concrete solver for a model with `dofs` degrees of freedom (never `Auto`).
    pub fn resolve(self, dofs: usize) -> EigenSolver {
        match self {
            EigenSolver::Auto if dofs <= AUTO_DENSE_MAX_DOFS => EigenSolver::Dense,
            EigenSolver::Auto => EigenSolver::Partial,
            s => s,
        }
    }
}

/// How the stiff (load-bearing) mode is chosen among the modes of a window of mode numbers.
///
/// Both rules score *clusters* of repeated eigenvalues, not single vectors, because the basis
/// inside a cluster is arbitrary: the score of a cluster is the largest score of any unit
/// vector in its span, and that vector is the reported stiff direction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum StiffModeRule {
    /// The paper's rule: the mode with the largest z participation
    /// `p_z(phi) = sum_i phi_iz^2 / sum_i |phi_i|^2` among modes `first_mode..=last_mode`.
    /// For a cluster `Phi_C`: the largest eigenvalue of `Phi_C^T Z Phi_C` (`Z` selects z DOFs).
    PaperZParticipation {
        /// First mode number (1-based), default 16 ("beyond the 15th").
        first_mode: usize,
        /// Last mode number (1-based, inclusive); `None` = the last computed mode.
        last_mode: Option<usize>,
    },
    /// Work-conjugate rule: the mode with the largest normalized projection on a load vector,
    /// `c(phi) = |phi . f| / (|phi| |f|)`; for a cluster `|Phi_C^T f| / |f|`, direction
    /// `Phi_C Phi_C^T f`. This is the share of the load that does work on the mode.
    WorkConjugate {
        /// Load vector `f`, N, length `3 n` (e.g. payload at the tray nodes).
        load: Vec<f64>,
        /// First mode number (1-based), default 16.
        first_mode: usize,
        /// Last mode number (1-based, inclusive); `None` = the last computed mode.
        last_mode: Option<usize>,
    },
}

impl StiffModeRule {
    /// The paper's z-participation rule on the window `16..` (all computed modes beyond the 15th).
    pub fn paper() -> Self {
        StiffModeRule::PaperZParticipation { first_mode: PAPER_FIRST_STIFF_MODE, last_mode: None }
    }

    /// The work-conjugate rule for `load` on the window `16..`.
    pub fn work_conjugate(load: Vec<f64>) -> Self {
        StiffModeRule::WorkConjugate { load, first_mode: PAPER_FIRST_STIFF_MODE, last_mode: None }
    }

    /// The default rule: work-conjugate when a non-zero load is given, the paper's rule otherwise.
    ///
    /// Why: the raw z fraction is ill-posed on woven corners, where every mode beyond the 15th
    /// has a similar z content (about a third of its motion), so the argmax flips with round-off
    /// and mesh refinement; the projection on the actual load singles out the mode that the load
    /// works against, which is what "load along the stiff mode" means.
    pub fn default_for(load: Option<&[f64]>) -> Self {
        match load {
            Some(f) if f.iter().any(|v| *v != 0.0) => Self::work_conjugate(f.to_vec()),
            _ => Self::paper(),
        }
    }

    /// The window `(first_mode, last_mode)` of 1-based mode numbers.
    pub fn window(&self) -> (usize, Option<usize>) {
        match self {
            StiffModeRule::PaperZParticipation { first_mode, last_mode }
            | StiffModeRule::WorkConjugate { first_mode, last_mode, .. } => {
                (*first_mode, *last_mode)
            }
        }
    }

    /// Short name for reports: `"z_participation"` or `"work_conjugate"`.
    pub fn name(&self) -> &'static str {
        match self {
            StiffModeRule::PaperZParticipation { .. } => "z_participation",
            StiffModeRule::WorkConjugate { .. } => "work_conjugate",
        }
    }
}

/// Settings of [`modes`](super::modes) and [`eigenpairs`](super::eigenpairs).
///
/// All tolerances are relative to the stiffness scale `s = max_i |K_ii|` (N/m), which both
/// solvers compute identically and cheaply. `s` is a lower bound of the largest eigenvalue and,
/// for bar & hinge meshes, within a small factor of it (Gershgorin: `lambda_max <= s + sum of
/// off-diagonals`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModalSettings {
    /// Number of lowest modes wanted (default 30). The solvers may return a few more so that the
    /// last cluster of repeated eigenvalues is complete, and at most `3 n`.
    pub count: usize,
    /// Solver choice (default `Auto`).
    pub solver: EigenSolver,
    /// A mode is rigid when `|lambda| <= rigid_tolerance * s` (default 1e-9). Round-off puts
    /// exact rigid modes of the test models near `1e-16 s`; their lowest elastic mode is at
    /// `1.5e-5 s` (toy three-face corner, 10 x 10 squares per face) and `2e-6 s` (26 x 26 sheet),
    /// so the default separates them by three decades either way.
    pub rigid_tolerance: f64,
    /// Shift `sigma` of shift-invert, N/m, negative; `None` (default) = `-rigid_tolerance * s`,
    /// just below the rigid cluster so that `K - sigma I` is positive definite. When the
    /// factorization finds a non-positive pivot (an eigenvalue below `sigma`), `sigma` is
    /// multiplied by 10 and the factorization retried, down to the Gershgorin lower bound.
    pub shift: Option<f64>,
    /// Sorted eigenvalues `lambda_i <= lambda_{i+1}` belong to one cluster when
    /// `lambda_{i+1} - lambda_i <= cluster_tolerance * max(|lambda_i|, |lambda_{i+1}|, rigid
    /// threshold)` (default 1e-6; exact symmetry repeats eigenvalues to about 1e-12); all rigid
    /// modes form one cluster.
    pub cluster_tolerance: f64,
    /// Largest accepted residual `|K phi - lambda phi| / s` of a partial-solver pair (default
    /// 1e-10; the eigenvalue error is about the squared residual over the gap to the next
    /// eigenvalue). Dense pairs are reported with their residual but never rejected.
    pub residual_tolerance: f64,
    /// Maximum number of thick restarts of the block Lanczos iteration (default 200); past it the
    /// best pairs so far go to the Rayleigh-Ritz polish, and are rejected if still not converged.
    pub max_restarts: usize,
    /// Stiff-mode rule; `None` (default) = [`StiffModeRule::default_for`] the model's external
    /// forces (work-conjugate when they are non-zero).
    pub stiff_rule: Option<StiffModeRule>,
}

impl Default for ModalSettings {
    fn default() -> Self {
        Self {
            count: 30,
            solver: EigenSolver::Auto,
            rigid_tolerance: 1e-9,
            shift: None,
            cluster_tolerance: 1e-6,
            residual_tolerance: 1e-10,
            max_restarts: 200,
            stiff_rule: None,
        }
    }
}

fn invalid(field: &'static str, value: impl std::fmt::Display, reason: &'static str) -> ModalError {
    ModalError::InvalidSetting { field, value: value.to_string(), reason }
}

impl ModalSettings {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), ModalError> {
        if self.count == 0 {
            return Err(invalid("count", self.count, "at least one mode is needed"));
        }
        let unit = |field, v: f64| {
            if v.is_finite() && (0.0..1.0).contains(&v) {
                Ok(())
            } else {
                Err(invalid(field, v, "must be finite, >= 0 and < 1"))
            }
        };
        unit("rigid_tolerance", self.rigid_tolerance)?;
        unit("cluster_tolerance", self.cluster_tolerance)?;
        if !(self.residual_tolerance.is_finite() && self.residual_tolerance > 0.0) {
            return Err(invalid(
                "residual_tolerance",
                self.residual_tolerance,
                "must be finite and > 0",
            ));
        }
        if let Some(s) = self.shift {
            if !(s.is_finite() && s < 0.0) {
                return Err(invalid(
                    "shift",
                    s,
                    "must be finite and negative (below the rigid modes)",
                ));
            }
        }
        if self.max_restarts == 0 {
            return Err(invalid("max_restarts", self.max_restarts, "must be at least 1"));
        }
        if let Some(rule) = &self.stiff_rule {
            let (first, last) = rule.window();
            if first == 0 {
                return Err(invalid("stiff_rule.first_mode", first, "mode numbers are 1-based"));
            }
            if let Some(l) = last {
                if l < first {
                    return Err(invalid("stiff_rule.last_mode", l, "must be >= first_mode"));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_resolves_by_size() {
        assert_eq!(EigenSolver::Auto.resolve(AUTO_DENSE_MAX_DOFS), EigenSolver::Dense);
        assert_eq!(EigenSolver::Auto.resolve(AUTO_DENSE_MAX_DOFS + 1), EigenSolver::Partial);
        assert_eq!(EigenSolver::Dense.resolve(1 << 20), EigenSolver::Dense);
    }

    #[test]
    fn default_rule_follows_load() {
        assert_eq!(StiffModeRule::default_for(None), StiffModeRule::paper());
        assert_eq!(StiffModeRule::default_for(Some(&[0.0; 6])), StiffModeRule::paper());
        let f = [0.0, 0.0, -1.0];
        assert_eq!(StiffModeRule::default_for(Some(&f)), StiffModeRule::work_conjugate(f.to_vec()));
    }

    #[test]
    fn bad_settings_are_rejected_with_their_field() {
        let s = ModalSettings { count: 0, ..Default::default() };
        assert_eq!(
            s.validate().unwrap_err().to_string(),
            "invalid modal setting `count` = 0: at least one mode is needed"
        );
        let s = ModalSettings { shift: Some(1.0), ..Default::default() };
        assert_eq!(
            s.validate().unwrap_err().to_string(),
            "invalid modal setting `shift` = 1: must be finite and negative (below the rigid modes)"
        );
        let s = ModalSettings { rigid_tolerance: f64::NAN, ..Default::default() };
        assert_eq!(
            s.validate().unwrap_err().to_string(),
            "invalid modal setting `rigid_tolerance` = NaN: must be finite, >= 0 and < 1"
        );
        let s = ModalSettings {
            stiff_rule: Some(StiffModeRule::PaperZParticipation { first_mode: 0, last_mode: None }),
            ..Default::default()
        };
        assert_eq!(
            s.validate().unwrap_err().to_string(),
            "invalid modal setting `stiff_rule.first_mode` = 0: mode numbers are 1-based"
        );
        assert!(ModalSettings::default().validate().is_ok());
    }
}
