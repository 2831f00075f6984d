//! The active-set updates of the polish ([`crate::contact::polish::polish`]): a bed of five
//! vertical springs under a plate at height `P`, each top free along `z` only, so the
//! spring's energy `k_i (z_i - h_i)^2 / 2` is exactly quadratic and the step program
//! `min sum_i k_i (z_i + d_i - h_i)^2 / 2  s.t.  z_i + d_i <= P` has the closed form
//! `z_i + d_i = min(h_i, P)`, plate force `N_i = k_i max(h_i - P, 0)`.
//!
//! The polish starts holding the wrong pairs: two whose springs are shorter than `P` (held
//! at the plate they pull) and none of the three taller ones (free, the step pushes them
//! through the plate). The updates release the two and hold the three.

use crate::contact::pairs::{build_pairs, Mode};
use crate::contact::polish::polish;
use crate::contact::polish_rows::{node_block_slots, PolishInput};
use crate::contact::{ContactSettings, Obstacle};
use crate::model::{model_size, Assembler, Model};
use crate::solve::linear::TangentSolver;
use crate::solve::Supports;
use nalgebra::Vector3;

/// Rest heights of the springs, m, their stiffnesses, N/m, and the tops' heights at the
/// iterate (each at or below the plate), m.
const H: [f64; 5] = [0.040, 0.045, 0.055, 0.060, 0.052];
const K: [f64; 5] = [100.0, 300.0, 200.0, 50.0, 400.0];
const Z: [f64; 5] = [0.030, 0.050, 0.050, 0.040, 0.045];
const P: f64 = 0.05;

#[test]
fn updates_release_the_pulling_pairs_and_hold_the_penetrating_ones() {
    // node 2i the fixed base, 2i + 1 the top
    let mut nodes = Vec::new();
    for (i, h) in H.iter().enumerate() {
        nodes.push(Vector3::new(0.02 * i as f64, 0.0, 0.0));
        nodes.push(Vector3::new(0.02 * i as f64, 0.0, *h));
    }
    let mut model = Model::with_nodes(nodes);
    let pairs: Vec<(usize, usize)> = (0..H.len()).map(|i| (2 * i, 2 * i + 1)).collect();
    super::add_bars(&mut model, &pairs, 1.0);
    let mut supports = Supports::none();
    for (i, (bar, k)) in model.bars.iter_mut().zip(K).enumerate() {
        bar.stiffness = k;
        supports = supports.fix(2 * i, [true; 3]).fix(2 * i + 1, [true, true, false]);
    }
    let mut x = model.reference_positions();
    (0..H.len()).for_each(|i| x[3 * (2 * i + 1) + 2] = Z[i]);
    let tops: Vec<usize> = (0..H.len()).map(|i| 2 * i + 1).collect();
    let obstacles = [Obstacle::plate_above(P).on_nodes(tops)];
    let dofs = supports.dof_map(&model);
    let pairs = build_pairs(&obstacles, &dofs, model.node_count());
    let asm = Assembler::new(&model, dofs);
    let mut lin = TangentSolver::new(&asm).expect("pattern");
    let (mut values, mut grad) = (asm.new_values(), vec![0.0; model.dof_count()]);
    let scale = asm.tangent(&model, &x, &mut values, &mut grad).expect("tangent");
    let np = pairs.len();
    let gaps: Vec<f64> = pairs.iter().map(|p| p.gap(&obstacles, &x, 1.0)).collect();
    // held: the pairs of the two shorter springs (a positive normal force on a zero step)
    let normal: Vec<f64> = pairs.iter().map(|p| if p.node <= 3 { scale } else { 0.0 }).collect();
    let free = asm.dofs().free_dofs().to_vec();
    let slots: Vec<_> = pairs.iter().map(|p| node_block_slots(&asm, &p.free)).collect();
    let (modes, zeros) = (vec![Mode::Frictionless; np], vec![0.0; np]);
    let (slips, d) = (vec![[0.0; 2]; np], vec![0.0; free.len()]);
    let l = model_size(&x);
    let input = PolishInput {
        pairs: &pairs,
        slots: &slots,
        modes: &modes,
        lagged: &zeros,
        grad: &grad,
        free: &free,
        gaps: &gaps,
        slips: &slips,
        d: &d,
        normal: &normal,
        force_scale: scale,
        length_scale: l,
        stick_slip: 1e-7 * l,
        gap_tolerance: 1e-9 * l,
        active: None,
        tray: None,
    };
    let reg = 1e-12 * TangentSolver::max_diagonal(&asm, &values);
    // without updates the wrong set is only rejected
    assert!(polish(&asm, &mut lin, &mut values, reg, &input, 0).is_none());
    let updates = ContactSettings::default().active_set_updates;
    let (step, forces, ..) =
        polish(&asm, &mut lin, &mut values, reg, &input, updates).expect("updated set");
    for (p, n) in pairs.iter().zip(&forces) {
        let i = p.node / 2;
        let dz = step[p.free[2].expect("free z")];
        assert!((Z[i] + dz - H[i].min(P)).abs() <= 1e-12, "spring {i}: z = {}", Z[i] + dz);
        let reference = K[i] * (H[i] - P).max(0.0);
        assert!((n - reference).abs() <= 1e-9 * scale, "spring {i}: {n} N vs {reference} N");
    }
}
