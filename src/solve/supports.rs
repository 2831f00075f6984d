//! Supports: prescribed degrees of freedom.
//!
//! A support fixes some Cartesian components of a node at their current values. The
//! minimal 3-2-1 support removes exactly the six rigid-body motions of a free body
//! without restraining its deformation (a statically determinate support).

use crate::model::{DofMap, Model};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One support: node and the components it fixes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Support {
    /// Node index.
    pub node: usize,
    /// Fixed components `[x, y, z]`.
    pub fixed: [bool; 3],
}

/// A set of supports.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Supports {
    /// The supports; a component fixed twice is fixed once.
    pub list: Vec<Support>,
}

/// A support that cannot be built.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SupportError {
    /// The node does not exist.
    #[error("support {index}: node {node} is out of range (the model has {count} nodes)")]
    NodeOutOfRange {
        /// Position in the support list.
        index: usize,
        /// The node.
        node: usize,
        /// Number of nodes.
        count: usize,
    },
    /// A DOF string with letters other than x, y, z.
    #[error(
        "support dofs '{0}' is invalid: use each of the letters x, y, z at most once, e.g. \"xz\""
    )]
    BadDofs(String),
    /// The three nodes of a 3-2-1 support are not distinct or are collinear.
    #[error(
        "3-2-1 support nodes {0:?} are collinear or repeated: they cannot remove all rigid motions"
    )]
    Collinear([usize; 3]),
}

/// Parses `"xyz"`-style component lists.
pub fn parse_dofs(s: &str) -> Result<[bool; 3], SupportError> {
    let mut f = [false; 3];
    if s.is_empty() {
        return Err(SupportError::BadDofs(s.to_string()));
    }
    for ch in s.chars() {
        let axis = match ch {
            'x' | 'X' => 0,
            'y' | 'Y' => 1,
            'z' | 'Z' => 2,
            _ => return Err(SupportError::BadDofs(s.to_string())),
        };
        if f[axis] {
            return Err(SupportError::BadDofs(s.to_string()));
        }
        f[axis] = true;
    }
    Ok(f)
}

fn dominant_axis(v: &Vector3<f64>) -> usize {
    v.iamax()
}

impl Supports {
    /// No supports.
    pub fn none() -> Self {
        Self::default()
    }

    /// Adds a support.
    pub fn fix(mut self, node: usize, fixed: [bool; 3]) -> Self {
        self.list.push(Support { node, fixed });
        self
    }

    /// Number of fixed components (counting repeats once).
    pub fn fixed_count(&self, model: &Model) -> usize {
        self.fixed_mask(model.node_count()).iter().filter(|&&f| f).count()
    }

    /// The minimal 3-2-1 support at nodes `a`, `b`, `c` of configuration `x`:
    /// `a` fixes x, y, z (translations); `b` fixes the two components other than the one most
    /// aligned with `b - a` (rotations about the two axes normal to `ab`); `c` fixes the
    /// component most aligned with the normal of the plane `abc` (rotation about `ab`).
    pub fn minimal_321(x: &[f64], a: usize, b: usize, c: usize) -> Result<Self, SupportError> {
        let p = |i: usize| Vector3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
        let ab = p(b) - p(a);
        let normal = ab.cross(&(p(c) - p(a)));
        if a == b || b == c || a == c || !(normal.norm() > 1e-12 * ab.norm_squared()) {
            return Err(SupportError::Collinear([a, b, c]));
        }
        let along = dominant_axis(&ab);
        let mut fb = [true; 3];
        fb[along] = false;
        // Rotation about ab moves c along the plane normal: fix that component of c.
        let mut fc = [false; 3];
        fc[dominant_axis(&normal)] = true;
        Ok(Self::none().fix(a, [true; 3]).fix(b, fb).fix(c, fc))
    }

    /// Checks node indices against the model.
    pub fn validate(&self, model: &Model) -> Result<(), SupportError> {
        for (index, s) in self.list.iter().enumerate() {
            if s.node >= model.node_count() {
                return Err(SupportError::NodeOutOfRange {
                    index,
                    node: s.node,
                    count: model.node_count(),
                });
            }
        }
        Ok(())
    }

    /// Per-DOF mask of fixed components.
    pub fn fixed_mask(&self, nodes: usize) -> Vec<bool> {
        let mut mask = vec![false; 3 * nodes];
        for s in &self.list {
            for a in 0..3 {
                if s.fixed[a] && s.node < nodes {
                    mask[3 * s.node + a] = true;
                }
            }
        }
        mask
    }

    /// The free/prescribed DOF map these supports define.
    pub fn dof_map(&self, model: &Model) -> DofMap {
        DofMap::from_fixed(&self.fixed_mask(model.node_count()))
    }
}

#[cfg(test)]
#[path = "supports_tests.rs"]
mod tests;
