//! The calibration in numbers: one line to print next to every step size, eigenvalue or
//! Pareto point (DESIGN.md 3b: the bending scale decides the step size).

use super::calibration::{BendingModulus, Calibration};
use super::face::{Diagonals, SideHinges, SquareStiffness};
use super::ribbon::RibbonSpec;
use serde::Serialize;
use std::fmt;

/// The calibration in numbers, for printing next to every result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CalibrationSummary {
    /// Grid square side `a`, m.
    pub square_side: f64,
    /// Refinement level `m`.
    pub refinement: usize,
    /// Diagonal pattern.
    pub diagonals: Diagonals,
    /// Wing choice of the side hinges.
    pub side_hinges: SideHinges,
    /// Young's modulus `E` of the ribbon, Pa: every bar and hinge stiffness is proportional
    /// to it.
    pub youngs_modulus: f64,
    /// Ribbon thickness `t`, m.
    pub thickness: f64,
    /// `d ln K_B,I / d ln t` of the bending hinges: 3, or 8/3 with the bending scale
    /// `S = (a / t)^{1/3}`.
    pub bending_thickness_exponent: f64,
    /// Weave shear factor `f`.
    pub weave_shear_factor: f64,
    /// Bending multiplier `S` in use.
    pub bending_scale: f64,
    /// Beam or plate bending modulus.
    pub bending_modulus: BendingModulus,
    /// Twisting multiplier `T`.
    pub twisting_scale: f64,
    /// Ribbon bar on an interior (or fold) grid line, `K_A`, N/m.
    pub ribbon_bar: f64,
    /// Ribbon bar on an outer boundary line (half a strip), N/m.
    pub ribbon_bar_boundary: f64,
    /// Shear bar, N/m.
    pub shear_bar: f64,
    /// Bending hinge stiffness per side bar on an interior or fold line, `K_B,I`, N m/rad
    /// (carried by two elements of half this value each with [`SideHinges::Paired`]).
    pub bending_hinge: f64,
    /// Twisting hinge, `K_B,II`, N m/rad.
    pub twisting_hinge: f64,
    /// `K_A s^2 / K_B,I`: the bar/hinge stiffness ratio that sets the conditioning.
    pub bar_hinge_ratio: f64,
}

impl CalibrationSummary {
    /// Summary of the elements generated from `square` (a [`woven_square`](super::calibration::woven_square) or
    /// [`strip_square`](super::calibration::strip_square) for the same ribbon, calibration and refinement).
    pub fn new(
        ribbon: &RibbonSpec,
        cal: &Calibration,
        refinement: usize,
        diagonals: Diagonals,
        side_hinges: SideHinges,
        square: &SquareStiffness,
    ) -> Self {
        let s = ribbon.square_side() / refinement.max(1) as f64;
        Self {
            square_side: ribbon.square_side(),
            refinement,
            diagonals,
            side_hinges,
            youngs_modulus: ribbon.youngs_modulus,
            thickness: ribbon.thickness,
            bending_thickness_exponent: match cal.bending_scale {
                super::calibration::BendingScale::FilipovPanel => 8.0 / 3.0,
                super::calibration::BendingScale::Fixed(_) => 3.0,
            },
            weave_shear_factor: cal.weave_shear_factor,
            bending_scale: cal.bending_scale_value(ribbon),
            bending_modulus: cal.bending_modulus,
            twisting_scale: cal.twisting_scale,
            ribbon_bar: square.axial_u,
            ribbon_bar_boundary: 0.5 * square.axial_u,
            shear_bar: square.shear,
            bending_hinge: square.bending_u,
            twisting_hinge: square.twisting,
            bar_hinge_ratio: square.axial_u * s * s / square.bending_u,
        }
    }
}

impl fmt::Display for CalibrationSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let modulus = match self.bending_modulus {
            BendingModulus::Beam => "beam",
            BendingModulus::Plate => "plate",
        };
        write!(
            f,
            "calibration: a = {:.4e} m, m = {}, diagonals = {:?}, side hinges = {:?}, shear factor f = {}, \
             bending scale S = {:.4} ({modulus}), twisting scale T = {}; \
             K_A = {:.4e} N/m (boundary {:.4e}), shear = {:.4e} N/m, \
             K_B,I = {:.4e} N m/rad, K_B,II = {:.4e} N m/rad, K_A s^2/K_B,I = {:.3e}",
            self.square_side,
            self.refinement,
            self.diagonals,
            self.side_hinges,
            self.weave_shear_factor,
            self.bending_scale,
            self.twisting_scale,
            self.ribbon_bar,
            self.ribbon_bar_boundary,
            self.shear_bar,
            self.bending_hinge,
            self.twisting_hinge,
            self.bar_hinge_ratio,
        )
    }
}
