//! Ground supports of a walking robot under the stick-slip rule.
//!
//! A sticking foot is fixed in x, y, z. A sliding foot is held on the ground (z) and free in
//! the ground plane (frictionless slip, as in the paper's rule). With a single sticking foot
//! the body could still spin about the vertical through it; we remove that rigid motion by
//! fixing the tangential component (normal to the line from the sticking foot) of the
//! farthest sliding foot. Its reaction is exactly zero: all other external forces are
//! vertical or act at the sticking foot, so the moment about the vertical axis through the
//! sticking foot balances only if that tangential reaction vanishes. The closure therefore
//! changes no shape and no step size (tested: the gauge reaction is at round-off level).
//! With no sticking foot (a relaxed robot on frictionless ground) the three in-plane rigid
//! motions are removed the same way: one foot fixed in x and y, a second in its tangential
//! component; their in-plane reactions vanish by horizontal force and moment balance.
//!
//! The gauge fixes *which* of these zero-energy positions the solver returns, and frictionless
//! sliding leaves that choice open. We close it by **minimum slip**: after the solve, the
//! configuration is moved rigidly in the ground plane (rotation about the vertical through the
//! sticking foot; with no sticking foot, translation and rotation) so that the sliding feet
//! move least in the least-squares sense, `min sum_i |u_i|^2` (2D Procrustes). This is the
//! limit of a vanishing isotropic tangential spring at each sliding foot (an O(k_t) spring
//! selects the same rotation as k_t -> 0), it is independent of which foot carries the gauge
//! (tested), and it keeps a mirror-symmetric gait straight (theta2 = 0).

use crate::model::node_position;
use crate::solve::Supports;
use nalgebra::{Rotation2, Vector2};
use serde::Serialize;

/// A named foot node.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Foot {
    /// Name used in problem files (e.g. "front").
    pub name: String,
    /// Node index.
    pub node: usize,
}

fn tangential_axis(x: &[f64], from: usize, to: usize) -> usize {
    let d = node_position(x, to) - node_position(x, from);
    // normal to d in the ground plane is (-d_y, d_x): fix the axis it is most aligned with
    if d.x.abs() >= d.y.abs() {
        1
    } else {
        0
    }
}

/// Supports for a phase in which the feet with indices `stick` stick and the others slide.
/// Returns the supports and, when a gauge component was added, `(foot index, axis)`.
pub fn ground_supports(
    x: &[f64],
    feet: &[Foot],
    stick: &[usize],
) -> (Supports, Option<(usize, usize)>) {
    let mut s = Supports::none();
    for (i, f) in feet.iter().enumerate() {
        let fixed = if stick.contains(&i) { [true; 3] } else { [false, false, true] };
        s = s.fix(f.node, fixed);
    }
    let anchor = match stick {
        [] => {
            s.list[0].fixed = [true; 3];
            Some(0)
        }
        [one] => Some(*one),
        _ => None,
    };
    let gauge = anchor.and_then(|a| {
        let pa = node_position(x, feet[a].node);
        let far = (0..feet.len()).filter(|&i| i != a).max_by(|&i, &j| {
            let di = (node_position(x, feet[i].node) - pa).xy().norm();
            let dj = (node_position(x, feet[j].node) - pa).xy().norm();
            di.total_cmp(&dj)
        })?;
        let axis = tangential_axis(x, feet[a].node, feet[far].node);
        s.list[far].fixed[axis] = true;
        Some((far, axis))
    });
    (s, gauge)
}

/// The rigid in-plane motion that minimum slip applied: `p <- R(angle) (p - pivot_after) +
/// pivot_before` on the (x, y) of every node. Kept so that sensitivities can undo and
/// differentiate it (`crate::sensitivity`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Slip {
    /// Rotation about the vertical, rad (counterclockwise).
    pub angle: f64,
    /// Pivot in the solved configuration (the sticking foot, or the sliding feet's centre).
    pub pivot_after: [f64; 2],
    /// Where the pivot goes (the same foot, or the centre, before the phase).
    pub pivot_before: [f64; 2],
}

impl Slip {
    /// No motion (more than one sticking foot).
    pub const NONE: Slip = Slip { angle: 0.0, pivot_after: [0.0; 2], pivot_before: [0.0; 2] };
}

/// Moves `after` rigidly in the ground plane so that the feet not in `stick` slide least from
/// `before` (see the module notes). With one sticking foot the motion is a rotation about the
/// vertical through it; with none, a rotation and a translation; with more, nothing.
pub fn minimum_slip(before: &[f64], after: &mut [f64], feet: &[Foot], stick: &[usize]) -> Slip {
    let xy = |x: &[f64], n: usize| Vector2::new(x[3 * n], x[3 * n + 1]);
    let sliding: Vec<usize> =
        (0..feet.len()).filter(|i| !stick.contains(i)).map(|i| feet[i].node).collect();
    let (pivot_after, pivot_before) = match stick {
        [one] => (xy(after, feet[*one].node), xy(before, feet[*one].node)),
        [] => {
            let n = sliding.len().max(1) as f64;
            let ca: Vector2<f64> = sliding.iter().map(|&f| xy(after, f)).sum::<Vector2<f64>>() / n;
            let cb: Vector2<f64> = sliding.iter().map(|&f| xy(before, f)).sum::<Vector2<f64>>() / n;
            (ca, cb)
        }
        _ => return Slip::NONE,
    };
    let (mut sin, mut cos) = (0.0, 0.0);
    for &f in &sliding {
        let a = xy(after, f) - pivot_after;
        let b = xy(before, f) - pivot_before;
        sin += a.x * b.y - a.y * b.x;
        cos += a.dot(&b);
    }
    let angle = sin.atan2(cos);
    let rot = Rotation2::new(angle);
    for p in after.chunks_exact_mut(3) {
        let q = rot * (Vector2::new(p[0], p[1]) - pivot_after) + pivot_before;
        p[0] = q.x;
        p[1] = q.y;
    }
    Slip {
        angle,
        pivot_after: [pivot_after.x, pivot_after.y],
        pivot_before: [pivot_before.x, pivot_before.y],
    }
}
