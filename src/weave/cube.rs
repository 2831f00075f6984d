//! The woven cube: three orthogonal ribbon groups, each wrapping the cube as belts, so that
//! all eight corners are woven corners (Tu & Filipov, "Corner-Based Modular Design": the
//! body-driven robot, whose body shrinks and expands).
//!
//! Geometry (trivial shape): the cube `[0, L]^3`, `L = n a` (`n` grid squares per face side,
//! default 4, i.e. 52 mm with the paper's 13 mm ribbon). Six faces, named by the side of the
//! robot they form when it stands on `bottom` and walks toward `+x`: `bottom` (`z = 0`), `top`
//! (`z = L`), `back` (`x = 0`), `front` (`x = L`), `right` (`y = 0`), `left` (`y = L`), each
//! oriented by its outward normal.
//!
//! Ribbons: group X forms `n` belts around the x axis (each over `right`, `bottom`, `left`,
//! `top`), group Y `n` belts around y (`back`, `bottom`, `front`, `top`), group Z `n` belts
//! around z (`back`, `right`, `front`, `left`); every face is crossed by two groups at right
//! angles and every cube edge is a fold crossed by one group, as in the corner. A belt is
//! `4 L` long; it is made of two ribbons, each covering two faces' worth (`2 L`, as a corner
//! ribbon does), spliced with an overlap of `length - 2 L` at two opposite mid-face lines:
//! group X at `z = L/2` on `right` and `left`, group Y at `x = L/2` on `bottom` and `top`,
//! group Z at `y = L/2` on `back` and `front`. Each face carries exactly one splice line and the
//! rule is invariant under the cyclic permutation of the axes and under the mirrors `x -> L - x`,
//! `y -> L - y`, `z -> L - z` (24 of the cube's 48 symmetries, the mirror of the gait among them).
//! The overlap mass is lumped on the splice lines; the ribbon mass is exact.
//!
//! Why `n` even: the checkerboard of [`Diagonals::One`] follows the parity of lattice
//! coordinates; a mirror `y -> L - y` maps it onto itself only when `n` is even (for odd `n` it
//! swaps the two diagonal directions). With `n` even the mesh has all 48 symmetries of the
//! cube, so mirror-image SMAs act symmetrically and the cube can stand on any face.
//!
//! Feet: the robot stands on `bottom`, on its four corners, the lower ends of the four vertical
//! woven corners' folds (`foot_front_left` at `(L, L, 0)`, `foot_front_right` `(L, 0, 0)`,
//! `foot_back_left` `(0, L, 0)`, `foot_back_right` `(0, 0, 0)`). Its rest shape is a rounded
//! "pillow": the belts bulge the faces outward, so the unloaded bottom face bulges 3.5 mm
//! (default cube) below the plane of its corners, and a flat ground would touch a patch around
//! its centre; contact is not modelled (as for the corner under heavy load). `feet_inset = k`
//! moves the feet to the grid corners `k` squares in from the corners (`k = 1`: 0.5 mm bulge),
//! which makes the step two orders of magnitude smaller still (the feet are then joined by the
//! stiff bottom face only). Tray: the interior of `top`. Holes: every grid corner of the four
//! side faces. Apex: the centre of `top`.

use super::error::{at_least_one, non_negative, side, WeaveError};
use super::face::{Axis, FaceSpec};
use super::shared::{
    actuation_kit_mass, even, grid_corner_nodes, interior_nodes, lump_ribbon_ends, spread_mass,
    WeaveSpec,
};
use super::woven::Weave;
use serde::{Deserialize, Serialize};

/// Parameters of a woven cube.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CubeSpec {
    /// Grid squares per face side `n` (even; default 4, i.e. 4 belts per group).
    pub squares: usize,
    /// Inset of the four feet from the corners of the bottom face, grid squares (default 0:
    /// the cube's bottom corners; less than `squares / 2`).
    pub feet_inset: usize,
    /// Ribbon, refinement, diagonals, calibration.
    pub weave: WeaveSpec,
    /// Mass of SMAs, wires, epoxy and tray, kg, on the `tray` nodes (default: the corner's
    /// actuation kit, 2.10 g).
    pub extra_mass: f64,
}

impl Default for CubeSpec {
    fn default() -> Self {
        Self {
            squares: 4,
            feet_inset: 0,
            weave: WeaveSpec::default(),
            extra_mass: actuation_kit_mass(),
        }
    }
}

/// The six faces: name, origin (in units of `n`), `u`, `v`, and the lattice axis (0, 1, 2)
/// whose mid-plane holds the face's splice line.
const FACES: [(&str, [i64; 3], Axis, Axis, usize); 6] = [
    ("bottom", [0, 0, 0], Axis::PlusY, Axis::PlusX, 0),
    ("top", [0, 0, 1], Axis::PlusX, Axis::PlusY, 0),
    ("back", [0, 0, 0], Axis::PlusZ, Axis::PlusY, 1),
    ("front", [1, 0, 0], Axis::PlusY, Axis::PlusZ, 1),
    ("right", [0, 0, 0], Axis::PlusX, Axis::PlusZ, 2),
    ("left", [0, 1, 0], Axis::PlusZ, Axis::PlusX, 2),
];

fn axis_index(a: Axis) -> usize {
    a.lattice().iter().position(|&c| c != 0).unwrap_or(0)
}

impl CubeSpec {
    /// Checks every parameter; errors name the parameter and the reason.
    pub fn validate(&self) -> Result<(), WeaveError> {
        side("squares", self.squares)?;
        at_least_one("weave.refinement", self.weave.refinement)?;
        let s = self.squares as f64;
        super::error::check_size(6.0 * s * s, self.weave.refinement)?;
        even("squares", self.squares, "must be even (mirror symmetry of the diagonal pattern)")?;
        self.weave.validate()?;
        non_negative("extra_mass", self.extra_mass)?;
        if self.feet_inset.saturating_mul(2) >= self.squares {
            return Err(WeaveError::InvalidCount {
                name: "feet_inset",
                value: self.feet_inset,
                reason: "must be less than squares / 2",
            });
        }
        let needed = 2.0 * self.face_side();
        if self.weave.ribbon.length < needed {
            return Err(WeaveError::RibbonTooShort { length: self.weave.ribbon.length, needed });
        }
        Ok(())
    }

    /// Face side `L = n a`, m.
    pub fn face_side(&self) -> f64 {
        self.squares as f64 * self.weave.ribbon.square_side()
    }

    /// Number of ribbons: 3 groups x `n` belts x 2 ribbons.
    pub fn ribbon_count(&self) -> usize {
        6 * self.squares
    }

    /// Mass of the ribbons, kg.
    pub fn ribbon_mass(&self) -> f64 {
        self.ribbon_count() as f64 * self.weave.ribbon.mass()
    }
}

/// Builds the woven cube in its trivial shape.
///
/// Node sets: `apex` (centre of `top`); `foot_front_left`, `foot_front_right`,
/// `foot_back_left`, `foot_back_right` and `feet`; `tray` (interior of `top`); `holes` (grid
/// corners of `front`, `back`, `left`, `right`); `face_<name>` for the six faces; `splices`.
///
/// Masses: the ribbons by area share, the splice overlaps (`length - 2 L` per ribbon position
/// and splice line) on the splice lines, `extra_mass` on the tray.
pub fn build_cube(spec: &CubeSpec) -> Result<Weave, WeaveError> {
    spec.validate()?;
    let (n, m) = (spec.squares, spec.weave.refinement);
    let big_n = (n * m) as i64;
    let square = spec.weave.square();
    let mut builder = spec.weave.builder()?;
    for (name, origin, u, v, _) in FACES {
        builder.add_face(&FaceSpec {
            name: name.to_string(),
            origin: origin.map(|o| o * n as i64),
            u,
            v,
            squares: [n, n],
            stiffness: square,
        })?;
    }
    let faces = builder.faces().to_vec();
    // Splice lines: the sub-grid line of each face at the mid-plane of its splice axis.
    let ribbon = &spec.weave.ribbon;
    let overlap =
        ribbon.density * ribbon.thickness * ribbon.width * (ribbon.length - 2.0 * spec.face_side());
    let mut splices = Vec::new();
    for (face, (_, _, u, v, axis)) in faces.iter().zip(FACES) {
        let mid = (big_n / 2) as usize;
        let line: Vec<usize> = if axis_index(u) == axis {
            (0..=big_n as usize).filter_map(|q| face.node(mid, q)).collect()
        } else {
            debug_assert_eq!(axis_index(v), axis);
            (0..=big_n as usize).filter_map(|p| face.node(p, mid)).collect()
        };
        // two ribbon ends overlap on each splice line: (length - 2 L) / 2 each
        lump_ribbon_ends(&mut builder, &line, m, overlap);
        splices.extend(line);
    }
    let face = |name: &str| faces.iter().find(|f| f.name == name).expect("cube face");
    let (top, bottom) = (face("top"), face("bottom"));
    let tray = interior_nodes(top);
    spread_mass(&mut builder, &tray, spec.extra_mass);
    let mut weave = spec.weave.finish(builder)?;
    // bottom has u = +y, v = +x: grid node (i, j) is at y = i a, x = j a
    let (k, far) = (spec.feet_inset, n - spec.feet_inset);
    let foot = |y: usize, x: usize| bottom.grid_node(y, x).into_iter().collect::<Vec<_>>();
    let feet = [
        ("foot_front_left", foot(far, far)),
        ("foot_front_right", foot(k, far)),
        ("foot_back_left", foot(far, k)),
        ("foot_back_right", foot(k, k)),
    ];
    weave.insert_set("feet", feet.iter().flat_map(|(_, f)| f.clone()).collect());
    for (name, nodes) in feet {
        weave.insert_set(name, nodes);
    }
    weave.insert_set("apex", top.grid_node(n / 2, n / 2).into_iter().collect());
    weave.insert_set("tray", tray);
    let holes = ["front", "back", "left", "right"]
        .iter()
        .flat_map(|f| grid_corner_nodes(face(f)))
        .collect();
    weave.insert_set("holes", holes);
    weave.insert_set("splices", splices);
    Ok(weave)
}
