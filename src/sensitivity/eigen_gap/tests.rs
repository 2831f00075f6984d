//! The eigenvalue gap on the paper's corner at m = 1: the tracked stiff eigenvalue's
//! derivative against Richardson central differences, the flexible cluster matrix against
//! one-sided differences of the recomputed cluster, its mean against
//! `Functional::FlexibleEigenvalue`, and the MAC of the tracked mode.

use super::*;
use crate::scene::Problem;
use crate::sensitivity::{gait_gradient, Functional, ParameterKind};

fn corner(fractional: bool) -> (Problem, Robot) {
    let mut problem = Problem::default_corner();
    if fractional {
        problem.actuators[0].from.at = [0.4, 3.3];
        problem.actuators[0].to.at = [1.3, 2.4];
    }
    let robot = problem.assemble_robot().unwrap();
    (problem, robot)
}

/// The four kinds the eigenvalues see (the payload must give zero) and their step sizes.
fn parameters(robot: &Robot) -> Vec<(Parameter, f64)> {
    let kinds = [
        (ParameterKind::FreeLength { spec: 0, coupled_coils: true }, 5e-4),
        (ParameterKind::InstalledLength { spec: 0 }, 5e-4),
        (ParameterKind::Attachment { spec: 0, end: 0, axis: 0 }, 0.05),
        (ParameterKind::Attachment { spec: 0, end: 1, axis: 1 }, 0.05),
        (ParameterKind::Payload, 1.0),
    ];
    kinds.into_iter().map(|(k, h)| (Parameter::new(robot, k).unwrap(), h)).collect()
}

/// Richardson extrapolation of central differences, `(4 D(h/2) - D(h)) / 3`.
fn richardson(f: impl Fn(f64) -> f64, h: f64) -> f64 {
    let d = |h: f64| (f(h) - f(-h)) / (2.0 * h);
    (4.0 * d(0.5 * h) - d(h)) / 3.0
}

fn sorted(m: &Mat<f64>) -> Vec<f64> {
    crate::sensitivity::eigen::symmetric_eigen(m.as_ref()).unwrap().0
}

#[test]
fn eigen_gap_stiff_derivative_matches_differences_of_the_tracked_mode() {
    for fractional in [false, true] {
        let (_, robot) = corner(fractional);
        let params = parameters(&robot);
        let list: Vec<Parameter> = params.iter().map(|(p, _)| p.clone()).collect();
        let gap = eigen_gap(&robot, &list, None).unwrap();
        assert!((gap.stiff_mac - 1.0).abs() < 1e-12, "MAC at the reference {}", gap.stiff_mac);
        assert_eq!(gap.stiff_multiplicity, 1, "a simple stiff mode");
        assert!(gap.stiff_mode_number >= 16 && gap.ratio > 1.0, "{gap:?}");
        for (k, (p, h)) in params.iter().enumerate() {
            if matches!(p.kind, ParameterKind::Attachment { .. }) != fractional {
                continue;
            }
            let v = p.value(&robot);
            let at = |t: f64| {
                let r = p.apply(&robot, v + t).unwrap();
                let g = eigen_gap(&r, &[], Some(&gap.stiff_mode)).unwrap();
                assert!(g.stiff_mac > 0.99, "{}: MAC {} at {t}", p.name, g.stiff_mac);
                assert_eq!(g.stiff_mode_number, gap.stiff_mode_number);
                g.stiff
            };
            let fd = richardson(at, *h);
            let g = gap.stiff_gradient[k];
            eprintln!("stiff {:.6e} N/m, d/d{}: {g:.9e} vs {fd:.9e}", gap.stiff, p.name);
            if p.kind == ParameterKind::Payload {
                assert_eq!(g, 0.0);
                assert!(fd.abs() <= 1e-12 * gap.stiff, "{fd}");
                continue;
            }
            let err = (g - fd).abs() / g.abs();
            assert!(g != 0.0 && err < 1e-6, "{}: {g} vs {fd} (relative {err:e})", p.name);
        }
    }
}

#[test]
fn eigen_gap_flexible_cluster_matrix_predicts_the_split_cluster() {
    for fractional in [false, true] {
        let (_, robot) = corner(fractional);
        let params = parameters(&robot);
        let list: Vec<Parameter> = params.iter().map(|(p, _)| p.clone()).collect();
        let gap = eigen_gap(&robot, &list, None).unwrap();
        let r = gap.flexible.len();
        eprintln!("flexible {:?}, next {:?}", gap.flexible, gap.flexible_next);
        assert_eq!(r, 2, "double flexible cluster: {:?}", gap.flexible);
        // the sorted pair recomputed at p + t d, for a direction d over the parameters
        let recomputed = |d: &[f64], t: f64| -> Vec<f64> {
            let mut moved = robot.clone();
            for ((p, _), dk) in params.iter().zip(d) {
                if *dk != 0.0 {
                    moved = p.apply(&moved, p.value(&moved) + t * dk).unwrap();
                }
            }
            let g = eigen_gap(&moved, &[], Some(&gap.stiff_mode)).unwrap();
            g.flexible.iter().copied().chain(g.flexible_next).take(r).collect()
        };
        let mut directions: Vec<Vec<f64>> = Vec::new();
        for (k, (p, h)) in params.iter().enumerate() {
            if matches!(p.kind, ParameterKind::Attachment { .. }) == fractional {
                let mut d = vec![0.0; params.len()];
                d[k] = *h;
                directions.push(d);
            }
        }
        // and a combination (free length with installed length, or both coordinates)
        let combined: Vec<f64> = directions.iter().fold(vec![0.0; params.len()], |acc, d| {
            acc.iter().zip(d).map(|(a, b)| a + b).collect()
        });
        directions.push(combined);
        for d in &directions {
            let slope = sorted(&gap.cluster_matrix_at(d).unwrap());
            let dm = gap.cluster_matrix_at(d).unwrap() - gap.cluster_matrix();
            let size = sorted(&dm).iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            // one-sided: the error of the first-order prediction falls as t^2
            let mut errors = Vec::new();
            for t in [1e-2, 5e-3, 2.5e-3] {
                let predicted = sorted(&(gap.cluster_matrix() + t * &dm));
                let found = recomputed(d, t);
                let e =
                    predicted.iter().zip(&found).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
                errors.push(e / (t * size));
            }
            eprintln!("flexible {:?} along {d:?}: M(d) eigenvalues {slope:?}, relative first-order errors {errors:?}", gap.flexible);
            if size == 0.0 {
                // the payload alone: nothing moves
                assert!(errors.iter().all(|e| e.is_nan() || *e == 0.0));
                continue;
            }
            assert!(errors[2] < 1e-4, "{errors:?}");
            assert!(errors[2] < 0.6 * errors[0] || errors[2] < 1e-8, "not first order: {errors:?}");
        }
    }
}

#[test]
fn eigen_gap_flexible_mean_matches_the_flexible_eigenvalue_functional() {
    let (problem, robot) = corner(true);
    let list: Vec<Parameter> = parameters(&robot).into_iter().map(|(p, _)| p).collect();
    let gap = eigen_gap(&robot, &list, None).unwrap();
    let (gait, newton) = (&problem.gait, &problem.solver.equilibrium);
    let f = [Functional::FlexibleEigenvalue];
    let g = gait_gradient(&robot, gait, newton, &list, &f).unwrap();
    // the functional's cluster (tolerance 1e-6) is the leading block of this one
    let own =
        crate::sensitivity::functional::flexible(&robot.model, &robot.rest.positions).unwrap();
    let r = own.values.len();
    assert!(r <= gap.flexible.len());
    assert!((g.functional_values[0] - own.values.iter().sum::<f64>() / r as f64).abs() < 1e-12);
    for (k, p) in list.iter().enumerate() {
        let m = &gap.flexible_matrices[k];
        let block = (0..r).map(|i| m[(i, i)]).sum::<f64>() / r as f64;
        let expected = g.gradient[0][k];
        eprintln!(
            "{}: leading block mean {block:.12e}, FlexibleEigenvalue {expected:.12e}",
            p.name
        );
        assert!((block - expected).abs() <= 1e-9 * expected.abs().max(1e-12), "{}", p.name);
    }
    // grouped by the functional's own tolerance, the clusters are the same and so are the means
    let grouped = EigenGapSettings { flexible_count: None, ..Default::default() };
    let same = eigen_gap_with(&robot, &list, None, &grouped).unwrap();
    assert_eq!(same.flexible.len(), r);
    for (mine, theirs) in same.flexible_mean_gradient().iter().zip(&g.gradient[0]) {
        assert!((mine - theirs).abs() <= 1e-9 * theirs.abs(), "{mine} vs {theirs}");
    }
}

#[test]
fn eigen_gap_soc_margin_is_twice_the_lowest_eigenvalue_of_the_gap_matrix() {
    let dm = |a: f64, b: f64, c: f64| Mat::from_fn(2, 2, |i, j| [[a, b], [b, c]][i][j]);
    let gap = EigenGap {
        parameters: vec!["p".into(), "q".into()],
        stiff: 300.0,
        stiff_gradient: vec![-4.0, 1.5],
        stiff_mode: vec![],
        stiff_mode_number: 20,
        stiff_multiplicity: 1,
        stiff_mac: 1.0,
        stiff_runner_up: 0.0,
        flexible: vec![2.0, 2.1],
        flexible_modes: Mat::zeros(0, 2),
        flexible_matrices: vec![dm(0.3, 0.2, -0.1), dm(-0.05, 0.4, 0.25)],
        flexible_next: None,
        ratio: 300.0 / 2.1,
    };
    for (ratio, dp) in [(100.0, [0.0, 0.0]), (120.0, [0.5, -0.3]), (140.0, [1.0, 2.0])] {
        let m = gap.cluster_matrix_at(&dp).unwrap();
        let s = 300.0 - 4.0 * dp[0] + 1.5 * dp[1];
        let g = Mat::from_fn(2, 2, |i, j| if i == j { s } else { 0.0 }) - ratio * &m;
        let lowest = sorted(&g)[0];
        let soc = gap.soc_margin(ratio, &dp).unwrap();
        assert!((soc - 2.0 * lowest).abs() < 1e-9 * s, "{soc} vs 2 x {lowest}");
    }
    assert!(gap.soc_margin(150.0, &[0.0, 0.0]).unwrap() < 0.0, "300 < 150 x 2.1");
    assert!(matches!(gap.cluster_matrix_at(&[1.0]), Err(SensitivityError::Parameter { .. })));
    assert!(matches!(
        gap.soc_margin(1.0, &[f64::NAN, 0.0]),
        Err(SensitivityError::Parameter { .. })
    ));
    let mean = gap.flexible_mean_gradient();
    assert!((mean[0] - 0.1).abs() < 1e-15 && (mean[1] - 0.1).abs() < 1e-15, "{mean:?}");
}

#[test]
fn eigen_gap_tracked_mac_stays_near_one_and_bad_references_are_typed_errors() {
    let (_, robot) = corner(true);
    let p = Parameter::new(&robot, ParameterKind::Attachment { spec: 0, end: 1, axis: 0 }).unwrap();
    let gap = eigen_gap(&robot, &[], None).unwrap();
    let mut last = 1.0;
    for t in [0.01, 0.05, 0.1] {
        let moved = p.apply(&robot, p.value(&robot) + t).unwrap();
        let g = eigen_gap(&moved, &[], Some(&gap.stiff_mode)).unwrap();
        eprintln!("to.u + {t}: MAC {:.12} (runner-up {:.3e})", g.stiff_mac, g.stiff_runner_up);
        assert!(g.stiff_mac > 0.999 && g.stiff_mac <= last + 1e-12, "{t}: {}", g.stiff_mac);
        assert!(g.stiff_runner_up < 1e-2);
        assert_eq!(g.stiff_mode_number, gap.stiff_mode_number);
        let dot: f64 = g.stiff_mode.iter().zip(&gap.stiff_mode).map(|(a, b)| a * b).sum();
        assert!(dot > 0.0, "the sign follows the reference");
        last = g.stiff_mac;
    }
    // a reference of the wrong length, a zero one, and one no mode resembles
    let n = robot.model.dof_count();
    for bad in [vec![1.0; n - 1], vec![0.0; n]] {
        let e = eigen_gap(&robot, &[], Some(&bad)).unwrap_err();
        assert!(matches!(e, SensitivityError::Reference { .. }), "{e}");
    }
    let lowest = gap.flexible_modes.col(0).iter().copied().collect::<Vec<f64>>();
    // the stiff mode tilted by a tenth of the lowest flexible one (orthonormal to it): MAC
    // 1 / (1 + 0.1^2) = 0.990099, kept at min_mac 0.98 and lost at 0.995
    let tilted: Vec<f64> = gap.stiff_mode.iter().zip(&lowest).map(|(a, b)| a + 0.1 * b).collect();
    let loose = EigenGapSettings { min_mac: 0.98, ..Default::default() };
    let kept = eigen_gap_with(&robot, &[], Some(&tilted), &loose).unwrap();
    assert!((kept.stiff_mac - 1.0 / 1.01).abs() < 1e-9, "MAC {}", kept.stiff_mac);
    assert_eq!(kept.stiff_mode_number, gap.stiff_mode_number);
    let strict = EigenGapSettings { min_mac: 0.995, ..Default::default() };
    let e = eigen_gap_with(&robot, &[], Some(&tilted), &strict).unwrap_err();
    assert!(
        e.to_string().starts_with("stiff mode lost: the best MAC with the reference mode is 0.990"),
        "{e}"
    );
    // half the stiff mode and half a flexible one: MAC 1/2 at best
    let mixed: Vec<f64> = gap.stiff_mode.iter().zip(&lowest).map(|(a, b)| a + b).collect();
    let e = eigen_gap(&robot, &[], Some(&mixed)).unwrap_err();
    assert!(
        e.to_string().starts_with("stiff mode lost: the best MAC with the reference mode is 0.500"),
        "{e}"
    );
    let bad = EigenGapSettings { min_mac: 0.0, ..Default::default() };
    assert!(matches!(
        eigen_gap_with(&robot, &[], None, &bad),
        Err(SensitivityError::Parameter { .. })
    ));
}
