//! Eigenvalue sensitivities against differences: simple eigenvalues (central differences,
//! Richardson extrapolated), a double eigenvalue of a symmetric sheet (one-sided differences
//! along chosen directions), and the stability margin of a von Mises truss under load
//! (differences of re-solved equilibria).

use super::*;
use crate::modal::clusters;
use crate::model::{sample, Bar, BarKind};
use crate::sensitivity::tangent_derivative::rest_state_change;
use crate::solve::{solve_static, NewtonSettings, StaticProblem, Supports};
use nalgebra::{DMatrix, DVector, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `(4 D(h/2) - D(h)) / 3`, `D(h) = (f(h) - f(-h)) / 2h`, for vector-valued `f`.
pub(super) fn central(f: impl Fn(f64) -> Vec<f64>, h: f64) -> Vec<f64> {
    let d =
        |h: f64| -> Vec<f64> { f(h).iter().zip(f(-h)).map(|(a, b)| (a - b) / (2.0 * h)).collect() };
    d(0.5 * h).iter().zip(d(h)).map(|(a, b)| (4.0 * a - b) / 3.0).collect()
}

fn random_vec(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect()
}

/// A pre-stressed wobbly sheet at a configuration off its rest shape.
fn prestressed_sheet() -> (Model, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut model = sample::sheet(3, 1.0, 0.2, 20.0, 1.0);
    for b in &mut model.bars {
        b.rest_length *= 1.0 + rng.gen_range(-0.03..0.03);
    }
    for h in &mut model.hinges {
        h.rest_angle += rng.gen_range(-0.1..0.1);
    }
    let x =
        model.reference_positions().iter().map(|p| p + 0.03 * rng.gen_range(-1.0..1.0)).collect();
    (model, x)
}

/// Applies `p += t c` for every weighted parameter.
fn apply(model: &mut Model, parameters: &[(Parameter, f64)], t: f64) {
    for &(p, c) in parameters {
        match p {
            Parameter::BarStiffness(i) => model.bars[i].stiffness += t * c,
            Parameter::BarRestLength(i) => model.bars[i].rest_length += t * c,
            Parameter::ActuatorRate(i) => {
                let a = &mut model.actuators[i];
                let k = a.rate();
                a.spring.shear_modulus *= (k + t * c) / k;
            }
            Parameter::ActuatorRestLength(i) => model.actuators[i].rest_length += t * c,
            Parameter::HingeStiffness(i) => model.hinges[i].stiffness += t * c,
            Parameter::HingeRestAngle(i) => model.hinges[i].rest_angle += t * c,
            Parameter::ActuatorEndWeight { actuator, end, node } => {
                model.actuators[actuator].ends[end].weights_mut()[node] += t * c
            }
        }
    }
}

fn moved(x: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    x.iter().zip(v).map(|(a, b)| a + t * b).collect()
}

#[test]
fn simple_eigenvalue_derivatives_match_central_differences_at_fixed_configuration() {
    let (model, x) = prestressed_sheet();
    let dofs = DofMap::all_free(model.dof_count());
    let (values, vectors) = supported_eigenpairs(&model, &x, &dofs).unwrap();
    let scale = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    // well separated eigenvalues only (relative gap > 1e-2 to both neighbours)
    let simple: Vec<usize> = (1..values.len() - 1)
        .filter(|&i| {
            let gap = (values[i] - values[i - 1]).min(values[i + 1] - values[i]);
            gap > 1e-2 * values[i].abs().max(1e-3 * scale)
        })
        .collect();
    assert!(simple.len() >= 10, "{} simple eigenvalues", simple.len());
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let v = random_vec(&mut rng, model.dof_count());
    let directions = [
        TangentChange::explicit(vec![(Parameter::BarStiffness(3), 1.0)]),
        TangentChange::explicit(vec![
            (Parameter::HingeRestAngle(2), 1.0),
            (Parameter::HingeStiffness(5), 2.0),
        ]),
        TangentChange::explicit(vec![(Parameter::BarRestLength(7), 1.0)]).with_state(v.clone()),
    ];
    let mut worst = 0.0_f64;
    for change in &directions {
        // h balances the truncation error (O(h^4) after extrapolation; 1e-3 leaves 1e-6 along
        // the motion v) and round-off (eps max|lambda| / h)
        let fd = central(
            |t| {
                let mut m = model.clone();
                apply(&mut m, &change.parameters, t);
                let xt = moved(&x, change.state.as_deref().unwrap_or(&vec![0.0; x.len()]), t);
                supported_eigenpairs(&m, &xt, &dofs).unwrap().0
            },
            2.5e-4,
        );
        let mut checked = 0;
        for &i in &simple {
            let phi = vectors.col_as_slice(i);
            let d = simple_eigenvalue_derivative(&model, &x, phi, change).unwrap();
            // modes the direction hardly touches have derivatives at round-off level: skip them
            if d.abs() < 1e-4 * scale {
                continue;
            }
            checked += 1;
            let err = (d - fd[i]).abs() / d.abs();
            worst = worst.max(err);
            assert!(err < 1e-6, "mode {i}: {d} vs {} (relative {err:e})", fd[i]);
        }
        assert!(checked >= 3, "only {checked} modes checked");
    }
    eprintln!("simple eigenvalue derivatives at fixed x: worst relative error {worst:.1e}");
}

/// A von Mises truss: supports 0 and 1 (fixed), apex 2 with its y fixed (the out-of-plane
/// motion is a mechanism), bars of stiffness 1000 N/m, stress-free as built, load `load` (N)
/// on the apex. `skew` moves the apex and one support off the symmetric layout.
fn von_mises(load: Vector3<f64>, skew: f64) -> (Model, Supports) {
    let nodes = vec![
        Vector3::new(-1.0, 0.0, 0.0),
        Vector3::new(1.0, 0.0, skew * 0.5),
        Vector3::new(skew, 0.0, 0.2),
    ];
    let mut model = Model::with_nodes(nodes);
    let x = model.reference_positions();
    for (i, j) in [(0, 2), (1, 2)] {
        let mut b =
            Bar { nodes: [i, j], stiffness: 1000.0, rest_length: 0.0, kind: BarKind::Generic };
        b.rest_length = b.length(&x);
        model.bars.push(b);
    }
    model.add_force(2, load);
    let supports =
        Supports::none().fix(0, [true; 3]).fix(1, [true; 3]).fix(2, [false, true, false]);
    (model, supports)
}

/// The equilibrium by `solve_static`, polished by exact Newton steps to `max|r| <= 1e-13 f`.
fn equilibrium(model: &Model, supports: &Supports) -> Vec<f64> {
    let problem = StaticProblem::loads_from_zero(model, supports);
    polish(model, supports, solve_static(&problem, &NewtonSettings::default()).unwrap().positions)
}

/// Exact Newton steps on the free DOFs from `x` until `max|r| <= 1e-13 f` (force scale `f`),
/// or until the residual, below `1e-10 f`, stops falling by 10x a step (the round-off floor of
/// stiff bars, `8 eps max|x| max k`, is above `1e-13 f` on the corner).
pub(super) fn polish(model: &Model, supports: &Supports, mut x: Vec<f64>) -> Vec<f64> {
    let dofs = supports.dof_map(model);
    let asm = Assembler::new(model, dofs.clone());
    let mut g = vec![0.0; x.len()];
    let mut last = f64::INFINITY;
    for _ in 0..10 {
        let scale = asm.gradient(model, &x, &mut g).unwrap();
        let r = dofs.restrict(&g);
        let rmax = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if rmax <= 1e-13 * scale || (rmax <= 1e-10 * scale && rmax > 0.1 * last) {
            return x;
        }
        last = rmax;
        let du = solve_free(model, &x, &dofs, &r);
        for (&d, u) in dofs.free_dofs().iter().zip(du) {
            x[d] -= u;
        }
    }
    panic!("Newton polish did not converge: max|r| = {last:e}");
}

/// `K^-1 b` on the free DOFs (dense LU).
fn solve_free(model: &Model, x: &[f64], dofs: &DofMap, b: &[f64]) -> Vec<f64> {
    let asm = Assembler::new(model, dofs.clone());
    let mut values = asm.new_values();
    asm.hessian(model, x, &mut values).unwrap();
    let k = asm.dense(&values);
    let nf = dofs.free_count();
    let kn = DMatrix::from_fn(nf, nf, |i, j| k[(i, j)]);
    kn.lu().solve(&DVector::from_column_slice(b)).unwrap().as_slice().to_vec()
}

/// `du/dp` from `K du = -dR/dp` (free DOFs), expanded to all DOFs.
pub(super) fn state_derivative(model: &Model, x: &[f64], dofs: &DofMap, dr_dp: &[f64]) -> Vec<f64> {
    let rhs: Vec<f64> = dofs.restrict(dr_dp).iter().map(|v| -v).collect();
    let du = solve_free(model, x, dofs, &rhs);
    let mut full = vec![0.0; x.len()];
    dofs.add_expanded(&mut full, &du, 1.0);
    full
}

/// `dR/dp` of the residual `R = grad Pi` for a bar's rest length (`-k e` on node j, `+k e` on
/// i) or stiffness (`(L - L0) e` on j, its negative on i).
fn bar_residual_derivative(model: &Model, x: &[f64], p: Parameter) -> Vec<f64> {
    let (i, s) = match p {
        Parameter::BarRestLength(i) => (i, -model.bars[i].stiffness),
        Parameter::BarStiffness(i) => (i, model.bars[i].length(x) - model.bars[i].rest_length),
        other => panic!("not a bar parameter: {other:?}"),
    };
    let [a, b] = model.bars[i].nodes;
    let pos = |n: usize| Vector3::new(x[3 * n], x[3 * n + 1], x[3 * n + 2]);
    let e = (pos(b) - pos(a)).normalize();
    let mut out = vec![0.0; x.len()];
    for c in 0..3 {
        out[3 * b + c] += s * e[c];
        out[3 * a + c] -= s * e[c];
    }
    out
}

#[test]
fn simple_eigenvalue_derivatives_follow_the_moving_equilibrium_of_a_von_mises_truss() {
    let (model, supports) = von_mises(Vector3::new(0.3, 0.0, -1.5), 0.1);
    let dofs = supports.dof_map(&model);
    let x = equilibrium(&model, &supports);
    let (values, vectors) = supported_eigenpairs(&model, &x, &dofs).unwrap();
    assert_eq!(values.len(), 2);
    let mut worst = 0.0_f64;
    for (p, h) in [(Parameter::BarRestLength(0), 1e-4), (Parameter::BarStiffness(1), 1e-1)] {
        let du = state_derivative(&model, &x, &dofs, &bar_residual_derivative(&model, &x, p));
        let change = TangentChange::explicit(vec![(p, 1.0)]).with_state(du);
        let fd = central(
            |t| {
                let mut m = model.clone();
                apply(&mut m, &[(p, 1.0)], t);
                supported_eigenpairs(&m, &equilibrium(&m, &supports), &dofs).unwrap().0
            },
            h,
        );
        for (i, fd_i) in fd.iter().enumerate() {
            let d =
                simple_eigenvalue_derivative(&model, &x, vectors.col_as_slice(i), &change).unwrap();
            let err = (d - fd_i).abs() / d.abs();
            worst = worst.max(err);
            assert!(err < 1e-6, "{p:?} eigenvalue {i}: {d} vs {fd_i} (relative {err:e})");
            // the state term matters: without it the derivative is wrong
            let fixed = TangentChange::explicit(vec![(p, 1.0)]);
            let d0 =
                simple_eigenvalue_derivative(&model, &x, vectors.col_as_slice(i), &fixed).unwrap();
            assert!((d0 - fd_i).abs() > 1e-3 * d.abs(), "{p:?}: state term negligible");
        }
    }
    eprintln!(
        "von Mises truss eigenvalue derivatives (moving state): worst relative error {worst:.1e}"
    );
}

/// The symmetric von Mises truss: vertical load `P` at which the apex snaps (limit point),
/// from `P(z) = 2 k (L0 - L) z / L`, `L = sqrt(1 + z^2)` (golden section on z in (0, 0.2)).
fn limit_load() -> f64 {
    let (k, l0) = (1000.0_f64, (1.0_f64 + 0.04).sqrt());
    let p = |z: f64| {
        let l = (1.0 + z * z).sqrt();
        2.0 * k * (l0 - l) * z / l
    };
    let (mut a, mut b) = (0.0, 0.2);
    let g = 0.5 * (5.0_f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if p(c) > p(d) {
            b = d;
        } else {
            a = c;
        }
    }
    p(0.5 * (a + b))
}

#[test]
fn stability_margin_of_a_von_mises_truss_falls_to_zero_at_the_limit_point() {
    let p_lim = limit_load();
    let mut margins = Vec::new();
    let fractions = [0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 0.97, 0.995];
    for f in fractions {
        let (model, supports) = von_mises(Vector3::new(0.0, 0.0, -f * p_lim), 0.0);
        let dofs = supports.dof_map(&model);
        let x = if f == 0.0 { model.reference_positions() } else { equilibrium(&model, &supports) };
        let margin = stability_margin(&model, &x, &dofs, 1e-8).unwrap();
        assert_eq!(margin.multiplicity(), 1);
        // closed form: the vertical stiffness -dP/dz = 2 k (e_z^2 + (L - L0)/L (1 - e_z^2))
        let z = x[8];
        let (l, l0) = ((1.0 + z * z).sqrt(), 1.04_f64.sqrt());
        let ez2 = z * z / (l * l);
        let closed = 2000.0 * (ez2 + (l - l0) / l * (1.0 - ez2));
        assert!((margin.value() - closed).abs() <= 1e-9 * closed.abs().max(1.0), "{f}");
        margins.push(margin.value());
    }
    assert!(margins.windows(2).all(|w| w[1] < w[0]), "{margins:?}");
    assert!(margins[7] < 0.1 * margins[0], "{margins:?}");
    // near the limit point lambda_min^2 is linear in P: extrapolated from the last two points
    // it vanishes at P_lim
    let (m1, m2) = (margins[6].powi(2), margins[7].powi(2));
    let zero = fractions[6] + (fractions[7] - fractions[6]) * m1 / (m1 - m2);
    assert!((zero - 1.0).abs() < 2e-3, "margin^2 extrapolates to zero at {zero} P_lim");
}

#[test]
fn stability_margin_derivative_with_respect_to_the_load_matches_re_solved_equilibria() {
    let p_lim = limit_load();
    let mut worst = 0.0_f64;
    // symmetric truss under a vertical load, and a skewed one under an inclined load
    for (skew, lateral) in [(0.0, 0.0), (0.1, 0.2)] {
        for f in [0.5, 0.9] {
            let load = |p: f64| Vector3::new(lateral * p, 0.0, -p);
            let (model, supports) = von_mises(load(f * p_lim), skew);
            let dofs = supports.dof_map(&model);
            let x = equilibrium(&model, &supports);
            let margin = stability_margin(&model, &x, &dofs, 1e-8).unwrap();
            // K du/dP = -dR/dP = the load per unit P (R = f_int - f)
            let mut unit = vec![0.0; model.dof_count()];
            unit[6..9].copy_from_slice(load(1.0).as_slice());
            let minus: Vec<f64> = unit.iter().map(|v| -v).collect();
            let du = state_derivative(&model, &x, &dofs, &minus);
            let d = margin.derivative(&model, &x, &TangentChange::state(du)).unwrap().values[0];
            let fd = central(
                |t| {
                    let (m, s) = von_mises(load(f * p_lim + t), skew);
                    vec![stability_margin(&m, &equilibrium(&m, &s), &dofs, 1e-8).unwrap().value()]
                },
                1e-3 * p_lim,
            )[0];
            let err = (d - fd).abs() / d.abs();
            worst = worst.max(err);
            if skew == 0.0 {
                assert!(d < 0.0, "the margin of the symmetric truss falls with the load");
            }
            assert!(err < 1e-6, "skew {skew}, P = {f} P_lim: {d} vs {fd} (relative {err:e})");
        }
    }
    eprintln!("stability margin d/dP vs re-solved equilibria: worst relative error {worst:.1e}");
}

/// The 2 x 2 sheet of `sample::sheet` with every diagonal through the centre node: flat, its
/// pattern has the square's four-fold symmetry, so eigenvalues come in pairs.
fn symmetric_sheet() -> (Model, Vec<f64>) {
    let model = sample::sheet(2, 1.0, 0.0, 20.0, 1.0);
    let x = model.reference_positions();
    (model, x)
}

#[test]
fn double_eigenvalue_directional_derivatives_match_one_sided_differences() {
    let (model, x) = symmetric_sheet();
    let dofs = DofMap::all_free(model.dof_count());
    let (values, vectors) = supported_eigenpairs(&model, &x, &dofs).unwrap();
    let scale = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let doubles: Vec<Cluster> = clusters(&values, 1e-9, 1e-9 * scale)
        .into_iter()
        .filter(|c| c.multiplicity == 2 && c.mean > 1e-6 * scale)
        .collect();
    assert!(doubles.len() >= 3, "double eigenvalues: {doubles:?}");
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let v = random_vec(&mut rng, model.dof_count());
    let mut shape = TangentChange::explicit(rest_state_change(&model, &x, &v).unwrap());
    shape.state = Some(v.clone());
    let directions = [
        TangentChange::explicit(vec![(Parameter::HingeStiffness(0), 1.0)]),
        TangentChange::explicit(vec![
            (Parameter::BarStiffness(2), 3.0),
            (Parameter::HingeStiffness(5), -1.0),
        ]),
        shape,
    ];
    let one_sided = |change: &TangentChange, t: f64| -> Vec<f64> {
        let mut m = model.clone();
        apply(&mut m, &change.parameters, t);
        let xt = match &change.state {
            Some(v) => {
                // the rest shape itself moves: the rest state follows it
                let xt = moved(&x, v, t);
                m.set_rest_state_to(&xt).unwrap();
                xt
            }
            None => x.clone(),
        };
        supported_eigenpairs(&m, &xt, &dofs).unwrap().0
    };
    let mut worst = 0.0_f64;
    let mut split = 0;
    for change in &directions {
        let t = 1e-4;
        let (l1, l2) = (one_sided(change, t), one_sided(change, 0.5 * t));
        let derivatives: Vec<ClusterDerivative> = doubles
            .iter()
            .map(|c| cluster_derivative(&model, &x, vectors.subcols(c.first_mode - 1, 2), change))
            .collect::<Result<_, _>>()
            .unwrap();
        let dir_max =
            derivatives.iter().flat_map(|d| d.values.iter()).fold(0.0_f64, |m, v| m.max(v.abs()));
        // round-off of the differences: eigenvalues to about 10 eps max|lambda|, combined
        // with weights of size 5/t
        let noise = 50.0 * f64::EPSILON * scale / t;
        for (c, cd) in doubles.iter().zip(&derivatives) {
            let mu_scale = cd.values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (k, i) in c.indices().enumerate() {
                // Richardson on one-sided differences: 2 D(t/2) - D(t) = mu + O(t^2)
                let d = |l: &[f64], t: f64| (l[i] - values[i]) / t;
                let fd = 2.0 * d(&l2, 0.5 * t) - d(&l1, t);
                if mu_scale <= 1e-12 * dir_max {
                    // a cluster the direction does not touch: the differences are round-off
                    assert!(fd.abs() <= noise, "cluster {c:?}: mu = 0 vs {fd} (noise {noise:e})");
                    continue;
                }
                let err = (cd.values[k] - fd).abs() / mu_scale;
                worst = worst.max(err);
                assert!(
                    err < 1e-6,
                    "cluster {c:?}, branch {k}: {} vs {fd} ({err:e})",
                    cd.values[k]
                );
            }
            if cd.values[1] - cd.values[0] > 1e-2 * mu_scale {
                split += 1;
                // the diagonal of M (derivatives of the fixed basis vectors) is not the answer
                let diag = [cd.matrix[(0, 0)], cd.matrix[(1, 1)]];
                assert!(diag.iter().any(|d| (d - cd.values[0]).abs() > 1e-6 * mu_scale));
            }
            let trace = cd.matrix[(0, 0)] + cd.matrix[(1, 1)];
            assert!((trace - cd.values[0] - cd.values[1]).abs() <= 1e-12 * mu_scale.max(1.0));
        }
    }
    assert!(split >= 3, "directions that split a double eigenvalue: {split}");
    eprintln!("double eigenvalue directional derivatives: worst relative error {worst:.1e}");
}

#[test]
fn track_cluster_follows_modes_by_mac() {
    let (model, x) = symmetric_sheet();
    let dofs = DofMap::all_free(model.dof_count());
    let (values, vectors) = supported_eigenpairs(&model, &x, &dofs).unwrap();
    let scale = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let cl = clusters(&values, 1e-9, 1e-9 * scale);
    let double = *cl.iter().find(|c| c.multiplicity == 2 && c.mean > 1e-6 * scale).unwrap();
    // any basis of the double cluster's span is the same cluster
    let (c, s) = (0.6, 0.8);
    let a = vectors.subcols(double.first_mode - 1, 2);
    let rotated = Mat::from_fn(a.nrows(), 2, |i, j| {
        if j == 0 {
            c * a[(i, 0)] + s * a[(i, 1)]
        } else {
            -s * a[(i, 0)] + c * a[(i, 1)]
        }
    });
    let t = track_cluster(rotated.as_ref(), vectors.as_ref(), &cl).unwrap();
    assert_eq!(t.cluster, double);
    assert!((t.score - 1.0).abs() < 1e-12 && t.runner_up < 1e-12, "{t:?}");
    // a simple elastic mode of a perturbed design, with the new modes in another order
    let (pm, px) = prestressed_sheet();
    let dofs = DofMap::all_free(pm.dof_count());
    let (v0, m0) = supported_eigenpairs(&pm, &px, &dofs).unwrap();
    let mut p2 = pm.clone();
    p2.hinges[3].stiffness *= 1.01;
    p2.bars[1].stiffness *= 0.99;
    let (v1, m1) = supported_eigenpairs(&p2, &px, &dofs).unwrap();
    let n = m1.ncols();
    let order: Vec<usize> = (0..n).rev().collect();
    let shuffled = Mat::from_fn(m1.nrows(), n, |i, j| m1[(i, order[j])]);
    let shuffled_values: Vec<f64> = order.iter().map(|&j| v1[j]).collect();
    let singles: Vec<Cluster> = (0..n)
        .map(|j| Cluster {
            first_mode: j + 1,
            multiplicity: 1,
            mean: shuffled_values[j],
            spread: 0.0,
        })
        .collect();
    let target = 20;
    let t = track_cluster(m0.subcols(target, 1), shuffled.as_ref(), &singles).unwrap();
    assert_eq!(order[t.cluster.first_mode - 1], target, "{t:?}");
    assert!(t.score > 0.99 && t.runner_up < 0.05, "{t:?}");
    assert!((t.cluster.mean - v0[target]).abs() < 0.05 * v0[target].abs());
    assert!((mac(m0.col_as_slice(target), m1.col_as_slice(target)) - t.score).abs() < 1e-12);
}

#[test]
fn length_errors_name_the_vector() {
    let (model, x) = symmetric_sheet();
    let phi = vec![0.0; 5];
    let err = simple_eigenvalue_derivative(&model, &x, &phi, &TangentChange::state(vec![0.0; 5]))
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        format!("mode block rows has length 5, expected {}", model.dof_count())
    );
}

#[test]
fn sparse_margin_solver_finds_a_negative_margin_past_the_limit_point() {
    // the apex pushed below its snap-through height: the vertical stiffness is negative
    let (model, supports) = von_mises(Vector3::zeros(), 0.0);
    let dofs = supports.dof_map(&model);
    let mut x = model.reference_positions();
    x[8] = 0.05;
    let dense = stability_margin_with(&model, &x, &dofs, 1e-8, MarginSolver::Dense).unwrap();
    let settings = LowestSettings { count: 1, guard: 1, ..Default::default() };
    let sparse =
        stability_margin_with(&model, &x, &dofs, 1e-8, MarginSolver::Sparse(settings)).unwrap();
    let (l, l0) = ((1.0_f64 + 0.0025).sqrt(), 1.04_f64.sqrt());
    let closed = 2000.0 * (0.0025 / (l * l) + (l - l0) / l * (1.0 - 0.0025 / (l * l)));
    assert!(closed < 0.0);
    assert!((dense.value() - closed).abs() <= 1e-10 * closed.abs());
    assert!((sparse.value() - closed).abs() <= 1e-9 * closed.abs(), "{}", sparse.value());
}

#[test]
fn margin_solvers_check_the_configuration_length() {
    let (model, supports) = von_mises(Vector3::zeros(), 0.0);
    let dofs = supports.dof_map(&model);
    let x = vec![0.0; 4];
    let expected = "configuration x has length 4, expected 9";
    assert_eq!(supported_eigenpairs(&model, &x, &dofs).unwrap_err().to_string(), expected);
    let s = LowestSettings::default();
    assert_eq!(lowest_eigenpairs(&model, &x, &dofs, &s).unwrap_err().to_string(), expected);
}
