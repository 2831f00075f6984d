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
        let reached = fold_angle(&[i, j, k, l]).unwrap();
        assert!(angle_distance(reached, t) < 1e-12, "built {reached}, target {t}");
    }
    [i, j, k, l]
}

/// `|a - b|` on the circle (angles modulo 2 pi).
fn angle_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    d.min(2.0 * PI - d)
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
    // wing i along +y; wing l folded from -y up to +z (towards the side of -m, m = r_ij x
    // r_kj = -z): the angle closes from pi to pi/2; folded down to -z it opens to 3 pi/2
    let mut q = p;
    q[3] = Vector3::new(0.5, 0.0, 1.0);
    assert!((fold_angle(&q).unwrap() - PI / 2.0).abs() < 1e-15);
    q[3] = Vector3::new(0.5, 0.0, -1.0);
    assert!((fold_angle(&q).unwrap() - 3.0 * PI / 2.0).abs() < 1e-15);
    // swapping the wings (i <-> l) and the axis (j <-> k) is the same hinge seen from the
    // other side: the same angle
    let swapped = [q[3], q[2], q[1], q[0]];
    assert!((fold_angle(&swapped).unwrap() - 3.0 * PI / 2.0).abs() < 1e-15);
    // a wing folded almost onto the other (theta -> 0) and almost through it (theta -> 2 pi)
    q[3] = Vector3::new(0.5, (1e-3f64).cos(), (1e-3f64).sin());
    assert!((fold_angle(&q).unwrap() - 1e-3).abs() < 1e-15);
    q[3].z = -q[3].z;
    assert!((fold_angle(&q).unwrap() - (2.0 * PI - 1e-3)).abs() < 1e-15);
}

/// Hinge nodes `[x_i, x_j, x_k, x_l]` with fold angle `theta`, by construction: axis
/// `j = 0`, `k = c e_x`; wing `i` at axial position `a_i`, distance `d_i` from the axis along
/// `e_y`; wing `l` at axial position `a_l`, distance `d_l` along `(0, cos theta, sin theta)`
/// (`theta = pi`: flat, `l` opposite `i`; `flat_is_pi_and_orientation` pins the sense); then
/// the rigid motion `x -> rot x + shift`. Checks that the angle reached is `theta`.
fn hinge_at(
    theta: f64,
    c: f64,
    wing_i: (f64, f64),
    wing_l: (f64, f64),
    rot: &nalgebra::Rotation3<f64>,
    shift: Vector3<f64>,
) -> [Vector3<f64>; 4] {
    let local = [
        Vector3::new(wing_i.0, wing_i.1, 0.0),
        Vector3::zeros(),
        Vector3::new(c, 0.0, 0.0),
        Vector3::new(wing_l.0, wing_l.1 * theta.cos(), wing_l.1 * theta.sin()),
    ];
    let p = local.map(|v| rot * v + shift);
    let reached = fold_angle(&p).unwrap();
    // round-off of the rigid motion: a few eps of the coordinates over the wing distance
    let size = shift.norm() + c + wing_i.0.abs() + wing_l.0.abs();
    let tol = 1e-13 * size / wing_i.1.min(wing_l.1);
    assert!(angle_distance(reached, theta) <= tol, "built {reached}, target {theta}");
    p
}

/// A random element shape for the finite-difference tests: the fold angle `theta` given,
/// axis length, wing positions along the axis (also beyond its ends) and wing distances
/// random, wing distances scaled by `wing_scale` (`1e-4`: wings nearly collapsed onto the
/// axis, sine of the wing-axis angle about 1e-4), random rigid motion and overall size.
/// Returns the nodes, the shortest length on which the shape varies and the size of the
/// coordinates (the difference step's scale and offset).
fn random_shape(
    rng: &mut ChaCha8Rng,
    theta: f64,
    wing_scale: (f64, f64),
) -> ([Vector3<f64>; 4], f64, f64) {
    let size = if rng.gen_bool(0.5) { 0.013 } else { 1.0 };
    let c = size * rng.gen_range(0.5..2.0);
    let wing_i = (size * rng.gen_range(-0.5..1.5), size * wing_scale.0 * rng.gen_range(0.5..1.5));
    let wing_l = (size * rng.gen_range(-0.5..1.5), size * wing_scale.1 * rng.gen_range(0.5..1.5));
    let rot = nalgebra::Rotation3::from_euler_angles(
        rng.gen_range(-PI..PI),
        rng.gen_range(-1.5..1.5),
        rng.gen_range(-PI..PI),
    );
    let shift = size * Vector3::new(rng.gen_range(-1.0..1.0), 0.5, rng.gen_range(-1.0..1.0));
    let p = hinge_at(theta, c, wing_i, wing_l, &rot, shift);
    let magnitude = p.iter().map(|v| v.amax()).fold(0.0, f64::max);
    // a node moved by h tilts the axis by h / c, which moves a wing's offset from the axis
    // by up to (lever / c) h: the wing distance over that leverage is the length scale
    let lever = [p[0] - p[1], p[0] - p[2], p[3] - p[1], p[3] - p[2]]
        .iter()
        .map(|v| v.norm())
        .fold(c, f64::max);
    (p, wing_i.1.min(wing_l.1).min(c) * c / lever, magnitude)
}

/// Fold angles of the finite-difference tests: within 1e-3 of 0, pi and 2 pi, and random.
fn test_angle(rng: &mut ChaCha8Rng, trial: usize) -> f64 {
    match trial % 6 {
        0 => rng.gen_range(1e-4..1e-3),
        1 => PI + rng.gen_range(-1e-3..1e-3),
        2 => 2.0 * PI - rng.gen_range(1e-4..1e-3),
        3 => PI,
        _ => rng.gen_range(0.05..2.0 * PI - 0.05),
    }
}

/// Relative tolerances of the finite-difference tests (docs/validation.md), gradient and
/// Hessian, for well-shaped elements (every fold angle, also within 1e-3 of 0, pi and 2 pi)
/// and for nearly collapsed wings (sine of the wing-axis angle 1e-3): there a rounding of
/// the coordinates moves the angle by about `eps |x| / (1e-3 |r|)`, a thousand times more,
/// (both wings: a million times), and differences resolve the derivatives only to about
/// 1e-5 (measured worst with this seed: 2.6e-8 and 8.7e-8 well-shaped, 1.7e-5 and 2.1e-5
/// nearly collapsed).
const TOLERANCE: [f64; 2] = [1e-7, 1e-6];
const COLLAPSED_TOLERANCE: [f64; 2] = [1e-4, 1e-4];
/// Entries below this fraction of the largest entry are compared against it (the floor).
const FLOOR: f64 = 1e-3;

#[test]
fn energy_gradient_and_hessian_match_central_differences() {
    use crate::numeric::finite_difference::{
        compare, gradient, jacobian, scaled_floor, step_with_offset,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut worst = [[0.0_f64; 2]; 2];
    for trial in 0..240 {
        let theta = test_angle(&mut rng, trial);
        // wing distances relative to the element size: one of every two shapes has a nearly
        // collapsed wing (i, l or both)
        let wings: (f64, f64) = match (trial / 6) % 4 {
            0 => (1e-3, rng.gen_range(0.3..1.0)),
            1 => (rng.gen_range(0.3..1.0), 1e-3),
            2 => (1e-3, 1e-3),
            _ => (rng.gen_range(0.3..1.0), rng.gen_range(0.3..1.0)),
        };
        let wings = if trial % 48 < 24 { wings } else { (wings.0.max(0.3), wings.1.max(0.3)) };
        let collapsed = usize::from(wings.0.min(wings.1) < 0.01);
        let [tol_g, tol_h] = if collapsed == 1 { COLLAPSED_TOLERANCE } else { TOLERANCE };
        let (p, scale, magnitude) = random_shape(&mut rng, theta, wings);
        let what = format!("trial {trial} (theta {theta}, wings {wings:?})");
        let hinge = Hinge {
            nodes: [0, 1, 2, 3],
            stiffness: rng.gen_range(0.1..10.0),
            rest_angle: theta + rng.gen_range(-0.5..0.5),
            kind: HingeKind::Generic,
            law: HingeLaw::Linear,
        };
        let x: Vec<f64> = p.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
        let h = step_with_offset(scale, magnitude);
        // the element energy: its gradient and Hessian
        let (_, g, k) = hinge.derivatives(&x, true).unwrap();
        let k = k.unwrap();
        let fd = gradient(|y| hinge.derivatives(y, false).unwrap().0, &x, h);
        let m = compare(g.as_slice(), &fd, scaled_floor(g.as_slice(), FLOOR));
        assert!(m.worst <= tol_g, "{what}: energy gradient {m}");
        let grad = |y: &[f64], out: &mut [f64]| {
            out.copy_from_slice(hinge.derivatives(y, false).unwrap().1.as_slice())
        };
        let fd2 = jacobian(grad, &x, 12, h);
        let m2 = compare(k.as_slice(), fd2.as_slice(), scaled_floor(k.as_slice(), FLOOR));
        assert!(m2.worst <= tol_h, "{what}: energy Hessian {m2}");
        // the fold angle itself: its gradient and closed-form Hessian
        let fa = fold_angle_derivatives(&p, true).unwrap();
        let nodes =
            |y: &[f64]| [0, 1, 2, 3].map(|n| Vector3::new(y[3 * n], y[3 * n + 1], y[3 * n + 2]));
        // unwrapped about theta: the differences stay off the cut at 0 = 2 pi
        let angle = |y: &[f64]| {
            let t = fold_angle(&nodes(y)).unwrap();
            t + 2.0 * PI * ((fa.theta - t) / (2.0 * PI)).round()
        };
        let fd = gradient(angle, &x, h);
        let m3 = compare(fa.gradient.as_slice(), &fd, scaled_floor(fa.gradient.as_slice(), FLOOR));
        assert!(m3.worst <= tol_g, "{what}: angle gradient {m3}");
        let angle_grad = |y: &[f64], out: &mut [f64]| {
            out.copy_from_slice(
                fold_angle_derivatives(&nodes(y), false).unwrap().gradient.as_slice(),
            )
        };
        let fd2 = jacobian(angle_grad, &x, 12, h);
        let hess = fa.hessian.unwrap();
        let m4 = compare(hess.as_slice(), fd2.as_slice(), scaled_floor(hess.as_slice(), FLOOR));
        assert!(m4.worst <= tol_h, "{what}: angle Hessian {m4}");
        let w = &mut worst[collapsed];
        w[0] = w[0].max(m.worst).max(m3.worst);
        w[1] = w[1].max(m2.worst).max(m4.worst);
    }
    println!("hinge, worst relative error (gradient, Hessian): well-shaped {:.1e}, {:.1e}; nearly collapsed {:.1e}, {:.1e}",
        worst[0][0], worst[0][1], worst[1][0], worst[1][1]);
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
    let targets = [None, Some(PI), Some(PI - 1e-7), Some(5e-4), Some(2.0 * PI - 5e-4), Some(1.0)];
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
            law: HingeLaw::Linear,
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
            law: HingeLaw::Linear,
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
    let h = flat_unit_hinge();
    let x: Vec<f64> = p.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
    let err = h.derivatives(&x, true).unwrap_err();
    // the kernel does not know its index; the assembly names it
    assert_eq!(
        err.to_string(),
        "hinge (nodes [0, 1, 2, 3]) is collapsed: wing node i lies on the axis line"
    );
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

/// The near-flat law's scalars: `M = dE/dtheta` and `dM/dtheta` by central differences in
/// all three ranges (closing, linear, opening, and across `theta1`, `theta2`); `E`, `M`,
/// `dM/dtheta` continuous at the ends of the linear band; the linear band equal to the
/// linear law bit for bit.
#[test]
fn near_flat_law_moment_and_tangent_match_central_differences() {
    let (k, theta0, theta1) = (0.7, 2.4, 0.6);
    let law = HingeLaw::NearFlat { theta1 };
    let theta2 = 2.0 * PI - theta1;
    let angles = [0.02, 0.1, 0.35, theta1 - 1e-3, theta1 + 1e-3, 2.0, PI, 4.5, theta2 + 1e-3];
    for theta in angles.into_iter().chain([theta2 + 0.3, 2.0 * PI - 0.05]) {
        let (_, m, kt) = law.evaluate(k, theta0, theta);
        // the step resolves tan's curvature (length scale: the distance to 0 or 2 pi)
        let h = 1e-6 * theta.min(2.0 * PI - theta).min(1.0);
        let e = |t: f64| law.evaluate(k, theta0, t).0;
        let mm = |t: f64| law.evaluate(k, theta0, t).1;
        let fd_m = (e(theta + h) - e(theta - h)) / (2.0 * h);
        let fd_k = (mm(theta + h) - mm(theta - h)) / (2.0 * h);
        assert!((fd_m - m).abs() <= 1e-7 * m.abs().max(k), "theta {theta}: M {m} vs {fd_m}");
        assert!((fd_k - kt).abs() <= 1e-6 * kt, "theta {theta}: dM/dtheta {kt} vs {fd_k}");
        assert!(kt >= k, "theta {theta}: the law never softens below k");
    }
    for tb in [theta1, theta2] {
        let (a, b) = (law.evaluate(k, theta0, tb - 1e-12), law.evaluate(k, theta0, tb + 1e-12));
        assert!((a.0 - b.0).abs() <= 1e-11 && (a.1 - b.1).abs() <= 1e-11, "{a:?} {b:?}");
        assert!((a.2 - b.2).abs() <= 1e-9 * k, "tangent jumps at {tb}: {a:?} {b:?}");
    }
    for theta in [theta1, 2.0, PI, theta2] {
        assert_eq!(law.evaluate(k, theta0, theta), HingeLaw::Linear.evaluate(k, theta0, theta));
    }
    // the closed form of the closing branch (Liu & Paulino 2017, eq. 8)
    let theta = 0.2;
    let expected = k * (theta1 - theta0)
        + 2.0 * k * theta1 / PI * (PI * (theta - theta1) / (2.0 * theta1)).tan();
    assert!((law.evaluate(k, theta0, theta).1 - expected).abs() <= 1e-12 * expected.abs());
}

/// The element with the near-flat law: energy gradient and Hessian against central
/// differences of its energy and gradient, with the fold closed beyond `theta1`, opened
/// beyond `theta2` and in the linear band.
#[test]
fn near_flat_hinge_gradient_and_hessian_match_central_differences() {
    use crate::numeric::finite_difference::{
        compare, gradient, jacobian, scaled_floor, step_with_offset,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for trial in 0..60 {
        let theta1 = rng.gen_range(0.4..1.2);
        let theta = match trial % 3 {
            0 => rng.gen_range(0.1..theta1),
            1 => 2.0 * PI - rng.gen_range(0.1..theta1),
            _ => rng.gen_range(theta1..2.0 * PI - theta1),
        };
        let (p, scale, magnitude) = random_shape(&mut rng, theta, (1.0, 1.0));
        let hinge = Hinge {
            nodes: [0, 1, 2, 3],
            stiffness: rng.gen_range(0.1..10.0),
            rest_angle: rng.gen_range(2.0..4.0),
            kind: HingeKind::Generic,
            law: HingeLaw::NearFlat { theta1 },
        };
        let what = format!("trial {trial} (theta {theta}, theta1 {theta1})");
        let x: Vec<f64> = p.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
        let h = step_with_offset(scale, magnitude);
        let (_, g, kk) = hinge.derivatives(&x, true).unwrap();
        let kk = kk.unwrap();
        let fd = gradient(|y| hinge.derivatives(y, false).unwrap().0, &x, h);
        let m = compare(g.as_slice(), &fd, scaled_floor(g.as_slice(), FLOOR));
        assert!(m.worst <= TOLERANCE[0], "{what}: energy gradient {m}");
        let grad = |y: &[f64], out: &mut [f64]| {
            out.copy_from_slice(hinge.derivatives(y, false).unwrap().1.as_slice())
        };
        let fd2 = jacobian(grad, &x, 12, h);
        let m2 = compare(kk.as_slice(), fd2.as_slice(), scaled_floor(kk.as_slice(), FLOOR));
        assert!(m2.worst <= TOLERANCE[1], "{what}: energy Hessian {m2}");
        // the moment is the law's, the Gauss-Newton blocks carry its tangent
        let (_, moment, _) = hinge.values(fold_angle(&p).unwrap());
        assert!((hinge.moment(&x).unwrap() - moment).abs() <= 1e-15 * moment.abs().max(1.0));
    }
}

/// A fold closed by a large moment `M_ext = 20 k`: with the linear law its equilibrium
/// angle `theta0 - M_ext / k` is far below 0 (the wings pass through each other); with the
/// near-flat law `M(theta) = -M_ext` has its root in `(0, theta1)`. Solved by Newton on the
/// element's own law from the rest angle, with the element's moment checked at the root.
#[test]
fn near_flat_law_keeps_a_closing_fold_open_where_the_linear_law_passes_through() {
    let (k, theta0, theta1) = (1e-3, 1.0, std::f64::consts::FRAC_PI_4);
    let load = 20.0 * k;
    assert!(theta0 - load / k < 0.0, "the linear law passes through theta = 0");
    let law = HingeLaw::NearFlat { theta1 };
    let mut theta = theta0;
    for _ in 0..200 {
        let (_, m, kt) = law.evaluate(k, theta0, theta);
        // damped Newton on M(theta) + M_ext = 0, kept in (0, 2 pi)
        let mut next = theta - (m + load) / kt;
        while next <= 0.0 {
            next = 0.5 * (next + theta).max(0.5 * theta);
        }
        theta = next;
    }
    let (_, m, _) = law.evaluate(k, theta0, theta);
    assert!((m + load).abs() <= 1e-12 * load, "residual {}", m + load);
    assert!(theta > 0.0 && theta < theta1, "theta {theta}");
    // the element: a hinge built at that angle carries that moment
    let p = hinge_at(
        theta,
        1.0,
        (0.5, 1.0),
        (0.5, 1.0),
        &nalgebra::Rotation3::identity(),
        Vector3::zeros(),
    );
    let x: Vec<f64> = p.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
    let hinge = Hinge {
        nodes: [0, 1, 2, 3],
        stiffness: k,
        rest_angle: theta0,
        kind: HingeKind::Generic,
        law,
    };
    assert!((hinge.moment(&x).unwrap() + load).abs() <= 1e-9 * load);
    let linear = Hinge { law: HingeLaw::Linear, ..hinge };
    assert!(linear.moment(&x).unwrap() > -load, "the linear law is weaker there");
}

/// A linear hinge of unit stiffness on nodes 0-3, at rest flat (`pi`).
fn flat_unit_hinge() -> Hinge {
    Hinge {
        nodes: [0, 1, 2, 3],
        stiffness: 1.0,
        rest_angle: PI,
        kind: HingeKind::Generic,
        law: HingeLaw::Linear,
    }
}

#[test]
fn the_wing_sine_is_the_sine_of_the_wing_axis_angle_and_zero_on_the_axis() {
    let hinge = flat_unit_hinge();
    // axis j = 0, k = (2, 0, 0); wing i at 30 degrees to the axis, wing l perpendicular
    let (a, b): (f64, f64) = (PI / 6.0, 0.3);
    let i = [3.0 * a.cos(), 3.0 * a.sin(), 0.0];
    let x = |l: [f64; 3]| [i, [0.0; 3], [2.0, 0.0, 0.0], l].concat();
    let s = hinge.wing_sine(&x([2.0, 0.0, -1.5]));
    assert!((s - 0.5).abs() < 1e-15, "{s}");
    // wing l at angle b to the axis (seen from k, it points back along -x), the smaller sine
    let s = hinge.wing_sine(&x([2.0 - b.cos(), 0.0, -b.sin()]));
    assert!((s - b.sin()).abs() < 1e-15, "{s}");
    assert_eq!(hinge.wing_sine(&x([3.0, 0.0, 0.0])), 0.0, "wing l on the axis line");
    assert_eq!(hinge.wing_sine(&x([2.0, 0.0, 0.0])), 0.0, "wing l of zero length");
}
