//! End-to-end tests of the modal analysis on hand-built sheets and bars.

use super::test_models::{corner, node, remove_corner_hinge, sheet, single_bar, BAR_K};
use super::*;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par, Side};

/// Sine of the largest principal angle between the spans of orthonormal `a` and `b`:
/// `|(I - A A^T) B|_2` (accurate for small angles, unlike `acos` of the cosines).
fn subspace_sine(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    let mut atb = Mat::<f64>::zeros(a.ncols(), b.ncols());
    matmul(atb.as_mut(), Accum::Replace, a.transpose(), b, 1.0, Par::Seq);
    let mut r = b.to_owned();
    matmul(r.as_mut(), Accum::Add, a, atb.as_ref(), -1.0, Par::Seq);
    let mut rtr = Mat::<f64>::zeros(b.ncols(), b.ncols());
    matmul(rtr.as_mut(), Accum::Replace, r.transpose(), r.as_ref(), 1.0, Par::Seq);
    let ev = rtr.self_adjoint_eigenvalues(Side::Lower).unwrap();
    ev.iter().copied().fold(0.0_f64, f64::max).max(0.0).sqrt()
}

fn settings(solver: EigenSolver, count: usize) -> ModalSettings {
    ModalSettings { solver, count, ..Default::default() }
}

#[test]
fn dense_and_partial_agree_on_a_mid_size_sheet() {
    let (model, x) = sheet(26, 0.05, 7);
    assert_eq!(model.dof_count(), 2187);
    let dense = eigenpairs(&model, &x, &settings(EigenSolver::Dense, 30)).unwrap();
    let partial = eigenpairs(&model, &x, &settings(EigenSolver::Partial, 30)).unwrap();
    assert_eq!(dense.report.solver, EigenSolver::Dense);
    assert_eq!(partial.report.solver, EigenSolver::Partial);
    assert_eq!(dense.len(), partial.len());
    let thr = dense.report.rigid_threshold;
    assert_eq!(dense.rigid_count(), 6);
    assert_eq!(partial.rigid_count(), 6);
    let mut worst = 0.0_f64;
    for (d, p) in dense.values.iter().zip(&partial.values).skip(6) {
        worst = worst.max((d - p).abs() / d.abs());
    }
    assert!(worst < 1e-8, "largest relative eigenvalue difference {worst:e}");
    let groups = clusters(&dense.values, 1e-3, thr);
    let mut worst_angle = 0.0_f64;
    for c in &groups {
        let r = c.indices();
        let s = subspace_sine(
            dense.vectors.subcols(r.start, r.len()),
            partial.vectors.subcols(r.start, r.len()),
        );
        worst_angle = worst_angle.max(s);
    }
    assert!(worst_angle < 1e-6, "largest principal angle sine {worst_angle:e}");
    let all = subspace_sine(dense.vectors.as_ref(), partial.vectors.as_ref());
    assert!(all < 1e-8, "whole-subspace sine {all:e}");
    assert!(partial.report.max_residual <= 1e-9 && dense.report.max_residual < 1e-12);
    println!(
        "dense/partial: max rel eigenvalue diff {worst:e}, max cluster sine {worst_angle:e}, \
         whole sine {all:e}, lambda_7 = {:e}, lambda_30 = {:e}, partial report {:?}",
        dense.values[6], dense.values[29], partial.report
    );
}

#[test]
fn partial_finds_exact_double_eigenvalues() {
    // flat D4-symmetric sheet: eigenvalues repeat exactly; the partial solver must deliver
    // both copies of each double
    let (model, x) = sheet(20, 0.0, 0);
    let dense = eigenpairs(&model, &x, &settings(EigenSolver::Dense, 30)).unwrap();
    let partial = eigenpairs(&model, &x, &settings(EigenSolver::Partial, 30)).unwrap();
    assert_eq!(partial.report.solver, EigenSolver::Partial);
    let thr = dense.report.rigid_threshold;
    let dc = clusters(&dense.values, 1e-6, thr);
    let pc = clusters(&partial.values, 1e-6, thr);
    let shape =
        |c: &[Cluster]| c.iter().map(|c| (c.first_mode, c.multiplicity)).collect::<Vec<_>>();
    assert_eq!(shape(&dc), shape(&pc));
    assert!(dc.iter().any(|c| c.multiplicity == 2 && c.first_mode > 6));
    for (d, p) in dense.values.iter().zip(&partial.values).skip(6) {
        assert!((d - p).abs() <= 1e-8 * d.abs(), "{d} vs {p}");
    }
}

#[test]
fn stress_free_sheet_has_six_rigid_modes_and_a_flap_adds_one() {
    let (model, x) = sheet(6, 0.05, 3);
    let s = settings(EigenSolver::Dense, 30);
    let a = modes(&model, &x, &s).unwrap();
    assert_eq!(a.rigid_count, 6);
    assert_eq!(a.flexible.first_mode, 7);
    let (mut flap, x) = sheet(6, 0.05, 3);
    remove_corner_hinge(&mut flap, 6);
    match modes(&flap, &x, &s) {
        Err(ModalError::RigidModeCount { found, expected, eigenvalues, .. }) => {
            assert_eq!((found, expected), (7, 6));
            assert_eq!(eigenvalues.len(), 12);
        }
        other => panic!("expected RigidModeCount, got {other:?}"),
    }
    let _ = node(6, 0, 0);
}

/// The whole message of a rigid-mode count error, from its structured fields (the eigenvalue
/// list is round-off of the machine: it is compared through the field, the rest as text).
fn rigid_count_message(err: &ModalError) -> String {
    let ModalError::RigidModeCount { found, expected, threshold, eigenvalues } = err else {
        panic!("expected RigidModeCount, got {err:?}");
    };
    format!(
        "expected {expected} rigid-body modes with |lambda| <= {threshold:e} N/m, found {found}; \
         lowest eigenvalues (N/m): {eigenvalues:?}. More means a mechanism (a node or panel \
         without enough bars or hinges); fewer means an unbalanced pre-stress (x is not an \
         equilibrium of the free structure) or a too tight `rigid_tolerance`"
    )
}

#[test]
fn unbalanced_prestress_removes_rigid_rotations() {
    // a bar that is 1 % too short: x is no longer an equilibrium, and a linearized rotation
    // u = w x x costs u^T K u = -g . (w x (w x x)) with g the unbalanced force pair k (L - L0) e
    // on the bar's ends. That vanishes only for w along the bar: 3 translations + 1 rotation.
    let (mut model, x) = sheet(6, 0.05, 3);
    model.bars[10].rest_length *= 0.99;
    let err = modes(&model, &x, &settings(EigenSolver::Dense, 30)).unwrap_err();
    assert!(matches!(err, ModalError::RigidModeCount { found: 4, expected: 6, .. }), "{err}");
    assert_eq!(err.to_string(), rigid_count_message(&err));
}

#[test]
fn energy_split_sums_to_the_modal_energy() {
    let (model, x) = sheet(8, 0.05, 11);
    let eig = eigenpairs(&model, &x, &settings(EigenSolver::Dense, 40)).unwrap();
    let k = StiffnessMatrix::assemble(&model, &x).unwrap();
    let parts = energy_splits(&model, &x, eig.vectors.as_ref()).unwrap();
    let mut kphi = vec![0.0; model.dof_count()];
    for (j, e) in parts.iter().enumerate().skip(6) {
        let phi = eig.vectors.col_as_slice(j);
        k.multiply(phi, &mut kphi).unwrap();
        let direct = 0.5 * phi.iter().zip(&kphi).map(|(a, b)| a * b).sum::<f64>();
        assert!((e.total() - direct).abs() <= 1e-12 * direct.abs(), "mode {}", j + 1);
        assert!((e.total() - 0.5 * eig.values[j]).abs() <= 1e-10 * eig.values[j]);
        let f = e.fractions().unwrap();
        assert!((f.bars + f.hinges + f.actuators - 1.0).abs() < 1e-12);
        assert!((f.ribbon + f.shear + f.other_bars - f.bars).abs() < 1e-12);
        assert!((f.bending + f.twisting + f.other_hinges - f.hinges).abs() < 1e-12);
    }
    // a single mode through the one-mode entry point gives the same split
    let one = energy_split(&model, &x, eig.vectors.col_as_slice(6)).unwrap();
    assert_eq!(one, parts[6]);
    // the flexible mode of a sheet is hinge (bending/twisting) dominated
    assert!(parts[6].fractions().unwrap().hinges > 0.5);
}

#[test]
fn single_bar_stretching_mode_is_pure_bar_energy() {
    let (model, x) = single_bar();
    let eig = eigenpairs(&model, &x, &settings(EigenSolver::Dense, 6)).unwrap();
    // free-free bar: 5 zero modes (3 translations, 2 rotations) and stretching 2 k
    assert_eq!(eig.rigid_count(), 5);
    assert!((eig.values[5] - 2.0 * BAR_K).abs() < 1e-9 * BAR_K);
    let e = energy_split(&model, &x, eig.vectors.col_as_slice(5)).unwrap();
    let f = e.fractions().unwrap();
    assert_eq!((f.bars, f.ribbon, f.hinges, f.actuators), (1.0, 1.0, 0.0, 0.0));
    assert!((e.total() - BAR_K).abs() < 1e-9 * BAR_K);
    // modes() insists on six rigid modes
    let err = modes(&model, &x, &settings(EigenSolver::Dense, 7)).unwrap_err();
    assert!(matches!(err, ModalError::RigidModeCount { found: 5, expected: 6, .. }), "{err}");
    assert_eq!(err.to_string(), rigid_count_message(&err));
}

#[test]
fn symmetric_square_sheet_has_double_eigenvalues() {
    let (model, x) = sheet(8, 0.0, 0);
    let a = modes(&model, &x, &settings(EigenSolver::Dense, 30)).unwrap();
    let doubles: Vec<&Cluster> = a.clusters.iter().filter(|c| c.multiplicity == 2).collect();
    assert!(!doubles.is_empty());
    for c in &doubles {
        assert!(c.spread <= 1e-10 * c.mean, "{c:?}");
    }
    // the rigid modes form one cluster
    assert_eq!((a.clusters[0].first_mode, a.clusters[0].multiplicity), (1, 6));
    // no cluster of more than two: D4 has 1- and 2-dimensional irreducible representations
    assert!(a.clusters.iter().skip(1).all(|c| c.multiplicity <= 2));
}

#[test]
fn flat_sheet_separates_in_plane_and_out_of_plane_motion() {
    // flat, stress-free: bars carry in-plane motion, hinges out-of-plane motion, so every
    // elastic mode has z participation 0 or 1 and the matching energy split
    let (model, x) = sheet(6, 0.0, 0);
    let a = modes(&model, &x, &settings(EigenSolver::Dense, 40)).unwrap();
    for m in a.modes.iter().filter(|m| !m.rigid) {
        let f = m.fractions.unwrap();
        if m.z_participation > 0.5 {
            assert!((m.z_participation - 1.0).abs() < 1e-9 && (f.hinges - 1.0).abs() < 1e-9);
        } else {
            assert!(m.z_participation < 1e-9 && (f.bars - 1.0).abs() < 1e-9);
        }
    }
    // the paper's rule then ties among all out-of-plane modes past the 15th (score 1) and
    // returns the first of them: the ill-posedness the work-conjugate rule removes
    assert_eq!(a.stiff.rule, "z_participation");
    assert!((a.stiff.score - 1.0).abs() < 1e-9);
    let first_out_of_plane = a.modes.iter().skip(15).find(|m| m.z_participation > 0.5).unwrap();
    assert_eq!(a.stiff.first_mode, a.clusters[first_out_of_plane.cluster].first_mode);
}

#[test]
fn work_conjugate_rule_picks_the_mode_the_load_works_on() {
    let (model, x) = sheet(8, 0.05, 5);
    let base = modes(&model, &x, &settings(EigenSolver::Dense, 40)).unwrap();
    // a load along a known combination of modes 20 and 31 (mostly 31)
    let load: Vec<f64> = (0..model.dof_count())
        .map(|i| 0.3 * base.vectors[(i, 19)] + 0.9 * base.vectors[(i, 30)])
        .collect();
    let s = ModalSettings {
        stiff_rule: Some(StiffModeRule::work_conjugate(load.clone())),
        ..settings(EigenSolver::Dense, 40)
    };
    let a = modes(&model, &x, &s).unwrap();
    assert_eq!(a.stiff.rule, "work_conjugate");
    assert_eq!((a.stiff.first_mode, a.stiff.multiplicity), (31, 1));
    assert!((a.stiff.score - 0.9 / (0.3_f64.hypot(0.9))).abs() < 1e-9);
    assert!((a.modes[19].load_projection.unwrap() - 0.3 / 0.3_f64.hypot(0.9)).abs() < 1e-9);
    // the model's own forces select the rule by default
    let mut loaded = model.clone();
    loaded.forces.clone_from(&load);
    let b = modes(&loaded, &x, &settings(EigenSolver::Dense, 40)).unwrap();
    assert_eq!((b.stiff.rule, b.stiff.first_mode), ("work_conjugate", 31));
    // the ratio is that of the selected modes' eigenvalues (mode 31 over mode 7, up to the
    // spread of a cluster), not merely above 1 (which eigenvalue ordering gives anyway)
    let expected = a.eigenvalues[30] / a.eigenvalues[a.flexible.first_mode - 1];
    assert!((a.stiff_to_flexible_ratio - expected).abs() <= 1e-6 * expected, "{expected}");
}

#[test]
fn flexible_mode_suggests_actuators_and_stiff_mode_loads() {
    let n = 8;
    let (model, x) = sheet(n, 0.05, 5);
    let a = modes(&model, &x, &settings(EigenSolver::Dense, 30)).unwrap();
    let corners = [node(n, 0, 0), node(n, n, 0), node(n, n, n), node(n, 0, n), node(n, 4, 4)];
    let pairs = a.suggest_actuators(&x, &corners, 3).unwrap();
    assert_eq!(pairs.len(), 3);
    assert!(pairs[0].score >= pairs[1].score && pairs[1].score >= pairs[2].score);
    // brute force: the best pair's score is the largest first-order distance change
    let phi = a.flexible_vectors();
    let mut best = 0.0_f64;
    for (s, &p) in corners.iter().enumerate() {
        for &q in &corners[s + 1..] {
            let d: Vec<f64> = (0..3).map(|k| x[3 * q + k] - x[3 * p + k]).collect();
            let len = d.iter().map(|v| v * v).sum::<f64>().sqrt();
            let sq: f64 = (0..phi.ncols())
                .map(|j| {
                    ((0..3)
                        .map(|k| (phi[(3 * q + k, j)] - phi[(3 * p + k, j)]) * d[k])
                        .sum::<f64>()
                        / len)
                        .powi(2)
                })
                .sum();
            best = best.max(sq.sqrt());
        }
    }
    assert!((pairs[0].score - best).abs() < 1e-14);
    let loads = a.suggest_loads(&corners, 5).unwrap();
    let top = loads[0];
    assert!(corners.iter().all(|&c| a.stiff.direction[3 * c + 2].abs() <= top.score));
}

#[test]
fn bad_input_is_reported_exactly() {
    let (model, x) = sheet(2, 0.0, 0);
    let s = ModalSettings::default();
    assert_eq!(
        modes(&model, &x[..5], &s).unwrap_err().to_string(),
        "configuration has length 5, expected 3 x nodes = 27"
    );
    let mut y = x.clone();
    y[7] = f64::NAN;
    assert_eq!(
        eigenpairs(&model, &y, &s).unwrap_err().to_string(),
        "configuration entry 7 (node 2, axis y) is not finite (NaN)"
    );
    let mut z = x.clone();
    z[3..6].copy_from_slice(&x[0..3]);
    assert_eq!(
        eigenpairs(&model, &z, &s).unwrap_err().to_string(),
        "cannot assemble the stiffness matrix: bar 0 (nodes [0, 1]) has zero length"
    );
    let few = ModalSettings { count: 6, ..Default::default() };
    assert_eq!(
        modes(&model, &x, &few).unwrap_err().to_string(),
        "invalid modal setting `count` = 6: a modal analysis needs more than the six rigid-body \
         modes"
    );
    // 27 DOF: the window 16.. holds modes, but a window past the computed ones is empty
    let far = ModalSettings {
        stiff_rule: Some(StiffModeRule::PaperZParticipation { first_mode: 40, last_mode: None }),
        ..Default::default()
    };
    assert_eq!(
        modes(&model, &x, &far).unwrap_err().to_string(),
        "stiff-mode window [40, 27] (1-based mode numbers) holds no computed mode cluster: 27 \
         modes computed; raise `count`"
    );
    let short = ModalSettings {
        stiff_rule: Some(StiffModeRule::work_conjugate(vec![1.0; 3])),
        ..Default::default()
    };
    assert_eq!(
        modes(&model, &x, &short).unwrap_err().to_string(),
        "load vector has length 3, expected 3 x nodes = 27"
    );
}

#[test]
fn partial_lowers_the_shift_on_an_indefinite_matrix() {
    // rest lengths 1 % longer than the flat sheet's bars: compressed bars, negative geometric
    // stiffness out of plane, so K has a band of negative eigenvalues (about -18 N/m) and
    // K - sigma I is indefinite for the default shift; the partial solver must lower sigma
    // and still find the lowest modes
    let (mut model, x) = sheet(20, 0.0, 0);
    for b in &mut model.bars {
        b.rest_length *= 1.01;
    }
    let dense = eigenpairs(&model, &x, &settings(EigenSolver::Dense, 30)).unwrap();
    let partial = eigenpairs(&model, &x, &settings(EigenSolver::Partial, 30)).unwrap();
    assert!(dense.values[0] < -10.0);
    assert!(partial.report.factorizations > 1);
    assert!(partial.report.shift.unwrap() < dense.values[0]);
    let thr = dense.report.rigid_threshold;
    for (d, p) in dense.values.iter().zip(&partial.values) {
        assert!((d - p).abs() <= 1e-8 * d.abs().max(thr), "{d} vs {p}");
    }
}

#[test]
fn three_fold_corner_has_double_modes_found_by_both_solvers() {
    let (model, x) = corner(10);
    assert_eq!(model.dof_count(), 3 * 331);
    let dense = modes(&model, &x, &settings(EigenSolver::Dense, 30)).unwrap();
    let partial = modes(&model, &x, &settings(EigenSolver::Partial, 30)).unwrap();
    assert_eq!(partial.solver.solver, EigenSolver::Partial);
    let shape = |a: &ModalAnalysis| {
        a.clusters.iter().map(|c| (c.first_mode, c.multiplicity)).collect::<Vec<_>>()
    };
    assert_eq!(shape(&dense), shape(&partial));
    // like the woven corner of the paper, the first elastic mode (the 7th) is a double
    assert_eq!((dense.flexible.first_mode, dense.flexible.multiplicity), (7, 2));
    // C3 has one- and two-dimensional real irreducible representations
    assert!(dense.clusters.iter().skip(1).all(|c| c.multiplicity <= 2));
    assert!(dense.clusters.iter().filter(|c| c.multiplicity == 2).count() >= 5);
    for (d, p) in dense.eigenvalues.iter().zip(&partial.eigenvalues).skip(6) {
        assert!((d - p).abs() <= 1e-8 * d, "{d} vs {p}");
    }
    println!(
        "corner: flexible {:?}, stiff {:?} ratio {:.1}, lambda_7 / s = {:e}, clusters {:?}",
        dense.flexible,
        (dense.stiff.first_mode, dense.stiff.multiplicity, dense.stiff.score),
        dense.stiff_to_flexible_ratio,
        dense.flexible.eigenvalue / dense.solver.stiffness_scale,
        shape(&dense)
    );
}
