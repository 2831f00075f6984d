//! What every robot assembled from woven faces shares: the weave parameters ([`WeaveSpec`]:
//! ribbon, refinement, diagonal pattern, side hinges, calibration) and the small pieces that
//! turn a face list into a [`Weave`] (mass of ribbon ends, tray and hole sets, face sets).
//!
//! A generator of a modular robot (the woven cube, the legged robots) embeds one
//! [`WeaveSpec`] (`[robot.<kind>.weave]` in a problem file), so every robot of the family is
//! woven from the same ribbon with the same stiffness calibration, and a change of ribbon,
//! refinement or calibration is made in one place. The corner predates this struct and keeps
//! its own (identical) fields, so that its problem files do not change.

use super::calibration::{woven_square, Calibration};
use super::error::{at_least_one, WeaveError};
use super::face::{Diagonals, Face, SideHinges, SquareStiffness};
use super::grid::{Grid, GridBuilder};
use super::ribbon::RibbonSpec;
use super::summary::CalibrationSummary;
use super::woven::Weave;
use serde::{Deserialize, Serialize};

/// Total mass of the paper's woven corner robot, kg ("The woven corner (10 g)"); the
/// modular robots carry the corner's actuation kit, derived from it.
pub const PAPER_CORNER_MASS: f64 = 10.0e-3;

/// Weave parameters shared by the modular robots; `Default` is the paper's ribbon and the
/// corner's defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WeaveSpec {
    /// The ribbon (paper: 135 x 13 x 0.2159 mm Mylar).
    pub ribbon: RibbonSpec,
    /// Refinement level `m`: each grid square split `m x m` (default 1).
    pub refinement: usize,
    /// Diagonal pattern (default [`Diagonals::One`]).
    pub diagonals: Diagonals,
    /// Wing nodes of the side hinges (default [`SideHinges::Paired`]: exact bending).
    pub side_hinges: SideHinges,
    /// Stiffness calibration.
    pub calibration: Calibration,
}

impl Default for WeaveSpec {
    fn default() -> Self {
        Self {
            ribbon: RibbonSpec::default(),
            refinement: 1,
            diagonals: Diagonals::One,
            side_hinges: SideHinges::Paired,
            calibration: Calibration::default(),
        }
    }
}

impl WeaveSpec {
    /// Checks the ribbon, the refinement and the calibration (with the shear floor).
    pub fn validate(&self) -> Result<(), WeaveError> {
        at_least_one("weave.refinement", self.refinement)?;
        self.ribbon.validate()?;
        self.calibration.validate()
    }

    /// Per-sub-square stiffness of a plain-woven face (two ribbon layers).
    pub fn square(&self) -> SquareStiffness {
        woven_square(&self.ribbon, &self.calibration, self.refinement)
    }

    /// An empty mesh builder for this weave.
    pub fn builder(&self) -> Result<GridBuilder, WeaveError> {
        Ok(GridBuilder::new(self.ribbon.square_side(), self.refinement, self.diagonals)?
            .with_side_hinges(self.side_hinges))
    }

    /// Finishes the mesh and wraps it in a [`Weave`] with its calibration summary; adds a
    /// `face_<name>` set for every face.
    pub fn finish(&self, builder: GridBuilder) -> Result<Weave, WeaveError> {
        let grid: Grid = builder.finish()?;
        let summary = CalibrationSummary::new(
            &self.ribbon,
            &self.calibration,
            self.refinement,
            self.diagonals,
            self.side_hinges,
            &self.square(),
        );
        let mut weave = Weave::from_grid(grid, summary);
        let faces: Vec<(String, Vec<usize>)> =
            weave.faces.iter().map(|f| (format!("face_{}", f.name), f.nodes())).collect();
        for (name, nodes) in faces {
            weave.insert_set(&name, nodes);
        }
        Ok(weave)
    }
}

/// Mass of the actuation kit of the paper's corner robot (two SMA coils, copper wires,
/// epoxy, loading tray), kg: the paper's 10 g minus its 15 default ribbons (7.90 g), i.e.
/// 2.10 g. The modular robots carry the same kit by default, on their tray.
pub fn actuation_kit_mass() -> f64 {
    PAPER_CORNER_MASS - 15.0 * RibbonSpec::default().mass()
}

/// Lumps the mass of ribbon ends on a line of sub-grid nodes that crosses `ribbons` parallel
/// ribbons at right angles (`line` has `ribbons * m + 1` nodes in order): each ribbon end of
/// mass `mass_per_end` goes to the `m + 1` nodes across that ribbon with trapezoid weights.
/// Used for the part of a ribbon beyond the faces it covers (the corner's free ends, the
/// cube's splice overlaps).
pub fn lump_ribbon_ends(builder: &mut GridBuilder, line: &[usize], m: usize, mass_per_end: f64) {
    let ribbons = line.len().saturating_sub(1) / m.max(1);
    for r in 0..ribbons {
        for k in 0..=m {
            let w = if k == 0 || k == m { 0.5 } else { 1.0 } / m as f64;
            builder.add_mass(line[r * m + k], w * mass_per_end);
        }
    }
}

/// The nodes of a face off its four edges: sub-grid corners `0 < p < a m`, `0 < q < b m`,
/// and every centre node ([`Diagonals::Two`]). The tray of the modular robots is the interior
/// of their top face: a loading plate on the domed top rests on its crown, not on its rim.
pub fn interior_nodes(face: &Face) -> Vec<usize> {
    let [nu, nv] = face.sub_squares();
    let mut out = Vec::new();
    for q in 1..nv {
        for p in 1..nu {
            out.extend(face.node(p, q));
        }
    }
    for q in 0..nv {
        for p in 0..nu {
            out.extend(face.centre(p, q));
        }
    }
    out
}

/// The grid-corner nodes of a face (candidate SMA holes), edges included.
pub fn grid_corner_nodes(face: &Face) -> Vec<usize> {
    let [a, b] = face.squares;
    (0..=b).flat_map(|j| (0..=a).filter_map(move |i| face.grid_node(i, j))).collect()
}

/// Mass of the lumps `extra` spread equally over `nodes`.
pub fn spread_mass(builder: &mut GridBuilder, nodes: &[usize], extra: f64) {
    if nodes.is_empty() {
        return;
    }
    for &n in nodes {
        builder.add_fixed_mass(n, extra / nodes.len() as f64);
    }
}

/// `Ok` when `value` is even (lattice symmetry and centre nodes need even counts).
pub(crate) fn even(
    name: &'static str,
    value: usize,
    reason: &'static str,
) -> Result<(), WeaveError> {
    if value % 2 == 0 {
        Ok(())
    } else {
        Err(WeaveError::InvalidCount { name, value, reason })
    }
}
