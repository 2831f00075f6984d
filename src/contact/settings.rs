//! Settings of the equilibrium solver with contact and friction, with their defaults and
//! accepted ranges.

use crate::check::{count_in, Range};
use serde::{Deserialize, Serialize};

/// Settings of [`super::solve_contact`]. Lengths are relative to the model size `L` (the
/// diagonal of the bounding box of the start configuration), forces to the force scale `F`
/// (the largest external force or element force component, as in
/// [`crate::solve::NewtonSettings`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSettings {
    /// Converged when `max|r_free - f_contact| <= relative_tolerance F + absolute_tolerance`
    /// (plus the round-off floor `8 eps max|x| max_e k_e`). Reachable below the conic
    /// solver's accuracy because every step is polished on its active set (`1e-9`, as the
    /// plain solver).
    pub relative_tolerance: f64,
    /// Absolute residual floor, N.
    pub absolute_tolerance: f64,
    /// Largest accepted penetration `max(-g)`, relative to `L` (`1e-9`: a nanometre on a
    /// metre-sized model). Iterates are projected onto the obstacles, so only the conic
    /// solver's feasibility error enters.
    pub penetration_tolerance: f64,
    /// A node farther than this (relative to `L`) from an obstacle is separated and must
    /// carry no reaction beyond the force tolerance (complementarity); a node in contact
    /// is sliding when its tangential slip over the solve exceeds this, sticking otherwise.
    pub contact_distance: f64,
    /// Newton iterations allowed per solve at fixed parameters and fixed lagged normals.
    pub max_iterations: usize,
    /// Backtracking (Armijo) halvings of a Newton step on the merit
    /// `Pi + sum N_lagged D(slip)`.
    pub max_backtracks: usize,
    /// Equal increments of the ramp from the start parameters to the model's (halved on a
    /// failure, down to `min_step`). Friction is path dependent: each increment dissipates
    /// relative to its own start.
    pub increments: usize,
    /// Smallest ramp increment before giving up. In `compress` and the crush's plate probe,
    /// the smallest plate sub-step as a fraction of the plate step
    /// (`crate::robot::plate_step`); the crush's load levels are one attempt each and are
    /// halved by `crush.min_fraction` instead.
    pub min_step: f64,
    /// Lagged normal forces are converged when `max_j |N_j - N_lagged_j| <=
    /// fixed_point_tolerance max(max_j N_j, force tolerance)`.
    pub fixed_point_tolerance: f64,
    /// The plain fixed point (after a joint iteration that failed) also stops where its
    /// change no longer halves from one iteration to the next and is at most
    /// `fixed_point_resolution max(max_j N_j, force tolerance)`: at a foot on the verge of
    /// slipping the stick distance (`contact_distance`) decides between sticking and a slip
    /// just past it, and the normals of the two differ by about the structure's stiffness
    /// times that distance (1.8e-7 of `N` on the corner at m = 4 under 10 x), which no
    /// tighter fixed point resolves (`1e-6`; docs/robustness.md).
    pub fixed_point_resolution: f64,
    /// Fixed-point iterations on the lagged normal forces per increment.
    pub max_fixed_point_iterations: usize,
    /// A Newton step longer than this (relative to `L`, infinity norm) means the loads
    /// push the structure off to infinity (nothing holds it: e.g. a block on an incline
    /// steeper than its friction angle): [`super::ContactError::Unbounded`].
    pub max_displacement: f64,
    /// Tolerance of the conic step (Clarabel's `tol_gap_abs`, `tol_gap_rel`, `tol_feas`),
    /// on data scaled by `L` and `F` (`1e-12`: at `1e-10` the program may stop with a
    /// multiplier on a row its own gap calls open, force times gap inside the tolerance,
    /// which stalled the quarter-height compression and the 50-cycle friction path;
    /// docs/robustness.md).
    pub program_tolerance: f64,
    /// Interior-point iterations allowed per conic step.
    pub program_max_iterations: u32,
    /// Where the exact tangent stays indefinite for 3 steps, step along its direction of
    /// negative curvature (solves without a tray; [`super::saddle`]). Off by
    /// default; on in the jump of a snap under the compression plate.
    pub negative_curvature: bool,
    /// Before each conic step of a solve without friction, solve the step on the
    /// active set of the last one (the pairs that carried force) with the sparse Cholesky
    /// factorization, and keep it where it is consistent (no negative normal force, no
    /// penetration): it is then the program's exact minimizer, and the interior-point solve
    /// is skipped (on by default; [`super::polish::on_last_active_set`]).
    pub reuse_active_set: bool,
    /// Where that step is not consistent (a held pair pulls, a free pair penetrates), solve
    /// it again on the updated set (the pulling pairs released, the penetrating ones held)
    /// up to this many times before the conic program decides (`6`; `0`: no updates).
    /// Each update is a sparse Cholesky factorization, the program about 20
    /// ([`super::polish::polish`], docs/performance.md).
    pub active_set_updates: usize,
    /// Newton iterations of the jump of a snap under the compression plate
    /// (`crate::robot::plate_step`; `400`): a jump that does not settle in them ends the
    /// compression with a typed error at the last converged plate height.
    pub snap_iterations: usize,
}

impl Default for ContactSettings {
    fn default() -> Self {
        Self {
            relative_tolerance: 1e-9,
            absolute_tolerance: 1e-12,
            penetration_tolerance: 1e-9,
            contact_distance: 1e-7,
            max_iterations: 60,
            max_backtracks: 40,
            increments: 1,
            min_step: 1e-3,
            fixed_point_tolerance: 1e-8,
            fixed_point_resolution: 1e-6,
            max_fixed_point_iterations: 30,
            max_displacement: 10.0,
            program_tolerance: 1e-12,
            program_max_iterations: 200,
            negative_curvature: false,
            reuse_active_set: true,
            active_set_updates: 6,
            snap_iterations: 400,
        }
    }
}

impl ContactSettings {
    /// Checks every field against its range; the message names the field
    /// (`contact.<field>`), its value and the range.
    pub fn validate(&self) -> Result<(), String> {
        let reals = [
            ("relative_tolerance", self.relative_tolerance, Range::positive_up_to(1e-3)),
            ("absolute_tolerance", self.absolute_tolerance, Range::closed(0.0, 1e-3)),
            ("penetration_tolerance", self.penetration_tolerance, Range::positive_up_to(1e-3)),
            ("contact_distance", self.contact_distance, Range::positive_up_to(1e-2)),
            ("min_step", self.min_step, Range::closed(1e-12, 1.0)),
            ("fixed_point_tolerance", self.fixed_point_tolerance, Range::positive_up_to(1e-2)),
            ("fixed_point_resolution", self.fixed_point_resolution, Range::closed(0.0, 1e-2)),
            ("max_displacement", self.max_displacement, Range::closed(1e-3, 1e6)),
            ("program_tolerance", self.program_tolerance, Range::closed(1e-14, 1e-4)),
        ];
        for (name, value, range) in reals {
            range.check(&format!("contact.{name}"), value)?;
        }
        let counts = [
            ("max_iterations", self.max_iterations, 1, 1000),
            ("max_backtracks", self.max_backtracks, 0, 60),
            ("increments", self.increments, 1, 100_000),
            ("max_fixed_point_iterations", self.max_fixed_point_iterations, 1, 1000),
            ("program_max_iterations", self.program_max_iterations as usize, 10, 10_000),
            ("active_set_updates", self.active_set_updates, 0, 1000),
            // the jump is a solve of that many iterations: the range of max_iterations
            ("snap_iterations", self.snap_iterations, 1, 1000),
        ];
        for (name, value, lo, hi) in counts {
            count_in(&format!("contact.{name}"), value, lo, hi)?;
        }
        Ok(())
    }
}
