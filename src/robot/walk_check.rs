//! Every converged state of a walk inspected for states a prototype could not take
//! ([`super::clearance`]): faces passing through each other, hinges folded onto themselves,
//! SMAs below their solid length. The loaded state and each cycle's actuated and relaxed
//! states are inspected with the robot's cold model (the checks read only the geometry).

use super::clearance::{Clearance, ClearanceError};
use super::{Robot, Walk};
use serde::Serialize;

/// Most violation lines kept (the count of all is kept too).
const KEPT: usize = 12;

/// What the inspection of a walk found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WalkClearance {
    /// States inspected.
    pub states: usize,
    /// Least clearance between non-adjacent faces over every state (up to the search's
    /// reach, [`Clearance::reach`]), m.
    pub min_clearance: f64,
    /// The state of the least clearance.
    pub closest_state: String,
    /// Violations, each prefixed with its state (the first [`KEPT`]).
    pub violations: Vec<String>,
    /// Number of violations in all.
    pub violation_count: usize,
}

impl WalkClearance {
    /// Whether no state has a violation.
    pub fn is_clear(&self) -> bool {
        self.violation_count == 0
    }

    /// One line: `min 9.19 mm (loaded) over 5 states, clear` or the first violation.
    pub fn summary(&self) -> String {
        let head = format!(
            "min {:.2} mm ({}) over {} states",
            self.min_clearance * 1e3,
            self.closest_state,
            self.states
        );
        match self.violations.first() {
            None => format!("{head}, clear"),
            Some(v) => format!("{head}, {} violation(s): {v}", self.violation_count),
        }
    }
}

/// Inspects every converged state of `w`, a walk of `robot`, with `clearance` (built once
/// from the robot's weave: [`Clearance::new`]).
pub fn inspect_walk(
    robot: &Robot,
    w: &Walk,
    clearance: &Clearance,
) -> Result<WalkClearance, ClearanceError> {
    let mut states: Vec<(String, &[f64])> = vec![("loaded".into(), &w.loaded.positions)];
    for (c, cycle) in w.cycles.iter().enumerate() {
        states.push((format!("cycle {} actuated", c + 1), &cycle.actuated.positions));
        states.push((format!("cycle {} relaxed", c + 1), &cycle.relaxed.positions));
    }
    let mut out = WalkClearance {
        states: states.len(),
        min_clearance: f64::INFINITY,
        closest_state: String::new(),
        violations: Vec::new(),
        violation_count: 0,
    };
    for (name, x) in states {
        let inspection = clearance.inspect(&robot.model, x)?;
        if inspection.min_clearance < out.min_clearance {
            out.min_clearance = inspection.min_clearance;
            out.closest_state.clone_from(&name);
        }
        let found = inspection.violations();
        out.violation_count += found.len();
        let room = KEPT.saturating_sub(out.violations.len());
        out.violations.extend(found.into_iter().take(room).map(|v| format!("{name}: {v}")));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Problem;

    #[test]
    fn the_default_corner_walks_clear_and_a_crossing_is_named_with_its_state() {
        let p = Problem::default_corner();
        let r = p.assemble_robot().unwrap();
        let w = crate::robot::walk(&r, &p.gait, &p.solver.equilibrium).unwrap();
        let clearance = Clearance::new(&r.weave);
        let c = inspect_walk(&r, &w, &clearance).unwrap();
        assert_eq!(c.states, 5);
        assert!(c.is_clear(), "{c:?}");
        assert!(c.min_clearance > 1e-3 && c.min_clearance <= clearance.reach(), "{c:?}");
        assert!(c.summary().ends_with("over 5 states, clear"), "{}", c.summary());
        // the relaxed state of cycle 2 with the apex pushed through the floor of the corner:
        // the apex (node 0) to the centroid of the far triangle of face xy's opposite corner
        let mut bad = w.clone();
        let x = &mut bad.cycles[1].relaxed.positions;
        let far = r.weave.triangles[r.weave.triangles.len() / 2];
        let centre: Vec<f64> =
            (0..3).map(|k| far.iter().map(|&n| x[3 * n + k]).sum::<f64>() / 3.0).collect();
        let apex = r.weave.node("apex").unwrap();
        for k in 0..3 {
            x[3 * apex + k] = centre[k] + if k == 2 { -1e-3 } else { 0.0 };
        }
        let c = inspect_walk(&r, &bad, &clearance).unwrap();
        assert!(!c.is_clear());
        assert!(
            c.violations.iter().all(|v| v.starts_with("cycle 2 relaxed: ")),
            "{:?}",
            c.violations
        );
        assert!(c.violations.iter().any(|v| v.contains("faces pass through each other")));
        assert_eq!(c.min_clearance, 0.0);
        assert_eq!(c.closest_state, "cycle 2 relaxed");
    }
}
