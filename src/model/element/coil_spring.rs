//! Helical coil spring (the SMA actuator's mechanics in its austenite, hot state).
//!
//! Rate `K = G d^4 / (8 n D^3)` (Shigley's Mechanical Engineering Design, 10th ed., eq. 10-9),
//! with `D` the **mean** coil diameter. Wahl factor `K_W = (4C - 1)/(4C - 4) + 0.615/C`,
//! spring index `C = D/d`; shear stress `tau = K_W 8 F D / (pi d^3)` (Shigley eq. 10-7).
//! Paper values (Tu & Filipov): G = 26.3 GPa, d = 0.51 mm, D = 3.45 mm, n = 37, free length
//! 19 mm, installed 35.6 mm: K = 146.4 N/m and a hot pull of 2.43 N. (Reading D = 3.45 mm as
//! the outer diameter, the mean is 2.94 mm and K = 237 N/m; we follow the paper's formula with
//! D as given, i.e. the mean.)

use serde::{Deserialize, Serialize};

/// A helical coil spring made of wire.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoilSpring {
    /// Shear modulus of the wire `G`, Pa (austenite for a hot SMA).
    pub shear_modulus: f64,
    /// Wire diameter `d`, m.
    pub wire_diameter: f64,
    /// Mean coil diameter `D`, m.
    pub coil_diameter: f64,
    /// Number of active coils `n`.
    pub active_coils: f64,
    /// Free (unstretched, closed-coil) length, m.
    pub free_length: f64,
}

/// Smallest accepted spring index `C = D/d`. The Wahl factor corrects the curvature of a
/// coil whose wire is thin against its diameter (`C` well above 1; at `C = 1` it is
/// infinite, below 1 the wire would be wider than the coil); Shigley recommends
/// `4 <= C <= 12` and the paper's coil has `C = 6.76`.
pub const MIN_SPRING_INDEX: f64 = 3.0;

/// A coil spring parameter out of its range.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringError {
    /// Field of [`CoilSpring`] (or `installed_length`).
    pub field: &'static str,
    /// The rejected value.
    pub value: f64,
    /// Why.
    pub reason: String,
}

impl std::fmt::Display for SpringError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} = {} {}", self.field, crate::check::short(self.value), self.reason)
    }
}

impl CoilSpring {
    /// Checks that the spring is physical and that its rate and stress are normal numbers:
    /// every field finite and positive, at least one active coil, spring index
    /// `C >= MIN_SPRING_INDEX`, free length at least the solid length `n d` (a closed-coil
    /// spring cannot be shorter).
    pub fn check(&self) -> Result<(), SpringError> {
        let err = |field, value, reason: &str| {
            Err(SpringError { field, value, reason: reason.to_string() })
        };
        for (field, value) in [
            ("shear_modulus", self.shear_modulus),
            ("wire_diameter", self.wire_diameter),
            ("coil_diameter", self.coil_diameter),
            ("active_coils", self.active_coils),
            ("free_length", self.free_length),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return err(field, value, "must be a positive number");
            }
        }
        if self.active_coils < 1.0 {
            return err("active_coils", self.active_coils, "must be at least 1");
        }
        if !(self.index() >= MIN_SPRING_INDEX) {
            return err(
                "coil_diameter",
                self.coil_diameter,
                &format!(
                    "gives a spring index D/d = {} with wire_diameter = {} m; it must be at \
                     least {MIN_SPRING_INDEX} (the Wahl factor's range; Shigley recommends 4 \
                     to 12)",
                    crate::check::short(self.index()),
                    crate::check::short(self.wire_diameter)
                ),
            );
        }
        let solid = self.active_coils * self.wire_diameter;
        if self.free_length < solid * (1.0 - 1e-12) {
            return err(
                "free_length",
                self.free_length,
                &format!(
                    "is below the solid length n d = {} m of {} coils of {} m wire",
                    crate::check::short(solid),
                    crate::check::short(self.active_coils),
                    crate::check::short(self.wire_diameter)
                ),
            );
        }
        let stress_per_newton = self.shear_stress(1.0);
        if !(self.rate().is_normal() && stress_per_newton.is_normal()) {
            return err(
                "wire_diameter",
                self.wire_diameter,
                "gives a spring rate or wire stress outside the range of double precision",
            );
        }
        Ok(())
    }

    /// [`Self::check`], plus an installed length at least the free length: an extension
    /// spring pulls from its free length on and cannot be compressed below it.
    pub fn check_installed(&self, installed_length: f64) -> Result<(), SpringError> {
        self.check()?;
        if !(installed_length.is_finite() && installed_length >= self.free_length) {
            return Err(SpringError {
                field: "installed_length",
                value: installed_length,
                reason: format!(
                    "must be at least the free length {} m (an extension spring cannot be \
                     compressed below its free length)",
                    crate::check::short(self.free_length)
                ),
            });
        }
        Ok(())
    }

    /// The Flexinol coil of Tu & Filipov: G = 26.3 GPa, d = 0.51 mm, D = 3.45 mm, 37 coils,
    /// free length 19 mm.
    pub fn paper() -> Self {
        Self {
            shear_modulus: 26.3e9,
            wire_diameter: 0.51e-3,
            coil_diameter: 3.45e-3,
            active_coils: 37.0,
            free_length: 19.0e-3,
        }
    }

    /// Spring rate `K = G d^4 / (8 n D^3)`, N/m.
    pub fn rate(&self) -> f64 {
        self.shear_modulus * self.wire_diameter.powi(4)
            / (8.0 * self.active_coils * self.coil_diameter.powi(3))
    }

    /// Spring index `C = D / d`.
    pub fn index(&self) -> f64 {
        self.coil_diameter / self.wire_diameter
    }

    /// Wahl correction factor `K_W = (4C - 1)/(4C - 4) + 0.615/C`.
    pub fn wahl_factor(&self) -> f64 {
        let c = self.index();
        (4.0 * c - 1.0) / (4.0 * c - 4.0) + 0.615 / c
    }

    /// Pull force `K (L - L_free)` at length `length`, N.
    pub fn pull_at(&self, length: f64) -> f64 {
        self.rate() * (length - self.free_length)
    }

    /// Maximum wire shear stress under axial force `force`, Pa: `K_W 8 F D / (pi d^3)`.
    pub fn shear_stress(&self, force: f64) -> f64 {
        self.wahl_factor() * 8.0 * force * self.coil_diameter
            / (std::f64::consts::PI * self.wire_diameter.powi(3))
    }

    /// `(dc/dd, dc/dD)` of the stress per unit force `c = K_W(C) 8 D / (pi d^3)`, `C = D/d`,
    /// with `dK_W/dC = -12 / (4C - 4)^2 - 0.615 / C^2`.
    pub fn stress_factor_derivatives(&self) -> (f64, f64) {
        let (d, big_d, c) = (self.wire_diameter, self.coil_diameter, self.index());
        let geometric = 8.0 * big_d / (std::f64::consts::PI * d.powi(3));
        let dk_dc = -12.0 / (4.0 * c - 4.0).powi(2) - 0.615 / (c * c);
        let factor = self.wahl_factor() * geometric;
        (
            -3.0 * factor / d - dk_dc * geometric * big_d / (d * d),
            factor / big_d + dk_dc * geometric / d,
        )
    }

    /// The same wire and coil with a different free length; a closed-coil spring has free
    /// length about `n d`, so the number of active coils (and the rate) follows:
    /// `n = free_length / d`.
    pub fn with_closed_free_length(&self, free_length: f64) -> Self {
        Self { free_length, active_coils: free_length / self.wire_diameter, ..*self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_rate_and_pull() {
        let s = CoilSpring::paper();
        assert!((s.rate() - 146.4).abs() < 0.05, "rate {}", s.rate());
        assert!((s.pull_at(35.6e-3) - 2.43).abs() < 0.005);
        let outer = CoilSpring { coil_diameter: 3.45e-3 - 0.51e-3, ..s };
        assert!((outer.rate() - 237.0).abs() < 1.0, "outer-diameter reading {}", outer.rate());
    }

    #[test]
    fn unphysical_springs_are_rejected_with_the_field() {
        let p = CoilSpring::paper();
        let msg = |s: CoilSpring| s.check().unwrap_err().to_string();
        // issue 9: wire as wide as the coil printed an infinite stress
        assert_eq!(
            msg(CoilSpring { wire_diameter: 3.45e-3, ..p }),
            "coil_diameter = 0.00345 gives a spring index D/d = 1 with wire_diameter = 0.00345 \
             m; it must be at least 3 (the Wahl factor's range; Shigley recommends 4 to 12)"
        );
        // wire wider than the coil gave -4704 MPa
        assert!(msg(CoilSpring { wire_diameter: 5e-3, ..p }).contains("D/d = 0.69"));
        // a 1e-120 m wire gave NaN
        assert_eq!(
            msg(CoilSpring { wire_diameter: 1e-120, ..p }),
            "wire_diameter = 1e-120 gives a spring rate or wire stress outside the \
             range of double precision"
        );
        assert_eq!(
            msg(CoilSpring { active_coils: 0.5, ..p }),
            "active_coils = 0.5 must be at least 1"
        );
        assert_eq!(
            msg(CoilSpring { free_length: 0.01, ..p }),
            "free_length = 0.01 is below the solid length n d = 0.01887 m of 37 coils \
             of 0.00051 m wire"
        );
        assert_eq!(
            msg(CoilSpring { shear_modulus: f64::NAN, ..p }),
            "shear_modulus = NaN must be a positive number"
        );
        // installed below the free length gave a -2.78 N pull and a -2.22 mm step
        assert_eq!(
            p.check_installed(1e-300).unwrap_err().to_string(),
            "installed_length = 1e-300 must be at least the free length 0.019 m (an \
             extension spring cannot be compressed below its free length)"
        );
        assert!(p.check().is_ok() && p.check_installed(0.019).is_ok());
    }

    #[test]
    fn closed_coil_free_length_sets_the_coil_count() {
        // the Wahl factor and stress are checked against tabulated values and the torsion of
        // a straight wire in tests/test_corner_paper_defaults.rs (not restated here)
        let s = CoilSpring::paper();
        // closed-coil free length couples free length and coil count
        let t = s.with_closed_free_length(0.51e-3 * 37.0);
        assert!((t.active_coils - 37.0).abs() < 1e-12);
    }

    /// The stress factor's derivatives in the two diameters against central differences.
    #[test]
    fn stress_factor_derivatives_match_central_differences() {
        let s = CoilSpring::paper();
        let c = |s: CoilSpring| s.shear_stress(1.0);
        let (dd, dcoil) = s.stress_factor_derivatives();
        let h = 1e-9;
        let wire = |v: f64| c(CoilSpring { wire_diameter: v, ..s });
        let coil = |v: f64| c(CoilSpring { coil_diameter: v, ..s });
        let fd_d = (wire(s.wire_diameter + h) - wire(s.wire_diameter - h)) / (2.0 * h);
        let fd_coil = (coil(s.coil_diameter + h) - coil(s.coil_diameter - h)) / (2.0 * h);
        assert!((dd - fd_d).abs() <= 1e-6 * fd_d.abs(), "{dd} vs {fd_d}");
        assert!((dcoil - fd_coil).abs() <= 1e-6 * fd_coil.abs(), "{dcoil} vs {fd_coil}");
    }
}
