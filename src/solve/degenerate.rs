//! Elements that pass through a degenerate state between two configurations: the check
//! that cuts a load step ([`super::path`]) or, in a settling descent, a Newton step
//! ([`super::newton`]).

use crate::model::Model;

/// Checks that no element passed through a degenerate state between two equilibria on the
/// path: a bar (or active bar) whose direction reversed went through zero length; a hinge
/// whose angle jumped by more than pi went through 0 = 2 pi (its panels passed through each
/// other). Such a step is cut; if it persists at the smallest step the load crushes the model.
pub(crate) fn crossing(model: &Model, before: &[f64], after: &[f64]) -> Option<String> {
    let dir = |x: &[f64], n: [usize; 2]| {
        crate::model::node_position(x, n[1]) - crate::model::node_position(x, n[0])
    };
    for (i, b) in model.bars.iter().enumerate() {
        if dir(before, b.nodes).dot(&dir(after, b.nodes)) <= 0.0 {
            return Some(format!("bar {i} (nodes {:?}) passed through zero length", b.nodes));
        }
    }
    for (i, a) in model.actuators.iter().enumerate() {
        let axis = |x: &[f64]| {
            let [xa, xb] = a.end_positions(x);
            xb - xa
        };
        if axis(before).dot(&axis(after)) <= 0.0 {
            return Some(format!(
                "active bar {i} (nodes {:?}) passed through zero length",
                a.main_nodes()
            ));
        }
    }
    for (i, h) in model.hinges.iter().enumerate() {
        match (h.angle(before), h.angle(after)) {
            (Ok(t0), Ok(t1)) if (t1 - t0).abs() <= std::f64::consts::PI => {}
            _ => {
                return Some(format!(
                    "hinge {i} (nodes {:?}) folded through 0 = 2 pi (its panels passed through each other)",
                    h.nodes
                ))
            }
        }
    }
    None
}
