//! The enumeration of SMA hole pairs behind the problem files of the modular robots: every
//! mirror pair of grid-corner holes in one side plane whose rest distance is within 1 mm of
//! the paper's installed length. Shared by `tests/test_robot_steps.rs` (the problem files use
//! the best pair) and `examples/robot_hole_pairs.rs` (which prints the table).

use activeweave::model::{node_position, CoilSpring};
use activeweave::robot::{install, ActuatorSpec, HoleRef, Robot};
use activeweave::weave::Weave;

/// Grid-corner holes of the side faces (top and bottom excluded), feet and ground-level
/// nodes excluded (an SMA there would drag on the ground), each node once.
pub fn hole_refs(w: &Weave) -> Vec<(HoleRef, usize)> {
    let mut out: Vec<(HoleRef, usize)> = Vec::new();
    for f in &w.faces {
        if f.name == "top" || f.name == "bottom" {
            continue;
        }
        for j in 0..=f.squares[1] {
            for i in 0..=f.squares[0] {
                let n = f.grid_node(i, j).unwrap();
                if out.iter().any(|(_, m)| *m == n)
                    || w.sets["feet"].contains(&n)
                    || w.model.nodes[n].z.abs() < 1e-9
                {
                    continue;
                }
                out.push((HoleRef::grid(&f.name, i, j), n));
            }
        }
    }
    out
}

/// The candidates of the enumeration behind the SMA holes of the problem files: every
/// mirror pair of holes in one side plane (for holes in the end planes, both on the left
/// half) whose rest-shape distance is within 1 mm of the paper's installed length 35.6 mm.
pub fn candidate_pairs(weave: &Weave, base: &Robot) -> Vec<(HoleRef, HoleRef, f64)> {
    let a = weave.calibration.square_side;
    let lat = |n: usize| weave.model.nodes[n] / a;
    let ymax = weave.model.nodes.iter().map(|q| q.y).fold(0.0, f64::max) / a;
    let xmax = weave.model.nodes.iter().map(|q| q.x).fold(0.0, f64::max) / a;
    let mid = 0.5 * ymax;
    // 0: the left plane y = max, 1: the front plane, 2: the back plane
    let plane = |n: usize| {
        let q = lat(n);
        if (q.y - ymax).abs() < 1e-9 {
            Some(0)
        } else if (q.x - xmax).abs() < 1e-9 {
            Some(1)
        } else if q.x.abs() < 1e-9 {
            Some(2)
        } else {
            None
        }
    };
    let holes = hole_refs(weave);
    let x = &base.rest.positions;
    let mut out = Vec::new();
    for (i, (ha, na)) in holes.iter().enumerate() {
        for (hb, nb) in &holes[i + 1..] {
            let (pa, pb) = (plane(*na), plane(*nb));
            if pa.is_none() || pa != pb {
                continue;
            }
            let (ya, yb) = (lat(*na).y, lat(*nb).y);
            if pa != Some(0)
                && (ya < mid - 1e-9
                    || yb < mid - 1e-9
                    || ((ya - mid).abs() < 1e-9 && (yb - mid).abs() < 1e-9))
            {
                continue;
            }
            let d = (node_position(x, *na) - node_position(x, *nb)).norm();
            if (d - 35.6e-3).abs() <= 1.0e-3 {
                out.push((ha.clone(), hb.clone(), d));
            }
        }
    }
    out
}

/// `base` with the mirror pair of SMAs `from`-`to` installed, or why not.
pub fn with_pair(base: &Robot, from: &HoleRef, to: &HoleRef) -> Robot {
    let spec = ActuatorSpec {
        from: from.clone(),
        to: to.clone(),
        mirror: true,
        spring: CoilSpring::paper(),
        installed_length: None,
        pad: 0.0,
    };
    let mut r = base.clone();
    r.actuators = install(&mut r.model, &r.weave, &r.rest.positions, &[spec]).unwrap();
    r
}
