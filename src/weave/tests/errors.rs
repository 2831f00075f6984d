//! Bad input is refused with exact messages.

use crate::weave::{
    build_corner, build_strip, Axis, Calibration, CornerSpec, Diagonals, FaceSpec, GridBuilder,
    RibbonSpec, SquareStiffness, StripSpec, WeaveError,
};

fn corner_error(spec: CornerSpec) -> String {
    build_corner(&spec).expect_err("must be refused").to_string()
}

#[test]
fn bad_corner_specs_name_the_parameter() {
    let d = CornerSpec::default;
    let ribbon = RibbonSpec::default;
    assert_eq!(
        corner_error(CornerSpec { ribbons_per_group: 0, ..d() }),
        "ribbons_per_group = 0 is invalid: must be between 1 and 40 grid squares (size limits: docs/problem-format.md)"
    );
    assert_eq!(
        corner_error(CornerSpec { ribbon: RibbonSpec { width: -0.013, ..ribbon() }, ..d() }),
        "ribbon.width = -0.013 is invalid: must be positive"
    );
    assert_eq!(
        corner_error(CornerSpec {
            calibration: Calibration { weave_shear_factor: 0.001, ..Default::default() },
            ..d()
        }),
        "calibration.weave_shear_factor = 0.001 is below the floor 0.01: with almost no shear \
         stiffness the grid squares shear into rhombi and the corner flattens"
    );
    assert_eq!(
        corner_error(CornerSpec {
            ribbon: RibbonSpec { youngs_modulus: f64::NAN, ..ribbon() },
            ..d()
        }),
        "ribbon.youngs_modulus = NaN is invalid: must be a finite number"
    );
    assert_eq!(
        corner_error(CornerSpec { refinement: 0, ..d() }),
        "refinement = 0 is invalid: must be at least 1"
    );
    assert_eq!(
        corner_error(CornerSpec { ribbon: RibbonSpec { poisson_ratio: 0.5, ..ribbon() }, ..d() }),
        "ribbon.poisson_ratio = 0.5 is invalid: must lie in (-1, 0.5) for an isotropic material"
    );
    assert_eq!(
        corner_error(CornerSpec { ribbon: RibbonSpec { gap: -1e-3, ..ribbon() }, ..d() }),
        "ribbon.gap = -0.001 is invalid: must not be negative"
    );
    assert_eq!(
        corner_error(CornerSpec { ribbon: RibbonSpec { length: 0.1, ..ribbon() }, ..d() }),
        "ribbon.length = 0.1 m is too short: each ribbon covers two faces, 0.13 m in all"
    );
    assert_eq!(
        corner_error(CornerSpec {
            calibration: Calibration { weave_shear_factor: 1.5, ..Default::default() },
            ..d()
        }),
        "calibration.weave_shear_factor = 1.5 is invalid: must not exceed 1 (the isotropic-plate \
         upper bound)"
    );
    assert_eq!(
        corner_error(CornerSpec {
            calibration: Calibration { weave_shear_factor: f64::NAN, ..Default::default() },
            ..d()
        }),
        "calibration.weave_shear_factor = NaN is invalid: must be a finite number"
    );
    assert_eq!(
        corner_error(CornerSpec {
            calibration: Calibration {
                bending_scale: crate::weave::BendingScale::Fixed(0.0),
                ..Default::default()
            },
            ..d()
        }),
        "calibration.bending_scale.fixed = 0 is invalid: must be positive"
    );
    assert_eq!(
        corner_error(CornerSpec { tray_squares: 6, ..d() }),
        "tray_squares = 6 is invalid: must not exceed ribbons_per_group"
    );
    assert_eq!(
        corner_error(CornerSpec { extra_mass: -1.0, ..d() }),
        "extra_mass = -1 is invalid: must not be negative"
    );
    assert_eq!(
        corner_error(CornerSpec { refinement: 100_000, ..d() }),
        "refinement 100000 of 75 grid squares gives about 7.50e11 nodes (2.25e12 DOF, about \
         1.3e7 GB of memory and 2.6e8 h per run): above the limit of 20000 nodes; lower the \
         refinement or the dimensions"
    );
    let e = build_strip(&StripSpec { squares: 0, ..Default::default() }).unwrap_err();
    assert_eq!(e.to_string(), "squares = 0 is invalid: must be at least 1");
}

#[test]
fn specs_parse_from_toml_and_refuse_unknown_fields() {
    let spec: CornerSpec = toml::from_str(
        "ribbons_per_group = 4\n\
         diagonals = \"two\"\n\
         [ribbon]\nwidth = 0.01\n\
         [calibration]\nweave_shear_factor = 0.3\nbending_scale = { fixed = 2.0 }\n",
    )
    .unwrap();
    assert_eq!(spec.ribbons_per_group, 4);
    assert_eq!(spec.diagonals, Diagonals::Two);
    assert_eq!(spec.ribbon.width, 0.01);
    assert_eq!(spec.ribbon.thickness, RibbonSpec::default().thickness);
    assert_eq!(spec.calibration.bending_scale, crate::weave::BendingScale::Fixed(2.0));
    let e = toml::from_str::<CornerSpec>("[ribbon]\nwidht = 0.01\n").unwrap_err();
    // toml's own message (the Display adds the offending line)
    assert_eq!(
        e.message(),
        "unknown field `widht`, expected one of `width`, `thickness`, `length`, `youngs_modulus`, \
         `poisson_ratio`, `density`, `gap`"
    );
    let e = toml::from_str::<CornerSpec>("[calibration]\nshear = 0.1\n").unwrap_err();
    assert_eq!(
        e.message(),
        "unknown field `shear`, expected one of `weave_shear_factor`, `shear_basis`, \
         `bending_scale`, `bending_modulus`, `twisting_scale`"
    );
    assert_eq!(toml::from_str::<CornerSpec>("").unwrap(), CornerSpec::default());
}

fn face(name: &str, origin: [i64; 3], u: Axis, v: Axis) -> FaceSpec {
    let stiffness =
        SquareStiffness { axial_u: 1.0, axial_v: 1.0, shear: 1.0, ..Default::default() };
    FaceSpec { name: name.into(), origin, u, v, squares: [2, 2], stiffness }
}

#[test]
fn bad_face_assemblies_are_refused() {
    let mut b = GridBuilder::new(0.01, 1, Diagonals::One).unwrap();
    let e = b.add_face(&face("f", [0, 0, 0], Axis::PlusX, Axis::MinusX)).unwrap_err();
    assert_eq!(e.to_string(), "face f: axes u = PlusX and v = MinusX must be perpendicular");
    b.add_face(&face("a", [0, 0, 0], Axis::PlusX, Axis::PlusY)).unwrap();
    let e = b.add_face(&face("b", [1, 1, 0], Axis::PlusY, Axis::PlusX)).unwrap_err();
    assert_eq!(
        e.to_string(),
        "face b overlaps face a at the sub-square centred at [0.015, 0.015, 0.0] m"
    );
    // A neighbour on the edge x = 2 a with its normal on the other side.
    b.add_face(&face("c", [2, 0, 0], Axis::PlusY, Axis::PlusZ)).unwrap();
    let e = b.clone().finish().unwrap_err();
    assert!(matches!(e, WeaveError::InconsistentOrientation { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "faces a and c meet at the edge between nodes 2 and 5 with opposite orientations: choose \
         u and v so that u x v points to the same side of the surface"
    );
    // Three faces on one edge.
    let mut b = GridBuilder::new(0.01, 1, Diagonals::One).unwrap();
    b.add_face(&face("a", [0, 0, 0], Axis::PlusX, Axis::PlusY)).unwrap();
    b.add_face(&face("b", [0, 0, 0], Axis::PlusZ, Axis::PlusX)).unwrap();
    b.add_face(&face("c", [0, 0, 0], Axis::MinusZ, Axis::PlusX)).unwrap();
    let e = b.finish().unwrap_err();
    assert!(matches!(e, WeaveError::NonManifoldEdge { count: 3, .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "the edge between nodes 0 and 1 is shared by 3 triangles (at most 2)"
    );
}

#[test]
fn unknown_sets_list_the_available_ones() {
    let w = build_strip(&StripSpec::default()).unwrap();
    assert_eq!(
        w.set("apex").unwrap_err().to_string(),
        "unknown node set \"apex\" (available: end, start)"
    );
    assert_eq!(
        w.placement(&w.model.reference_positions()).unwrap_err().to_string(),
        "unknown node set \"foot_front\" (available: end, start)"
    );
    assert_eq!(
        w.placement(&[0.0; 3]).unwrap_err().to_string(),
        "configuration has length 3, expected 66 (3 per node)"
    );
}
