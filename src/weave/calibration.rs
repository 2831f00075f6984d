//! Stiffness calibration: from ribbon geometry and material to bar and hinge stiffnesses.
//!
//! Notation: `E`, `nu`, `G = E / (2 (1 + nu))` of the ribbon; thickness `t`, width `w`; grid
//! square side `a = w + gap`; refinement `m`; sub-square side `s = a / m`; a ribbon's material
//! width per sub-strip `c = w / m`. The paper (Tu & Filipov) names the families `K_A` (bars),
//! `K_B,I` (bending hinges on grid-square sides) and `K_B,II` (hinges on the diagonals).
//!
//! **Stretching, `K_A = E A / L`.** A ribbon's cross-section is lumped onto the grid lines that
//! run along it: each line carries half of each adjacent ribbon sub-strip, so an interior line
//! has `A = c t` (two halves) and a boundary line `c t / 2`; `L = s`. The total across a face is
//! `n w t`, exact. Only the ribbons running along a line count: a plain weave's ribbons are not
//! bonded, so crossing ribbons cannot carry tension from one to the next.
//!
//! **Shear diagonals.** Upper bound: an isotropic plate (one ribbon layer of thickness `t`,
//! fill `w / a`). For a square panel of side `s` with edge bars and two crossed diagonals of
//! area `A_D` (Filipov et al. 2017, "Bar and hinge models for scalable analysis of origami",
//! IJSS 124, N4B6/N5B8 in-plane model), a homogeneous strain `eps` stores
//! `E s / 2 [A_x e_xx^2 + A_y e_yy^2 + sqrt2 A_D ((e_xx + e_yy)^2 / 2 + 2 e_xy^2)]`, against the
//! plate's `E t s^2 / (2 (1 - nu^2)) [e_xx^2 + e_yy^2 + 2 nu e_xx e_yy + 2 (1 - nu) e_xy^2]`.
//! Matching the `e_xx e_yy` term gives Filipov's Poisson-matched value
//! `A_D = nu t (H^2 + W^2)^{3/2} / (2 H W (1 - nu^2))`, i.e. `sqrt2 nu t s / (1 - nu^2)` for a
//! square; it reproduces the shear modulus only at `nu = 1/3` (at 0.38 it is 1.23 x too stiff).
//! Matching the `e_xy^2` term instead gives `A_D = t s / (sqrt2 (1 + nu))`, i.e. a full
//! diagonal of `k = E A_D / (sqrt2 s) = G t`. A weave has no Poisson coupling between its two
//! unbonded ribbon layers, and its diagonals stand for shear only, so the default basis is the
//! shear-matched plate ([`ShearBasis::PlateShear`]). Per pattern: [`Diagonals::One`](super::Diagonals::One) carries
//! both diagonals' stiffness on its single diagonal (`2 G t`; the checkerboard restores the
//! symmetry on average) and each half-diagonal of [`Diagonals::Two`](super::Diagonals::Two) is a full diagonal's
//! half in series (`2 G t`): both are `k = f 2 G t w / a`, independent of `s`, where `f` is
//! the weave shear factor. A plain weave shears by trellising: crossing ribbons rotate about
//! each other, resisted only by friction and the split pins, so `f < 1`.
//! The diagonals also add a little stretching stiffness (at most `f G t` per unit width under
//! lateral constraint, 7% of `E t` at the default `f = 0.2`); it is left in (a compensation
//! would depend on the lateral constraint) and its effect is measured by the calibration tests.
//!
//! **Bending, `K_B,I`.** A ribbon (material width `c`) crossing a hinge line, with span `s`
//! between parallel hinge lines, is a beam segment: `K = S E' c t^3 / (12 s)`, where
//! `E' = E` ([`BendingModulus::Beam`], default) or `E / (1 - nu^2)` (`Plate`, a wide ribbon whose
//! anticlastic curvature is suppressed; 1.17 x here), and `S` is the bending scale. With the
//! default paired side hinges ([`SideHinges::Paired`](super::SideHinges::Paired): two elements of `K / 2` per side bar,
//! wings at the neighbouring sub-squares' corners) each hinge line measures the discrete
//! curvature of the sub-grid lines, and a chain of hinge lines reproduces `E I / L` exactly for
//! the hinged length. With wings on the adjacent triangles (`SideHinges::TriangleWings`) the
//! sub-squares relax by folding on their diagonals: for pattern Two the centre rises by `d`,
//! the side hinge turns by `kappa s + 4 d / s` (wings at `s / 2`) and the half-diagonal hinges
//! fold by `2 sqrt2 d / s` each; eliminating `d` in a strip gives the effective hinge-line
//! stiffness `2 K k_d / (K + 2 k_d)` (`k_d` the twisting hinge below), and pattern One's
//! alternating edge zigzag gives the same: 0.59 `K` for Mylar at any refinement (the tests
//! measure it). Filipov et al. (2017) found that bar & hinge panel bending must grow as
//! `(L / t)^{1/3}` (`L` a panel length) to match thin-plate results; the default
//! [`BendingScale::FilipovPanel`] uses `S = (a / t)^{1/3}` (3.92 for the paper's ribbon) with the
//! grid square side `a`, not `s`, so that refining the mesh converges to a fixed continuum.
//! Why not `S = 1`: the bare ribbon value lets the 2.4 N SMA fold the corner far more than the
//! paper's photographs show (steps of centimetres with snap-through), while a few times stiffer
//! hinges (this factor, or counting both ribbon layers) give millimetre steps that fall with
//! payload as in the paper (DESIGN.md 3b). This scale decides the step size almost alone:
//! report it with every step.
//!
//! **Twisting, `K_B,II`.** Calibrated to St-Venant torsion of one strip, `G J / L` with
//! `J = w t^3 / 3`. Under the twist field `z = phi' x y` the side hinges stay flat (for both
//! patterns and both side-hinge choices) and every sub-square folds on its diagonals: by `sqrt2 phi' s` on the single
//! diagonal ([`Diagonals::One`](super::Diagonals::One)) or by `phi' s / sqrt2` on each of four half-diagonals (`Two`).
//! The energy per sub-square, `K phi'^2 s^2` in both cases, must equal the strip's
//! `G t^3 phi'^2 / 6` per unit area over the ribbon area `c s`: `K = T G c t^3 / (6 s)` per
//! ribbon layer crossing the sub-square, with a twisting scale `T` (default 1). A woven face has
//! two layers, a single strip one. (The plate twist energy `D (1 - nu) phi'^2 = G t^3 phi'^2 / 6`
//! is the same, so there is no beam/plate choice here.)

use super::error::{positive, WeaveError};
use super::face::SquareStiffness;
use super::ribbon::RibbonSpec;
use serde::{Deserialize, Serialize};

/// Default weave shear factor `f`: 0.2 of the isotropic-plate shear stiffness.
///
/// No measurement of Mylar-weave trellising is available; 0.2 lies in the range that keeps
/// the corner's shape (DESIGN.md 3b) while leaving the shear diagonals an order of magnitude
/// softer than the ribbon bars. It is a model parameter to calibrate against experiments.
pub const DEFAULT_WEAVE_SHEAR_FACTOR: f64 = 0.2;

/// Smallest accepted weave shear factor.
///
/// Below it the grid squares shear into rhombi under the fold-line prestress and the corner
/// flattens (DESIGN.md 3b). Evidence: rest shapes of the default corner (rest angles ramped
/// from trivial to pi, `tests/shear_floor.rs` in this module: the floor and 20 and 50 x below
/// it in the suite, the whole sweep with `--ignored`):
///
/// ```text
/// f        apex height/trivial  apex angle sum  max square shear
/// 1        0.820                249.1 deg        7.0 deg
/// 0.2      0.809                250.0            6.7
/// 0.01     0.785                254.6            5.2
/// 0.001    0.756                264.3            2.2
/// 5e-4     0.731                274.2            4.0   (apex flatter than trivial)
/// 2e-4     0.639                317.1           15.7
/// 1e-4     0.394                357.6           29.2   (flat: no angle deficit left)
/// ```
///
/// The floor 0.01 is about 20 x above the onset (5e-4) and keeps the rest shape within 3% of
/// the default's height. The onset scales with the hinge/shear stiffness ratio, i.e. with the
/// bending scale (3.92 here): a bending scale many times larger moves it up proportionally.
pub const MIN_WEAVE_SHEAR_FACTOR: f64 = 0.01;

/// Which isotropic-plate value the shear diagonals scale down from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ShearBasis {
    /// Shear-matched plate: the diagonals reproduce the plate shear modulus `G` exactly
    /// (full diagonal `k = G t`).
    #[default]
    PlateShear,
    /// Filipov et al. (2017) Poisson-matched areas (`k = E nu t / (1 - nu^2)` per full
    /// diagonal); equal to `PlateShear` at `nu = 1/3`.
    FilipovPoisson,
}

/// Multiplier `S` of the bare bending hinge stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BendingScale {
    /// `S = (a / t)^{1/3}` with the grid square side `a` (Filipov et al. 2017).
    #[default]
    FilipovPanel,
    /// A fixed multiplier (1 = bare ribbon beam).
    Fixed(f64),
}

/// Bending modulus of the ribbon in the hinge formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BendingModulus {
    /// Narrow beam, `E` (Euler-Bernoulli; what the calibration tests compare with).
    #[default]
    Beam,
    /// Wide plate strip, `E / (1 - nu^2)`.
    Plate,
}

/// The calibration choices (all overridable from a problem file).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Calibration {
    /// Shear diagonals as a fraction `f` of the isotropic-plate value, in
    /// `[MIN_WEAVE_SHEAR_FACTOR, 1]`; default [`DEFAULT_WEAVE_SHEAR_FACTOR`].
    pub weave_shear_factor: f64,
    /// The plate value `f` multiplies (default [`ShearBasis::PlateShear`]).
    pub shear_basis: ShearBasis,
    /// Multiplier of bending hinges (default [`BendingScale::FilipovPanel`], Filipov et al. 2017).
    pub bending_scale: BendingScale,
    /// Beam or plate modulus in bending hinges (default [`BendingModulus::Beam`]).
    pub bending_modulus: BendingModulus,
    /// Multiplier `T` of twisting hinges (default 1: exact St-Venant torsion).
    pub twisting_scale: f64,
}

impl Default for Calibration {
    fn default() -> Self {
        Self {
            weave_shear_factor: DEFAULT_WEAVE_SHEAR_FACTOR,
            shear_basis: ShearBasis::PlateShear,
            bending_scale: BendingScale::FilipovPanel,
            bending_modulus: BendingModulus::Beam,
            twisting_scale: 1.0,
        }
    }
}

impl Calibration {
    /// Checks the factors; the error names the field (`calibration.<field>`).
    pub fn validate(&self) -> Result<(), WeaveError> {
        self.validate_shear()?;
        self.validate_hinges()
    }

    /// Checks the hinge scales only (a single strip does not need the shear floor).
    pub(crate) fn validate_hinges(&self) -> Result<(), WeaveError> {
        if let BendingScale::Fixed(s) = self.bending_scale {
            positive("calibration.bending_scale.fixed", s)?;
        }
        positive("calibration.twisting_scale", self.twisting_scale)
    }

    fn validate_shear(&self) -> Result<(), WeaveError> {
        check_weave_shear_factor(self.weave_shear_factor)
    }

    /// The bending multiplier `S` for a ribbon.
    pub fn bending_scale_value(&self, ribbon: &RibbonSpec) -> f64 {
        match self.bending_scale {
            BendingScale::FilipovPanel => (ribbon.square_side() / ribbon.thickness).cbrt(),
            BendingScale::Fixed(s) => s,
        }
    }

    /// The modulus `E'` of the bending hinge formula, Pa.
    pub fn bending_modulus_value(&self, ribbon: &RibbonSpec) -> f64 {
        match self.bending_modulus {
            BendingModulus::Beam => ribbon.youngs_modulus,
            BendingModulus::Plate => {
                ribbon.youngs_modulus / (1.0 - ribbon.poisson_ratio * ribbon.poisson_ratio)
            }
        }
    }
}

/// Checks a weave shear factor: finite, at least [`MIN_WEAVE_SHEAR_FACTOR`], at most 1.
pub(crate) fn check_weave_shear_factor(f: f64) -> Result<(), WeaveError> {
    if !f.is_finite() {
        return Err(WeaveError::InvalidParameter {
            name: "calibration.weave_shear_factor",
            value: f,
            reason: "must be a finite number",
        });
    }
    if f < MIN_WEAVE_SHEAR_FACTOR {
        return Err(WeaveError::ShearFactorBelowFloor { value: f, floor: MIN_WEAVE_SHEAR_FACTOR });
    }
    if f > 1.0 {
        return Err(WeaveError::InvalidParameter {
            name: "calibration.weave_shear_factor",
            value: f,
            reason: "must not exceed 1 (the isotropic-plate upper bound)",
        });
    }
    Ok(())
}

/// Stretching bar `K_A = E c t / L` for ribbon material of width `c` (m) over length `L` (m).
pub fn ribbon_bar_stiffness(ribbon: &RibbonSpec, material_width: f64, length: f64) -> f64 {
    ribbon.youngs_modulus * material_width * ribbon.thickness / length
}

/// Shear bar (diagonal of [`Diagonals::One`](super::Diagonals::One) or half-diagonal of `Two`),
/// `k = f 2 G_b t w / a` with `G_b = G` (plate shear) or `E nu / (1 - nu^2)` (Filipov's
/// Poisson-matched basis); N/m, independent of the refinement.
pub fn shear_bar_stiffness(ribbon: &RibbonSpec, cal: &Calibration) -> f64 {
    let nu = ribbon.poisson_ratio;
    let basis = match cal.shear_basis {
        ShearBasis::PlateShear => ribbon.shear_modulus(),
        ShearBasis::FilipovPoisson => ribbon.youngs_modulus * nu / (1.0 - nu * nu),
    };
    let fill = ribbon.width / ribbon.square_side();
    cal.weave_shear_factor * 2.0 * basis * ribbon.thickness * fill
}

/// Bending hinge `K_B,I = S E' c t^3 / (12 L)` for a ribbon of material width `c` (m) crossing
/// the hinge line, span `L` (m) between parallel hinge lines; N m/rad.
pub fn bending_hinge_stiffness(
    ribbon: &RibbonSpec,
    cal: &Calibration,
    crossing_width: f64,
    span: f64,
) -> f64 {
    cal.bending_scale_value(ribbon)
        * cal.bending_modulus_value(ribbon)
        * crossing_width
        * ribbon.thickness.powi(3)
        / (12.0 * span)
}

/// Twisting hinge `K_B,II = T G c t^3 / (6 s)` per ribbon layer of material width `c` (m)
/// crossing a sub-square of side `s` (m), for either diagonal pattern; N m/rad.
pub fn twisting_hinge_stiffness(
    ribbon: &RibbonSpec,
    cal: &Calibration,
    crossing_width: f64,
    sub_square_side: f64,
) -> f64 {
    cal.twisting_scale * ribbon.shear_modulus() * crossing_width * ribbon.thickness.powi(3)
        / (6.0 * sub_square_side)
}

/// Per-sub-square stiffness of a plain-woven face: two ribbon layers at right angles, each of
/// material width `w / m` per sub-strip.
pub fn woven_square(ribbon: &RibbonSpec, cal: &Calibration, refinement: usize) -> SquareStiffness {
    let m = refinement.max(1) as f64;
    let s = ribbon.square_side() / m;
    let c = ribbon.width / m;
    let axial = ribbon_bar_stiffness(ribbon, c, s);
    let bending = bending_hinge_stiffness(ribbon, cal, c, s);
    SquareStiffness {
        axial_u: axial,
        axial_v: axial,
        bending_u: bending,
        bending_v: bending,
        shear: shear_bar_stiffness(ribbon, cal),
        twisting: 2.0 * twisting_hinge_stiffness(ribbon, cal, c, s),
        areal_mass: 2.0 * ribbon.density * ribbon.thickness * ribbon.width / ribbon.square_side(),
    }
}

/// Per-sub-square stiffness of a single ribbon running along `u`. Across the ribbon (`v`)
/// the ribbon's own material acts: transverse bars `E t` (a sub-column of width `s` over
/// length `s`) and transverse bending `S E' t^3 / 12` (width `s`, span `s`); twisting counts
/// the one layer.
pub fn strip_square(ribbon: &RibbonSpec, cal: &Calibration, refinement: usize) -> SquareStiffness {
    let m = refinement.max(1) as f64;
    let s = ribbon.square_side() / m;
    let c = ribbon.width / m;
    SquareStiffness {
        axial_u: ribbon_bar_stiffness(ribbon, c, s),
        axial_v: ribbon_bar_stiffness(ribbon, s, s),
        bending_u: bending_hinge_stiffness(ribbon, cal, c, s),
        bending_v: bending_hinge_stiffness(ribbon, cal, s, s),
        shear: shear_bar_stiffness(ribbon, cal),
        twisting: twisting_hinge_stiffness(ribbon, cal, c, s),
        areal_mass: ribbon.density * ribbon.thickness * ribbon.width / ribbon.square_side(),
    }
}
