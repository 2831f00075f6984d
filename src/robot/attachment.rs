//! SMA ends as points on faces: face coordinates to interpolation weights, their rates, and
//! the mirror image of a point in face coordinates.
//!
//! A point `(u, v)` (grid squares along the face's `u` and `v`) lies in one sub-square of the
//! face (`Face::locate`); its weights are bilinear in the local coordinates
//! `(s, t) = (u m - p, v m - q)`, so `dw/du = m dw/ds` and `dw/dv = m dw/dt`. Integer
//! coordinates are the grid-corner holes (weight 1 on the hole's node). An end bonded
//! through a square pad of side `b > 0` is the pad average of that interpolation, with exact
//! rates ([`super::pad`]); `b = 0` is the point.
//!
//! **Mirror.** Robots are mirror-symmetric about the vertical plane through their heading,
//! `y = 0` after [`super::placement`]. The mirror of a face point is computed on the trivial
//! (lattice) shape, where it is exact: place the trivial shape (`T`), reflect `y -> -y` (`S`),
//! and map back, `P' = T^-1 S T P`; then find the face that contains `P'` and its coordinates.
//! The map is affine, so its Jacobian `d(u', v')/d(u, v)` is constant: it carries the
//! gradient of a mirrored end back to the design coordinates.

use super::{placement, HoleRef, RobotError};
use crate::model::element::{bilinear_weight_derivatives, Attachment, EndWeights};
use crate::model::node_position;
use crate::weave::{Placement, Weave};
use nalgebra::{Matrix3, Vector3};

/// An end resolved on the mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Located {
    /// The interpolated point.
    pub attachment: Attachment,
    /// `dw/du` and `dw/dv` of its weights (slot by slot), per grid square.
    pub weight_rates: [EndWeights; 2],
}

/// Resolves the face point `hole` of `weave` (a point end); `key` names it in errors.
pub fn locate(weave: &Weave, hole: &HoleRef, key: &str) -> Result<Located, RobotError> {
    locate_pad(weave, hole, 0.0, key, "pad")
}

/// Resolves the face point `hole` of `weave` bonded through a square pad of side `pad` (m;
/// `0`: the point itself, bilinear in its sub-square); `key` names the point and `pad_key`
/// the pad in errors. The pad must be finite, `>= 0` and below the face's smaller side.
pub fn locate_pad(
    weave: &Weave,
    hole: &HoleRef,
    pad: f64,
    key: &str,
    pad_key: &str,
) -> Result<Located, RobotError> {
    let face = weave.face(&hole.face).ok_or_else(|| RobotError::Invalid {
        key: format!("{key}.face"),
        reason: format!(
            "unknown face '{}' (faces: {})",
            hole.face,
            weave.faces.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ")
        ),
    })?;
    let [u, v] = hole.at;
    let (corners, [s, t]) = face.locate(u, v).ok_or_else(|| RobotError::Invalid {
        key: format!("{key}.at"),
        reason: format!(
            "[{}, {}] is outside face '{}' (0 to {} along u, 0 to {} along v, in grid squares)",
            crate::check::short(u),
            crate::check::short(v),
            hole.face,
            face.squares[0],
            face.squares[1]
        ),
    })?;
    check_pad(pad, pad_key)?;
    let size = face.squares[0].min(face.squares[1]) as f64 * face.square_side;
    if pad >= size {
        return Err(RobotError::Invalid {
            key: pad_key.to_string(),
            reason: format!(
                "{} m does not fit on face '{}': the pad's side must be below the face's \
                 smaller side, {} m",
                crate::check::short(pad),
                hole.face,
                crate::check::short(size)
            ),
        });
    }
    if pad > 0.0 {
        let (attachment, weight_rates) = super::pad::pad_attachment(face, [u, v], pad, pad_key)?;
        return Ok(Located { attachment, weight_rates });
    }
    let m = face.refinement as f64;
    let [ds, dt] = bilinear_weight_derivatives(s, t);
    let mut weight_rates = [[0.0; crate::model::element::ATTACHMENT_CAPACITY]; 2];
    for k in 0..4 {
        weight_rates[0][k] = m * ds[k];
        weight_rates[1][k] = m * dt[k];
    }
    Ok(Located { attachment: Attachment::bilinear(corners, s, t), weight_rates })
}

/// `Ok` when the pad side `pad` (m) is finite and `>= 0`; else an error on `pad_key`.
pub fn check_pad(pad: f64, pad_key: &str) -> Result<(), RobotError> {
    if pad.is_finite() && pad >= 0.0 {
        return Ok(());
    }
    Err(RobotError::Invalid {
        key: pad_key.to_string(),
        reason: format!(
            "{} is out of range: the side of the square bonded pad of each end must be finite \
             and >= 0 (m; 0 is a point end)",
            crate::check::short(pad)
        ),
    })
}

/// The mirror `y -> -y` of the placed robot, in the frame of the weave's trivial shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Mirror {
    /// `T^-1 S T` as `p -> A p + b`.
    linear: Matrix3<f64>,
    offset: Vector3<f64>,
    /// Every face's frame in the trivial shape.
    frames: Vec<FaceFrame>,
}

/// A face's lattice frame read off its nodes in the trivial shape (so that it holds for a
/// weave whose nodes were moved rigidly): the corner `(0, 0)` and the edge vectors `U`, `V`
/// of the whole face (`a` and `b` grid squares long).
#[derive(Debug, Clone, PartialEq)]
struct FaceFrame {
    origin: Vector3<f64>,
    edges: [Vector3<f64>; 2],
    squares: [usize; 2],
}

impl FaceFrame {
    /// Face coordinates (grid squares) of the point `p` of the face's plane.
    fn coordinates(&self, p: &Vector3<f64>) -> [f64; 2] {
        let d = p - self.origin;
        [0, 1]
            .map(|k| d.dot(&self.edges[k]) / self.edges[k].norm_squared() * self.squares[k] as f64)
    }

    /// Distance of `p` from the face's plane.
    fn offset(&self, p: &Vector3<f64>) -> f64 {
        (p - self.origin).dot(&self.edges[0].cross(&self.edges[1]).normalize())
    }

    /// `d p / d at_k`: one grid square along the face's axis `k`.
    fn axis(&self, k: usize) -> Vector3<f64> {
        self.edges[k] / self.squares[k] as f64
    }
}

impl Mirror {
    /// The mirror of `weave` (from the placement of its trivial shape).
    pub fn new(weave: &Weave) -> Result<Self, RobotError> {
        let x = weave.model.reference_positions();
        let t: Placement = placement(weave, &x)?;
        let s = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
        // T p = R p + c;  T^-1 S T p = R^T (S (R p + c) - c)
        let linear = t.rotation.transpose() * s * t.rotation;
        let offset = t.rotation.transpose() * (s * t.translation - t.translation);
        let corner = |f: &crate::weave::Face, i, j| {
            f.grid_node(i, j).map(|n| node_position(&x, n)).ok_or(RobotError::Invalid {
                key: "robot".into(),
                reason: format!("face '{}' has no corner node ({i}, {j})", f.name),
            })
        };
        let frames = weave
            .faces
            .iter()
            .map(|f| {
                let origin = corner(f, 0, 0)?;
                let edges =
                    [corner(f, f.squares[0], 0)? - origin, corner(f, 0, f.squares[1])? - origin];
                Ok(FaceFrame { origin, edges, squares: f.squares })
            })
            .collect::<Result<_, RobotError>>()?;
        Ok(Self { linear, offset, frames })
    }

    /// The image of face point `hole` and the Jacobian `J[i][j] = d at'_i / d at_j`.
    pub fn image(
        &self,
        weave: &Weave,
        hole: &HoleRef,
        key: &str,
    ) -> Result<(HoleRef, [[f64; 2]; 2]), RobotError> {
        let index = weave.faces.iter().position(|f| f.name == hole.face).ok_or_else(|| {
            RobotError::Invalid {
                key: format!("{key}.face"),
                reason: format!("unknown face '{}'", hole.face),
            }
        })?;
        let own = &self.frames[index];
        let point = own.origin + hole.at[0] * own.axis(0) + hole.at[1] * own.axis(1);
        let p = self.linear * point + self.offset;
        let size = self
            .frames
            .iter()
            .map(|f| f.edges[0].norm().max(f.edges[1].norm()))
            .fold(0.0, f64::max);
        for (face, frame) in weave.faces.iter().zip(&self.frames) {
            if frame.offset(&p).abs() > 1e-9 * size {
                continue;
            }
            let at = frame.coordinates(&p);
            let inside = (0..2).all(|k| at[k] >= -1e-9 && at[k] <= frame.squares[k] as f64 + 1e-9);
            if inside {
                let at = [0, 1].map(|k| snap(at[k], frame.squares[k]));
                // the image of one grid square along each own axis, in the image face's axes
                let image = [0, 1].map(|k| self.linear * own.axis(k));
                let along = |k: usize, d: &Vector3<f64>| {
                    d.dot(&frame.edges[k]) / frame.edges[k].norm_squared() * frame.squares[k] as f64
                };
                let jacobian = [0, 1].map(|i| [0, 1].map(|j| along(i, &image[j])));
                return Ok((HoleRef { face: face.name.clone(), at }, jacobian));
            }
        }
        Err(RobotError::Invalid {
            key: format!("{key}.mirror"),
            reason: format!(
                "the mirror image (about the x-z plane) of {hole} lies on no face: the weave is \
                 not mirror-symmetric"
            ),
        })
    }
}

/// Clamps a coordinate into `[0, n]` and removes round-off next to an integer (a mirrored
/// hole is a hole).
fn snap(c: f64, n: usize) -> f64 {
    let r = c.round();
    let c = if (c - r).abs() <= 1e-12 * n.max(1) as f64 { r } else { c };
    c.clamp(0.0, n as f64)
}
