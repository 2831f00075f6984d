//! Calibration against closed forms on a one-ribbon strip (linear stiffness, dense solve).
//!
//! The strip is `N = 10` grid squares long (`L = 130 mm`), refined `m`, sub-square side `s`.
//! Supports: "clamp" = every DOF of the first two node lines (`x = 0` and `x = s`) fixed, which
//! leaves a hinged length `L - s` (no hinge sits on the boundary line `x = 0`).

use super::{doc_row, linear_solve, trapezoid};

const CALIBRATION_TABLE: &str = "| load case | reference | result |";
use crate::weave::calibration::bending_hinge_stiffness as bending_k;
use crate::weave::{
    build_strip, BendingModulus, BendingScale, Calibration, Diagonals, RibbonSpec, ShearBasis,
    SideHinges, StripSpec, Weave,
};

const N: usize = 10;

fn bare() -> Calibration {
    Calibration { bending_scale: BendingScale::Fixed(1.0), ..Default::default() }
}

fn strip(m: usize, d: Diagonals, cal: Calibration) -> Weave {
    build_strip(&StripSpec {
        squares: N,
        refinement: m,
        diagonals: d,
        calibration: cal,
        ..Default::default()
    })
    .unwrap()
}

/// Nodes of sub-grid line `p` (at `x = p s`), across the strip.
fn line(w: &Weave, p: usize) -> Vec<usize> {
    let f = &w.faces[0];
    (0..=f.refinement).map(|q| f.node(p, q).unwrap()).collect()
}

fn clamp(w: &Weave) -> Vec<bool> {
    let mut fixed = vec![false; w.model.dof_count()];
    for p in [0, 1] {
        for n in line(w, p) {
            fixed[3 * n..3 * n + 3].iter_mut().for_each(|f| *f = true);
        }
    }
    fixed
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

/// `E A / L`: end force `P` spread by trapezoid weights, `K = P / u_end` (work-conjugate).
fn axial_stiffness(m: usize, d: Diagonals) -> f64 {
    let w = strip(m, d, bare());
    let mut fixed = vec![false; w.model.dof_count()];
    for n in 0..w.model.node_count() {
        fixed[3 * n + 2] = true; // out-of-plane motion is decoupled at the flat state
    }
    for n in line(&w, 0) {
        fixed[3 * n] = true;
        fixed[3 * n + 1] = true;
    }
    let end = line(&w, N * m);
    let wts = trapezoid(end.len());
    let mut f = vec![0.0; w.model.dof_count()];
    for (&n, &c) in end.iter().zip(&wts) {
        f[3 * n] = c;
    }
    let u = linear_solve(&w.model, &fixed, &f);
    1.0 / end.iter().zip(&wts).map(|(&n, c)| c * u[3 * n]).sum::<f64>()
}

#[test]
fn strip_reproduces_ea_over_l() {
    let r = RibbonSpec::default();
    let expected = r.youngs_modulus * r.area() / (N as f64 * r.square_side());
    // One diagonal, one square wide: the strip is a statically determinate truss, exact.
    assert!(rel(axial_stiffness(1, Diagonals::One), expected).abs() < 1e-9);
    // Otherwise the diagonals add stiffness, at most f G / E (7.2% at f = 0.2).
    let bound = 0.2 / (2.0 * 1.38);
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for (m, d) in
        [(2, Diagonals::One), (3, Diagonals::One), (1, Diagonals::Two), (2, Diagonals::Two)]
    {
        let e = rel(axial_stiffness(m, d), expected);
        println!("stretch m={m} {d:?}: K/(EA/L) - 1 = {e:.3e}");
        assert!(e > -1e-9 && e < bound, "m={m} {d:?}: {e}");
        (lo, hi) = (lo.min(e), hi.max(e));
    }
    let row = doc_row(CALIBRATION_TABLE, "stretching, one diagonal, m = 1");
    let range = format!(
        "to 1e-9 (other patterns: {:+.1}% to {:+.1}% from the shear diagonals, below the derived bound f G/E = {:.1}%)",
        100.0 * lo,
        100.0 * hi,
        100.0 * bound
    );
    assert_eq!(row[2], range, "docs/validation.md");
}

/// Couple `M = F s` on the last segment; `k = M / Phi` (work-conjugate end rotation).
fn bending_stiffness(m: usize, d: Diagonals, sh: SideHinges, cal: Calibration) -> f64 {
    let w = build_strip(&StripSpec {
        squares: N,
        refinement: m,
        diagonals: d,
        side_hinges: sh,
        calibration: cal,
        ..Default::default()
    })
    .unwrap();
    let s = w.calibration.square_side / m as f64;
    let (last, prev) = (line(&w, N * m), line(&w, N * m - 1));
    let wts = trapezoid(last.len());
    let mut f = vec![0.0; w.model.dof_count()];
    for k in 0..wts.len() {
        f[3 * last[k] + 2] += wts[k];
        f[3 * prev[k] + 2] -= wts[k];
    }
    let u = linear_solve(&w.model, &clamp(&w), &f);
    let phi: f64 =
        (0..wts.len()).map(|k| wts[k] * (u[3 * last[k] + 2] - u[3 * prev[k] + 2])).sum::<f64>() / s;
    s / phi
}

#[test]
fn strip_reproduces_ei_over_l() {
    let r = RibbonSpec::default();
    let ei = r.youngs_modulus * r.second_moment();
    let big_l = N as f64 * r.square_side();
    for d in [Diagonals::One, Diagonals::Two] {
        for m in [1, 2, 4] {
            let s = r.square_side() / m as f64;
            let k = bending_stiffness(m, d, SideHinges::Paired, bare());
            // Exact for the hinged length L - s; against L the error is s / (L - s).
            let e = rel(k, ei / (big_l - s));
            println!(
                "bending m={m} {d:?}: k (L-s)/EI - 1 = {e:.2e}, k L/EI - 1 = {:.3e}",
                rel(k, ei / big_l)
            );
            // docs/validation.md: "to 1e-10"
            assert!(e.abs() < 1e-10, "m={m} {d:?}: {e}");
        }
    }
    let row = doc_row(CALIBRATION_TABLE, "bending, both patterns, m = 1, 2, 4");
    assert_eq!(row[2], "to 1e-10");
    // The bending scale and the plate modulus multiply the result.
    let scaled = Calibration { bending_modulus: BendingModulus::Plate, ..Default::default() };
    let s = r.square_side();
    let factor = (r.square_side() / r.thickness).cbrt() / (1.0 - 0.38f64 * 0.38);
    let k = bending_stiffness(1, Diagonals::Two, SideHinges::Paired, scaled);
    assert!(rel(k, factor * ei / (big_l - s)).abs() < 1e-9);
    assert!((factor * (1.0 - 0.38f64 * 0.38) - 3.9195).abs() < 1e-4);
    assert!((bending_k(&r, &bare(), r.width, s) - ei / s).abs() < 1e-12 * ei / s);
}

/// With wings on the triangles, sub-squares relax by folding on their diagonals: a strip's
/// hinge line is worth `2 K k_d / (K + 2 k_d)` instead of `K` (derivation in `calibration`).
#[test]
fn triangle_wing_side_hinges_are_softer_as_derived() {
    let r = RibbonSpec::default();
    let ei = r.youngs_modulus * r.second_moment();
    let big_l = N as f64 * r.square_side();
    let s = r.square_side();
    let (kb, kd) = (ei / s, r.shear_modulus() * r.torsion_constant() / (2.0 * s));
    let ratio = 2.0 * kd / (kb + 2.0 * kd);
    assert!((ratio - 0.5917).abs() < 1e-4);
    let mut measured = Vec::new();
    for d in [Diagonals::One, Diagonals::Two] {
        let k = bending_stiffness(1, d, SideHinges::TriangleWings, bare());
        let e = rel(k, ratio * ei / (big_l - s));
        println!(
            "triangle wings {d:?}: k (L-s)/EI = {:.4}, derived {ratio:.4}",
            k * (big_l - s) / ei
        );
        // The derivation is for an infinite strip; the clamp and the free end add a few %.
        assert!(e.abs() < 0.05, "{d:?}: {e}");
        measured.push(k * (big_l - s) / ei);
    }
    // docs/validation.md (cantilever section): "measured 0.605-0.613 EI, derived 0.592"
    let (lo, hi) = (measured[0].min(measured[1]), measured[0].max(measured[1]));
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/validation.md");
    let doc = std::fs::read_to_string(path).unwrap().replace('\n', " ");
    let claim = format!("(measured {lo:.3}-{hi:.3} EI, derived {ratio:.3})");
    assert!(doc.contains(&claim), "docs/validation.md should say {claim}");
}

/// Strip length of the torsion test, grid squares (390 mm: end effects decay over ~0.4 a).
const NT: usize = 30;

/// End torque by a linear distribution of forces across the end line of an `NT`-square strip;
/// returns `T / Phi_end` and the twist rate `Phi'` between lines at `0.4 L` and `0.6 L`, for
/// `T = 1`.
fn torsion(m: usize, d: Diagonals) -> (f64, f64) {
    let spec = StripSpec {
        squares: NT,
        refinement: m,
        diagonals: d,
        calibration: bare(),
        ..Default::default()
    };
    let w = build_strip(&spec).unwrap();
    let a = w.calibration.square_side;
    let s = a / m as f64;
    let wts = trapezoid(m + 1);
    let arm: Vec<f64> = (0..=m).map(|q| q as f64 * s - 0.5 * a).collect();
    let norm: f64 = (0..=m).map(|q| wts[q] * arm[q] * arm[q]).sum();
    let c: Vec<f64> = (0..=m).map(|q| wts[q] * arm[q] / norm).collect(); // sum c arm = 1
    let end = line(&w, NT * m);
    let mut f = vec![0.0; w.model.dof_count()];
    for q in 0..=m {
        f[3 * end[q] + 2] = c[q];
    }
    let u = linear_solve(&w.model, &clamp(&w), &f);
    let rot = |p: usize| line(&w, p).iter().zip(&c).map(|(&n, cq)| cq * u[3 * n + 2]).sum::<f64>();
    let (p1, p2) = (4 * NT * m / 10, 6 * NT * m / 10);
    (1.0 / rot(NT * m), (rot(p2) - rot(p1)) / ((p2 - p1) as f64 * s))
}

#[test]
fn strip_reproduces_gj_over_l() {
    let r = RibbonSpec::default();
    let gj = r.shear_modulus() * r.torsion_constant();
    let big_l = NT as f64 * r.square_side();
    for d in [Diagonals::One, Diagonals::Two] {
        for m in [1, 2, 4] {
            let s = r.square_side() / m as f64;
            let (k, rate) = torsion(m, d);
            let (e_end, e_rate) = (rel(k, gj / (big_l - s)), rel(1.0 / rate, gj));
            println!("torsion m={m} {d:?}: k(L-s)/GJ - 1 = {e_end:.3e}, GJ from twist rate - 1 = {e_rate:.3e}");
            // Away from the ends the twist rate is St-Venant's. Near the clamp, non-uniform
            // twist bends the sub-grid lines (kappa_x = phi'' y, restrained warping, decay
            // length ~0.4 a) and stiffens the whole strip slightly.
            // docs/validation.md: the twist rate "to 5e-12", the whole strip "+0.5%" (at the
            // printed precision: 0.45% to 0.55%)
            assert!(e_rate.abs() < 5e-12, "m={m} {d:?}: {e_rate}");
            assert!(e_end > 0.0045 && e_end < 0.0055, "m={m} {d:?}: {e_end}");
        }
    }
    let row = doc_row(CALIBRATION_TABLE, "torsion, twist rate away from the ends");
    assert_eq!(row[2], "to 5e-12 (whole strip: +0.5%, warping restraint at the clamp)");
}

/// Tip deflection under a tip load `P = 1` N spread across the end line.
fn tip_deflection(m: usize, d: Diagonals) -> f64 {
    let w = strip(m, d, bare());
    let end = line(&w, N * m);
    let wts = trapezoid(end.len());
    let mut f = vec![0.0; w.model.dof_count()];
    for (&n, &c) in end.iter().zip(&wts) {
        f[3 * n + 2] = c;
    }
    let u = linear_solve(&w.model, &clamp(&w), &f);
    end.iter().zip(&wts).map(|(&n, c)| c * u[3 * n + 2]).sum()
}

/// Cantilever: converges to `P L^3 / (3 E I)` as `m` grows. The hinge chain is exactly
/// `delta = P s^3 (n-1) n (2n-1) / (6 E I)` (`n = N m`); against the full length `L` the error
/// is first order (`-3 s / (2 L)`), against `L - s/2` (clamp at mid first segment) second order.
#[test]
fn cantilever_converges_to_euler_bernoulli() {
    let r = RibbonSpec::default();
    let ei = r.youngs_modulus * r.second_moment();
    let big_l = N as f64 * r.square_side();
    println!("   m  pattern  delta/delta_EB(L)-1  delta/delta_EB(L-s/2)-1");
    for d in [Diagonals::One, Diagonals::Two] {
        let mut previous = f64::INFINITY;
        for m in [1, 2, 4, 8] {
            let n = (N * m) as f64;
            let s = r.square_side() / m as f64;
            let delta = tip_deflection(m, d);
            let chain = s.powi(3) * (n - 1.0) * n * (2.0 * n - 1.0) / (6.0 * ei);
            assert!(rel(delta, chain).abs() < 1e-8, "m={m}: {}", rel(delta, chain));
            let e_full = rel(delta, big_l.powi(3) / (3.0 * ei));
            let e_mid = rel(delta, (big_l - 0.5 * s).powi(3) / (3.0 * ei));
            println!("{m:>4}  {d:?}      {e_full:>12.4e}        {e_mid:>12.4e}");
            // the doc's table, both patterns, at its printed precision
            let row = doc_row("| m | error vs full length L | error vs L - s/2 |", &m.to_string());
            let digits = |v: f64, cell: &str| {
                let mantissa = cell.split('e').next().unwrap();
                let decimals = mantissa.split('.').nth(1).map_or(0, str::len);
                format!("{v:.decimals$e}")
            };
            assert_eq!(digits(e_full, &row[1]), row[1], "m={m} {d:?}: vs L");
            assert_eq!(digits(e_mid, &row[2]), row[2], "m={m} {d:?}: vs L - s/2");
            assert!(e_full.abs() < previous, "error must fall with m");
            assert!(e_mid.abs() < 0.3 / (n * n), "second order against L - s/2");

            previous = e_full.abs();
        }
        assert!(previous < 0.02);
    }
}

#[test]
fn shear_and_twist_formulas() {
    let r = RibbonSpec::default();
    let g = r.shear_modulus();
    let cal = Calibration::default();
    let k = crate::weave::calibration::shear_bar_stiffness(&r, &cal);
    assert!(rel(k, 0.2 * 2.0 * g * r.thickness).abs() < 1e-14);
    let filipov = Calibration { shear_basis: ShearBasis::FilipovPoisson, ..cal };
    let kf = crate::weave::calibration::shear_bar_stiffness(&r, &filipov);
    // Filipov's Poisson-matched diagonal is 2 nu / (1 - nu) times the shear-matched one.
    assert!(rel(kf / k, 2.0 * 0.38 / 0.62).abs() < 1e-12);
    let kt = crate::weave::calibration::twisting_hinge_stiffness(&r, &cal, r.width, r.width);
    assert!(rel(kt, g * r.torsion_constant() / (2.0 * r.width)).abs() < 1e-14);
}
