//! Bonded pads: an SMA end epoxied onto the ribbon acts through a square pad of side `b`
//! (m), centred at the end's face point and aligned with the face's `u`, `v` axes. The end's
//! position is the pad average of the face's bilinear interpolation,
//!
//! ```text
//! x_end = (1/A) ∫_pad x dA = sum_i w_i x_i,   w_i = (1/A) ∫_pad N_i dA = alpha_p beta_q,
//! ```
//!
//! with the tensor-product hat functions `N_i(x, y) = a_p(x) a_q(y)` of the sub-grid node
//! `i = (p, q)` (coordinates `x = u m`, `y = v m` in sub-squares, `m` the refinement). Along
//! one axis the pad covers `[lo, hi] = [x - r, x + r] ∩ [0, n]` (half side
//! `r = b m / (2 a)` sub-squares, `a` the grid-square side, `n` the face's sub-squares): a
//! pad reaching past the face's edge is clipped to the face and renormalized,
//!
//! ```text
//! alpha_p = (1/L) ∫_lo^hi a_p(x) dx,   L = hi - lo,
//! ```
//!
//! exact per sub-square piece (`a_p` is linear there: the piece's length times `a_p` at its
//! midpoint). The rates follow from Leibniz's rule with `dlo/dx = [x - r > 0]`,
//! `dhi/dx = [x + r < n]` (1 while that side is not clipped, else 0):
//!
//! ```text
//! d alpha_p/dx = (a_p(hi) dhi/dx - a_p(lo) dlo/dx - alpha_p (dhi/dx - dlo/dx)) / L,
//! ```
//!
//! (unclipped: `a_p(x + r) - a_p(x - r)` over `2 r`), and `dw/du = m (d alpha_p/dx) beta_q`,
//! `dw/dv = m alpha_p (d beta_q/dy)`, per grid square. Where the pad lies inside one
//! sub-square the average of the bilinear field over the centred square is its value at the
//! centre: the weights are the point's bilinear weights. Weights sum to 1 (`sum_p a_p = 1`).

use super::RobotError;
use crate::model::element::{Attachment, EndWeights, ATTACHMENT_CAPACITY};
use crate::weave::Face;

/// One axis of a pad: the first sub-grid node it touches and, per node from there, the
/// normalized integral `alpha_p` and its rate `d alpha_p / dx` (per sub-square).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct PadAxis {
    pub first: usize,
    pub alpha: Vec<f64>,
    pub rate: Vec<f64>,
}

/// The hat function of node `p` at `y` (sub-square units).
fn hat(p: usize, y: f64) -> f64 {
    (1.0 - (y - p as f64).abs()).max(0.0)
}

/// The pad axis of centre `x` and half side `r > 0` on `[0, n]` (all in sub-squares).
pub(super) fn pad_axis(x: f64, r: f64, n: usize) -> PadAxis {
    let nf = n as f64;
    let (lo, hi) = ((x - r).max(0.0), (x + r).min(nf));
    let length = hi - lo;
    let first = (lo.floor() as usize).min(n.saturating_sub(1));
    let last = (hi.ceil() as usize).clamp(first + 1, n);
    let (dlo, dhi) = (f64::from(u8::from(x - r > 0.0)), f64::from(u8::from(x + r < nf)));
    let mut alpha = Vec::with_capacity(last - first + 1);
    let mut rate = Vec::with_capacity(last - first + 1);
    for p in first..=last {
        // the pieces [j, j + 1] of a_p's support, j = p - 1 and p
        let integral: f64 = [p.wrapping_sub(1), p]
            .into_iter()
            .filter(|&j| j < n)
            .map(|j| {
                let (a, b) = (lo.max(j as f64), hi.min(j as f64 + 1.0));
                if b > a {
                    (b - a) * hat(p, 0.5 * (a + b))
                } else {
                    0.0
                }
            })
            .sum();
        let w = integral / length;
        alpha.push(w);
        rate.push((hat(p, hi) * dhi - hat(p, lo) * dlo - w * (dhi - dlo)) / length);
    }
    PadAxis { first, alpha, rate }
}

/// The pad-averaged attachment of the point `(u, v)` (grid squares) of `face` for a pad of
/// side `pad` (m, `> 0`), and its rates `dw/du`, `dw/dv` per grid square. `pad_key` names
/// the pad in errors (too many nodes for one attachment).
pub(super) fn pad_attachment(
    face: &Face,
    [u, v]: [f64; 2],
    pad: f64,
    pad_key: &str,
) -> Result<(Attachment, [EndWeights; 2]), RobotError> {
    let m = face.refinement as f64;
    let [nu, nv] = face.sub_squares();
    let r = 0.5 * pad * m / face.square_side;
    let (a, b) = (pad_axis(u * m, r, nu), pad_axis(v * m, r, nv));
    let count = a.alpha.len() * b.alpha.len();
    if count > ATTACHMENT_CAPACITY {
        return Err(RobotError::Invalid {
            key: pad_key.to_string(),
            reason: format!(
                "a {} m pad covers {} x {} nodes of face '{}' at refinement {}: at most {} \
                 nodes per end; lower the pad or the refinement",
                crate::check::short(pad),
                a.alpha.len(),
                b.alpha.len(),
                face.name,
                face.refinement,
                ATTACHMENT_CAPACITY
            ),
        });
    }
    let (mut nodes, mut weights) = (Vec::with_capacity(count), Vec::with_capacity(count));
    let mut rates = [[0.0; ATTACHMENT_CAPACITY]; 2];
    for (j, (&beta, &dbeta)) in b.alpha.iter().zip(&b.rate).enumerate() {
        for (i, (&alpha, &dalpha)) in a.alpha.iter().zip(&a.rate).enumerate() {
            let node = face.node(a.first + i, b.first + j).ok_or_else(|| RobotError::Invalid {
                key: pad_key.to_string(),
                reason: format!(
                    "face '{}' has no node ({}, {})",
                    face.name,
                    a.first + i,
                    b.first + j
                ),
            })?;
            let k = nodes.len();
            nodes.push(node);
            weights.push(alpha * beta);
            rates[0][k] = m * dalpha * beta;
            rates[1][k] = m * alpha * dbeta;
        }
    }
    let attachment = Attachment::from_parts(&nodes, &weights).expect("checked above");
    Ok((attachment, rates))
}

#[cfg(test)]
#[path = "pad_tests.rs"]
mod tests;
