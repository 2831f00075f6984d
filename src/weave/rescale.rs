//! A generated weave with another ribbon modulus or weave shear factor, without generating
//! it again: both enter the stiffnesses as factors (module [`super::calibration`]), so the
//! elements are rescaled in place.
//!
//! * Every bar (`K_A = E A / L`, shear `k = f 2 G t w / a` with `G = E / (2 (1 + nu))`) and
//!   every hinge (`S E' c t^3 / (12 s)`, `T G c t^3 / (6 s)`) is proportional to `E`.
//! * Only the shear bars depend on `f`, proportionally.
//! * The ribbon thickness `t`: bars `~ t`, twisting hinges `~ t^3`, bending hinges `~ t^3`
//!   or `t^{8/3}` with the bending scale `S = (a / t)^{1/3}`
//!   ([`CalibrationSummary::bending_thickness_exponent`](super::CalibrationSummary)), and
//!   the ribbons' lumped mass `~ t` (the actuation kit's, [`Weave::fixed_masses`], stays).

use super::calibration::check_weave_shear_factor;
use super::{Weave, WeaveError};
use crate::model::{BarKind, HingeKind};

impl Weave {
    /// The same weave with ribbon modulus `modulus` (Pa): every element stiffness scaled by
    /// `modulus / E`.
    pub fn with_youngs_modulus(&self, modulus: f64) -> Result<Self, WeaveError> {
        if !(modulus.is_finite() && modulus > 0.0) {
            return Err(WeaveError::InvalidParameter {
                name: "ribbon.youngs_modulus",
                value: modulus,
                reason: "must be a positive finite number",
            });
        }
        let ratio = modulus / self.calibration.youngs_modulus;
        let mut out = self.clone();
        out.model.bars.iter_mut().for_each(|b| b.stiffness *= ratio);
        out.model.hinges.iter_mut().for_each(|h| h.stiffness *= ratio);
        let c = &mut out.calibration;
        c.youngs_modulus = modulus;
        for k in [&mut c.ribbon_bar, &mut c.ribbon_bar_boundary, &mut c.shear_bar] {
            *k *= ratio;
        }
        c.bending_hinge *= ratio;
        c.twisting_hinge *= ratio;
        Ok(out)
    }

    /// The same weave with ribbon thickness `thickness` (m): stiffnesses and ribbon masses
    /// scaled by their powers of `thickness / t` (module notes).
    pub fn with_ribbon_thickness(&self, thickness: f64) -> Result<Self, WeaveError> {
        if !(thickness.is_finite() && thickness > 0.0) {
            return Err(WeaveError::InvalidParameter {
                name: "ribbon.thickness",
                value: thickness,
                reason: "must be a positive finite number",
            });
        }
        let r = thickness / self.calibration.thickness;
        let bending = r.powf(self.calibration.bending_thickness_exponent);
        let mut out = self.clone();
        out.model.bars.iter_mut().for_each(|b| b.stiffness *= r);
        for h in out.model.hinges.iter_mut() {
            h.stiffness *= match h.kind {
                HingeKind::Bending => bending,
                _ => r * r * r,
            };
        }
        for (m, &fixed) in out.model.masses.iter_mut().zip(&self.fixed_masses) {
            *m = fixed + (*m - fixed) * r;
        }
        let c = &mut out.calibration;
        c.thickness = thickness;
        for k in [&mut c.ribbon_bar, &mut c.ribbon_bar_boundary, &mut c.shear_bar] {
            *k *= r;
        }
        c.bending_hinge *= bending;
        c.twisting_hinge *= r * r * r;
        c.bending_scale *= bending / (r * r * r);
        c.bar_hinge_ratio *= r / bending;
        Ok(out)
    }

    /// The same weave with weave shear factor `factor` (`0.01 <= f <= 1`, as in a problem
    /// file): the shear bars scaled by `factor / f`.
    pub fn with_weave_shear_factor(&self, factor: f64) -> Result<Self, WeaveError> {
        check_weave_shear_factor(factor)?;
        let ratio = factor / self.calibration.weave_shear_factor;
        let mut out = self.clone();
        for b in out.model.bars.iter_mut().filter(|b| b.kind == BarKind::Shear) {
            b.stiffness *= ratio;
        }
        out.calibration.weave_shear_factor = factor;
        out.calibration.shear_bar *= ratio;
        out.calibration.bar_hinge_ratio = self.calibration.bar_hinge_ratio;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use crate::weave::{build_corner, BendingScale, Calibration, CornerSpec, RibbonSpec};

    /// Rescaling reproduces the weave generated with the other value, element by element.
    #[test]
    fn rescaled_weaves_equal_generated_ones() {
        let base = CornerSpec::default();
        let weave = build_corner(&base).unwrap();
        let ribbon = RibbonSpec { youngs_modulus: 2.5e9, ..base.ribbon.clone() };
        let stiffer = build_corner(&CornerSpec { ribbon, ..base.clone() }).unwrap();
        let calibration = Calibration { weave_shear_factor: 0.35, ..base.calibration };
        let sheared = build_corner(&CornerSpec { calibration, ..base.clone() }).unwrap();
        // the extra (kit) mass is the spec's own: it does not follow the ribbon
        let ribbon = RibbonSpec { thickness: 0.3e-3, ..base.ribbon.clone() };
        let thicker = build_corner(&CornerSpec { ribbon, ..base.clone() }).unwrap();
        let fixed = Calibration { bending_scale: BendingScale::Fixed(2.0), ..base.calibration };
        let plain = build_corner(&CornerSpec { calibration: fixed, ..base.clone() }).unwrap();
        let ribbon = RibbonSpec { thickness: 0.3e-3, ..base.ribbon.clone() };
        let plain_thicker =
            build_corner(&CornerSpec { ribbon, calibration: fixed, ..base.clone() }).unwrap();
        for (generated, rescaled) in [
            (&stiffer, weave.with_youngs_modulus(2.5e9).unwrap()),
            (&sheared, weave.with_weave_shear_factor(0.35).unwrap()),
            (&thicker, weave.with_ribbon_thickness(0.3e-3).unwrap()),
            (&plain_thicker, plain.with_ribbon_thickness(0.3e-3).unwrap()),
        ] {
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * a.abs().max(b.abs());
            let bars = generated.model.bars.iter().zip(&rescaled.model.bars);
            assert!(bars.clone().all(|(a, b)| close(a.stiffness, b.stiffness)));
            let hinges = generated.model.hinges.iter().zip(&rescaled.model.hinges);
            assert!(hinges.clone().all(|(a, b)| close(a.stiffness, b.stiffness)));
            let masses = generated.model.masses.iter().zip(&rescaled.model.masses);
            assert!(masses.clone().all(|(a, b)| close(*a, *b)));
            let (g, r) = (&generated.calibration, &rescaled.calibration);
            for (a, b) in [
                (g.thickness, r.thickness),
                (g.bending_scale, r.bending_scale),
                (g.youngs_modulus, r.youngs_modulus),
                (g.weave_shear_factor, r.weave_shear_factor),
                (g.ribbon_bar, r.ribbon_bar),
                (g.shear_bar, r.shear_bar),
                (g.bending_hinge, r.bending_hinge),
                (g.twisting_hinge, r.twisting_hinge),
                (g.bar_hinge_ratio, r.bar_hinge_ratio),
            ] {
                assert!(close(a, b), "{a} vs {b}");
            }
        }
        let err = weave.with_weave_shear_factor(0.001).unwrap_err().to_string();
        assert!(err.contains("0.001"), "{err}");
        let err = weave.with_youngs_modulus(-1.0).unwrap_err().to_string();
        assert!(err.contains("ribbon.youngs_modulus"), "{err}");
    }
}
