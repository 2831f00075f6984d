//! The woven corner: three groups of ribbons plain-woven into three mutually perpendicular
//! square faces (Tu & Filipov, "Fabrication of SMA-integrated 3D woven corners").
//!
//! Geometry (trivial shape, a non-smooth corner of a trirectangular tetrahedron): apex at the
//! origin; faces XY (`z = 0`), YZ (`x = 0`) and ZX (`y = 0`), each `n x n` grid squares of side
//! `a = w + gap` (`n` = ribbons per group, face side `L = n a`). Group A covers XY and YZ
//! (crossing the fold on the y axis), B covers XY and ZX (x axis), C covers YZ and ZX (z axis);
//! every face is crossed by two groups at right angles and every ribbon crosses one fold.
//!
//! Faces are oriented with the outward normal (away from the octant `x, y, z > 0`): XY has
//! `u = +y, v = +x`, YZ `u = +z, v = +y`, ZX `u = +x, v = +z`. This choice is invariant under
//! the corner's three-fold rotation `x -> y -> z -> x` and, with the lattice-parity checkerboard
//! of [`Diagonals::One`], under the mirror `x <-> y`; the fold hinges have the trivial angle
//! `3 pi / 2` (convex seen from outside).
//!
//! The robot stands apex-up on the three far face corners. Front foot: the far corner of face
//! XY, `(L, L, 0)`, the face crossed by groups A and B; the mirror `x <-> y` that maps the
//! corner onto itself fixes it and swaps the back feet, the far corners of ZX `(L, 0, L)` (back
//! left) and YZ `(0, L, L)` (back right). [`Weave::placement`] turns the three-fold axis
//! `(1, 1, 1)` vertical (apex up), the front foot toward `+x` and the mirror plane into the
//! x-z plane, so that mirror-image SMAs are mirror images about the x-z plane.

use super::calibration::{woven_square, Calibration};
use super::error::{at_least_one, non_negative, side, WeaveError};
use super::face::{Axis, Diagonals, Face, FaceEdge, FaceSpec, SideHinges};
use super::grid::GridBuilder;
use super::ribbon::RibbonSpec;
use super::shared::{lump_ribbon_ends, spread_mass};
use super::summary::CalibrationSummary;
use super::woven::Weave;
use serde::{Deserialize, Serialize};

pub use super::shared::PAPER_CORNER_MASS;

/// Parameters of a woven corner; `Default` is the paper's corner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CornerSpec {
    /// Ribbons per group `n` (paper: 5, i.e. 15 ribbons and 5 x 5 squares per face).
    pub ribbons_per_group: usize,
    /// The ribbon (paper: 135 x 13 x 0.2159 mm Mylar).
    pub ribbon: RibbonSpec,
    /// Refinement level `m`: each grid square split `m x m` (default 1).
    pub refinement: usize,
    /// Diagonal pattern (default [`Diagonals::One`]: the cheapest triangulated mesh; it keeps
    /// the corner's three-fold and mirror symmetry, and the shear and twisting calibration is
    /// the same for both patterns, so the choice is a speed/accuracy knob).
    pub diagonals: Diagonals,
    /// Wing nodes of the side hinges (default [`SideHinges::Paired`]: exact bending).
    pub side_hinges: SideHinges,
    /// Stiffness calibration.
    pub calibration: Calibration,
    /// Mass of the SMAs, copper wires, epoxy and loading tray, kg, lumped equally on the
    /// `tray` nodes. Default: 10 g (the paper's robot) minus the default ribbons' 7.90 g.
    pub extra_mass: f64,
    /// Size of the tray region around the apex, in grid squares along each fold (default 1).
    pub tray_squares: usize,
}

impl Default for CornerSpec {
    fn default() -> Self {
        let ribbon = RibbonSpec::default();
        let extra_mass = PAPER_CORNER_MASS - 15.0 * ribbon.mass();
        Self {
            ribbons_per_group: 5,
            ribbon,
            refinement: 1,
            diagonals: Diagonals::One,
            side_hinges: SideHinges::Paired,
            calibration: Calibration::default(),
            extra_mass,
            tray_squares: 1,
        }
    }
}

impl CornerSpec {
    /// Checks every parameter; errors name the parameter and the reason.
    pub fn validate(&self) -> Result<(), WeaveError> {
        side("ribbons_per_group", self.ribbons_per_group)?;
        at_least_one("refinement", self.refinement)?;
        let n = self.ribbons_per_group as f64;
        super::error::check_size(3.0 * n * n, self.refinement)?;
        self.ribbon.validate()?;
        self.calibration.validate()?;
        non_negative("extra_mass", self.extra_mass)?;
        if self.tray_squares > self.ribbons_per_group {
            return Err(WeaveError::InvalidCount {
                name: "tray_squares",
                value: self.tray_squares,
                reason: "must not exceed ribbons_per_group",
            });
        }
        let needed = 2.0 * self.face_side();
        if self.ribbon.length < needed {
            return Err(WeaveError::RibbonTooShort { length: self.ribbon.length, needed });
        }
        Ok(())
    }

    /// Face side `L = n a`, m.
    pub fn face_side(&self) -> f64 {
        self.ribbons_per_group as f64 * self.ribbon.square_side()
    }

    /// Mass of the `3 n` ribbons, kg.
    pub fn ribbon_mass(&self) -> f64 {
        3.0 * self.ribbons_per_group as f64 * self.ribbon.mass()
    }
}

/// The three faces: name, `u`, `v` (origin at the apex).
const FACES: [(&str, Axis, Axis); 3] = [
    ("xy", Axis::PlusY, Axis::PlusX),
    ("yz", Axis::PlusZ, Axis::PlusY),
    ("zx", Axis::PlusX, Axis::PlusZ),
];

/// Builds the woven corner in its trivial shape.
///
/// Node sets: `apex`; `foot_front`, `foot_back_left`, `foot_back_right` (far corners of XY,
/// ZX, YZ) and `feet`; `tray` (nodes within `tray_squares` grid squares of the apex along both
/// face directions); `holes` (candidate SMA attachment points: every grid-corner node not on the
/// outer boundary, fold and apex nodes included); `fold_x`, `fold_y`, `fold_z`, `fold_edges`;
/// `boundary` (outer edges); `face_xy`, `face_yz`, `face_zx`.
///
/// Masses: the ribbons by area share, plus the part of each ribbon beyond its two faces
/// (`length - 2 L`, half at each end) on the boundary nodes where it ends (trapezoid weights
/// across the ribbon), plus `extra_mass` on the tray nodes. The ribbon mass is exact.
pub fn build_corner(spec: &CornerSpec) -> Result<Weave, WeaveError> {
    spec.validate()?;
    let (n, m) = (spec.ribbons_per_group, spec.refinement);
    let ribbon = &spec.ribbon;
    let square = woven_square(ribbon, &spec.calibration, m);
    let mut builder = GridBuilder::new(ribbon.square_side(), m, spec.diagonals)?
        .with_side_hinges(spec.side_hinges);
    for (name, u, v) in FACES {
        builder.add_face(&FaceSpec {
            name: name.to_string(),
            origin: [0, 0, 0],
            u,
            v,
            squares: [n, n],
            stiffness: square,
        })?;
    }
    let faces = builder.faces().to_vec();
    // Ribbon ends: ribbons along u end on the UMax edge, ribbons along v on VMax.
    let end_mass = 0.5
        * ribbon.density
        * ribbon.thickness
        * ribbon.width
        * (ribbon.length - 2.0 * spec.face_side());
    for face in &faces {
        for edge in [FaceEdge::UMax, FaceEdge::VMax] {
            lump_ribbon_ends(&mut builder, &face.edge_nodes(edge), m, end_mass);
        }
    }
    let limit = spec.tray_squares * m;
    let mut tray = Vec::new();
    for face in &faces {
        for q in 0..=limit {
            for p in 0..=limit {
                tray.extend(face.node(p, q));
                if p < limit && q < limit {
                    tray.extend(face.centre(p, q));
                }
            }
        }
    }
    tray.sort_unstable();
    tray.dedup();
    spread_mass(&mut builder, &tray, spec.extra_mass);
    let grid = builder.finish()?;
    let summary = CalibrationSummary::new(
        ribbon,
        &spec.calibration,
        m,
        spec.diagonals,
        spec.side_hinges,
        &square,
    );
    let mut weave = Weave::from_grid(grid, summary);
    let [xy, yz, zx] = [&faces[0], &faces[1], &faces[2]];
    let far = |f: &Face| f.grid_node(n, n).into_iter().collect::<Vec<_>>();
    weave.insert_set("apex", xy.node(0, 0).into_iter().collect());
    weave.insert_set("foot_front", far(xy));
    weave.insert_set("foot_back_left", far(zx));
    weave.insert_set("foot_back_right", far(yz));
    weave.insert_set("feet", [far(xy), far(zx), far(yz)].concat());
    weave.insert_set("tray", tray);
    let mut holes = Vec::new();
    for face in &faces {
        for j in 0..n {
            for i in 0..n {
                holes.extend(face.grid_node(i, j));
            }
        }
    }
    weave.insert_set("holes", holes);
    let fold_x = xy.edge_nodes(FaceEdge::UMin);
    let fold_y = xy.edge_nodes(FaceEdge::VMin);
    let fold_z = yz.edge_nodes(FaceEdge::VMin);
    weave.insert_set("fold_edges", [fold_x.clone(), fold_y.clone(), fold_z.clone()].concat());
    weave.insert_set("fold_x", fold_x);
    weave.insert_set("fold_y", fold_y);
    weave.insert_set("fold_z", fold_z);
    let boundary = faces
        .iter()
        .flat_map(|f| [f.edge_nodes(FaceEdge::UMax), f.edge_nodes(FaceEdge::VMax)].concat())
        .collect();
    weave.insert_set("boundary", boundary);
    for face in &faces {
        weave.insert_set(&format!("face_{}", face.name), face.nodes());
    }
    Ok(weave)
}
