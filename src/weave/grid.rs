//! Assembly of woven faces ([`FaceSpec`]) into one bar & hinge mesh.
//!
//! A face is a rectangular woven patch of `a x b` grid squares (side `square_side`, the ribbon
//! width plus the gap), placed in 3D by an origin and two perpendicular in-plane unit vectors
//! `u`, `v`. Each grid square is split into `m x m` sub-squares (refinement level `m`, sub-square
//! side `s = square_side / m`). Bars lie on the sub-square sides ([`BarKind::Ribbon`]) and on
//! their diagonals ([`BarKind::Shear`]); every bar shared by two triangles carries hinges,
//! [`HingeKind::Bending`] on sides (a pair per bar by default, see [`SideHinges`]) and
//! [`HingeKind::Twisting`] on diagonals, including the bars on fold edges where faces meet.
//!
//! Exact merging by construction: faces live on a cubic lattice. Origins are integer lattice
//! points in grid-square units and `u`, `v` are lattice directions ([`Axis`](super::Axis)); a node's key is
//! its integer lattice coordinate in half sub-square units (half units for the centre nodes of
//! [`Diagonals::Two`]). Faces that share an edge therefore share the very same nodes, bars and
//! hinges, without any tolerance search. Cubes and corner-based robots have axis-aligned faces;
//! an overall rigid motion (e.g. [`Placement`](super::Placement)) handles any other orientation.
//!
//! Stiffness is lumped per sub-square ([`SquareStiffness`](super::SquareStiffness)): each sub-square gives half of the
//! axial stiffness of the ribbon material running along `u` to each of its two `u`-sides (so an
//! interior grid line carries half of each adjacent ribbon strip and a boundary line half of
//! one), half of the bending stiffness of that material to the hinges on each of its two
//! `v`-sides (which that material crosses), and likewise for `v`. A fold hinge thus gets one half
//! from each face. Shear bars and twisting hinges belong to one sub-square. Masses are lumped by
//! area: each triangle gives a third of its mass to each vertex.
//!
//! Orientation: triangles are stored counter-clockwise about the face normal `n = u x v`; a
//! hinge `[i, j, k, l]` has `(i, j, k)` counter-clockwise, with `i` and `l` in the two different
//! triangles (or sub-squares) next to the axis, so folding both wings toward `+n` gives an
//! angle below pi and a flat patch gives exactly pi. Faces joined along an edge must have
//! normals on the same side of the surface ([`WeaveError::InconsistentOrientation`] otherwise).

use super::error::{at_least_one, WeaveError};
use super::face::{Diagonals, Face, FaceSpec, SideHinges, MAX_SUB_SQUARES_PER_FACE};
use crate::model::{Bar, BarKind, Hinge, HingeKind, Model};
use nalgebra::Vector3;
use std::collections::HashMap;
use std::f64::consts::PI;

/// The assembled mesh: a [`Model`] (hinge rest angles pi, bars stress-free), its faces and
/// its triangles.
#[derive(Debug, Clone)]
pub struct Grid {
    /// Nodes, bars, hinges and lumped masses.
    pub model: Model,
    /// The faces in the order added.
    pub faces: Vec<Face>,
    /// Triangles, counter-clockwise about their face normal.
    pub triangles: Vec<[usize; 3]>,
    /// Face index of every triangle.
    pub triangle_faces: Vec<usize>,
    /// The part of each node's lumped mass that is not the ribbons' (the actuation kit), kg.
    pub fixed_masses: Vec<f64>,
}

#[derive(Debug, Clone)]
struct BarAcc {
    nodes: [usize; 2],
    kind: BarKind,
    stiffness: f64,
    hinge_stiffness: f64,
    /// Adjacent triangles and whether each traverses the bar from `nodes[0]` to `nodes[1]`.
    triangles: Vec<(usize, bool)>,
    /// For side bars: per adjacent sub-square, the corners across it from `nodes[0]` and
    /// `nodes[1]`, and whether it traverses the bar from `nodes[0]` to `nodes[1]`.
    squares: Vec<([usize; 2], bool)>,
}

/// Builds a mesh face by face; shared lattice nodes are merged by construction.
#[derive(Debug, Clone)]
pub struct GridBuilder {
    square_side: f64,
    refinement: usize,
    diagonals: Diagonals,
    side_hinges: SideHinges,
    nodes: Vec<Vector3<f64>>,
    node_keys: HashMap<[i64; 3], usize>,
    masses: Vec<f64>,
    fixed_masses: Vec<f64>,
    bars: Vec<BarAcc>,
    bar_index: HashMap<[usize; 2], usize>,
    triangles: Vec<[usize; 3]>,
    triangle_faces: Vec<usize>,
    sub_squares: HashMap<[i64; 3], usize>,
    faces: Vec<Face>,
}

fn add(a: [i64; 3], b: [i64; 3]) -> [i64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: [i64; 3], s: i64) -> [i64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

impl GridBuilder {
    /// A builder for grid squares of side `square_side` (m), refinement `m` and a diagonal
    /// pattern.
    pub fn new(
        square_side: f64,
        refinement: usize,
        diagonals: Diagonals,
    ) -> Result<Self, WeaveError> {
        super::error::positive("grid.square_side", square_side)?;
        at_least_one("refinement", refinement)?;
        Ok(Self {
            square_side,
            refinement,
            diagonals,
            side_hinges: SideHinges::default(),
            nodes: Vec::new(),
            node_keys: HashMap::new(),
            masses: Vec::new(),
            fixed_masses: Vec::new(),
            bars: Vec::new(),
            bar_index: HashMap::new(),
            triangles: Vec::new(),
            triangle_faces: Vec::new(),
            sub_squares: HashMap::new(),
            faces: Vec::new(),
        })
    }

    /// Chooses the wing nodes of side hinges (default [`SideHinges::Paired`]).
    pub fn with_side_hinges(mut self, side_hinges: SideHinges) -> Self {
        self.side_hinges = side_hinges;
        self
    }

    /// Sub-square side `s = square_side / m`, m.
    pub fn sub_square_side(&self) -> f64 {
        self.square_side / self.refinement as f64
    }

    /// The faces added so far.
    pub fn faces(&self) -> &[Face] {
        &self.faces
    }

    /// Adds a lumped mass (kg) of ribbon at a node (it scales with the ribbon thickness).
    pub fn add_mass(&mut self, node: usize, mass: f64) {
        if let Some(m) = self.masses.get_mut(node) {
            *m += mass;
        }
    }

    /// Adds a lumped mass (kg) that is not ribbon (the actuation kit) at a node.
    pub fn add_fixed_mass(&mut self, node: usize, mass: f64) {
        if let (Some(m), Some(f)) = (self.masses.get_mut(node), self.fixed_masses.get_mut(node)) {
            *m += mass;
            *f += mass;
        }
    }

    fn node_at(&mut self, key: [i64; 3]) -> usize {
        if let Some(&i) = self.node_keys.get(&key) {
            return i;
        }
        let h = 0.5 * self.sub_square_side();
        let i = self.nodes.len();
        self.nodes.push(Vector3::new(key[0] as f64 * h, key[1] as f64 * h, key[2] as f64 * h));
        self.masses.push(0.0);
        self.fixed_masses.push(0.0);
        self.node_keys.insert(key, i);
        i
    }

    fn bar(&mut self, a: usize, b: usize, kind: BarKind, k: f64, hinge_k: f64) {
        let nodes = [a.min(b), a.max(b)];
        let idx = *self.bar_index.entry(nodes).or_insert_with(|| {
            self.bars.push(BarAcc {
                nodes,
                kind,
                stiffness: 0.0,
                hinge_stiffness: 0.0,
                triangles: Vec::new(),
                squares: Vec::new(),
            });
            self.bars.len() - 1
        });
        let bar = &mut self.bars[idx];
        bar.stiffness += k;
        bar.hinge_stiffness += hinge_k;
    }

    /// Records that a sub-square traverses side `x -> y` (counter-clockwise) with `x'`, `y'`
    /// the corners across the sub-square from `x` and `y`.
    fn side(&mut self, x: usize, y: usize, across: [usize; 2]) {
        let (key, nb) = if x < y { ([x, y], across) } else { ([y, x], [across[1], across[0]]) };
        if let Some(&bi) = self.bar_index.get(&key) {
            self.bars[bi].squares.push((nb, x < y));
        }
    }

    fn triangle(&mut self, t: [usize; 3], face: usize, areal_mass: f64) {
        let id = self.triangles.len();
        self.triangles.push(t);
        self.triangle_faces.push(face);
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            let key = [a.min(b), a.max(b)];
            if let Some(&bi) = self.bar_index.get(&key) {
                self.bars[bi].triangles.push((id, a < b));
            }
        }
        let [p0, p1, p2] = t.map(|i| self.nodes[i]);
        let share = areal_mass * 0.5 * (p1 - p0).cross(&(p2 - p0)).norm() / 3.0;
        for i in t {
            self.masses[i] += share;
        }
    }

    /// Adds a face; returns its index. Nodes on lattice points already used are shared.
    pub fn add_face(&mut self, spec: &FaceSpec) -> Result<usize, WeaveError> {
        let (u, v) = (spec.u.lattice(), spec.v.lattice());
        if u.iter().zip(&v).map(|(a, b)| a * b).sum::<i64>() != 0 {
            return Err(WeaveError::ParallelAxes { face: spec.name.clone(), u: spec.u, v: spec.v });
        }
        at_least_one("face squares along u", spec.squares[0])?;
        at_least_one("face squares along v", spec.squares[1])?;
        let m = self.refinement;
        let (nu, nv) = (spec.squares[0].saturating_mul(m), spec.squares[1].saturating_mul(m));
        if nu.saturating_mul(nv) > MAX_SUB_SQUARES_PER_FACE {
            return Err(WeaveError::InvalidCount {
                name: "refinement",
                value: m,
                reason: "makes a face of more than 4,000,000 sub-squares",
            });
        }
        let face_id = self.faces.len();
        let base = scale(spec.origin, 2 * m as i64);
        let key =
            |p: usize, q: usize| add(base, add(scale(u, 2 * p as i64), scale(v, 2 * q as i64)));
        let mut corners = Vec::with_capacity((nu + 1) * (nv + 1));
        for q in 0..=nv {
            for p in 0..=nu {
                corners.push(self.node_at(key(p, q)));
            }
        }
        let uv = add(u, v);
        let mut centres = Vec::new();
        for q in 0..nv {
            for p in 0..nu {
                let c = add(key(p, q), uv);
                if let Some(&other) = self.sub_squares.get(&c) {
                    let h = 0.5 * self.sub_square_side();
                    return Err(WeaveError::OverlappingFaces {
                        face: spec.name.clone(),
                        other: self.faces[other].name.clone(),
                        centre: c.map(|k| k as f64 * h),
                    });
                }
                self.sub_squares.insert(c, face_id);
                if self.diagonals == Diagonals::Two {
                    centres.push(self.node_at(c));
                }
            }
        }
        let k = spec.stiffness;
        let at = |p: usize, q: usize| corners[q * (nu + 1) + p];
        // Lowest lattice corner of a sub-square: c00 or c11 when u and v point the same way.
        let main_through_lowest = spec.u.positive() == spec.v.positive();
        for q in 0..nv {
            for p in 0..nu {
                let (c00, c10, c11, c01) = (at(p, q), at(p + 1, q), at(p + 1, q + 1), at(p, q + 1));
                for (a, b) in [(c00, c10), (c01, c11)] {
                    self.bar(a, b, BarKind::Ribbon, 0.5 * k.axial_u, 0.5 * k.bending_v);
                }
                for (a, b) in [(c00, c01), (c10, c11)] {
                    self.bar(a, b, BarKind::Ribbon, 0.5 * k.axial_v, 0.5 * k.bending_u);
                }
                self.side(c00, c10, [c01, c11]);
                self.side(c10, c11, [c00, c01]);
                self.side(c11, c01, [c10, c00]);
                self.side(c01, c00, [c11, c10]);
                match self.diagonals {
                    Diagonals::One => {
                        let k00 = add(base, add(scale(u, 2 * p as i64), scale(v, 2 * q as i64)));
                        let low = add(k00, add(u.map(|x| x.min(0) * 2), v.map(|x| x.min(0) * 2)));
                        let even = (low.iter().sum::<i64>() / 2).rem_euclid(2) == 0;
                        if even == main_through_lowest {
                            self.bar(c00, c11, BarKind::Shear, k.shear, k.twisting);
                            self.triangle([c00, c10, c11], face_id, k.areal_mass);
                            self.triangle([c00, c11, c01], face_id, k.areal_mass);
                        } else {
                            self.bar(c10, c01, BarKind::Shear, k.shear, k.twisting);
                            self.triangle([c00, c10, c01], face_id, k.areal_mass);
                            self.triangle([c10, c11, c01], face_id, k.areal_mass);
                        }
                    }
                    Diagonals::Two => {
                        let ce = centres[q * nu + p];
                        for c in [c00, c10, c11, c01] {
                            self.bar(c, ce, BarKind::Shear, k.shear, k.twisting);
                        }
                        for (a, b) in [(c00, c10), (c10, c11), (c11, c01), (c01, c00)] {
                            self.triangle([a, b, ce], face_id, k.areal_mass);
                        }
                    }
                }
            }
        }
        let (uu, vv) = (spec.u.unit(), spec.v.unit());
        self.faces.push(Face {
            name: spec.name.clone(),
            origin: spec.origin.map(|o| o as f64 * self.square_side).into(),
            u: uu,
            v: vv,
            normal: uu.cross(&vv),
            squares: spec.squares,
            refinement: m,
            square_side: self.square_side,
            corners,
            centres,
        });
        Ok(face_id)
    }

    /// Finishes the mesh: bars stress-free at their reference lengths, hinges (rest angle pi,
    /// as the paper assigns) on every bar shared by two triangles: one on each diagonal, one
    /// or a pair on each side ([`SideHinges`]).
    pub fn finish(self) -> Result<Grid, WeaveError> {
        let mut model = Model::with_nodes(self.nodes);
        model.masses = self.masses;
        let third = |t: [usize; 3], a: usize, b: usize| {
            t.into_iter().find(|&n| n != a && n != b).unwrap_or(a)
        };
        for acc in &self.bars {
            let [a, b] = acc.nodes;
            let rest_length = (model.nodes[b] - model.nodes[a]).norm();
            model.bars.push(Bar {
                nodes: acc.nodes,
                stiffness: acc.stiffness,
                rest_length,
                kind: acc.kind,
            });
            match acc.triangles.as_slice() {
                [] | [_] => {}
                &[(t1, f1), (t2, f2)] => {
                    if f1 == f2 {
                        return Err(WeaveError::InconsistentOrientation {
                            first: self.faces[self.triangle_faces[t1]].name.clone(),
                            second: self.faces[self.triangle_faces[t2]].name.clone(),
                            a,
                            b,
                        });
                    }
                    let (fwd, bwd) = if f1 { (t1, t2) } else { (t2, t1) };
                    let paired = self.side_hinges == SideHinges::Paired;
                    match (acc.kind, acc.squares.as_slice()) {
                        (BarKind::Ribbon, &[(n1, s1), (n2, s2)]) if paired && s1 != s2 => {
                            let (fw, bw) = if s1 { (n1, n2) } else { (n2, n1) };
                            for end in 0..2 {
                                model.hinges.push(Hinge {
                                    nodes: [fw[end], a, b, bw[end]],
                                    stiffness: 0.5 * acc.hinge_stiffness,
                                    rest_angle: PI,
                                    kind: HingeKind::Bending,
                                    law: crate::model::HingeLaw::Linear,
                                });
                            }
                        }
                        _ => {
                            let i = third(self.triangles[fwd], a, b);
                            let l = third(self.triangles[bwd], a, b);
                            let kind = match acc.kind {
                                BarKind::Shear => HingeKind::Twisting,
                                _ => HingeKind::Bending,
                            };
                            model.hinges.push(Hinge {
                                nodes: [i, a, b, l],
                                stiffness: acc.hinge_stiffness,
                                rest_angle: PI,
                                kind,
                                law: crate::model::HingeLaw::Linear,
                            });
                        }
                    }
                }
                many => {
                    return Err(WeaveError::NonManifoldEdge { a, b, count: many.len() });
                }
            }
        }
        Ok(Grid {
            model,
            fixed_masses: self.fixed_masses,
            faces: self.faces,
            triangles: self.triangles,
            triangle_faces: self.triangle_faces,
        })
    }
}
