//! The limb-driven robots: the woven walker (two legs), crawler (three legs) and dog (four
//! legs), corner-unit legs joined under a woven body (Tu & Filipov, "Corner-Based Modular
//! Design"; the paper shows photographs only, so the topology below is this crate's choice).
//!
//! Topology (trivial shape, lattice units of one grid square `a`; `A x B` body, skirt height
//! `h_b`, leg length `h_l`, leg width `w`, `H = h_l + h_b`):
//! - **Body**: an open-bottom box: `top` (`z = H`, `x in [0, A]`, `y in [0, B]`) and four skirts
//!   of height `h_b` (`front` at `x = A`, `back` at `x = 0`, `left` at `y = B`, `right` at
//!   `y = 0`). Its four top corners are woven corners (top + two skirts).
//! - **Legs** continue the skirts below the body (`z in [0, h_l]`) at the body's vertical
//!   edges, so that each leg and the woven corner above it form one corner unit whose two
//!   vertical faces are extended downward and whose fold runs down the leg to the foot:
//!   * a *corner leg* under a body corner: two outer faces `w` wide, one in each skirt plane,
//!     closed by two inner faces into a `w x w` square tube ([`LeggedSpec::closed_legs`]; open,
//!     it is an angle section); its foot is the lower end of its outer fold;
//!   * a *wide leg* under one end of the body: the end skirt continued over the full width
//!     `B`, with `w`-wide returns in both side planes and an inner plate (a `w x B` box
//!     section; open, a channel); it holds the two woven corners of that end and has two feet,
//!     the lower ends of its two outer folds.
//! - The robots: walker = a wide front leg and a wide back leg (2 legs, 4 feet); crawler = a wide
//!   front leg and two back corner legs (3 legs, 4 feet); dog = four corner legs (4 legs, 4
//!   feet). They share the body and leg dimensions ([`LeggedSpec`]) and differ in their legs
//!   and in the default skirt height ([`LegLayout::default_body_height`]). Feet:
//!   `foot_front_left` `(A, B, 0)`, `foot_front_right` `(A, 0, 0)`, `foot_back_left` `(0, B, 0)`,
//!   `foot_back_right` `(0, 0, 0)`, a rectangle; the robot walks toward `+x` and is
//!   mirror-symmetric about `y = B / 2` (`B` even keeps the diagonal checkerboard symmetric, see
//!   the cube).
//!
//! Why closed legs and these heights (rest shapes and loaded shapes on frictionless ground at
//! 70 x self-weight, `m = 1`): with open legs every combination of `w` in 1..2, `h_l` in 1..3,
//! `h_b` in 1..4 and bodies of 6 to 8 squares either buckles into a twisted (asymmetric) rest
//! shape or folds its legs inward under 3 to 65 x self-weight (a bending mode of the open
//! sections, which the payload loads on frictionless ground). Tubes make that mode stretch the
//! ribbons. With tubes and `w = 2`, `h_l = 3` on a 6 x 6 body, four corner legs need
//! `h_b = 3` (lower skirts buckle the dog into a twisted rest shape, or form-finding fails),
//! and robots with a wide leg need `h_b = 1` (with 2 or 3 they collapse at 47 to 64 x); these
//! are the defaults.
//!
//! Faces (outward normals): `top`; skirts `front`, `back`, `left`, `right`; legs
//! `<leg>_leg_<facing>` with `<leg>` one of `front_left`, `front_right`, `back_left`,
//! `back_right` (corner legs) or `front`, `back` (wide legs) and `<facing>` the direction of
//! the face's outward normal (`front` = +x, `back` = -x, `left` = +y, `right` = -y): e.g.
//! `front_left_leg_left` (outer, in the left skirt's plane), `front_left_leg_back` (inner),
//! `front_leg_front` (the wide front plate). Outer leg faces are coplanar with the skirt above
//! and share its nodes (a flat seam, trivial angle pi).
//!
//! Ribbons: the top's two groups run down the skirts and legs of the four sides, a third group
//! runs around the skirts (and around the legs). Ribbons are cut to the faces they cover, so the
//! mass is the woven area's (two layers) and `ribbon.length` is not used.
//!
//! Node sets: `apex` (centre of `top`), the four feet and `feet`, `tray` ([`Tray`]: by default
//! the four top corners, where the load goes straight down the corner folds into the legs),
//! `holes` (grid corners of skirts and legs, feet excluded), `leg_<leg>` (nodes of each leg),
//! `face_<name>`.

use super::error::{at_least_one, non_negative, side, WeaveError};
use super::face::{Axis, Face, FaceSpec};
use super::shared::{
    actuation_kit_mass, even, grid_corner_nodes, interior_nodes, spread_mass, WeaveSpec,
};
use super::woven::Weave;
use serde::{Deserialize, Serialize};

/// Body and leg dimensions shared by the walker, the crawler and the dog.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LeggedSpec {
    /// Body length `A` (along the walking direction x) and width `B`, grid squares (both even;
    /// default 6 x 6, i.e. 78 x 78 mm).
    pub body: [usize; 2],
    /// Skirt height `h_b` of the body, grid squares (default: the robot's
    /// [`LegLayout::default_body_height`], 3 for the dog, 1 for the walker and the crawler).
    pub body_height: Option<usize>,
    /// Leg length `h_l` below the body, grid squares (default 3).
    pub leg_length: usize,
    /// Width `w` of each leg face (corner legs) or return (wide legs), grid squares
    /// (default 2; `2 w < A` and `2 w < B`).
    pub leg_width: usize,
    /// Close each leg into a tube (default true): corner legs get two inner faces (a `w x w`
    /// square section), wide legs one (a `w x B` box section). Open legs (angle and channel
    /// sections) fold inward under a payload of 3 to 65 x self-weight on frictionless ground;
    /// the default closed legs carry 70 x.
    pub closed_legs: bool,
    /// Size of each of the four tray regions around the body's top corners, grid squares
    /// (default 1, as the corner's tray at its apex).
    pub tray_squares: usize,
    /// Where the payload sits (default [`Tray::Corners`]).
    pub tray: Tray,
    /// Ribbon, refinement, diagonals, calibration.
    pub weave: WeaveSpec,
    /// Mass of SMAs, wires, epoxy and tray, kg, on the `tray` nodes (default: the corner's
    /// actuation kit, 2.10 g).
    pub extra_mass: f64,
}

impl Default for LeggedSpec {
    fn default() -> Self {
        Self {
            body: [6, 6],
            body_height: None,
            leg_length: 3,
            leg_width: 2,
            closed_legs: true,
            tray_squares: 1,
            tray: Tray::Corners,
            weave: WeaveSpec::default(),
            extra_mass: actuation_kit_mass(),
        }
    }
}

/// Where the payload of a legged robot sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Tray {
    /// On the four woven corners of the body's top (within `tray_squares` of each, on the
    /// top and the skirts): the load goes straight down the corner folds into the legs.
    #[default]
    Corners,
    /// On the interior of the top face (a plate resting on the domed top).
    Top,
}

/// The legs at one end of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndLegs {
    /// Two corner legs (angle sections), one foot each.
    Pair,
    /// One wide leg (channel section) with two feet.
    Wide,
}

/// Which legs a robot has at its front and back ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LegLayout {
    /// Front end.
    pub front: EndLegs,
    /// Back end.
    pub back: EndLegs,
}

impl LegLayout {
    /// The woven walker: one wide leg at each end.
    pub const WALKER: Self = Self { front: EndLegs::Wide, back: EndLegs::Wide };
    /// The woven crawler: a wide front leg, two back corner legs.
    pub const CRAWLER: Self = Self { front: EndLegs::Wide, back: EndLegs::Pair };
    /// The woven dog: four corner legs.
    pub const DOG: Self = Self { front: EndLegs::Pair, back: EndLegs::Pair };

    /// The default skirt height `h_b`, grid squares: 3 for four corner legs (with 1 or 2 the
    /// dog's corner legs buckle into a twisted, asymmetric rest shape during form-finding), 1
    /// when a wide leg is present (with 2 or 3 the walker and the crawler collapse under 47 to
    /// 64 x self-weight); see the module notes.
    pub fn default_body_height(&self) -> usize {
        if self.front == EndLegs::Pair && self.back == EndLegs::Pair {
            3
        } else {
            1
        }
    }

    /// Number of legs.
    pub fn legs(&self) -> usize {
        let count = |e: EndLegs| if e == EndLegs::Pair { 2 } else { 1 };
        count(self.front) + count(self.back)
    }
}

impl LeggedSpec {
    /// Checks every parameter; errors name the parameter and the reason.
    pub fn validate(&self) -> Result<(), WeaveError> {
        let [a, b] = self.body;
        side("body[0]", a)?;
        side("body[1]", b)?;
        even("body[0]", a, "must be even (the apex is the centre node of the top)")?;
        even("body[1]", b, "must be even (mirror symmetry of the diagonal pattern)")?;
        if let Some(h) = self.body_height {
            side("body_height", h)?;
        }
        side("leg_length", self.leg_length)?;
        side("leg_width", self.leg_width)?;
        at_least_one("weave.refinement", self.weave.refinement)?;
        super::error::check_size(self.squares_bound(), self.weave.refinement)?;
        if self.leg_width.saturating_mul(2) >= a.min(b) {
            return Err(WeaveError::InvalidCount {
                name: "leg_width",
                value: self.leg_width,
                reason: "must be less than half the body length and width (legs must not touch)",
            });
        }
        at_least_one("tray_squares", self.tray_squares)?;
        if self.tray_squares.saturating_mul(2) > a.min(b)
            || self.tray_squares > self.body_height.unwrap_or(1)
        {
            return Err(WeaveError::InvalidCount {
                name: "tray_squares",
                value: self.tray_squares,
                reason: "must not exceed half the body length and width, nor the body height",
            });
        }
        self.weave.validate()?;
        non_negative("extra_mass", self.extra_mass)
    }

    /// An upper bound of [`Self::squares`] over every leg layout, in floating point (no
    /// overflow on absurd dimensions): top, skirts of the highest default, and two ends of
    /// the larger of a closed pair of corner legs and a closed wide leg.
    fn squares_bound(&self) -> f64 {
        let [a, b] = self.body.map(|v| v as f64);
        let (w, hl) = (self.leg_width as f64, self.leg_length as f64);
        let hb = self.body_height.map_or(3.0, |h| h as f64);
        let end = (8.0 * w * hl).max((2.0 * b + 2.0 * w) * hl);
        a * b + 2.0 * (a + b) * hb + 2.0 * end
    }

    /// The skirt height `h_b` in use for `layout`, grid squares.
    pub fn body_height_for(&self, layout: LegLayout) -> usize {
        self.body_height.unwrap_or_else(|| layout.default_body_height())
    }

    /// Number of grid squares of the surface with `layout`'s legs: top, skirts, and per leg
    /// `2 w h_l` (open corner leg), `4 w h_l` (closed), `(B + 2 w) h_l` (open wide leg) or
    /// `(2 B + 2 w) h_l` (closed).
    pub fn squares(&self, layout: LegLayout) -> usize {
        let [a, b] = self.body;
        let (w, hl) = (self.leg_width, self.leg_length);
        let c = usize::from(self.closed_legs);
        let end = |e: EndLegs| match e {
            EndLegs::Pair => 2 * (2 + 2 * c) * w * hl,
            EndLegs::Wide => (b + 2 * w + c * b) * hl,
        };
        a * b + 2 * (a + b) * self.body_height_for(layout) + end(layout.front) + end(layout.back)
    }

    /// Length of the free boundary, grid squares: the body's bottom rim `2 (A + B)`, plus per
    /// leg what it adds: an open leg `2 h_l` (its two free vertical edges; its bottom edge
    /// replaces the rim it hangs from), a closed corner leg `4 w` (bottom rim `4 w` and inner
    /// top edges `2 w` for the `2 w` of rim it hangs from), a closed wide leg `2 B`.
    pub fn boundary_length(&self, layout: LegLayout) -> usize {
        let [a, b] = self.body;
        let per = |e: EndLegs| match (e, self.closed_legs) {
            (_, false) => 2 * self.leg_length,
            (EndLegs::Pair, true) => 4 * self.leg_width,
            (EndLegs::Wide, true) => 2 * b,
        };
        let count = |e: EndLegs| if e == EndLegs::Pair { 2 } else { 1 };
        2 * (a + b)
            + count(layout.front) * per(layout.front)
            + count(layout.back) * per(layout.back)
    }

    /// Euler characteristic `V - E + F` of the triangulated surface: 1 for the open-bottom
    /// body (a disk), minus one for each closed leg (each tube adds a hole).
    pub fn euler_characteristic(&self, layout: LegLayout) -> i64 {
        1 - if self.closed_legs { layout.legs() as i64 } else { 0 }
    }
}

/// A vertical plane of the lattice: normal along x (`axis` 0) or y (1), outward normal
/// toward `+` (`positive`) or `-`, at coordinate `at` (grid squares). Faces are named after the
/// direction of their outward normal (`front` = +x, `back` = -x, `left` = +y, `right` = -y).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Plane {
    axis: usize,
    positive: bool,
    at: usize,
}

impl Plane {
    fn facing(&self) -> &'static str {
        match (self.axis, self.positive) {
            (0, true) => "front",
            (0, false) => "back",
            (_, true) => "left",
            _ => "right",
        }
    }

    /// The face on this plane over `[s0, s1]` of the horizontal coordinate along the plane
    /// (y on x-planes, x on y-planes) and `[z0, z0 + height]`, with its outward normal.
    fn face(&self, name: String, s: [usize; 2], z0: usize, height: usize) -> FaceSpec {
        let (at, s0, len, z0) = (self.at as i64, s[0] as i64, s[1] - s[0], z0 as i64);
        let (origin, u, v, squares) = match (self.axis, self.positive) {
            (0, true) => ([at, s0, z0], Axis::PlusY, Axis::PlusZ, [len, height]),
            (0, false) => ([at, s0, z0], Axis::PlusZ, Axis::PlusY, [height, len]),
            (_, true) => ([s0, at, z0], Axis::PlusZ, Axis::PlusX, [height, len]),
            _ => ([s0, at, z0], Axis::PlusX, Axis::PlusZ, [len, height]),
        };
        FaceSpec { name, origin, u, v, squares, stiffness: Default::default() }
    }
}

/// One leg: name, faces (plane, interval) and feet (name, lattice point).
struct Leg {
    name: &'static str,
    faces: Vec<(Plane, [usize; 2])>,
    feet: Vec<(&'static str, [usize; 2])>,
}

fn legs_of(spec: &LeggedSpec, layout: LegLayout) -> Vec<Leg> {
    let [a, b] = spec.body;
    let w = spec.leg_width;
    let plane = |axis: usize, positive: bool, at: usize| Plane { axis, positive, at };
    let (left, right) = (plane(1, true, b), plane(1, false, 0));
    let mut legs = Vec::new();
    for (front, end) in [(true, layout.front), (false, layout.back)] {
        // the end plane, the leg's inner plane (closed legs) and the interval along x
        let (outer, inner, xs) = if front {
            (plane(0, true, a), plane(0, false, a - w), [a - w, a])
        } else {
            (plane(0, false, 0), plane(0, true, w), [0, w])
        };
        let x = outer.at;
        let (fl, fr) = if front {
            ("foot_front_left", "foot_front_right")
        } else {
            ("foot_back_left", "foot_back_right")
        };
        let closed = spec.closed_legs;
        match end {
            EndLegs::Pair => {
                let (nl, nr) =
                    if front { ("front_left", "front_right") } else { ("back_left", "back_right") };
                let mut faces_l = vec![(outer, [b - w, b]), (left, xs)];
                let mut faces_r = vec![(outer, [0, w]), (right, xs)];
                if closed {
                    faces_l.extend([(inner, [b - w, b]), (plane(1, false, b - w), xs)]);
                    faces_r.extend([(inner, [0, w]), (plane(1, true, w), xs)]);
                }
                legs.push(Leg { name: nl, faces: faces_l, feet: vec![(fl, [x, b])] });
                legs.push(Leg { name: nr, faces: faces_r, feet: vec![(fr, [x, 0])] });
            }
            EndLegs::Wide => {
                let mut faces = vec![(outer, [0, b]), (left, xs), (right, xs)];
                if closed {
                    faces.push((inner, [0, b]));
                }
                legs.push(Leg {
                    name: outer.facing(),
                    faces,
                    feet: vec![(fl, [x, b]), (fr, [x, 0])],
                });
            }
        }
    }
    legs
}

/// The tray: the nodes of the body faces (`top` and the skirts) within `tray_squares` grid
/// squares of one of the four top corners along both directions of their face (the corner's
/// tray rule at each of the body's woven corners).
fn corner_tray(spec: &LeggedSpec, body: &[Face]) -> Vec<usize> {
    let [a, b] = spec.body;
    let height = spec.leg_length + spec.body_height.unwrap_or(1); // resolved by the caller
    let m = spec.weave.refinement;
    let limit = (spec.tray_squares * m) as f64 + 0.25;
    let mut tray = Vec::new();
    for face in body {
        let side = face.square_side / m as f64;
        let [nu, nv] = face.sub_squares();
        let near = |p: nalgebra::Vector3<f64>| {
            [(0, 0), (a, 0), (0, b), (a, b)].iter().any(|&(cx, cy)| {
                let c =
                    nalgebra::Vector3::new(cx as f64, cy as f64, height as f64) * face.square_side;
                (p - c).abs().max() <= limit * side
            })
        };
        for q in 0..=nv {
            for p in 0..=nu {
                if let Some(n) = face.node(p, q) {
                    if near(face.point(p as f64 * side, q as f64 * side)) {
                        tray.push(n);
                    }
                }
            }
        }
        for q in 0..nv {
            for p in 0..nu {
                if let Some(n) = face.centre(p, q) {
                    if near(face.point((p as f64 + 0.5) * side, (q as f64 + 0.5) * side)) {
                        tray.push(n);
                    }
                }
            }
        }
    }
    tray.sort_unstable();
    tray.dedup();
    tray
}

/// Builds a legged robot with `layout`'s legs in its trivial shape (see the module notes).
pub fn build_legged(spec: &LeggedSpec, layout: LegLayout) -> Result<Weave, WeaveError> {
    let resolved = LeggedSpec { body_height: Some(spec.body_height_for(layout)), ..spec.clone() };
    resolved.validate()?;
    let spec = &resolved;
    let [a, b] = spec.body;
    let (hb, hl) = (spec.body_height_for(layout), spec.leg_length);
    let height = (hl + hb) as i64;
    let square = spec.weave.square();
    let mut builder = spec.weave.builder()?;
    let mut add = |f: FaceSpec| builder.add_face(&FaceSpec { stiffness: square, ..f });
    add(FaceSpec {
        name: "top".into(),
        origin: [0, 0, height],
        u: Axis::PlusX,
        v: Axis::PlusY,
        squares: [a, b],
        stiffness: square,
    })?;
    let skirts = [
        (Plane { axis: 0, positive: true, at: a }, b),
        (Plane { axis: 0, positive: false, at: 0 }, b),
        (Plane { axis: 1, positive: true, at: b }, a),
        (Plane { axis: 1, positive: false, at: 0 }, a),
    ];
    for (plane, len) in skirts {
        add(plane.face(plane.facing().into(), [0, len], hl, hb))?;
    }
    let legs = legs_of(spec, layout);
    for leg in &legs {
        for &(plane, s) in &leg.faces {
            add(plane.face(format!("{}_leg_{}", leg.name, plane.facing()), s, 0, hl))?;
        }
    }
    let faces: Vec<Face> = builder.faces().to_vec();
    let top = &faces[0];
    let tray = match spec.tray {
        Tray::Corners => corner_tray(spec, &faces[..5]),
        Tray::Top => interior_nodes(top),
    };
    spread_mass(&mut builder, &tray, spec.extra_mass);
    let mut weave = spec.weave.finish(builder)?;
    let h = 0.5 * weave.calibration.square_side / spec.weave.refinement as f64;
    let node_at = |p: [usize; 3]| {
        let target = nalgebra::Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64)
            * (2 * spec.weave.refinement) as f64
            * h;
        weave.model.nodes.iter().position(|q| (q - target).norm() < 0.1 * h)
    };
    let mut feet = Vec::new();
    let mut foot_sets = Vec::new();
    for leg in &legs {
        for &(name, [x, y]) in &leg.feet {
            let node = node_at([x, y, 0]).expect("foot node exists");
            feet.push(node);
            foot_sets.push((name, node));
        }
    }
    for (name, node) in foot_sets {
        weave.insert_set(name, vec![node]);
    }
    weave.insert_set("feet", feet.clone());
    weave.insert_set("apex", top.grid_node(a / 2, b / 2).into_iter().collect());
    weave.insert_set("tray", tray);
    let holes: Vec<usize> =
        faces[1..].iter().flat_map(grid_corner_nodes).filter(|n| !feet.contains(n)).collect();
    weave.insert_set("holes", holes);
    for leg in &legs {
        let nodes = faces
            .iter()
            .filter(|f| f.name.starts_with(&format!("{}_leg_", leg.name)))
            .flat_map(Face::nodes)
            .collect();
        weave.insert_set(&format!("leg_{}", leg.name), nodes);
    }
    Ok(weave)
}

/// The woven walker (two wide legs).
pub fn build_walker(spec: &LeggedSpec) -> Result<Weave, WeaveError> {
    build_legged(spec, LegLayout::WALKER)
}

/// The woven crawler (a wide front leg and two back corner legs).
pub fn build_crawler(spec: &LeggedSpec) -> Result<Weave, WeaveError> {
    build_legged(spec, LegLayout::CRAWLER)
}

/// The woven dog (four corner legs).
pub fn build_dog(spec: &LeggedSpec) -> Result<Weave, WeaveError> {
    build_legged(spec, LegLayout::DOG)
}
