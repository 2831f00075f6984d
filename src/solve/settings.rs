//! Newton settings: every knob that trades speed for accuracy, with its default.

use serde::{Deserialize, Serialize};

/// Settings of the incremental Newton-Raphson solver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NewtonSettings {
    /// Converged when `max|r_free| <= relative_tolerance * force_scale + absolute_tolerance`,
    /// where `force_scale` is the larger of the largest external force and the largest
    /// element force component; the round-off floor `8 eps max|x| max_e k_e` is added
    /// (stiff bars set a residual floor: DESIGN.md section 3b).
    pub relative_tolerance: f64,
    /// Relative tolerance of the intermediate increments (lambda < 1): they only need to
    /// stay on the equilibrium path, the last increment converges to `relative_tolerance`.
    pub path_tolerance: f64,
    /// Absolute residual floor, N.
    pub absolute_tolerance: f64,
    /// Newton iterations allowed per increment.
    pub max_iterations: usize,
    /// Number of equal increments the ramp starts with (the first step is `1/increments`).
    pub increments: usize,
    /// Smallest load-step fraction before giving up.
    pub min_step: f64,
    /// Largest load-step fraction.
    pub max_step: f64,
    /// Grow the step by `growth` after an increment that took at most this many iterations.
    pub easy_iterations: usize,
    /// Step growth factor after easy increments (the step halves after a failure).
    pub growth: f64,
    /// Chord corrections (reusing the last factorization) after each Newton step, kept
    /// while they lower the energy; 0 disables them.
    pub chord_steps: usize,
    /// Backtracking line search on the energy (Armijo) with at most this many halvings.
    pub max_backtracks: usize,
    /// Reject equilibria whose tangent has an eigenvalue below
    /// `singular_ratio * max|K_ii|` (mechanisms, missing supports, unstable states).
    pub singular_ratio: f64,
    /// Check the tangent at every converged increment (`false`: only at the end).
    pub check_every_increment: bool,
    /// Continuation in the bar stiffness, `0 < s <= 1`: follow the ramp with every bar's
    /// stiffness times `s` first, then solve the true model from that shape (falls back to
    /// the plain ramp if either stage fails). 1 disables it. For paths that start from a
    /// flat, stress-free sheet (form-finding: `0.01`, docs/performance.md).
    pub bar_softening: f64,
    /// Where the load ramp of a gait half cycle or of the relaxed shape stops, follow the
    /// path through the limit point and the snap ([`crate::solve::solve_through_limit_points`]);
    /// on by default, so that a design that fails says why (a snap-through, a bifurcation, a
    /// collapsed hinge, with its ramp fraction). Converging ramps cost the same either way;
    /// a failing one costs up to ~15 x more: `false` keeps the fast, unnamed failure.
    pub limit_points: bool,
    /// With `limit_points`: what a followed path that loses stability at a bifurcation does
    /// (default: stop with [`crate::solve::SolveError::Bifurcation`]).
    pub bifurcation: BranchChoice,
    /// Where the exact tangent stays indefinite for a few Newton steps (a descent creeping
    /// near a saddle), step along its direction of negative curvature
    /// ([`crate::solve`]'s `negative_curvature`): the descent then settles in a stable state
    /// instead of converging slowly towards the saddle. Off by default (an unstable branch
    /// is followed, not left); on for the jump of a snap-through.
    pub negative_curvature: bool,
    /// Newton iterations of the jump of a snap-through ([`crate::solve::solve_through_limit_points`]):
    /// crossing a well of the energy takes many line-searched descent steps (`400`). A jump
    /// that does not settle in them ends in a typed error with the state where it started.
    pub snap_iterations: usize,
}

/// Which way a path goes at a bifurcation ([`NewtonSettings::bifurcation`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BranchChoice {
    /// Stop with the bifurcation error (the fraction, the critical eigenvalue, the state).
    #[default]
    Stop,
    /// Switch onto the branch along `+phi`, the critical mode signed so that its largest
    /// component is positive ([`crate::solve::arc_length::follow_branch`]).
    Positive,
    /// The mirror choice: along `-phi`.
    Negative,
}

impl BranchChoice {
    /// The sign of the mode the switch follows (`None` for [`BranchChoice::Stop`]).
    pub fn sign(self) -> Option<f64> {
        match self {
            BranchChoice::Stop => None,
            BranchChoice::Positive => Some(1.0),
            BranchChoice::Negative => Some(-1.0),
        }
    }
}

impl Default for NewtonSettings {
    fn default() -> Self {
        Self {
            relative_tolerance: 1e-9,
            path_tolerance: 1e-7,
            absolute_tolerance: 1e-12,
            max_iterations: 40,
            increments: 1,
            min_step: 1e-5,
            max_step: 1.0,
            easy_iterations: 5,
            growth: 1.5,
            max_backtracks: 40,
            chord_steps: 3,
            singular_ratio: 1e-12,
            check_every_increment: false,
            bar_softening: 1.0,
            limit_points: true,
            bifurcation: BranchChoice::Stop,
            negative_curvature: false,
            snap_iterations: 400,
        }
    }
}

/// A converged state's largest residual component is at most this fraction of the largest
/// external force on a free DOF, whatever the tolerances and the internal force scale say: a
/// residual comparable to the load is never an equilibrium (issue 9: with `k = 1e17` the
/// round-off floor alone exceeded the load and a state with all reactions zero passed).
pub const LOAD_ACCURACY: f64 = 1e-3;

/// Accepted ranges of the settings (documented in docs/problem-format.md).
pub mod limits {
    use crate::check::Range;
    /// `relative_tolerance`: a looser tolerance is no equilibrium.
    pub const RELATIVE_TOLERANCE: Range = Range::positive_up_to(1e-3);
    /// `path_tolerance` of the intermediate increments.
    pub const PATH_TOLERANCE: Range = Range::positive_up_to(1e-2);
    /// `absolute_tolerance`, N.
    pub const ABSOLUTE_TOLERANCE: Range = Range::closed(0.0, 1e-3);
    /// `min_step` (a smaller step is round-off of lambda).
    pub const MIN_STEP: Range = Range::closed(1e-12, 1.0);
    /// `max_step`.
    pub const MAX_STEP: Range = Range::positive_up_to(1.0);
    /// `growth`.
    pub const GROWTH: Range = Range::closed(1.0, 10.0);
    /// `singular_ratio`.
    pub const SINGULAR_RATIO: Range = Range::positive_up_to(1e-2);
    /// `bar_softening`.
    pub const BAR_SOFTENING: Range = Range::positive_up_to(1.0);
    /// `max_iterations`.
    pub const MAX_ITERATIONS: (usize, usize) = (1, 1000);
    /// `increments`.
    pub const INCREMENTS: (usize, usize) = (1, 100_000);
    /// `max_backtracks` (a step halved 60 times is below round-off).
    pub const MAX_BACKTRACKS: (usize, usize) = (0, 60);
    /// `chord_steps`.
    pub const CHORD_STEPS: (usize, usize) = (0, 100);
    /// `easy_iterations`.
    pub const EASY_ITERATIONS: (usize, usize) = (0, 1000);
    /// [`super::NewtonSettings::snap_iterations`].
    /// (the jump is a Newton solve of that many iterations: the range of
    /// [`MAX_ITERATIONS`]).
    pub const SNAP_ITERATIONS: (usize, usize) = MAX_ITERATIONS;
}

impl NewtonSettings {
    /// Checks every field against its range ([`limits`]); the message names the field
    /// (`newton.<field>`), its value and the range.
    pub fn validate(&self) -> Result<(), String> {
        self.validate_at("newton")
    }

    /// [`Self::validate`] with the fields named `<prefix>.<field>` (the key path in a file,
    /// e.g. `solver.equilibrium`).
    pub fn validate_at(&self, prefix: &str) -> Result<(), String> {
        use crate::check::count_in;
        let key = |name: &str| format!("{prefix}.{name}");
        let reals = [
            ("relative_tolerance", self.relative_tolerance, limits::RELATIVE_TOLERANCE),
            ("path_tolerance", self.path_tolerance, limits::PATH_TOLERANCE),
            ("absolute_tolerance", self.absolute_tolerance, limits::ABSOLUTE_TOLERANCE),
            ("min_step", self.min_step, limits::MIN_STEP),
            ("max_step", self.max_step, limits::MAX_STEP),
            ("growth", self.growth, limits::GROWTH),
            ("singular_ratio", self.singular_ratio, limits::SINGULAR_RATIO),
            ("bar_softening", self.bar_softening, limits::BAR_SOFTENING),
        ];
        for (name, value, range) in reals {
            range.check(&key(name), value)?;
        }
        let counts = [
            ("max_iterations", self.max_iterations, limits::MAX_ITERATIONS),
            ("increments", self.increments, limits::INCREMENTS),
            ("max_backtracks", self.max_backtracks, limits::MAX_BACKTRACKS),
            ("chord_steps", self.chord_steps, limits::CHORD_STEPS),
            ("easy_iterations", self.easy_iterations, limits::EASY_ITERATIONS),
            ("snap_iterations", self.snap_iterations, limits::SNAP_ITERATIONS),
        ];
        for (name, value, (lo, hi)) in counts {
            count_in(&key(name), value, lo, hi)?;
        }
        if self.min_step > self.max_step {
            return Err(format!(
                "{prefix}.min_step = {} and max_step = {} must satisfy min_step <= max_step",
                crate::check::short(self.min_step),
                crate::check::short(self.max_step)
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_branch_choice_reads_from_a_file_and_an_unknown_one_is_named() {
        let s: NewtonSettings =
            toml::from_str("limit_points = true\nbifurcation = \"negative\"").unwrap();
        assert_eq!(s.bifurcation, BranchChoice::Negative);
        assert_eq!(s.bifurcation.sign(), Some(-1.0));
        assert_eq!(NewtonSettings::default().bifurcation.sign(), None);
        assert!(!s.negative_curvature && !NewtonSettings::default().negative_curvature);
        let on: NewtonSettings = toml::from_str("negative_curvature = true").unwrap();
        assert!(on.negative_curvature);
        let err = toml::from_str::<NewtonSettings>("bifurcation = \"left\"").unwrap_err();
        assert!(
            err.to_string()
                .contains("unknown variant `left`, expected one of `stop`, `positive`, `negative`"),
            "{err}"
        );
    }
}
