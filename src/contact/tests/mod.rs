//! Tests of contact and friction against closed forms.

mod active_set;
mod incline;
mod input;
mod plain;
mod plate;
mod ratchet;
mod saddle;
pub(crate) mod snap_plate;

use crate::model::{Bar, BarKind, Model};

/// A bar between nodes `p` and `q` of stiffness `k`, stress-free in the configuration `x`.
fn bar(x: &[f64], p: usize, q: usize, k: f64) -> Bar {
    let mut b = Bar { nodes: [p, q], stiffness: k, rest_length: 0.0, kind: BarKind::Generic };
    b.rest_length = b.length(x);
    b
}

/// Adds stress-free bars between the listed node pairs.
fn add_bars(model: &mut Model, pairs: &[(usize, usize)], k: f64) {
    let x = model.reference_positions();
    for &(p, q) in pairs {
        model.bars.push(bar(&x, p, q, k));
    }
}
mod tray;
mod tray_friction;
