//! Tests of the tangent derivatives: every derivative against central differences (Richardson
//! extrapolated, so that the truncation error is O(h^4) and the comparison measures the
//! derivative, not the difference scheme), at seeded random configurations.

use super::*;
use crate::model::element::{fold_angle, Hinge, HingeKind};
use crate::model::{sample, ActiveBar, Assembler, Bar, BarKind, CoilSpring};
use num_dual::{Dual64, HyperDual64};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `(4 D(h/2) - D(h)) / 3` with the central difference `D(h) = (f(h) - f(-h)) / 2h`.
fn richardson<const R: usize, const C: usize>(
    f: impl Fn(f64) -> SMatrix<f64, R, C>,
    h: f64,
) -> SMatrix<f64, R, C> {
    let d = |h: f64| (f(h) - f(-h)) / (2.0 * h);
    (4.0 * d(0.5 * h) - d(h)) / 3.0
}

/// `max |a - b| / max(max |b|, floor)`.
fn relative_error(a: &[f64], b: &[f64], floor: f64) -> f64 {
    let diff = a.iter().zip(b).fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()));
    let scale = b.iter().fold(0.0_f64, |m, q| m.max(q.abs()));
    diff / scale.max(floor)
}

fn random_vec(rng: &mut ChaCha8Rng, n: usize, s: f64) -> Vec<f64> {
    (0..n).map(|_| s * rng.gen_range(-1.0..1.0)).collect()
}

/// A hinge on nodes 0..4 of a random configuration with fold angle `target` (or random).
fn random_hinge(rng: &mut ChaCha8Rng, target: Option<f64>) -> (Hinge, Vec<f64>) {
    let v = |rng: &mut ChaCha8Rng| {
        Vector3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0))
    };
    let j = v(rng);
    let k = j + Vector3::new(1.0, 0.0, 0.0) + 0.3 * v(rng);
    let i = (j + k) * 0.5 + Vector3::new(0.0, 1.0, 0.0) + 0.3 * v(rng);
    let mut l = (j + k) * 0.5 + Vector3::new(0.0, -1.0, 0.0) + 0.3 * v(rng);
    if let Some(t) = target {
        let axis = nalgebra::Unit::new_normalize(k - j);
        for _ in 0..3 {
            let now = fold_angle(&[i, j, k, l]).unwrap();
            let rot = nalgebra::Rotation3::from_axis_angle(&axis, now - t);
            let turned = j + rot * (l - j);
            let rot2 = nalgebra::Rotation3::from_axis_angle(&axis, t - now);
            let other = j + rot2 * (l - j);
            let err = |q: Vector3<f64>| (fold_angle(&[i, j, k, q]).unwrap() - t).abs();
            l = if err(turned) < err(other) { turned } else { other };
        }
        assert!((fold_angle(&[i, j, k, l]).unwrap() - t).abs() < 1e-12);
    }
    let x = [i, j, k, l].iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    let theta0 = fold_angle(&[i, j, k, l]).unwrap() + rng.gen_range(-0.5..0.5);
    let h = Hinge {
        nodes: [0, 1, 2, 3],
        stiffness: rng.gen_range(0.1..10.0),
        rest_angle: theta0,
        kind: HingeKind::Generic,
        law: crate::model::HingeLaw::Linear,
    };
    (h, x)
}

/// Fold angles the hinge tests visit: random, near flat (both sides and exactly pi), and a
/// right angle (where a plain dual `atan2` divides by zero).
fn targets(s: usize) -> Option<f64> {
    use std::f64::consts::{FRAC_PI_2, PI};
    [None, Some(PI), Some(PI - 1e-7), Some(PI + 1e-9), Some(FRAC_PI_2), Some(3.0 * FRAC_PI_2)]
        [s % 6]
}

#[test]
fn generic_fold_angle_and_its_derivatives_match_the_closed_form_kernel() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut worst = [0.0_f64; 3];
    for s in 0..120 {
        let (h, x) = random_hinge(&mut rng, targets(s));
        let (e, g, hess) = h.derivatives(&x, true).unwrap();
        let hess = hess.unwrap();
        let p64: [Vec3f; 4] = std::array::from_fn(|a| std::array::from_fn(|c| x[3 * a + c]));
        let e_generic = hinge_energy_generic(&p64, h.stiffness, h.rest_angle);
        worst[0] = worst[0].max((e_generic - e).abs() / e.abs().max(1e-12));
        let mut g_dual = [0.0; 12];
        let mut h_dual = [0.0; 144];
        for r in 0..12 {
            let q: [[Dual64; 3]; 4] = std::array::from_fn(|a| {
                std::array::from_fn(|c| Dual64::new(x[3 * a + c], f64::from(3 * a + c == r)))
            });
            g_dual[r] = hinge_energy_generic(&q, h.stiffness, h.rest_angle).eps;
            for c in 0..12 {
                let q: [[HyperDual64; 3]; 4] = std::array::from_fn(|a| {
                    std::array::from_fn(|d| {
                        let i = 3 * a + d;
                        HyperDual64::new(x[i], f64::from(i == r), f64::from(i == c), 0.0)
                    })
                });
                h_dual[12 * r + c] = hinge_energy_generic(&q, h.stiffness, h.rest_angle).eps1eps2;
            }
        }
        worst[1] = worst[1].max(relative_error(&g_dual, g.as_slice(), 1e-12));
        let hess_rows: Vec<f64> = (0..144).map(|i| hess[(i / 12, i % 12)]).collect();
        worst[2] = worst[2].max(relative_error(&h_dual, &hess_rows, 1e-12));
    }
    eprintln!("generic hinge kernel vs f64 kernel (energy, gradient, Hessian): {worst:?}");
    // energy, gradient and Hessian of the generic kernel are those of the f64 kernel
    assert!(worst.iter().all(|&w| w < 1e-10), "relative errors {worst:?}");
}

type Vec3f = [f64; 3];

#[test]
fn element_hessian_derivatives_match_central_differences_of_element_hessians() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let h = 1e-3;
    let mut worst = [0.0_f64; 3];
    for s in 0..120 {
        // bar and active bar: random ends, stiffness, stress-free length (tension and compression)
        let x = random_vec(&mut rng, 6, 1.0);
        let v = random_vec(&mut rng, 6, 1.0);
        let bar = Bar {
            nodes: [0, 1],
            stiffness: rng.gen_range(0.1..10.0),
            rest_length: rng.gen_range(0.1..2.0),
            kind: BarKind::Generic,
        };
        let exact = bar_hessian_derivative(&bar, &x, &v).unwrap();
        let fd = richardson(
            |t| {
                let xt: Vec<f64> = x.iter().zip(&v).map(|(a, b)| a + t * b).collect();
                bar.derivatives(&xt, true).unwrap().2.unwrap()
            },
            h,
        );
        // floor: 1e-6 k (the size of dK for a unit motion of a unit bar)
        worst[0] =
            worst[0].max(relative_error(exact.as_slice(), fd.as_slice(), 1e-6 * bar.stiffness));
        let mut act = ActiveBar::new([1, 0], CoilSpring::paper(), rng.gen_range(0.5..2.0));
        act.rest_length = rng.gen_range(0.1..2.0);
        let exact = active_bar_hessian_derivative(&act, &x, &v).unwrap();
        let fd = richardson(
            |t| {
                let xt: Vec<f64> = x.iter().zip(&v).map(|(a, b)| a + t * b).collect();
                act.derivatives(&xt, true).unwrap().2.unwrap()
            },
            h,
        );
        worst[1] = worst[1].max(relative_error(exact.as_slice(), fd.as_slice(), 1e-6 * act.rate()));
        // hinge, including near-flat and right-angle folds
        let (hinge, x) = random_hinge(&mut rng, targets(s));
        let v = random_vec(&mut rng, 12, 1.0);
        let exact = hinge_hessian_derivative(&hinge, &x, &v).unwrap();
        let fd = richardson(
            |t| {
                let xt: Vec<f64> = x.iter().zip(&v).map(|(a, b)| a + t * b).collect();
                hinge.derivatives(&xt, true).unwrap().2.unwrap()
            },
            h,
        );
        worst[2] =
            worst[2].max(relative_error(exact.as_slice(), fd.as_slice(), 1e-6 * hinge.stiffness));
    }
    eprintln!("element dK[v] vs differences (bar, active bar, hinge): {worst:?}");
    assert!(worst.iter().all(|&w| w < 1e-8), "bar, active bar, hinge: {worst:?}");
}

/// A small pre-stressed model: a wobbly 3 x 3 sheet with random rest lengths and angles, two
/// active bars (one hot, pre-stretched), at a random configuration near the reference.
fn prestressed_model(seed: u64) -> (Model, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut model = sample::sheet(3, 1.0, 0.2, 50.0, 2.0);
    for b in &mut model.bars {
        b.rest_length *= 1.0 + rng.gen_range(-0.05..0.05);
    }
    for h in &mut model.hinges {
        h.rest_angle += rng.gen_range(-0.2..0.2);
    }
    let x0 = model.reference_positions();
    let len = |a: usize, b: usize| (node(&x0, a) - node(&x0, b)).norm();
    model.actuators.push(ActiveBar::new([0, 15], CoilSpring::paper(), len(0, 15)));
    let mut hot = ActiveBar::new([3, 12], CoilSpring::paper(), len(3, 12));
    hot.state = ActuatorState::Hot;
    hot.rest_length = 0.8 * len(3, 12);
    model.actuators.push(hot);
    let x = x0.iter().map(|p| p + 0.05 * rng.gen_range(-1.0..1.0)).collect();
    (model, x)
}

fn assembled(model: &Model, x: &[f64], dofs: &DofMap) -> Mat<f64> {
    let asm = Assembler::new(model, dofs.clone());
    let mut values = asm.new_values();
    asm.hessian(model, x, &mut values).unwrap();
    asm.dense(&values)
}

fn flat(m: MatRef<'_, f64>) -> Vec<f64> {
    (0..m.ncols()).flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)])).collect()
}

/// Richardson-extrapolated central difference of the assembled free-DOF Hessian along `t`.
fn assembled_difference(f: impl Fn(f64) -> Mat<f64>, h: f64) -> Mat<f64> {
    let d = |h: f64| (f(h) - f(-h)) * (1.0 / (2.0 * h));
    (d(0.5 * h) * 4.0 - d(h)) * (1.0 / 3.0)
}

#[test]
fn assembled_hessian_derivative_matches_central_differences_on_a_prestressed_model() {
    for seed in 0..4 {
        let (model, x) = prestressed_model(seed);
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let v = random_vec(&mut rng, model.dof_count(), 1.0);
        let mut fixed = vec![false; model.dof_count()];
        for d in [0, 1, 2, 4, 5, 3 * 7 + 2] {
            fixed[d] = seed % 2 == 1;
        }
        let dofs = DofMap::from_fixed(&fixed);
        let exact = hessian_derivative(&model, &x, &v, &dofs).unwrap().to_dense();
        let fd = assembled_difference(
            |t| {
                let xt: Vec<f64> = x.iter().zip(&v).map(|(a, b)| a + t * b).collect();
                assembled(&model, &xt, &dofs)
            },
            1e-3,
        );
        // floor: 1e-6 x the largest bar stiffness (entries of dK are k L0/L^2 for unit motions)
        let err = relative_error(&flat(exact.as_ref()), &flat(fd.as_ref()), 1e-6 * 50.0);
        eprintln!("assembled dK[v] vs differences, seed {seed}: {err:.1e}");
        assert!(err < 1e-7, "seed {seed}: relative error {err:e}");
        // the element-by-element forms agree with the assembled matrix
        let n = model.dof_count();
        let expand = |u: &[f64]| {
            let mut full = vec![0.0; n];
            dofs.add_expanded(&mut full, u, 1.0);
            full
        };
        let nf = dofs.free_count();
        let phi = expand(&random_vec(&mut rng, nf, 1.0));
        let psi = expand(&random_vec(&mut rng, nf, 1.0));
        let (pr, sr) = (dofs.restrict(&phi), dofs.restrict(&psi));
        let reference: f64 =
            (0..nf).map(|i| (0..nf).map(|j| pr[i] * exact[(i, j)] * sr[j]).sum::<f64>()).sum();
        let f = directional_form(&model, &x, &v, &phi, &psi).unwrap();
        assert!((f - reference).abs() <= 1e-12 * reference.abs().max(1.0), "{f} vs {reference}");
        let w = form_gradient(&model, &x, &phi, &psi).unwrap();
        let wv: f64 = w.iter().zip(&v).map(|(a, b)| a * b).sum();
        assert!((wv - reference).abs() <= 1e-12 * reference.abs().max(1.0), "{wv} vs {reference}");
        let block = Mat::from_fn(n, 3, |i, j| [&phi, &psi, &v][j][i]);
        let m = directional_block(&model, &x, &v, block.as_ref()).unwrap();
        assert!((m[(0, 1)] - reference).abs() <= 1e-12 * reference.abs().max(1.0));
        assert_eq!(m[(0, 1)], m[(1, 0)]);
        let f22 = directional_form(&model, &x, &v, &v, &v).unwrap();
        assert!((m[(2, 2)] - f22).abs() <= 1e-12 * f22.abs().max(1.0));
    }
}

#[test]
fn parameter_derivatives_match_central_differences() {
    let (model, x) = prestressed_model(7);
    let dofs = DofMap::all_free(model.dof_count());
    let params = [
        Parameter::BarStiffness(3),
        Parameter::BarRestLength(5),
        Parameter::ActuatorRate(0),
        Parameter::ActuatorRestLength(1),
        Parameter::HingeStiffness(2),
        Parameter::HingeRestAngle(4),
        Parameter::ActuatorEndWeight { actuator: 1, end: 1, node: 0 },
    ];
    for p in params {
        let exact = parameter_hessian(&model, &x, p, &dofs).unwrap().to_dense();
        let set = |m: &mut Model, t: f64| match p {
            Parameter::BarStiffness(i) => m.bars[i].stiffness += t,
            Parameter::BarRestLength(i) => m.bars[i].rest_length += t,
            // the rate is the coil's: scale the shear modulus (K is linear in G)
            Parameter::ActuatorRate(i) => {
                let a = &mut m.actuators[i];
                let k = a.rate();
                a.spring.shear_modulus *= (k + t) / k;
            }
            Parameter::ActuatorRestLength(i) => m.actuators[i].rest_length += t,
            Parameter::HingeStiffness(i) => m.hinges[i].stiffness += t,
            Parameter::HingeRestAngle(i) => m.hinges[i].rest_angle += t,
            Parameter::ActuatorEndWeight { actuator, end, node } => {
                m.actuators[actuator].ends[end].weights_mut()[node] += t
            }
        };
        let fd = assembled_difference(
            |t| {
                let mut m = model.clone();
                set(&mut m, t);
                assembled(&m, &x, &dofs)
            },
            1e-3,
        );
        let err = relative_error(&flat(exact.as_ref()), &flat(fd.as_ref()), 1e-9);
        eprintln!("dK/dp vs differences, {p:?}: {err:.1e}");
        assert!(err < 1e-8, "{p:?}: relative error {err:e}");
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = model.dof_count();
        let (phi, psi) = (random_vec(&mut rng, n, 1.0), random_vec(&mut rng, n, 1.0));
        let reference: f64 =
            (0..n).map(|i| (0..n).map(|j| phi[i] * exact[(i, j)] * psi[j]).sum::<f64>()).sum();
        let f = parameter_form(&model, &x, p, &phi, &psi).unwrap();
        assert!((f - reference).abs() <= 1e-12 * reference.abs().max(1.0), "{p:?}");
        let block = Mat::from_fn(n, 2, |i, j| [&phi, &psi][j][i]);
        let m = parameter_block(&model, &x, p, block.as_ref()).unwrap();
        assert!((m[(1, 0)] - reference).abs() <= 1e-12 * reference.abs().max(1.0), "{p:?}");
    }
    let bad = Parameter::HingeStiffness(model.hinges.len());
    assert_eq!(
        parameter_form(&model, &x, bad, &x, &x).unwrap_err().to_string(),
        format!(
            "parameter {bad:?} is out of range: the model has {} such elements",
            model.hinges.len()
        )
    );
}

#[test]
fn rest_state_change_is_the_derivative_of_the_rest_state() {
    let (mut model, x) = prestressed_model(9);
    model.set_rest_state_to(&x).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let v = random_vec(&mut rng, model.dof_count(), 1.0);
    let change = rest_state_change(&model, &x, &v).unwrap();
    let rest = |t: f64| {
        let mut m = model.clone();
        let xt: Vec<f64> = x.iter().zip(&v).map(|(a, b)| a + t * b).collect();
        m.set_rest_state_to(&xt).unwrap();
        let p = m.parameters();
        let mut all = p.bar_rest;
        all.extend(p.actuator_rest);
        all.extend(p.hinge_rest);
        all
    };
    let h = 1e-4;
    let (rp, rm) = (rest(h), rest(-h));
    let fd: Vec<f64> = rp.iter().zip(&rm).map(|(a, b)| (a - b) / (2.0 * h)).collect();
    let (nb, na) = (model.bars.len(), model.actuators.len());
    let mut exact = vec![0.0; fd.len()];
    for (p, d) in change {
        let slot = match p {
            Parameter::BarRestLength(i) => i,
            Parameter::ActuatorRestLength(i) => nb + i,
            Parameter::HingeRestAngle(i) => nb + na + i,
            other => panic!("unexpected {other:?}"),
        };
        exact[slot] = d;
    }
    // the hot actuator keeps its free length
    assert_eq!(exact[nb + 1], 0.0);
    assert!(exact[nb] != 0.0);
    let err = relative_error(&exact, &fd, 1e-12);
    eprintln!("rest-state change vs differences: {err:.1e}");
    assert!(err < 1e-6, "relative error {err:e}");
}

#[test]
fn collapsed_elements_are_typed_errors_not_nan() {
    let (mut model, mut x) = prestressed_model(4);
    let n = model.dof_count();
    let v = vec![1.0; n];
    // wing node i of the (only) hinge moved onto its axis line (midpoint of j and k)
    model.hinges = vec![model.hinges[2].clone(), model.hinges[3].clone()];
    model.hinges.swap(0, 1);
    let [i, j, k, _] = model.hinges[1].nodes;
    for c in 0..3 {
        x[3 * i + c] = 0.5 * (x[3 * j + c] + x[3 * k + c]);
    }
    let err = directional_form(&model, &x, &v, &v, &v).unwrap_err();
    let DerivativeError::Element(ElementError::CollapsedHinge { index, what, .. }) = err.clone()
    else {
        panic!("{err:?}")
    };
    assert_eq!((index, what), (Some(1), "wing node i lies on the axis line"));
    // a bar whose ends coincide (after moving its second node onto its first)
    let (model2, mut x2) = prestressed_model(4);
    let [a, b] = model2.bars[0].nodes;
    for c in 0..3 {
        x2[3 * b + c] = x2[3 * a + c];
    }
    let err = hessian_derivative(&model2, &x2, &v, &DofMap::all_free(n)).unwrap_err();
    assert!(
        matches!(err, DerivativeError::Element(ElementError::CollapsedBar { index: Some(0), .. })),
        "{err:?}"
    );
    model.hinges.clear();
    let err = directional_form(&model, &x, &v[..5], &v, &v).unwrap_err();
    assert_eq!(err.to_string(), format!("direction v has length 5, expected {n}"));
}
