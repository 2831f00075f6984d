//! A face: a rectangular woven patch on the lattice, what each of its sub-squares
//! contributes, and (once assembled) the map from its sub-grid to model nodes.
//!
//! A face of `a x b` grid squares (side `square_side`, the ribbon width plus the gap) is placed
//! in 3D by an origin and two perpendicular in-plane unit vectors `u`, `v` (normal `u x v`).
//! Origins are integer lattice points in grid-square units and `u`, `v` lattice directions
//! ([`Axis`]), which is what lets [`GridBuilder`](super::GridBuilder) merge the nodes of
//! neighbouring faces exactly. Each grid square is split into `m x m` sub-squares; sub-grid
//! corner `(p, q)` lies at `origin + p s u + q s v`, `s = square_side / m`.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Largest number of sub-squares one face may have (guards against absurd refinement input).
pub const MAX_SUB_SQUARES_PER_FACE: usize = 4_000_000;

/// A lattice direction: the in-plane axes of a face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// `+x`.
    PlusX,
    /// `-x`.
    MinusX,
    /// `+y`.
    PlusY,
    /// `-y`.
    MinusY,
    /// `+z`.
    PlusZ,
    /// `-z`.
    MinusZ,
}

impl Axis {
    /// Integer lattice vector.
    pub fn lattice(self) -> [i64; 3] {
        match self {
            Axis::PlusX => [1, 0, 0],
            Axis::MinusX => [-1, 0, 0],
            Axis::PlusY => [0, 1, 0],
            Axis::MinusY => [0, -1, 0],
            Axis::PlusZ => [0, 0, 1],
            Axis::MinusZ => [0, 0, -1],
        }
    }

    /// Unit vector.
    pub fn unit(self) -> Vector3<f64> {
        let [x, y, z] = self.lattice();
        Vector3::new(x as f64, y as f64, z as f64)
    }

    pub(super) fn positive(self) -> bool {
        self.lattice().iter().sum::<i64>() > 0
    }
}

/// Diagonal pattern of the (sub-)squares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Diagonals {
    /// One diagonal per sub-square; its direction alternates in a checkerboard (by the parity
    /// of the sub-square's lowest lattice corner) so that on average the pattern is symmetric.
    /// The diagonal of an even sub-square runs through its lowest lattice corner.
    #[default]
    One,
    /// Both diagonals with a centre node (four half-diagonals and four triangles per
    /// sub-square), like the N5B8 panel of Filipov et al. (2017).
    Two,
}

/// How the bending hinges on sub-square sides pick their wing nodes.
///
/// With wings on the triangles next to the axis (`TriangleWings`, the classic bar & hinge
/// choice), a side hinge sees only one corner (pattern One) or the centre node (Two) of each
/// neighbouring sub-square, and the sub-squares can relax by folding on their diagonals: a
/// uniform bending of a strip then costs `2 k_s k_d / (k_s + 2 k_d)` instead of `k_s` per hinge
/// line (`k_s` side, `k_d` diagonal hinge), 41% too soft for a Mylar ribbon at every refinement,
/// and the bending scale cannot be raised above `2 k_d`. `Paired` (default) puts two hinges of
/// half the stiffness on each interior side bar, one per axis end node, with wings at the
/// neighbouring corners of the two adjacent sub-squares (across the sub-square from that end
/// node): each measures the second difference of the heights along one sub-grid line, so
/// side hinges measure the curvature exactly, are blind to in-square diagonal folds, and
/// bending and twisting decouple (the calibration tests show `E I / L` and `G J / L` exactly).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SideHinges {
    /// Two half-stiffness hinges per interior side bar, wings at the adjacent sub-squares'
    /// far corners.
    #[default]
    Paired,
    /// One hinge per interior side bar, wings at the third vertices of the two adjacent
    /// triangles (softer in bending, see above).
    TriangleWings,
}

/// Stiffness and mass that one sub-square contributes (see the module notes for the lumping).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SquareStiffness {
    /// `E A / s` of the ribbon material running along `u` in one sub-square, N/m; half goes to
    /// each of the two `u`-side bars.
    pub axial_u: f64,
    /// `E A / s` of the material running along `v`, N/m; half to each `v`-side bar.
    pub axial_v: f64,
    /// Full hinge stiffness of the material running along `u` across one hinge line, N m/rad;
    /// half goes to the hinge on each of the two `v`-sides (which that material crosses).
    pub bending_u: f64,
    /// Same for the material running along `v`; half to each `u`-side hinge.
    pub bending_v: f64,
    /// Axial stiffness of each shear bar (diagonal or half-diagonal), N/m.
    pub shear: f64,
    /// Stiffness of each twisting hinge (on a diagonal or half-diagonal), N m/rad.
    pub twisting: f64,
    /// Mass per unit area of the patch, kg/m^2.
    pub areal_mass: f64,
}

/// A face to add: placement on the lattice, size and stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceSpec {
    /// Name (used in node sets and error messages).
    pub name: String,
    /// Lattice point of the face origin, in grid squares.
    pub origin: [i64; 3],
    /// First in-plane axis.
    pub u: Axis,
    /// Second in-plane axis (perpendicular to `u`); the normal is `u x v`.
    pub v: Axis,
    /// Number of grid squares along `u` and `v`.
    pub squares: [usize; 2],
    /// Per-sub-square stiffness and mass.
    pub stiffness: SquareStiffness,
}

/// One of the four edges of a face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaceEdge {
    /// The edge at `u` coordinate 0 (runs along `v`).
    UMin,
    /// The edge at the largest `u` coordinate.
    UMax,
    /// The edge at `v` coordinate 0 (runs along `u`).
    VMin,
    /// The edge at the largest `v` coordinate.
    VMax,
}

/// A placed face and the indices of its nodes in the assembled model.
#[derive(Debug, Clone, PartialEq)]
pub struct Face {
    /// Name.
    pub name: String,
    /// Origin, m.
    pub origin: Vector3<f64>,
    /// In-plane unit vector `u`.
    pub u: Vector3<f64>,
    /// In-plane unit vector `v`.
    pub v: Vector3<f64>,
    /// Unit normal `u x v`.
    pub normal: Vector3<f64>,
    /// Grid squares along `u` and `v`.
    pub squares: [usize; 2],
    /// Refinement level `m`.
    pub refinement: usize,
    /// Grid square side, m.
    pub square_side: f64,
    pub(super) corners: Vec<usize>,
    pub(super) centres: Vec<usize>,
}

impl Face {
    /// Sub-squares along `u` and `v` (`squares * m`).
    pub fn sub_squares(&self) -> [usize; 2] {
        [self.squares[0] * self.refinement, self.squares[1] * self.refinement]
    }

    /// Node at sub-grid corner `(p, q)`, `0 <= p <= a m`, `0 <= q <= b m`.
    pub fn node(&self, p: usize, q: usize) -> Option<usize> {
        let [nu, nv] = self.sub_squares();
        (p <= nu && q <= nv).then(|| self.corners[q * (nu + 1) + p])
    }

    /// Node at grid-square corner `(i, j)` (sub-grid corner `(i m, j m)`).
    pub fn grid_node(&self, i: usize, j: usize) -> Option<usize> {
        self.node(i.checked_mul(self.refinement)?, j.checked_mul(self.refinement)?)
    }

    /// Centre node of sub-square `(p, q)` ([`Diagonals::Two`] only).
    pub fn centre(&self, p: usize, q: usize) -> Option<usize> {
        let [nu, nv] = self.sub_squares();
        (p < nu && q < nv && !self.centres.is_empty()).then(|| self.centres[q * nu + p])
    }

    /// All nodes of the face: sub-grid corners (row by row along `u`), then centres.
    pub fn nodes(&self) -> Vec<usize> {
        self.corners.iter().chain(&self.centres).copied().collect()
    }

    /// The sub-grid corner nodes on one edge, in increasing coordinate order.
    pub fn edge_nodes(&self, edge: FaceEdge) -> Vec<usize> {
        let [nu, nv] = self.sub_squares();
        match edge {
            FaceEdge::UMin => (0..=nv).filter_map(|q| self.node(0, q)).collect(),
            FaceEdge::UMax => (0..=nv).filter_map(|q| self.node(nu, q)).collect(),
            FaceEdge::VMin => (0..=nu).filter_map(|p| self.node(p, 0)).collect(),
            FaceEdge::VMax => (0..=nu).filter_map(|p| self.node(p, nv)).collect(),
        }
    }

    /// The sub-square that contains the point at face coordinates `(u, v)` (in grid squares,
    /// `0 <= u <= a`, `0 <= v <= b`): its corner nodes `[c00, c10, c01, c11]` and the local
    /// coordinates `(s, t)` in `[0, 1]` with `u m = p + s`, `v m = q + t` (`m` the refinement,
    /// `(p, q)` the sub-square's lowest corner). On a sub-grid line the sub-square above it is
    /// taken (below it at the face's far edge), so integer coordinates give local `0` (or
    /// `1` at the far edge) and weight 1 on the grid-corner node. `None` outside the face or
    /// for a non-finite coordinate.
    pub fn locate(&self, u: f64, v: f64) -> Option<([usize; 4], [f64; 2])> {
        let [nu, nv] = self.sub_squares();
        let m = self.refinement as f64;
        let cell = |c: f64, n: usize| -> Option<(usize, f64)> {
            if !(c.is_finite() && (0.0..=n as f64).contains(&(c * m))) {
                return None;
            }
            let p = ((c * m).floor() as usize).min(n - 1);
            Some((p, c * m - p as f64))
        };
        let ((p, s), (q, t)) = (cell(u, nu)?, cell(v, nv)?);
        let corners = [
            self.node(p, q)?,
            self.node(p + 1, q)?,
            self.node(p, q + 1)?,
            self.node(p + 1, q + 1)?,
        ];
        Some((corners, [s, t]))
    }

    /// The point at surface coordinates `(a, b)` (metres along `u` and `v` from the origin) in
    /// the reference configuration.
    pub fn point(&self, a: f64, b: f64) -> Vector3<f64> {
        self.origin + a * self.u + b * self.v
    }
}
