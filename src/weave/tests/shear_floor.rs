//! Where does the corner flatten? Rest shapes of the default corner for a sweep of the weave
//! shear factor, by a small self-contained damped Newton (dense, minimal 3-2-1 support) that
//! ramps the hinge rest angles from their trivial values to pi. This is the evidence for
//! `MIN_WEAVE_SHEAR_FACTOR`, checked by `corner_flattens_below_the_shear_floor` at the floor
//! and 20 and 50 times below it. The whole sweep (`SHEAR_FLOOR_FACTORS=0.1,0.01` and
//! `SHEAR_FLOOR_STEPS=400` override it):
//!
//! ```text
//! cargo test --release --lib weave::tests::shear_floor -- --ignored --nocapture
//! ```

use crate::model::{node_position, Assembler, BarKind, DofMap, Model};
use crate::weave::{build_corner, Calibration, CornerSpec, Weave, MIN_WEAVE_SHEAR_FACTOR};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use std::f64::consts::PI;

/// Minimizes the energy from `x` with Newton steps (shifted when indefinite) and a
/// backtracking line search. Returns the final gradient norm (free DOFs) or `None`.
fn minimize(model: &Model, asm: &Assembler, x: &mut [f64], tol: f64) -> Option<f64> {
    let dofs = asm.dofs().clone();
    let free = dofs.free_dofs().to_vec();
    let mut g = vec![0.0; x.len()];
    let mut values = asm.new_values();
    for _ in 0..200 {
        asm.gradient(model, x, &mut g).ok()?;
        let gf: Vec<f64> = free.iter().map(|&d| g[d]).collect();
        let gnorm = gf.iter().map(|v| v * v).sum::<f64>().sqrt();
        if gnorm <= tol {
            return Some(gnorm);
        }
        if std::env::var("SHEAR_FLOOR_DEBUG").is_ok() {
            eprintln!("  |g| = {gnorm:.3e} (tol {tol:.1e})");
        }
        asm.hessian(model, x, &mut values).ok()?;
        let k = asm.dense(&values);
        let rhs = Mat::from_fn(free.len(), 1, |i, _| -gf[i]);
        let diag_max = (0..free.len()).map(|i| k[(i, i)].abs()).fold(0.0, f64::max);
        let mut shift = 0.0;
        let step = loop {
            let mut ks = k.clone();
            for i in 0..free.len() {
                ks[(i, i)] += shift;
            }
            if let Ok(llt) = ks.llt(Side::Lower) {
                break llt.solve(&rhs);
            }
            shift = if shift == 0.0 { 1e-10 * diag_max } else { 10.0 * shift };
        };
        let e0 = asm.energy(model, x).ok()?.total();
        let slope: f64 = (0..free.len()).map(|i| gf[i] * step[(i, 0)]).sum();
        let trial_at = |t: f64| {
            let mut trial = x.to_vec();
            for (i, &d) in free.iter().enumerate() {
                trial[d] += t * step[(i, 0)];
            }
            trial
        };
        // Near a minimum the energy change drops below round-off (the stiff bars carry most of
        // the energy): accept a full step that reduces the residual, else backtrack on energy.
        let full = trial_at(1.0);
        let mut gt = vec![0.0; x.len()];
        let residual_drops = asm.gradient(model, &full, &mut gt).is_ok()
            && free.iter().map(|&d| gt[d] * gt[d]).sum::<f64>().sqrt() < 0.5 * gnorm;
        if residual_drops {
            x.copy_from_slice(&full);
            continue;
        }
        let mut t = 1.0;
        loop {
            let trial = trial_at(t);
            if let Ok(e) = asm.energy(model, &trial) {
                if e.total() <= e0 + 1e-4 * t * slope {
                    x.copy_from_slice(&trial);
                    break;
                }
            }
            t *= 0.5;
            if t < 1e-10 {
                return None;
            }
        }
    }
    None
}

struct Shape {
    height_ratio: f64,
    apex_angle_sum_deg: f64,
    max_shear_deg: f64,
}

fn rest_shape(w: &Weave, factor: f64, steps: usize) -> Option<Shape> {
    let mut model = w.model.clone();
    for b in &mut model.bars {
        if b.kind == BarKind::Shear {
            b.stiffness *= factor / w.calibration.weave_shear_factor;
        }
    }
    let trivial = w.trivial_angles().ok()?;
    let node = |s: &str| w.node(s).unwrap();
    let mut fixed = vec![false; model.dof_count()];
    let (apex, front, left) = (node("apex"), node("foot_front"), node("foot_back_left"));
    for d in [3 * apex, 3 * apex + 1, 3 * apex + 2, 3 * front, 3 * front + 2, 3 * left + 2] {
        fixed[d] = true;
    }
    let asm = Assembler::new(&model, DofMap::from_fixed(&fixed));
    let mut x = model.reference_positions();
    let s = w.calibration.square_side / w.calibration.refinement as f64;
    // Relative to the hinge force scale K_B,I pi / s (about 4 N); the stiff bars (1e6 N/m)
    // leave a round-off floor near 1e-8 N, so a tighter absolute tolerance stalls.
    let tol = 1e-7 * w.calibration.bending_hinge * PI / s;
    for step in 1..=steps {
        let lambda = step as f64 / steps as f64;
        for (h, t0) in model.hinges.iter_mut().zip(&trivial) {
            h.rest_angle = t0 + lambda * (PI - t0);
        }
        if minimize(&model, &asm, &mut x, tol).is_none() {
            eprintln!("f = {factor}: no convergence at ramp step {step}/{steps}");
            return None;
        }
    }
    let p = w.placement(&x).ok()?;
    let apex_z = p.apply(&node_position(&x, apex)).z;
    let big_l = w.faces[0].squares[0] as f64 * w.calibration.square_side;
    let height_ratio = apex_z / (2.0 * big_l / 3f64.sqrt());
    let mut apex_angle_sum_deg = 0.0;
    let mut max_shear_deg: f64 = 0.0;
    for f in &w.faces {
        let [nu, nv] = f.sub_squares();
        for q in 0..nv {
            for pp in 0..nu {
                let c = |a, b| node_position(&x, f.node(a, b).unwrap());
                let (o, e1, e2) = (c(pp, q), c(pp + 1, q), c(pp, q + 1));
                let ang = ((e1 - o).normalize().dot(&(e2 - o).normalize())).acos().to_degrees();
                max_shear_deg = max_shear_deg.max((ang - 90.0).abs());
                if pp == 0 && q == 0 {
                    apex_angle_sum_deg += ang;
                }
            }
        }
    }
    Some(Shape { height_ratio, apex_angle_sum_deg, max_shear_deg })
}

/// The rest shapes of the default corner (shear factor replaced by each of `factors`),
/// printed as a table; `None` where the ramp does not converge.
fn sweep(factors: &[f64], steps: usize) -> Vec<(f64, Option<Shape>)> {
    let spec = CornerSpec {
        calibration: Calibration { weave_shear_factor: 1.0, ..Default::default() },
        ..Default::default()
    };
    let w = build_corner(&spec).unwrap();
    println!(
        "shear factor f | apex height / trivial | angle sum at apex (deg) | max square shear (deg)"
    );
    factors
        .iter()
        .map(|&f| {
            let shape = rest_shape(&w, f, steps);
            match &shape {
                Some(s) => println!(
                    "{f:>14} | {:>21.4} | {:>23.2} | {:>22.2}",
                    s.height_ratio, s.apex_angle_sum_deg, s.max_shear_deg
                ),
                None => println!("{f:>14} | Newton did not converge"),
            }
            (f, shape)
        })
        .collect()
}

/// The evidence for `MIN_WEAVE_SHEAR_FACTOR` (a few seconds): at the floor the corner keeps
/// its shape (sharper than trivial at the apex, height within a few % of the default's); 20
/// or 50 times below it, it flattens (apex angle sum past 270 deg). Each of these rest shapes
/// must be found: a solve that fails is a failure of the test, not evidence for the floor.
#[test]
fn corner_flattens_below_the_shear_floor() {
    let f = MIN_WEAVE_SHEAR_FACTOR;
    let results = sweep(&[f, f / 20.0, f / 50.0], 200);
    let shape = |i: usize| {
        let (f, s) = &results[i];
        s.as_ref().unwrap_or_else(|| panic!("f = {f}: the rest-angle ramp did not converge"))
    };
    assert!(shape(0).apex_angle_sum_deg < 270.0 && shape(0).height_ratio > 0.75);
    assert!(shape(1).apex_angle_sum_deg > 270.0 || shape(2).apex_angle_sum_deg > 270.0);
}

/// The whole sweep behind the floor (about a minute): `SHEAR_FLOOR_FACTORS=0.1,0.01` and
/// `SHEAR_FLOOR_STEPS=400` override it.
#[test]
#[ignore = "sweep for the shear floor (about a minute); run with --ignored --nocapture"]
fn shear_floor_sweep() {
    let steps: usize =
        std::env::var("SHEAR_FLOOR_STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(200);
    let list: Vec<f64> = std::env::var("SHEAR_FLOOR_FACTORS")
        .ok()
        .map(|s| s.split(',').filter_map(|v| v.trim().parse().ok()).collect())
        .unwrap_or_else(|| {
            vec![1.0, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001, 5e-4, 3e-4, 2e-4, 1e-4]
        });
    let results = sweep(&list, steps);
    assert!(results.iter().any(|(_, s)| s.is_some()), "no factor converged");
}
