//! Tests of the weave generators: mesh topology and geometry, calibration against closed
//! forms, and bad input.

mod calibration;
mod errors;
mod mesh;
mod shear_floor;
mod symmetry;

use crate::model::{Assembler, DofMap, Model};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// Linear response `K u = f` at the reference configuration (which must be stress-free), with
/// the DOFs marked in `fixed` held at zero. Returns the full displacement vector.
pub(super) fn linear_solve(model: &Model, fixed: &[bool], f: &[f64]) -> Vec<f64> {
    let x = model.reference_positions();
    let dofs = DofMap::from_fixed(fixed);
    let asm = Assembler::new(model, dofs.clone());
    let mut values = asm.new_values();
    asm.hessian(model, &x, &mut values).expect("hessian");
    let k = asm.dense(&values);
    let free = dofs.free_dofs();
    let rhs = Mat::from_fn(free.len(), 1, |i, _| f[free[i]]);
    let llt = k.llt(Side::Lower).expect("stiffness must be positive definite");
    let u = llt.solve(&rhs);
    let mut full = vec![0.0; model.dof_count()];
    for (i, &d) in free.iter().enumerate() {
        full[d] = u[(i, 0)];
    }
    full
}

/// Trapezoid weights of `count` equally spaced nodes (sum 1).
pub(super) fn trapezoid(count: usize) -> Vec<f64> {
    let m = (count - 1) as f64;
    (0..count).map(|k| if k == 0 || k + 1 == count { 0.5 / m } else { 1.0 / m }).collect()
}

/// The cells of the row of `docs/validation.md` whose first cell is `first`, in the first
/// table whose header starts with `header` (so that a test fails when the doc drifts).
pub(super) fn doc_row(header: &str, first: &str) -> Vec<String> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/validation.md");
    let doc = std::fs::read_to_string(path).expect("docs/validation.md");
    doc.lines()
        .skip_while(|l| !l.starts_with(header))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim().trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .find(|cells: &Vec<String>| cells[0] == first)
        .unwrap_or_else(|| panic!("docs/validation.md: no row {first:?} under {header:?}"))
}
