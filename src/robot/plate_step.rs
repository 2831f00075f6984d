//! One plate increment under displacement control (the compression, the crush's plate
//! probe): adaptive sub-steps of the plate, and the snap's jump from the last converged
//! sub-step.
//!
//! The increment `from -> to` is taken in sub-steps, each one contact solve of a single
//! Newton attempt (the solver's own halving is off: a state at an intermediate plate height
//! is an equilibrium with the plate there, so the compression keeps it and goes on from it).
//! A sub-step that fails is halved; one that converges lets the next one double, up to the
//! rest of the increment.
//!
//! **Snaps.** Where a sub-step of less than [`JUMP_BELOW`] of the increment still fails,
//! the weave under the plate is taken to snap (the tangent reduced to the active contacts
//! turns indefinite and no equilibrium continues the branch, [`super::compression`]): the
//! same sub-step is solved again as the snap's jump, `snap_iterations` energy-descent
//! iterations with steps along negative curvature, which settle in a stable equilibrium
//! past the snap. The jump starts from the last converged sub-step, the state nearest the
//! limit point, so the attempts before it are not thrown away (before, it restarted from the
//! increment's start). Halving goes on in jump mode down to `min_step` of the increment;
//! after a converged jump the sub-steps are plain again.

use crate::contact::{
    solve_contact, ContactEquilibrium, ContactError, ContactProblem, ContactSettings, NodeContact,
    Obstacle,
};
use crate::model::Model;
use crate::solve::{StaticProblem, Supports};

/// A plain sub-step shorter than this fraction of the increment that still fails is solved
/// as a snap's jump (module documentation).
pub const JUMP_BELOW: f64 = 0.125;

/// The fixed parts of every plate increment of one run.
pub(super) struct PlateSteps<'a> {
    /// The model, its loads applied in full (the plate's move is the only ramp).
    pub model: &'a Model,
    /// The supports at the feet.
    pub supports: &'a Supports,
    /// The ground under every node but the feet.
    pub ground: &'a Obstacle,
    /// The nodes under the plate (`None`: every node).
    pub plate_nodes: Option<&'a [usize]>,
    /// The user's contact settings (`min_step` is the smallest sub-step, as a fraction of
    /// the increment).
    pub settings: &'a ContactSettings,
}

/// A converged plate increment.
pub(super) struct Stepped {
    /// The equilibrium with the plate at the increment's end.
    pub eq: ContactEquilibrium,
    /// Newton iterations of the converged sub-steps.
    pub iterations: usize,
    /// Of those, the iterations of the sub-steps solved as a snap's jump (0: no snap).
    pub jump_iterations: usize,
}

/// A plate increment that failed.
pub(super) struct StepFailure {
    /// Plate height of the last converged sub-step, m.
    pub converged: f64,
    /// The failed sub-step's error.
    pub source: ContactError,
}

impl PlateSteps<'_> {
    /// The increment from the equilibrium `start` (its positions and, if known, its
    /// contacts) with the plate at `from` to the plate at `to` (module documentation).
    pub fn take(
        &self,
        start: (&[f64], Option<&[NodeContact]>),
        from: f64,
        to: f64,
    ) -> Result<Stepped, StepFailure> {
        // the sub-steps follow the branch (they fail at a snap, and the jump takes it)
        let plain = ContactSettings {
            increments: 1,
            min_step: 1.0,
            negative_curvature: false,
            ..self.settings.clone()
        };
        let jump = ContactSettings {
            max_iterations: plain.snap_iterations,
            negative_curvature: true,
            ..plain.clone()
        };
        let (mut at, mut h) = (None::<ContactEquilibrium>, from);
        let (mut fraction, mut jumping) = (1.0, false);
        let (mut iterations, mut jump_iterations) = (0, 0);
        loop {
            let current = at.as_ref().map_or(start, |eq| (&eq.positions, Some(&eq.contacts)));
            let left = (to - h) / (to - from);
            let (next, whole) = if fraction >= left - 1e-12 {
                (to, true)
            } else {
                (h + fraction * (to - from), false)
            };
            let settings = if jumping { &jump } else { &plain };
            let tried = fraction.min(left);
            match self.solve(current, h, next, settings) {
                Ok(eq) => {
                    iterations += eq.stats.iterations;
                    if jumping {
                        jump_iterations += eq.stats.iterations;
                    }
                    jumping = false;
                    if whole {
                        return Ok(Stepped { eq, iterations, jump_iterations });
                    }
                    (at, h) = (Some(eq), next);
                    fraction = (2.0 * fraction).min(1.0);
                }
                Err(ContactError::NotConverged(_))
                    if !jumping && (tried < JUMP_BELOW || 0.5 * tried < self.settings.min_step) =>
                {
                    jumping = true
                }
                Err(ContactError::NotConverged(_)) if 0.5 * tried >= self.settings.min_step => {
                    fraction = 0.5 * tried
                }
                Err(source) => return Err(StepFailure { converged: h, source }),
            }
        }
    }

    /// One sub-step: the plate moved from `from` to `to` from the equilibrium `at`.
    fn solve(
        &self,
        (x, contacts): (&[f64], Option<&[NodeContact]>),
        from: f64,
        to: f64,
        settings: &ContactSettings,
    ) -> Result<ContactEquilibrium, ContactError> {
        let mut statics = StaticProblem::loads_from_zero(self.model, self.supports);
        statics.x0 = x.to_vec();
        statics.start = self.model.parameters();
        let plate = Obstacle::moving_plate(from, to);
        let plate = match self.plate_nodes {
            Some(nodes) => plate.on_nodes(nodes.to_vec()),
            None => plate,
        };
        let obstacles = [self.ground.clone(), plate];
        let problem = ContactProblem { statics, obstacles: &obstacles, previous: contacts };
        solve_contact(&problem, settings)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::tests::snap_plate::{reference, supports, truss, H0};

    /// The asymmetric von Mises truss of `crate::contact`'s plate tests pressed past its
    /// limit point in one plate step whose single Newton attempt cannot converge in 2
    /// iterations: the sub-steps (halved, then doubled, each from the last converged one)
    /// reach the closed-form equilibrium on the descending branch.
    #[test]
    fn sub_steps_reach_the_closed_form_truss_under_the_plate() {
        let m = truss();
        let supports = supports();
        let ground = Obstacle::ground().on_nodes(vec![]);
        let settings = ContactSettings { max_iterations: 2, ..Default::default() };
        let steps = PlateSteps {
            model: &m,
            supports: &supports,
            ground: &ground,
            plate_nodes: Some(&[2]),
            settings: &settings,
        };
        let h = 0.3 * H0;
        let one = ContactSettings { min_step: 1.0, ..settings.clone() };
        let whole = steps.solve((&m.reference_positions(), None), H0, h, &one);
        assert!(
            matches!(whole, Err(ContactError::NotConverged(_))),
            "one attempt converged: {:?}",
            whole.map(|e| e.stats.iterations)
        );
        let x0 = m.reference_positions();
        let Ok(s) = steps.take((&x0, None), H0, h) else { panic!("no sub-steps converged") };
        let (x, p) = reference(h);
        let plate = -s.eq.total_force(1).z;
        assert!((plate - p).abs() <= 1e-9 * p, "plate load {plate} vs reference {p}");
        assert!((s.eq.positions[6] - x).abs() <= 1e-12, "apex x {} vs {x}", s.eq.positions[6]);
        assert!((s.eq.positions[8] - h).abs() <= 1e-12);
        // several sub-steps; with 2 iterations a sub-step under 1/8 of the step also fails,
        // is taken for a snap and gets the jump's budget, in which it converges (the truss
        // under the plate is stable: the jump is then plain Newton)
        assert!(s.iterations > settings.max_iterations, "{} iterations", s.iterations);
        assert!(s.jump_iterations < s.iterations, "{} in the jump", s.jump_iterations);
    }
}
