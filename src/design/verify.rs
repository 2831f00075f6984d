//! The step of a problem checked on finer meshes: the problem walked at its own refinement
//! `m`, at a finer `M` and, where one lies between them, at the level nearest `sqrt(m M)`,
//! with the Richardson estimate of each level's discretization error
//! ([`crate::numeric::richardson`]): the observed order from three levels, none claimed
//! where the steps do not converge monotonically.

use crate::numeric::richardson::Richardson;
use crate::robot::{walk, RobotError};
use crate::scene::Problem;
use serde::Serialize;

/// The step at one refinement.
#[derive(Debug, Clone, Serialize)]
pub struct LevelStep {
    /// Refinement `m`.
    pub refinement: usize,
    /// Periodic mean step, m.
    pub step_m: f64,
    /// The orbit's period.
    pub period: usize,
    /// Nodes of the mesh.
    pub nodes: usize,
}

/// A step and its discretization error.
#[derive(Debug, Clone, Serialize)]
pub struct StepVerification {
    /// The step at each level, coarsest (the problem's own) first.
    pub levels: Vec<LevelStep>,
    /// Richardson extrapolation over the levels.
    pub richardson: Richardson,
}

impl StepVerification {
    /// The estimated error of the problem's own step, relative to the extrapolated step.
    pub fn relative_error(&self) -> Option<f64> {
        let star = self.richardson.extrapolated?;
        Some(self.richardson.errors.first().copied().flatten()? / star.abs().max(f64::MIN_POSITIVE))
    }
}

/// The levels walked to verify refinement `m` against `fine`: `m`, the level nearest
/// `sqrt(m fine)` strictly between them (if any), and `fine`.
pub fn verification_levels(m: usize, fine: usize) -> Vec<usize> {
    let mid = ((m * fine) as f64).sqrt().round() as usize;
    let mid = mid.clamp(m + 1, fine.saturating_sub(1).max(m + 1));
    let mut levels = vec![m];
    if mid > m && mid < fine {
        levels.push(mid);
    }
    levels.push(fine);
    levels
}

/// Walks `problem` at its refinement and on the finer levels up to `fine`
/// ([`verification_levels`]). `fine` must exceed the problem's refinement.
pub fn verify_step(problem: &Problem, fine: usize) -> Result<StepVerification, RobotError> {
    let m = problem.robot.refinement();
    if fine <= m {
        return Err(RobotError::OutOfRange(format!(
            "verify = {fine} is out of range: the verification refinement must exceed the \
             problem's refinement {m}"
        )));
    }
    let levels = verification_levels(m, fine);
    let steps = levels
        .iter()
        .map(|&level| {
            let mut p = problem.clone();
            p.robot = p.robot.with_refinement(level);
            let robot = p.assemble_robot()?;
            let w = walk(&robot, &p.gait, &p.solver.equilibrium)?;
            Ok(LevelStep {
                refinement: level,
                step_m: w.motion().step,
                period: w.orbit.period,
                nodes: robot.model.node_count(),
            })
        })
        .collect::<Result<Vec<_>, RobotError>>()?;
    let values: Vec<f64> = steps.iter().map(|s| s.step_m).collect();
    let richardson = Richardson::new(&levels, &values, None);
    Ok(StepVerification { levels: steps, richardson })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_levels_put_one_between_where_there_is_room() {
        assert_eq!(verification_levels(1, 4), [1, 2, 4]);
        assert_eq!(verification_levels(1, 2), [1, 2]);
        assert_eq!(verification_levels(1, 3), [1, 2, 3]);
        assert_eq!(verification_levels(2, 6), [2, 3, 6]);
        assert_eq!(verification_levels(4, 6), [4, 5, 6]);
    }

    #[test]
    fn a_verification_refinement_not_above_the_problem_is_refused() {
        let p = Problem::default_corner();
        let e = verify_step(&p, 1).unwrap_err().to_string();
        assert_eq!(
            e,
            "verify = 1 is out of range: the verification refinement must exceed the \
             problem's refinement 1"
        );
    }
}
