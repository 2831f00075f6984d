//! Tests of the hinge kernel, with the straightforward reference formulas they compare to.

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_hinge(rng: &mut ChaCha8Rng, target: Option<f64>) -> [Vector3<f64>; 4] {
    let mut r = || -> Vector3<f64> {
        Vector3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0))
    };
    let j = r();
    let k = j + Vector3::new(1.0, 0.0, 0.0) + 0.3 * r();
    let i = (j + k) * 0.5 + Vector3::new(0.0, 1.0, 0.0) + 0.3 * r();
    let mut l = (j + k) * 0.5 + Vector3::new(0.0, -1.0, 0.0) + 0.3 * r();
    if let Some(t) = target {
        // rotate l about the axis so that the angle is exactly t
        let axis = (k - j).normalize();
        let now = fold_angle(&[i, j, k, l]).unwrap();
        let rot =
            nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), now - t);
        let p = l - j;
        l = j + rot * p;
        let got = fold_angle(&[i, j, k, l]).unwrap();
        if (got - t).abs() > 1e-9 {
            let rot = nalgebra::Rotation3::from_axis_angle(
                &nalgebra::Unit::new_normalize(axis),
                2.0 * (t - now),
            );
            l = j + rot * (l - j);
        }
    }
    [i, j, k, l]
}

fn perturbed(p: &[Vector3<f64>; 4], dof: usize, h: f64) -> [Vector3<f64>; 4] {
    let mut q = *p;
    q[dof / 3][dof % 3] += h;
    q
}

#[test]
fn flat_is_pi_and_orientation() {
    let p = [
        Vector3::new(0.5, 1.0, 0.0),
        Vector3::zeros(),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.5, -1.0, 0.0),
    ];
    assert!((fold_angle(&p).unwrap() - PI).abs() < 1e-15);
    let mut q = p;
    q[3] = Vector3::new(0.5, 0.0, 1.0); // wing l folded up by 90 degrees
    let t = fold_angle(&q).unwrap();
    assert!((t - PI / 2.0).abs() < 1e-14 || (t - 3.0 * PI / 2.0).abs() < 1e-14, "{t}");
}

#[test]
fn gradient_and_hessian_match_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let targets = [None, Some(PI), Some(PI - 1e-7), Some(0.05), Some(2.0 * PI - 0.05), Some(1.0)];
    for trial in 0..200 {
        let p = random_hinge(&mut rng, targets[trial % targets.len()]);
        let fa = fold_angle_derivatives(&p, true).unwrap();
        let h = 1e-6;
        let hess = fa.hessian.unwrap();
        for d in 0..12 {
            let tp = fold_angle(&perturbed(&p, d, h)).unwrap();
            let tm = fold_angle(&perturbed(&p, d, -h)).unwrap();
            let mut diff = tp - tm;
            if diff > PI {
                diff -= 2.0 * PI;
            } else if diff < -PI {
                diff += 2.0 * PI;
            }
            let fd = diff / (2.0 * h);
            assert!(
                (fd - fa.gradient[d]).abs() < 1e-7 * (1.0 + fa.gradient[d].abs()),
                "trial {trial} dof {d}: fd {fd} vs {}",
                fa.gradient[d]
            );
            let gp = fold_angle_derivatives(&perturbed(&p, d, h), false).unwrap().gradient;
            let gm = fold_angle_derivatives(&perturbed(&p, d, -h), false).unwrap().gradient;
            for e in 0..12 {
                let fd2 = (gp[e] - gm[e]) / (2.0 * h);
                assert!(
                    (fd2 - hess[(e, d)]).abs() < 1e-6 * (1.0 + hess[(e, d)].abs()),
                    "trial {trial} H[{e},{d}]: fd {fd2} vs {}",
                    hess[(e, d)]
                );
            }
        }
    }
}

/// Four random points: wing projections anywhere along (and beyond) the axis.
fn random_general(rng: &mut ChaCha8Rng) -> [Vector3<f64>; 4] {
    let mut r = || -> Vector3<f64> {
        Vector3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0))
    };
    [r(), r(), r(), r()]
}

#[test]
fn optimized_hessian_equals_the_closed_form() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let targets = [None, Some(PI), Some(PI - 1e-7), Some(0.05), Some(2.0 * PI - 0.05), Some(1.0)];
    let mut checked = 0;
    for trial in 0..3000 {
        let mut p = if trial % 3 == 2 {
            random_general(&mut rng)
        } else {
            random_hinge(&mut rng, targets[trial % targets.len()])
        };
        // woven-corner scale (13 mm squares, 0.1 m from the origin) on every other trial
        if trial % 2 == 1 {
            let shift = Vector3::new(0.1, -0.05, 0.07);
            p = p.map(|v| 0.013 * v + shift);
        }
        let Ok(reference) = closed_form_hessian(&p) else { continue };
        let documented = documented_angle(&p);
        let mut d = fold_angle(&p).unwrap() - documented;
        if d > PI {
            d -= 2.0 * PI;
        } else if d < -PI {
            d += 2.0 * PI;
        }
        assert!(d.abs() <= 1e-14, "trial {trial}: angle {d:e} off the documented formula");
        let fa = fold_angle_derivatives(&p, true).unwrap();
        let h = fa.hessian.unwrap();
        let scale = reference.amax();
        let err = (h - reference).amax();
        assert!(err <= 1e-12 * scale, "trial {trial}: |H - H_ref| = {err:e}, |H_ref| = {scale:e}");
        assert_eq!(h, h.transpose(), "trial {trial}: not exactly symmetric");
        // the element matrix k g g^T + k dt H of Hinge::derivatives, against the reference
        let hinge = Hinge {
            nodes: [0, 1, 2, 3],
            stiffness: rng.gen_range(0.1..10.0),
            rest_angle: fa.theta + rng.gen_range(-0.5..0.5),
            kind: HingeKind::Generic,
        };
        let x: Vec<f64> = p.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
        let (e, g, k) = hinge.derivatives(&x, true).unwrap();
        let k = k.unwrap();
        let (kk, dt) = (hinge.stiffness, fa.theta - hinge.rest_angle);
        let k_ref = kk * fa.gradient * fa.gradient.transpose() + (kk * dt) * reference;
        let err = (k - k_ref).amax();
        assert!(err <= 1e-12 * k_ref.amax(), "trial {trial}: element matrix {err:e}");
        let asym = (k - k.transpose()).amax();
        assert!(asym <= 1e-15 * k_ref.amax(), "trial {trial}: element matrix asymmetry {asym:e}");
        assert_eq!(e, 0.5 * kk * dt * dt);
        let g_ref = (kk * dt) * fa.gradient;
        assert!((g - g_ref).amax() <= 1e-15 * g_ref.amax());
        let (e2, g2, none) = hinge.derivatives(&x, false).unwrap();
        assert!(none.is_none());
        assert_eq!((e2, g2), (e, g));
        checked += 1;
    }
    assert!(checked > 2900, "{checked}");
}

#[test]
fn gauss_newton_blocks_are_the_exact_blocks_without_the_curvature_term() {
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    for trial in 0..500 {
        let p = random_hinge(&mut rng, None);
        let x: Vec<f64> = p.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
        let fa = fold_angle_derivatives(&p, true).unwrap();
        let hinge = Hinge {
            nodes: [0, 1, 2, 3],
            stiffness: rng.gen_range(0.1..10.0),
            rest_angle: fa.theta + rng.gen_range(-1.0..1.0),
            kind: HingeKind::Generic,
        };
        let mut exact = [[Matrix3::zeros(); 4]; 4];
        let mut gn = [[Matrix3::zeros(); 4]; 4];
        let eg = hinge.tangent_blocks(&x, &mut exact).unwrap();
        let eg2 = hinge.gauss_newton_blocks(&x, &mut gn).unwrap();
        assert_eq!(eg, eg2, "trial {trial}: energy and gradient");
        let kdt = hinge.stiffness * (fa.theta - hinge.rest_angle);
        let h = fa.hessian.unwrap();
        let mut m = SMatrix::<f64, 12, 12>::zeros();
        for a in 0..4 {
            for b in 0..4 {
                let curvature = kdt * h.fixed_view::<3, 3>(3 * a, 3 * b);
                let err = (exact[a][b] - curvature - gn[a][b]).amax();
                assert!(err <= 1e-12 * exact[a][b].amax().max(1.0), "trial {trial}: {a}{b}");
                m.fixed_view_mut::<3, 3>(3 * a, 3 * b).copy_from(&gn[a][b]);
            }
        }
        let min_eig = m.symmetric_eigenvalues().min();
        assert!(min_eig >= -1e-12 * m.amax(), "trial {trial}: eigenvalue {min_eig}");
    }
}

#[test]
fn collapsed_wing_is_reported_not_nan() {
    let p = [
        Vector3::new(0.5, 0.0, 0.0),
        Vector3::zeros(),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.5, -1.0, 0.0),
    ];
    assert_eq!(fold_angle(&p), Err(Collapse::WingI));
    let h = Hinge { nodes: [0, 1, 2, 3], stiffness: 1.0, rest_angle: PI, kind: HingeKind::Generic };
    let x: Vec<f64> = p.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
    let err = h.derivatives(&x, true).unwrap_err();
    assert_eq!(err.to_string(), "hinge 18446744073709551615 (nodes [0, 1, 2, 3]) is collapsed: wing node i lies on the axis line");
    assert_eq!(
        err.at(4).to_string(),
        "hinge 4 (nodes [0, 1, 2, 3]) is collapsed: wing node i lies on the axis line"
    );
}

/// The fold angle exactly as in the module documentation: the reference for [`angle_of`].
fn documented_angle(p: &[Vector3<f64>; 4]) -> f64 {
    let [xi, xj, xk, xl] = *p;
    let (r_ij, r_kj, r_kl) = (xi - xj, xk - xj, xk - xl);
    let (m, n) = (r_ij.cross(&r_kj), r_kj.cross(&r_kl));
    let t = (m.cross(&n).dot(&r_kj) / r_kj.norm()).atan2(m.dot(&n));
    if t < 0.0 {
        t + 2.0 * PI
    } else {
        t
    }
}

/// Closed-form Hessian exactly as in the module documentation (Liu & Paulino 2017), assembled
/// into a 12 x 12 matrix and symmetrized: the reference for the optimized blocks.
fn closed_form_hessian(p: &[Vector3<f64>; 4]) -> Result<SMatrix<f64, 12, 12>, Collapse> {
    let f = frame(p)?;
    let Frame { r_ij, r_kj, r_kl, m, n, c, .. } = f;
    let mm = m.norm_squared();
    let nn = n.norm_squared();
    let c2 = c * c;
    let gi = (c / mm) * m;
    let gl = (-c / nn) * n;
    let a = r_ij.dot(&r_kj) / c2;
    let b = r_kl.dot(&r_kj) / c2;
    let m4 = mm * mm;
    let n4 = nn * nn;
    let h_ii = -(c / m4) * sym(&m, &r_kj.cross(&m));
    let h_ll = (c / n4) * sym(&n, &r_kj.cross(&n));
    let h_ik = m * r_kj.transpose() / (mm * c) + (c / m4) * sym(&m, &r_ij.cross(&m));
    let h_ij = -m * r_kj.transpose() / (mm * c) + (c / m4) * sym(&m, &(r_kj - r_ij).cross(&m));
    let h_lj = n * r_kj.transpose() / (nn * c) - (c / n4) * sym(&n, &r_kl.cross(&n));
    let h_lk = -n * r_kj.transpose() / (nn * c) - (c / n4) * sym(&n, &(r_kj - r_kl).cross(&n));
    let da_j = ((2.0 * a - 1.0) * r_kj - r_ij) / c2;
    let db_j = (2.0 * b * r_kj - r_kl) / c2;
    let da_k = (r_ij - 2.0 * a * r_kj) / c2;
    let db_k = ((1.0 - 2.0 * b) * r_kj + r_kl) / c2;
    let h_jj = gi * da_j.transpose() + (a - 1.0) * h_ij - gl * db_j.transpose() - b * h_lj;
    let h_jk = gi * da_k.transpose() + (a - 1.0) * h_ik - gl * db_k.transpose() - b * h_lk;
    let h_kk = gl * db_k.transpose() + (b - 1.0) * h_lk - gi * da_k.transpose() - a * h_ik;
    // blocks[row][col], node order i, j, k, l
    let z = Matrix3::zeros();
    let blocks = [
        [h_ii, h_ij, h_ik, z],
        [h_ij.transpose(), h_jj, h_jk, h_lj.transpose()],
        [h_ik.transpose(), h_jk.transpose(), h_kk, h_lk.transpose()],
        [z, h_lj, h_lk, h_ll],
    ];
    let mut h = SMatrix::<f64, 12, 12>::zeros();
    for (r, row) in blocks.iter().enumerate() {
        for (s, blk) in row.iter().enumerate() {
            h.fixed_view_mut::<3, 3>(3 * r, 3 * s).copy_from(blk);
        }
    }
    // H_jj and H_kk are symmetric only up to round-off; restore exact symmetry.
    Ok((h + h.transpose()) * 0.5)
}
