//! Tests of the assembler against a straightforward dense assembly.

use super::*;
use crate::model::element::Attachment;
use crate::model::sample::sheet;
use crate::model::{ActiveBar, ActuatorState, CoilSpring};
use nalgebra::DMatrix;

/// The pattern by the straightforward rule (one sorted list per column): column `f_b`
/// holds `f_b` and every free `f_a` that shares an element with it.
fn reference_pattern(model: &Model, dofs: &DofMap) -> (Vec<usize>, Vec<usize>) {
    let mut cols: Vec<Vec<usize>> = (0..dofs.free_count()).map(|i| vec![i]).collect();
    let mut add = |nodes: &[usize]| {
        let ld: Vec<usize> = nodes.iter().flat_map(|&n| [3 * n, 3 * n + 1, 3 * n + 2]).collect();
        for &a in &ld {
            for &b in &ld {
                if let (Some(fa), Some(fb)) = (dofs.free_index(a), dofs.free_index(b)) {
                    cols[fb].push(fa);
                }
            }
        }
    };
    model.bars.iter().for_each(|b| add(&b.nodes));
    model.actuators.iter().for_each(|a| add(&a.nodes()));
    model.hinges.iter().for_each(|h| add(&h.nodes));
    let (mut col_ptr, mut row_idx) = (vec![0], Vec::new());
    for mut c in cols {
        c.sort_unstable();
        c.dedup();
        row_idx.extend(c);
        col_ptr.push(row_idx.len());
    }
    (col_ptr, row_idx)
}

/// A pre-stressed 3 x 3 sheet with an actuator, a node in no element and partly fixed nodes.
fn model_and_dofs() -> (Model, DofMap, Vec<f64>) {
    let mut model = sheet(3, 0.01, 0.2, 1e3, 1e-2);
    model.nodes.push(Vector3::new(0.05, 0.05, 0.01));
    model.forces.resize(model.dof_count(), 0.0);
    model.masses.resize(model.node_count(), 0.0);
    let n = model.node_count();
    let mut act = ActiveBar::new([1, n - 2], CoilSpring::paper(), 0.02);
    act.set_state(ActuatorState::Hot);
    model.actuators.push(act);
    // a pad-like end of 9 nodes (slots of different counts per actuator)
    let w = [0.05, 0.1, 0.05, 0.1, 0.4, 0.1, 0.05, 0.1, 0.05];
    let pad = Attachment::from_parts(&[0, 1, 2, 4, 5, 6, 8, 9, 10], &w).unwrap();
    let ends = [pad, Attachment::bilinear([n - 7, n - 6, n - 3, n - 2], 0.3, 0.6)];
    let mut act = ActiveBar::attached(ends, CoilSpring::paper(), 0.015);
    act.set_state(ActuatorState::Hot);
    model.actuators.push(act);
    for (i, b) in model.bars.iter_mut().enumerate() {
        b.rest_length *= 1.0 + 0.01 * ((i % 7) as f64 - 3.0);
    }
    for (i, h) in model.hinges.iter_mut().enumerate() {
        h.rest_angle += 0.05 * ((i % 5) as f64 - 2.0);
    }
    let mut fixed = vec![false; model.dof_count()];
    for d in [0, 1, 2, 3 * 3 + 1, 3 * 3 + 2, 3 * 7 + 2, 3 * (n - 1), 3 * (n - 1) + 2] {
        fixed[d] = true;
    }
    let x: Vec<f64> = model
        .reference_positions()
        .iter()
        .enumerate()
        .map(|(d, v)| v + 1e-4 * ((d * 37 % 11) as f64 - 5.0))
        .collect();
    (model, DofMap::from_fixed(&fixed), x)
}

#[test]
fn pattern_and_values_match_the_straightforward_assembly() {
    let (model, dofs, x) = model_and_dofs();
    for dofs in [dofs, DofMap::all_free(model.dof_count())] {
        let asm = Assembler::new(&model, dofs.clone());
        let (col_ptr, row_idx) = reference_pattern(&model, &dofs);
        assert_eq!(asm.symbolic().col_ptr(), &col_ptr[..]);
        assert_eq!(asm.symbolic().row_idx(), &row_idx[..]);
        for (i, &s) in asm.diagonal_slots().iter().enumerate() {
            assert_eq!(asm.symbolic().row_idx()[s], i);
            assert!((col_ptr[i]..col_ptr[i + 1]).contains(&s));
        }
        // the element matrices of the public kernels, summed densely over the free DOFs
        let nf = dofs.free_count();
        let mut dense = DMatrix::<f64>::zeros(nf, nf);
        let mut grad = vec![0.0; model.dof_count()];
        let mut add = |nodes: &[usize], g: &[f64], k: &[f64]| {
            let ld: Vec<usize> =
                nodes.iter().flat_map(|&n| [3 * n, 3 * n + 1, 3 * n + 2]).collect();
            for (r, &a) in ld.iter().enumerate() {
                grad[a] += g[r];
                for (c, &b) in ld.iter().enumerate() {
                    if let (Some(fa), Some(fb)) = (dofs.free_index(a), dofs.free_index(b)) {
                        dense[(fa, fb)] += k[r * ld.len() + c];
                    }
                }
            }
        };
        for b in &model.bars {
            let (_, g, k) = b.derivatives(&x, true).unwrap();
            add(&b.nodes, g.as_slice(), k.unwrap().transpose().as_slice());
        }
        for a in &model.actuators {
            // W^T g and W^T H W on the interpolation nodes
            let (_, g, k) = a.derivatives(&x, true).unwrap();
            let k = k.unwrap();
            let d = 3 * a.node_count();
            let end = |r: usize| 3 * a.slot(r / 3).0 + r % 3;
            let gn: Vec<f64> = (0..d).map(|r| a.weight(r / 3) * g[end(r)]).collect();
            let kn: Vec<f64> = (0..d * d)
                .map(|i| {
                    let (r, c) = (i / d, i % d);
                    a.weight(r / 3) * a.weight(c / 3) * k[(end(r), end(c))]
                })
                .collect();
            add(&a.nodes(), &gn, &kn);
        }
        for h in &model.hinges {
            let (_, g, k) = h.derivatives(&x, true).unwrap();
            add(&h.nodes, g.as_slice(), k.unwrap().transpose().as_slice());
        }
        let mut values = asm.new_values();
        let mut g = vec![0.0; model.dof_count()];
        let scale = asm.tangent(&model, &x, &mut values, &mut g).unwrap();
        let got = asm.dense(&values);
        let kmax = dense.amax();
        for r in 0..nf {
            for c in 0..nf {
                assert!((got[(r, c)] - dense[(r, c)]).abs() <= 1e-14 * kmax, "K[{r},{c}]");
            }
        }
        let mut gg = vec![0.0; model.dof_count()];
        assert_eq!(asm.gradient(&model, &x, &mut gg).unwrap(), scale);
        let gmax = grad.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for d in 0..model.dof_count() {
            let expected = grad[d] - model.forces[d];
            assert!((g[d] - expected).abs() <= 1e-14 * gmax, "tangent gradient {d}");
            assert!((gg[d] - expected).abs() <= 1e-14 * gmax, "gradient {d}");
        }
        let mut h_only = asm.new_values();
        asm.hessian(&model, &x, &mut h_only).unwrap();
        assert_eq!(h_only, values);
    }
}
