//! The stopping test of the contact Newton at an iterate (formulas in [`super::newton`]):
//! which of its conditions hold, and in words the ones that do not, so that a contact solve
//! that does not converge says why.

use super::pairs::Pair;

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
        .into_iter()
        .filter_map(|(met, what)| (!met).then_some(what))
        .collect::<Vec<_>>()
        .join(", ")
    }
}
