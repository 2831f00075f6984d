//! Goal: the assembled gradient and sparse Hessian of a whole model equal central finite
//! differences of the assembled energy and gradient (`numeric::finite_difference`).
//! Model: a 4 x 4 triangulated sheet (bars + hinges, `common::sheet` with its seed) with
//! random rest lengths/angles (so it is pre-stressed), one hot active bar, random nodal
//! loads, a random configuration; four seeds, each drawing every one of these.
//! Supports: none (all DOFs) and a 3-2-1 set (reduced pattern).
//! Tolerance (docs/validation.md): relative 1e-7 (gradient and Hessian; measured 2.1e-8 and
//! 1.7e-8), entries
//! below 1e-3 of the largest compared against that floor.

mod common;

use activeweave::model::{ActiveBar, ActuatorState, Assembler, CoilSpring, DofMap, Model};
use activeweave::numeric::finite_difference::{
    compare, gradient, jacobian, scaled_floor, step_with_offset,
};
use activeweave::solve::Supports;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const TOLERANCE: [f64; 2] = [1e-7, 1e-7];
const FLOOR: f64 = 1e-3;

/// The pre-stressed, loaded sheet of `seed` and a random configuration near its reference.
fn random_system(seed: u64) -> (Model, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut model = common::sheet(4, 0.01, 0.2, seed);
    for b in &mut model.bars {
        b.rest_length *= rng.gen_range(0.9..1.1);
    }
    for h in &mut model.hinges {
        h.rest_angle += rng.gen_range(-0.3..0.3);
    }
    let n = model.node_count();
    let (a, b) = (rng.gen_range(0..n / 2), rng.gen_range(n / 2..n));
    let mut act = ActiveBar::new([a, b], CoilSpring::paper(), 0.02);
    act.set_state(ActuatorState::Hot);
    model.actuators.push(act);
    for i in 0..n {
        let f = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        model.add_force(i, f * 1e-2);
    }
    let x = model.reference_positions().iter().map(|v| v + rng.gen_range(-1e-3..1e-3)).collect();
    (model, x)
}

#[test]
fn the_sheet_follows_its_seed() {
    let (a, b, c) = (
        common::sheet(3, 0.01, 0.2, 1),
        common::sheet(3, 0.01, 0.2, 1),
        common::sheet(3, 0.01, 0.2, 2),
    );
    assert_eq!(a.nodes, b.nodes);
    assert_ne!(a.nodes, c.nodes);
    // stress-free as built
    let asm = Assembler::new(&a, DofMap::all_free(a.dof_count()));
    assert!(asm.energy(&a, &a.reference_positions()).unwrap().total().abs() < 1e-30);
}

#[test]
fn gradient_and_hessian_of_a_whole_model() {
    let mut worst = [0.0_f64; 2];
    for seed in [11, 12, 13, 14] {
        let (model, x) = random_system(seed);
        // the shortest bar sets the length scale, the coordinates (up to 0.04 m) the offset
        let scale = model.bars.iter().map(|b| b.length(&x)).fold(f64::MAX, f64::min);
        let magnitude = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let h = step_with_offset(scale, magnitude);
        for (name, dofs) in [
            ("all DOFs", DofMap::all_free(model.dof_count())),
            ("3-2-1 DOFs", Supports::minimal_321(&x, 0, 4, 20).unwrap().dof_map(&model)),
        ] {
            let what = format!("seed {seed}, {name}");
            let asm = Assembler::new(&model, dofs.clone());
            let free = dofs.free_dofs().to_vec();
            let mut g = vec![0.0; model.dof_count()];
            asm.gradient(&model, &x, &mut g).unwrap();
            let mut values = asm.new_values();
            asm.hessian(&model, &x, &mut values).unwrap();
            let dense = asm.dense(&values);
            // differences over the free DOFs, the others held at x
            let full = |y: &[f64]| {
                let mut z = x.clone();
                for (&d, &v) in free.iter().zip(y) {
                    z[d] = v;
                }
                z
            };
            let y0 = dofs.restrict(&x);
            let fd = gradient(|y| asm.energy(&model, &full(y)).unwrap().total(), &y0, h);
            let gf = dofs.restrict(&g);
            let m = compare(&gf, &fd, scaled_floor(&gf, FLOOR));
            assert!(m.worst <= TOLERANCE[0], "{what}: gradient {m}");
            let fd2 = jacobian(
                |y, out| {
                    let mut gy = vec![0.0; model.dof_count()];
                    asm.gradient(&model, &full(y), &mut gy).unwrap();
                    out.copy_from_slice(&dofs.restrict(&gy));
                },
                &y0,
                free.len(),
                h,
            );
            let k: Vec<f64> = (0..free.len())
                .flat_map(|c| (0..free.len()).map(move |r| (r, c)))
                .map(|(r, c)| dense[(r, c)])
                .collect();
            let m2 = compare(&k, fd2.as_slice(), scaled_floor(&k, FLOOR));
            assert!(m2.worst <= TOLERANCE[1], "{what}: Hessian {m2}");
            worst = [worst[0].max(m.worst), worst[1].max(m2.worst)];
            // both triangles stored and equal up to summation order: an entry is a sum of
            // element terms up to the largest entry's size (bars of 1e3 N/m), so its round-off
            // is relative to that scale, not to the entry (a cancelled sum such as 0.0103 N/m
            // of terms near 1e2 differs by 1.7e-15 between the triangles): relative 1e-13
            // with a floor of 1e-3 of the largest entry
            let transposed: Vec<f64> = (0..free.len())
                .flat_map(|c| (0..free.len()).map(move |r| (r, c)))
                .map(|(r, c)| dense[(c, r)])
                .collect();
            let sym = compare(&k, &transposed, scaled_floor(&k, FLOOR));
            assert!(sym.worst <= 1e-13, "{what}: K - K^T {sym}");
        }
    }
    println!("assembly: worst relative error, gradient {:.1e}, Hessian {:.1e}", worst[0], worst[1]);
}
