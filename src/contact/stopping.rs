//! The stopping test of the contact Newton at an iterate (formulas in [`super::newton`]):
//! which of its conditions hold, and in words the ones that do not, so that a contact solve
//! that does not converge says why.

use super::pairs::Pair;
use crate::model::Model;

/// The measures of an iterate that the stopping test compares with its tolerances.
pub(super) struct Measures {
    /// `max|r_free - f_c|` (with the tray's rows), N.
    pub residual: f64,
    /// Its tolerance `rtol F + atol + floor`, N, and the load-accuracy cap, N.
    pub force_tolerance: f64,
    pub cap: f64,
    /// Largest penetration and its tolerance, m.
    pub penetration: f64,
    pub penetration_tolerance: f64,
    /// Largest normal force of a pair (or tray node) farther than the contact distance from
    /// its obstacle, N, and which pair it is.
    pub separated_force: f64,
    pub separated: String,
    /// The friction step that led here was taken in full (or there is no friction).
    pub dissipation_holds: bool,
    /// Largest change of the lagged normal forces and its tolerance, N.
    pub lag_change: f64,
    pub lag_tolerance: f64,
}

/// The largest normal force of a pair whose gap exceeds `distance`, with the pair in words
/// (empty when there is none).
pub(super) fn separated_pair(
    pairs: &[Pair],
    gaps: &[f64],
    normal: &[f64],
    distance: f64,
) -> (f64, String) {
    let (mut force, mut which) = (0.0_f64, String::new());
    for ((g, n), p) in gaps.iter().zip(normal).zip(pairs) {
        if *g > distance && n.abs() > force {
            force = n.abs();
            which = format!(" (node {}, obstacle {}, gap {g:.3e} m)", p.node, p.obstacle);
        }
    }
    (force, which)
}

impl Measures {
    /// The conditions that fail, in words, comma-separated; empty when the iterate converged.
    pub fn unmet(&self) -> String {
        self.conditions()
            .into_iter()
            .filter_map(|(met, what)| (!met).then_some(what))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Every condition but the fixed point holds: the forces balance on the lagged normals.
    pub fn balanced(&self) -> bool {
        self.conditions()[..4].iter().all(|c| c.0)
    }

    /// The conditions with their descriptions, the fixed point last.
    fn conditions(&self) -> [(bool, String); 5] {
        let m = self;
        [
            (
                m.residual <= m.force_tolerance && m.residual <= m.cap,
                format!(
                    "residual {:.3e} N (tolerance {:.3e} N, load cap {:.3e} N)",
                    m.residual, m.force_tolerance, m.cap
                ),
            ),
            (
                m.penetration <= m.penetration_tolerance,
                format!("penetration {:.3e} m", m.penetration),
            ),
            (
                m.separated_force <= m.force_tolerance,
                format!("a separated pair carries {:.3e} N{}", m.separated_force, m.separated),
            ),
            (m.dissipation_holds, "the friction step was not taken in full".to_string()),
            (
                m.lag_change <= m.lag_tolerance,
                format!("lagged normal forces moved {:.3e} N", m.lag_change),
            ),
        ]
    }
}

/// The length of the shortest cycle (1 to 12 iterations; 1: a plateau) that the last three periods of
/// `residuals` repeat to `rel` relative, if any: iterates that cycle, each step accepted by
/// the line search within its round-off allowance, instead of converging.
pub(super) fn residual_cycle(residuals: &[f64], rel: f64) -> Option<usize> {
    (1..=12).find(|&p| {
        let n = residuals.len();
        n >= 3 * p
            && (n - 2 * p..n).all(|i| {
                let (a, b) = (residuals[i], residuals[i - p]);
                (a - b).abs() <= rel * a.abs().max(b.abs())
            })
    })
}

/// Wing sine below which a stalled solve names its most nearly collapsed hinge (a wing
/// within 0.06 degrees of its axis: the hinge's forces grow as the inverse of the sine).
const NEARLY_COLLAPSED: f64 = 1e-3;

/// `reason`, followed by [`nearly_collapsed`]'s note if there is one.
pub(super) fn with_collapse(reason: String, model: &Model, x: &[f64]) -> String {
    match nearly_collapsed(model, x) {
        Some(note) => format!("{reason}; {note}"),
        None => reason,
    }
}

/// `the hinge i (nodes ..) is nearly collapsed: ...` for the hinge of `model` with the
/// smallest wing sine at `x`, if it is below [`NEARLY_COLLAPSED`].
fn nearly_collapsed(model: &Model, x: &[f64]) -> Option<String> {
    let (i, s) = (model.hinges.iter().map(|h| h.wing_sine(x)).enumerate())
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    (s < NEARLY_COLLAPSED).then(|| {
        format!(
            "hinge {i} (nodes {:?}) is nearly collapsed: a wing at sine {s:.2e} to its axis",
            model.hinges[i].nodes
        )
    })
}

/// Why a contact Newton that ran out of iterations did not converge, beyond its unmet
/// conditions: whether the residuals cycle, the pairs in contact at the last iterate (a
/// structure that rests on too few contacts to hold it stably stalls at its balance point),
/// and whether the exact tangent was indefinite throughout with its active-set polish never
/// applying (the unloaded cube, balanced on the one node of its bulge, stalls so: its
/// tangent reduced to that contact is not positive definite; docs/validation.md).
/// `(iterations, modified, exact_polished)` count the steps taken, those with a modified
/// tangent and those polished with the exact one.
pub(super) fn stall_summary(
    residuals: &[f64],
    touching: &[usize],
    (iterations, modified, exact_polished): (usize, usize, usize),
) -> String {
    let mut out = Vec::new();
    match residual_cycle(residuals, 1e-6) {
        Some(1) => out.push("the residual no longer changes".to_string()),
        Some(p) => out.push(format!("the iterates cycle with period {p}")),
        None => {}
    }
    let shown: Vec<String> = touching.iter().take(8).map(|n| n.to_string()).collect();
    let more = if touching.len() > 8 { ", ..." } else { "" };
    out.push(format!("{} node(s) in contact ({}{more})", touching.len(), shown.join(", ")));
    if iterations > 0 && modified == iterations && exact_polished == 0 {
        out.push(
            "the exact tangent was indefinite at every iterate and no step was polished with it"
                .to_string(),
        );
    }
    out.join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_residual_sequence_that_repeats_is_a_cycle_of_its_shortest_period() {
        let period3 = [1.0, 5e-6, 1e-3, 2e-2];
        let r: Vec<f64> = (0..14).map(|i| if i < 2 { 7.0 } else { period3[(i - 2) % 3] }).collect();
        assert_eq!(residual_cycle(&r, 1e-6), Some(3));
        let plateau = vec![2.93e-8; 10];
        assert_eq!(residual_cycle(&plateau, 1e-6), Some(1));
    }

    #[test]
    fn a_cycle_near_round_off_repeats_only_to_its_noise() {
        // the corner at m = 4 under 10 x: a period-5 cycle whose values agree to about 1e-4
        let period5 = [1.793032e-6, 5.950262e-7, 1.879498e-7, 7.352158e-8, 1.091707e-9];
        let noise = [1.0, 1.0 - 2e-6, 1.0 + 3e-6, 1.0 - 1e-5, 1.0 + 2.6e-4, 1.0 - 1e-4];
        let r: Vec<f64> = (0..20).map(|i| period5[i % 5] * noise[i % 6]).collect();
        assert_eq!(residual_cycle(&r, 1e-6), None);
        assert_eq!(residual_cycle(&r, 1e-3), Some(5));
    }

    #[test]
    fn a_converging_or_short_sequence_is_no_cycle() {
        let r: Vec<f64> = (0..30).map(|i| 0.3_f64.powi(i)).collect();
        assert_eq!(residual_cycle(&r, 1e-6), None);
        assert_eq!(residual_cycle(&[1.0, 2.0, 1.0, 2.0, 1.0], 1e-6), None);
        let creeping: Vec<f64> = (0..40).map(|i| 2.88e-8 * (1.0 + 3e-4 * i as f64)).collect();
        assert_eq!(residual_cycle(&creeping, 1e-6), None);
    }

    #[test]
    fn the_stall_summary_names_the_contacts_and_an_indefinite_tangent_throughout() {
        let s = stall_summary(&[1.0, 0.5, 0.2], &[12], (60, 60, 0));
        assert_eq!(
            s,
            "1 node(s) in contact (12); the exact tangent was indefinite at every iterate and no \
             step was polished with it"
        );
        let nodes: Vec<usize> = (0..10).collect();
        let s = stall_summary(&[3.0, 1.0, 3.0, 1.0, 3.0, 1.0], &nodes, (60, 58, 2));
        assert_eq!(
            s,
            "the iterates cycle with period 2; 10 node(s) in contact (0, 1, 2, 3, 4, 5, 6, 7, ...)"
        );
    }
}
