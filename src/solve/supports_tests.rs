//! Unit tests of the supports: the component parser, the minimal 3-2-1 support against the
//! six rigid motions it must remove, masks and errors.

use super::*;
use nalgebra::{Matrix6, Vector3};

#[test]
fn dof_strings() {
    assert_eq!(parse_dofs("xz").unwrap(), [true, false, true]);
    assert_eq!(parse_dofs("ZYX").unwrap(), [true; 3]);
    // a repeated letter is a typo (issue 9), not a support
    for bad in ["", "xq", "x z", "yy", "xzx"] {
        assert_eq!(
            parse_dofs(bad).unwrap_err().to_string(),
            format!(
                "support dofs '{bad}' is invalid: use each of the letters x, y, z at most once, \
                 e.g. \"xz\""
            )
        );
    }
}

/// The six rigid motions (three translations, three rotations about the origin) at the
/// positions `x`, as columns of a `3 n x 6` list.
fn rigid_motions(x: &[f64]) -> Vec<[f64; 6]> {
    x.chunks(3)
        .flat_map(|p| {
            let p = Vector3::new(p[0], p[1], p[2]);
            (0..3).map(move |a| {
                let mut row = [0.0; 6];
                row[a] = 1.0;
                for (r, axis) in [Vector3::x(), Vector3::y(), Vector3::z()].iter().enumerate() {
                    row[3 + r] = axis.cross(&p)[a];
                }
                row
            })
        })
        .collect()
}

#[test]
fn minimal_321_removes_exactly_the_six_rigid_motions() {
    // a general triangle of support nodes among others: the fixed components restricted to
    // the rigid motions form a non-singular 6 x 6 matrix (no rigid motion survives), and
    // there are exactly six (no deformation is restrained)
    let x = [
        0.1, 0.2, 0.0, 1.0, 0.3, 0.1, 0.2, 0.9, 0.4, 0.5, 0.5, 0.8, // nodes 0..3
    ];
    for (a, b, c) in [(0, 1, 2), (1, 3, 2), (3, 0, 1), (2, 3, 0)] {
        let s = Supports::minimal_321(&x, a, b, c).unwrap();
        let mask = s.fixed_mask(4);
        assert_eq!(mask.iter().filter(|&&f| f).count(), 6);
        let rigid = rigid_motions(&x);
        let rows: Vec<&[f64; 6]> = (0..12).filter(|&d| mask[d]).map(|d| &rigid[d]).collect();
        let m = Matrix6::from_fn(|i, j| rows[i][j]);
        let det = m.determinant();
        assert!(det.abs() > 1e-3, "{a}{b}{c}: a rigid motion is left free (det {det:e})");
        // the first node is fixed in all three components, the second in the two across ab
        assert_eq!(s.list[0], Support { node: a, fixed: [true; 3] });
        let ab = Vector3::new(
            x[3 * b] - x[3 * a],
            x[3 * b + 1] - x[3 * a + 1],
            x[3 * b + 2] - x[3 * a + 2],
        );
        assert!(
            !s.list[1].fixed[ab.iamax()] && s.list[1].fixed.iter().filter(|&&f| f).count() == 2
        );
    }
    // along the x axis with the third node above: b fixes y and z, c fixes y (the normal)
    let flat = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 1.0];
    let s = Supports::minimal_321(&flat, 0, 1, 2).unwrap();
    assert_eq!(s.list[1].fixed, [false, true, true]);
    assert_eq!(s.list[2].fixed, [false, true, false]);
}

#[test]
fn collinear_or_repeated_nodes_are_named() {
    let line = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.0];
    let message = |a, b, c| Supports::minimal_321(&line, a, b, c).unwrap_err().to_string();
    assert_eq!(
        message(0, 1, 2),
        "3-2-1 support nodes [0, 1, 2] are collinear or repeated: they cannot remove all rigid \
         motions"
    );
    assert_eq!(
        message(0, 1, 1),
        "3-2-1 support nodes [0, 1, 1] are collinear or repeated: they cannot remove all rigid \
         motions"
    );
}

#[test]
fn masks_counts_and_validation() {
    let mut model = Model::with_nodes(vec![Vector3::zeros(), Vector3::x(), Vector3::y()]);
    model.forces.resize(9, 0.0);
    let s = Supports::none()
        .fix(0, [true, false, true])
        .fix(0, [true, true, false])
        .fix(2, [false, false, true]);
    assert_eq!(s.fixed_count(&model), 4, "a component fixed twice counts once");
    assert_eq!(s.fixed_mask(3), vec![true, true, true, false, false, false, false, false, true]);
    let map = s.dof_map(&model);
    assert_eq!(map.free_dofs(), &[3, 4, 5, 6, 7]);
    assert!(s.validate(&model).is_ok());
    let bad = s.clone().fix(7, [true; 3]);
    assert_eq!(
        bad.validate(&model).unwrap_err().to_string(),
        "support 3: node 7 is out of range (the model has 3 nodes)"
    );
    // an out-of-range support fixes nothing in the mask (validation reports it)
    assert_eq!(bad.fixed_mask(3), s.fixed_mask(3));
}
