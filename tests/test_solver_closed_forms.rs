//! Goal: the nonlinear solver reproduces closed-form equilibria.
//! 1. A single bar under axial load: L = L0 + F/k exactly (linear spring in length).
//! 2. Von Mises two-bar truss (supports at (+-a, 0, 0), apex at (0, 0, h) sliding along z):
//!    P(z) = 2 k (L0/L - 1) z, L = sqrt(a^2 + z^2), before the limit point L^3 = L0 a^2.
//! 3. A fold of two rigid-ish triangular panels (bars 1e8 x stiffer than the hinge), one panel
//!    clamped, tip load F normal to the free panel at arm r: k phi = F r cos(phi).
//!
//! Newton must converge quadratically on the smooth truss problem.
//! References: Bazant & Cedolin, "Stability of Structures" (von Mises truss); statics.

use activeweave::model::sample::folding_panels;
use activeweave::model::{Bar, BarKind, Model};
use activeweave::solve::{solve_static, NewtonSettings, SolveError, StaticProblem, Supports};
use nalgebra::Vector3;

fn bar(model: &Model, i: usize, j: usize, k: f64) -> Bar {
    let mut b = Bar { nodes: [i, j], stiffness: k, rest_length: 0.0, kind: BarKind::Generic };
    b.rest_length = b.length(&model.reference_positions());
    b
}

#[test]
fn single_bar_axial_load() {
    let mut m = Model::with_nodes(vec![Vector3::zeros(), Vector3::new(0.1, 0.0, 0.0)]);
    m.bars.push(bar(&m, 0, 1, 2.0e4));
    m.add_force(1, Vector3::new(30.0, 0.0, 0.0));
    let s = Supports::none().fix(0, [true; 3]).fix(1, [false, true, true]);
    let eq =
        solve_static(&StaticProblem::loads_from_zero(&m, &s), &NewtonSettings::default()).unwrap();
    let u = eq.positions[3] - 0.1;
    assert!((u - 30.0 / 2.0e4).abs() < 1e-12, "u = {u}");
    assert!((eq.reactions[0] + 30.0).abs() < 1e-9);
}

fn von_mises(a: f64, h: f64, k: f64, p: f64) -> (Model, Supports) {
    let mut m = Model::with_nodes(vec![
        Vector3::new(-a, 0.0, 0.0),
        Vector3::new(a, 0.0, 0.0),
        Vector3::new(0.0, 0.0, h),
    ]);
    m.bars.push(bar(&m, 0, 2, k));
    m.bars.push(bar(&m, 1, 2, k));
    m.add_force(2, Vector3::new(0.0, 0.0, -p));
    let s = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]).fix(2, [true, true, false]);
    (m, s)
}

#[test]
fn von_mises_truss_before_the_limit_point() {
    let (a, h, k): (f64, f64, f64) = (1.0, 0.5, 1.0e3);
    let l0 = (a * a + h * h).sqrt();
    let z_limit = ((l0 * a * a).powf(2.0 / 3.0) - a * a).sqrt();
    for z in [0.48_f64, 0.45, 0.4, 0.35, 0.3] {
        assert!(z > z_limit);
        let l = (a * a + z * z).sqrt();
        let p = 2.0 * k * (l0 / l - 1.0) * z;
        let (m, s) = von_mises(a, h, k, p);
        let settings = NewtonSettings { increments: 4, ..Default::default() };
        let eq = solve_static(&StaticProblem::loads_from_zero(&m, &s), &settings).unwrap();
        let z_num = eq.positions[8];
        assert!((z_num - z).abs() < 1e-9, "P = {p}: z = {z_num}, closed form {z}");
        assert!((eq.reactions[2] + eq.reactions[5] - p).abs() < 1e-8 * p);
    }
}

#[test]
fn newton_converges_quadratically() {
    let (a, h, k): (f64, f64, f64) = (1.0, 0.5, 1.0e3);
    let (m, s) = von_mises(a, h, k, 40.0);
    let settings = NewtonSettings { relative_tolerance: 1e-13, ..Default::default() };
    let eq = solve_static(&StaticProblem::loads_from_zero(&m, &s), &settings).unwrap();
    let r = &eq.stats.last_residuals;
    assert!(r.len() >= 4, "residuals {r:?}");
    let e: Vec<f64> = r.iter().map(|v| v / r[0]).collect();
    let mut checked = 0;
    for w in e.windows(2) {
        if w[0] < 1e-2 && w[1] > 1e-14 {
            assert!(w[1] <= 50.0 * w[0] * w[0], "not quadratic: {e:?}");
            checked += 1;
        }
    }
    assert!(checked >= 1, "no iteration in the quadratic range: {e:?}");
}

/// A stiff-barred triangle pair folding about its axis under a tip load `f`, hinge `k_hinge`,
/// bars `ratio * k_hinge / r^2`. Returns the fold angle, the moment residual
/// `k phi - F r cos phi` (rigid panels), the residual floor the solver reports (as a moment)
/// and the Newton iterations.
fn panel_fold(
    f: f64,
    ratio: f64,
    singular_ratio: f64,
) -> Result<(f64, f64, f64, usize), SolveError> {
    let (r, k_hinge) = (0.05, 0.02);
    let m = folding_panels(r, ratio * k_hinge / (r * r), k_hinge, f);
    let s = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]).fix(2, [true; 3]);
    let settings = NewtonSettings { increments: 10, singular_ratio, ..Default::default() };
    let eq = solve_static(&StaticProblem::loads_from_zero(&m, &s), &settings)?;
    let (y, z) = (eq.positions[10], eq.positions[11]);
    let phi = (-z).atan2(-y);
    let floor = eq.stats.residual.max(eq.stats.roundoff_floor) * r;
    Ok((phi, k_hinge * phi - f * r * phi.cos(), floor, eq.stats.iterations))
}

#[test]
fn rigid_panel_fold_under_tip_load() {
    for f in [0.1, 0.4, 1.0] {
        let (phi, residual, _, _) = panel_fold(f, 1e8, 1e-12).unwrap();
        assert!(
            residual.abs() < 1e-6 * f * 0.05,
            "F = {f}: phi = {phi}, k phi - F r cos phi = {residual}"
        );
    }
}

#[test]
fn panel_fold_is_stable_at_huge_stiffness_ratios_and_near_flat() {
    // bar/hinge stiffness ratios from 1e4 to 1e10 and folds from 2.5e-4 rad (near flat) to
    // about 1 rad: the moment balance holds to the residual floor the solver reports
    // (coordinate round-off in the stiffest bar, DESIGN.md 3b) plus the bars' compliance,
    // and the restoration of rejected full steps keeps Newton's iterations bounded
    for ratio in [1e4, 1e6, 1e8, 1e10] {
        for f in [1e-4, 0.1, 1.0] {
            let (phi, residual, floor, iterations) = panel_fold(f, ratio, 1e-12)
                .unwrap_or_else(|e| panic!("ratio {ratio:e}, F = {f}: {e}"));
            assert!(phi.is_finite() && phi > 0.0, "ratio {ratio:e}, F = {f}: phi = {phi}");
            // rigid-panel closed form, exact as ratio -> infinity: compliance ~ F r / ratio
            let compliance = 10.0 * f * 0.05 / ratio;
            assert!(
                residual.abs() <= 1e-6 * f * 0.05 + compliance + 10.0 * floor,
                "ratio {ratio:e}, F = {f}: phi = {phi}, residual {residual:e}, floor {floor:e}"
            );
            // docs/validation.md: "Newton stays within 40 iterations up to a ratio of 1e10"
            assert!(iterations <= 40, "ratio {ratio:e}, F = {f}: {iterations} iterations");
        }
    }
}

/// The table of `cargo run --release --example stiffness_ratio` in docs/validation.md, row by
/// row (the same solves as the example): fold, Newton iterations and increments exactly as
/// printed; the closed-form residual at its two printed digits where it is the bars'
/// compliance (above 1e-12 F r), else below that round-off floor (its digits there depend on
/// the rounding of the machine); the errors by their printed part.
#[test]
fn stiffness_ratio_table_of_the_docs() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/validation.md");
    let doc = std::fs::read_to_string(path).unwrap();
    let header = "| ratio | F (N) | fold (rad) | Newton iterations | increments |";
    let rows: Vec<Vec<String>> = doc
        .lines()
        .skip_while(|l| !l.starts_with(header))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim().trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect();
    assert_eq!(rows.len(), 15, "five ratios x three loads");
    let (r, k_hinge) = (0.05, 0.02);
    for row in rows {
        let (ratio, f): (f64, f64) = (row[0].parse().unwrap(), row[1].parse().unwrap());
        let m = folding_panels(r, ratio * k_hinge / (r * r), k_hinge, f);
        let s = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]).fix(2, [true; 3]);
        let settings = NewtonSettings { increments: 10, ..Default::default() };
        let what = format!("ratio {}, F = {}", row[0], row[1]);
        match solve_static(&StaticProblem::loads_from_zero(&m, &s), &settings) {
            Ok(eq) => {
                let phi = (-eq.positions[11]).atan2(-eq.positions[10]);
                let residual = k_hinge * phi - f * r * phi.cos();
                let got = [
                    format!("{phi:.4}"),
                    eq.stats.iterations.to_string(),
                    eq.stats.increments.to_string(),
                ];
                assert_eq!(row[2..5], got, "{what}");
                let printed: f64 = row[5].parse().unwrap();
                if printed.abs() > 1e-12 * f * r {
                    assert_eq!(row[5], format!("{residual:.1e}"), "{what}: residual");
                } else {
                    assert!(residual.abs() <= 1e-12 * f * r, "{what}: residual {residual:e}");
                }
            }
            Err(e) => {
                let what_err = e.to_string();
                let short = what_err.split(':').next().unwrap();
                assert_eq!(row[5], format!("error: {short}"), "{what}");
                assert!(row[2..5].iter().all(|c| c == "-"), "{what}");
            }
        }
    }
}

#[test]
fn panel_fold_beyond_the_conditioning_limit_is_a_typed_error() {
    // at 1e12 a small fold's stiffness is 1e-12 of the largest diagonal: the stability check
    // names the floppy node, and a smaller `singular_ratio` accepts the (correct) result
    match panel_fold(1e-4, 1e12, 1e-12) {
        Err(SolveError::SingularTangent { nodes, .. }) => assert_eq!(nodes, vec![3]),
        other => panic!("expected SingularTangent, got {other:?}"),
    }
    let (phi, residual, floor, _) = panel_fold(1e-4, 1e12, 1e-15).unwrap();
    assert!(residual.abs() <= 1e-6 * 1e-4 * 0.05 + 10.0 * floor, "phi {phi}, {residual:e}");
}
