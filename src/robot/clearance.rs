//! States a prototype could take: the checks the bar & hinge model does not make, on one
//! configuration (issue 31, item 5). The model has no ribbon self-contact, so a converged
//! state can be one the woven Mylar cannot reach. [`Clearance::inspect`] reports, by name:
//!
//! 1. **Faces that pass through each other.** The surface is the weave's triangles
//!    ([`Weave::triangles`]: each sub-square split by its diagonal(s)). Two triangles that
//!    share no node and intersect (closed triangles, Möller 1997, [`geometry`]) are a
//!    crossing; triangles that share a node are neighbours and never counted (they touch by
//!    construction; how neighbours fold is the hinge test's). Candidate pairs come from
//!    axis-aligned boxes on a uniform grid ([`broad`]). The **minimum clearance** is the
//!    smallest distance between two non-adjacent triangles (exact: the least of the six
//!    vertex-triangle and nine edge-edge distances), searched up to the reach `r`
//!    ([`Clearance::reach`]; default the sub-square side `s`, the distance of the nearest
//!    non-adjacent triangles of a flat patch): when no pair is nearer than `r` the clearance
//!    reported is `r` and [`Inspection::closest`] is `None`. It is zero when faces cross.
//!    The boxes are grown by `r / 2` for the search; the exact distance is computed only for
//!    pairs whose lower bounds (box gap, gap of the projections on the line of centroids)
//!    are below the least distance found so far, starting from the pairs of smallest box
//!    gap. A triangle of zero area (a crushed sub-square) is reported and left out of both
//!    tests.
//! 2. **Hinges folded onto themselves.** A hinge's angle `theta` (in `[0, 2 pi)`, flat = pi,
//!    [`crate::model::Hinge::angle`]) measures the dihedral between its wings `(i, j, k)` and
//!    `(j, k, l)`; the fold left between the wings is `phi = min(theta, 2 pi - theta)`, zero
//!    when one wing lies on the other (a half turn from flat, either way). A hinge with
//!    `phi < tol` ([`Clearance::fold_tolerance`], default [`DEFAULT_FOLD_TOLERANCE`] =
//!    5 degrees) is folded onto itself: the wings share nodes, so the crossing test cannot
//!    see them. Why 5 degrees: wing tips at a distance `w` from the axis are `w phi` apart,
//!    at 5 degrees 1.1 mm for `w` = 13 mm (`m` = 1) and 0.28 mm for `w` = 3.25 mm (`m` = 4),
//!    a few ribbon thicknesses (0.216 mm) or about one; a hinge lumps the bending of a
//!    sub-square, so a tighter fold stands for a crease the ribbon does not take. The
//!    tolerance is a setting, not a contact law. A hinge whose angle is undefined (axis of
//!    zero length, wing on the axis line) is reported as collapsed.
//! 3. **SMAs below their solid length.** A coil spring cannot be shorter than its solid
//!    length `n d` (active coils times wire diameter, [`crate::model::CoilSpring`]); an
//!    actuator with current length `L = |x_b - x_a|` ([`crate::model::ActiveBar::length`])
//!    below `n d` is reported.
//!
//! Lengths in metres, angles in radians.

pub mod broad;
pub mod geometry;

use self::broad::{overlapping_pairs, Aabb};
use self::geometry::{
    is_degenerate, longest_edge, separation_bound, triangle_distance, triangles_intersect,
    Triangle, TOLERANCE,
};
use crate::check::short;
use crate::model::element::ElementError;
use crate::model::{node_position, Model};
use crate::weave::Weave;
use serde::Serialize;
use std::f64::consts::PI;
use thiserror::Error;

/// The pairs of smallest box gap whose distance is computed first (to start the pruning of
/// the others with a small least distance).
const SEED_PAIRS: usize = 32;

/// Default fold tolerance: a hinge folded to within 5 degrees of closed, rad.
pub const DEFAULT_FOLD_TOLERANCE: f64 = 5.0 * PI / 180.0;

/// Why a configuration could not be inspected.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ClearanceError {
    /// `x` does not have three entries per node.
    #[error("the configuration has {found} entries; the model needs {expected} (3 per node)")]
    WrongLength {
        /// Entries given.
        found: usize,
        /// Entries needed.
        expected: usize,
    },
    /// A coordinate that is not a finite number.
    #[error("node {node} has a coordinate that is not a finite number")]
    NonFinite {
        /// The node.
        node: usize,
    },
    /// An element (or surface triangle) names a node the model does not have.
    #[error("{what} {index} names node {node}, but the model has {count} nodes")]
    NodeOutOfRange {
        /// "triangle", "hinge" or "SMA".
        what: &'static str,
        /// Its index.
        index: usize,
        /// The node.
        node: usize,
        /// Nodes in the model.
        count: usize,
    },
    /// A setting out of its range.
    #[error("{0}")]
    OutOfRange(String),
}

/// Two non-adjacent triangles of the surface that intersect.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Crossing {
    /// Triangle indices (into [`Weave::triangles`]), the smaller first.
    pub triangles: [usize; 2],
    /// Their nodes.
    pub nodes: [[usize; 3]; 2],
    /// Their faces' names.
    pub faces: [String; 2],
}

/// A hinge folded onto itself.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FoldedHinge {
    /// Index in [`Model::hinges`].
    pub index: usize,
    /// Nodes `[i, j, k, l]` (axis `j`-`k`).
    pub nodes: [usize; 4],
    /// Angle `theta`, rad (flat = pi).
    pub angle: f64,
    /// Fold left between the wings `min(theta, 2 pi - theta)`, rad.
    pub fold: f64,
}

/// A hinge whose angle is undefined.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CollapsedHinge {
    /// Index in [`Model::hinges`].
    pub index: usize,
    /// Nodes `[i, j, k, l]`.
    pub nodes: [usize; 4],
    /// What collapsed.
    pub what: String,
}

/// An SMA shorter than its solid length.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShortSma {
    /// Index in [`Model::actuators`].
    pub index: usize,
    /// The node of largest weight of each end.
    pub nodes: [usize; 2],
    /// Current length, m.
    pub length: f64,
    /// Solid length `n d`, m.
    pub solid_length: f64,
}

/// A triangle of zero area.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlatTriangle {
    /// Index (into [`Weave::triangles`]).
    pub index: usize,
    /// Its nodes.
    pub nodes: [usize; 3],
    /// Its face's name.
    pub face: String,
}

/// What [`Clearance::inspect`] found in one configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// Non-adjacent triangles that intersect, sorted by triangle index.
    pub intersections: Vec<Crossing>,
    /// Smallest distance between non-adjacent triangles, m: zero when some intersect,
    /// [`Inspection::reach`] when none is nearer than that.
    pub min_clearance: f64,
    /// The two triangles at the minimum clearance (`None` beyond the reach).
    pub closest: Option<[usize; 2]>,
    /// How far the clearance was searched, m.
    pub reach: f64,
    /// Triangles of zero area (left out of the surface tests).
    pub flat_triangles: Vec<FlatTriangle>,
    /// Hinges folded onto themselves.
    pub folded_hinges: Vec<FoldedHinge>,
    /// The fold tolerance they were tested with, rad.
    pub fold_tolerance: f64,
    /// Hinges whose angle is undefined.
    pub collapsed_hinges: Vec<CollapsedHinge>,
    /// SMAs below their solid length.
    pub short_smas: Vec<ShortSma>,
}

impl Inspection {
    /// Whether the state is one the prototype could take (nothing reported).
    pub fn is_clear(&self) -> bool {
        self.intersections.is_empty()
            && self.flat_triangles.is_empty()
            && self.folded_hinges.is_empty()
            && self.collapsed_hinges.is_empty()
            && self.short_smas.is_empty()
    }

    /// One short named reason per violation.
    pub fn violations(&self) -> Vec<String> {
        let mut out = Vec::new();
        for c in &self.intersections {
            out.push(format!(
                "faces pass through each other: triangles {} (face {}, nodes {:?}) and {} (face \
                 {}, nodes {:?})",
                c.triangles[0], c.faces[0], c.nodes[0], c.triangles[1], c.faces[1], c.nodes[1]
            ));
        }
        for t in &self.flat_triangles {
            out.push(format!(
                "triangle {} (face {}, nodes {:?}) is crushed to zero area",
                t.index, t.face, t.nodes
            ));
        }
        for h in &self.folded_hinges {
            out.push(format!(
                "hinge {} (nodes {:?}) folds onto itself: theta = {} rad leaves {} degrees \
                 between its wings (tolerance {} degrees)",
                h.index,
                h.nodes,
                short(h.angle),
                short(h.fold.to_degrees()),
                short(self.fold_tolerance.to_degrees())
            ));
        }
        for h in &self.collapsed_hinges {
            out.push(format!("hinge {} (nodes {:?}) is collapsed: {}", h.index, h.nodes, h.what));
        }
        for s in &self.short_smas {
            out.push(format!(
                "SMA {} (nodes {:?}) is shorter than its solid length: {} m < n d = {} m",
                s.index,
                s.nodes,
                short(s.length),
                short(s.solid_length)
            ));
        }
        out
    }
}

/// The surface of a weave, built once, and the tolerances of the checks.
#[derive(Debug, Clone, PartialEq)]
pub struct Clearance {
    triangles: Vec<[usize; 3]>,
    triangle_faces: Vec<usize>,
    face_names: Vec<String>,
    reach: f64,
    fold_tolerance: f64,
}

/// How the candidate pairs of triangles are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pairs {
    /// Boxes grown by half the reach, on the uniform grid.
    Grid,
    /// Every pair (the reference the grid is tested against).
    #[cfg_attr(not(test), allow(dead_code))]
    All,
}

impl Clearance {
    /// The surface of `weave` ([`Weave::triangles`] and their faces), reach the sub-square
    /// side `s = square_side / m` (the distance of the nearest non-adjacent triangles of a
    /// flat patch), fold tolerance [`DEFAULT_FOLD_TOLERANCE`].
    pub fn new(weave: &Weave) -> Self {
        let names = weave.faces.iter().map(|f| f.name.clone()).collect();
        let mut c = Self::from_triangles(&weave.triangles, names, &weave.triangle_faces);
        c.reach = weave
            .faces
            .iter()
            .map(|f| f.square_side / f.refinement as f64)
            .filter(|s| s.is_finite())
            .fold(0.0, f64::max);
        c
    }

    /// A surface from its triangles, the face names and each triangle's face (a triangle
    /// with a face index out of range is named by its index); reach 0 until
    /// [`Clearance::with_reach`].
    pub fn from_triangles(triangles: &[[usize; 3]], faces: Vec<String>, of: &[usize]) -> Self {
        Self {
            triangles: triangles.to_vec(),
            triangle_faces: (0..triangles.len())
                .map(|t| of.get(t).copied().unwrap_or(usize::MAX))
                .collect(),
            face_names: faces,
            reach: 0.0,
            fold_tolerance: DEFAULT_FOLD_TOLERANCE,
        }
    }

    /// The same checks with another clearance reach `r >= 0`, m.
    pub fn with_reach(mut self, reach: f64) -> Result<Self, ClearanceError> {
        if !(reach.is_finite() && reach >= 0.0) {
            return Err(ClearanceError::OutOfRange(format!(
                "clearance reach = {} must be a finite length of at least 0 m",
                short(reach)
            )));
        }
        self.reach = reach;
        Ok(self)
    }

    /// The same checks with another fold tolerance, `0 <= tol <= pi` rad.
    pub fn with_fold_tolerance(mut self, tol: f64) -> Result<Self, ClearanceError> {
        if !(0.0..=PI).contains(&tol) {
            return Err(ClearanceError::OutOfRange(format!(
                "fold tolerance = {} rad must lie in [0, pi]",
                short(tol)
            )));
        }
        self.fold_tolerance = tol;
        Ok(self)
    }

    /// How far the clearance is searched, m.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// The fold tolerance, rad.
    pub fn fold_tolerance(&self) -> f64 {
        self.fold_tolerance
    }

    /// The surface triangles.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }

    /// Inspects configuration `x` (flattened positions, 3 per node of `model`): the surface
    /// of this weave, `model`'s hinges and `model`'s actuators.
    pub fn inspect(&self, model: &Model, x: &[f64]) -> Result<Inspection, ClearanceError> {
        self.inspect_with(model, x, Pairs::Grid)
    }

    #[cfg(test)]
    fn inspect_all_pairs(&self, model: &Model, x: &[f64]) -> Result<Inspection, ClearanceError> {
        self.inspect_with(model, x, Pairs::All)
    }

    fn inspect_with(
        &self,
        model: &Model,
        x: &[f64],
        pairs: Pairs,
    ) -> Result<Inspection, ClearanceError> {
        self.validate(model, x)?;
        let (intersections, min_clearance, closest, flat_triangles) = self.surface(x, pairs);
        let (folded_hinges, collapsed_hinges) = self.hinges(model, x);
        Ok(Inspection {
            intersections,
            min_clearance,
            closest,
            reach: self.reach,
            flat_triangles,
            folded_hinges,
            fold_tolerance: self.fold_tolerance,
            collapsed_hinges,
            short_smas: short_smas(model, x),
        })
    }

    fn validate(&self, model: &Model, x: &[f64]) -> Result<(), ClearanceError> {
        let count = model.node_count();
        if x.len() != model.dof_count() {
            return Err(ClearanceError::WrongLength {
                found: x.len(),
                expected: model.dof_count(),
            });
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(ClearanceError::NonFinite { node: i / 3 });
        }
        let check = |what, index, nodes: &[usize]| match nodes.iter().find(|&&n| n >= count) {
            Some(&node) => Err(ClearanceError::NodeOutOfRange { what, index, node, count }),
            None => Ok(()),
        };
        for (i, t) in self.triangles.iter().enumerate() {
            check("triangle", i, t)?;
        }
        for (i, h) in model.hinges.iter().enumerate() {
            check("hinge", i, &h.nodes)?;
        }
        for (i, a) in model.actuators.iter().enumerate() {
            check("SMA", i, &a.nodes())?;
        }
        Ok(())
    }

    fn face_name(&self, t: usize) -> String {
        match self.triangle_faces.get(t).and_then(|&f| self.face_names.get(f)) {
            Some(name) => name.clone(),
            None => format!("#{}", self.triangle_faces.get(t).copied().unwrap_or(usize::MAX)),
        }
    }

    /// Crossings, minimum clearance, its pair and the flat triangles.
    fn surface(
        &self,
        x: &[f64],
        pairs: Pairs,
    ) -> (Vec<Crossing>, f64, Option<[usize; 2]>, Vec<FlatTriangle>) {
        let mut flat = Vec::new();
        let mut live: Vec<usize> = Vec::with_capacity(self.triangles.len());
        let mut shapes: Vec<Triangle> = Vec::with_capacity(self.triangles.len());
        for (i, t) in self.triangles.iter().enumerate() {
            let shape = t.map(|n| node_position(x, n));
            if is_degenerate(&shape) {
                flat.push(FlatTriangle { index: i, nodes: *t, face: self.face_name(i) });
            } else {
                live.push(i);
                shapes.push(shape);
            }
        }
        let boxes: Vec<Aabb> = shapes.iter().map(|s| Aabb::of(s)).collect();
        let edges: Vec<f64> = shapes.iter().map(longest_edge).collect();
        let candidates = match pairs {
            Pairs::Grid => {
                let grown: Vec<Aabb> = boxes.iter().map(|b| b.grown(0.5 * self.reach)).collect();
                overlapping_pairs(&grown)
            }
            Pairs::All => {
                let n = live.len() as u32;
                (0..n).flat_map(|a| (a + 1..n).map(move |b| (a, b))).collect()
            }
        };
        // first pass: the crossings, and the box gap (a lower bound of the distance) of the
        // other pairs within the reach
        let mut crossings = Vec::new();
        let mut near: Vec<(f64, u32, u32)> = Vec::new();
        for (a, b) in candidates {
            let (i, j) = (a as usize, b as usize);
            let (ta, tb) = (&self.triangles[live[i]], &self.triangles[live[j]]);
            if ta.iter().any(|n| tb.contains(n)) {
                continue;
            }
            let gap = boxes[i].distance(&boxes[j]);
            let tol = 4.0 * TOLERANCE * edges[i].max(edges[j]);
            if gap <= tol
                && separation_bound(&shapes[i], &shapes[j]) <= tol
                && triangles_intersect(&shapes[i], &shapes[j])
            {
                let (i, j) = (live[i], live[j]);
                crossings.push(Crossing {
                    triangles: [i, j],
                    nodes: [*ta, *tb],
                    faces: [self.face_name(i), self.face_name(j)],
                });
            } else if gap < self.reach && crossings.is_empty() {
                near.push((gap, a, b));
            }
        }
        // second pass: exact distances, first of the pairs of smallest gap (a good first
        // `best`), then of every pair whose lower bounds are below `best`
        let (mut best, mut closest) = (self.reach, None);
        if crossings.is_empty() {
            let first = near.len().min(SEED_PAIRS);
            if first > 0 && first < near.len() {
                near.select_nth_unstable_by(first - 1, |p, q| p.0.total_cmp(&q.0));
            }
            for &(gap, a, b) in &near {
                let (i, j) = (a as usize, b as usize);
                if gap < best && separation_bound(&shapes[i], &shapes[j]) < best {
                    let d = triangle_distance(&shapes[i], &shapes[j]);
                    if d < best {
                        best = d;
                        closest = Some([live[i], live[j]]);
                    }
                }
            }
        }
        crossings.sort_by_key(|c| c.triangles);
        if let Some(c) = crossings.first() {
            (best, closest) = (0.0, Some(c.triangles));
        }
        (crossings, best, closest, flat)
    }

    /// Folded and collapsed hinges of `model` in `x` (indices checked).
    fn hinges(&self, model: &Model, x: &[f64]) -> (Vec<FoldedHinge>, Vec<CollapsedHinge>) {
        let (mut folded, mut collapsed) = (Vec::new(), Vec::new());
        for (index, h) in model.hinges.iter().enumerate() {
            match h.angle(x) {
                Ok(angle) => {
                    let fold = angle.min(2.0 * PI - angle);
                    if !(fold >= self.fold_tolerance) {
                        folded.push(FoldedHinge { index, nodes: h.nodes, angle, fold });
                    }
                }
                Err(e) => {
                    let what = match e {
                        ElementError::CollapsedHinge { what, .. } => what.to_string(),
                        other => other.to_string(),
                    };
                    collapsed.push(CollapsedHinge { index, nodes: h.nodes, what });
                }
            }
        }
        (folded, collapsed)
    }
}

/// Actuators of `model` shorter than their solid length `n d` in `x` (indices checked).
fn short_smas(model: &Model, x: &[f64]) -> Vec<ShortSma> {
    let mut out = Vec::new();
    for (index, a) in model.actuators.iter().enumerate() {
        let length = a.length(x);
        let solid_length = a.spring.active_coils * a.spring.wire_diameter;
        if !(length >= solid_length) {
            out.push(ShortSma { index, nodes: a.main_nodes(), length, solid_length });
        }
    }
    out
}

#[cfg(test)]
mod tests;
