//! Enumeration, rounding + local search, and the Nelder-Mead baseline.

use super::fixtures::{eval, rosenbrock, Fun};
use crate::optimize::{
    enumerate, nearest, nelder_mead, round_and_search, DiscreteError, DiscreteValue, EvalFailure,
    NelderMeadError, NelderMeadSettings, SmoothProblem, Sqp, SqpSettings,
};

/// F = -(x - 0.37)^2 - 2 (y + 0.21)^2 + 0.3 x y subject to x + y <= -0.05 ("budget").
fn smooth(x: &[f64]) -> (f64, Vec<f64>, f64) {
    let (a, b) = (x[0], x[1]);
    let f = -(a - 0.37).powi(2) - 2.0 * (b + 0.21).powi(2) + 0.3 * a * b;
    let g = vec![-2.0 * (a - 0.37) + 0.3 * b, -4.0 * (b + 0.21) + 0.3 * a];
    (f, g, -0.05 - a - b)
}

fn discrete_value(x: &[f64]) -> Result<DiscreteValue, EvalFailure> {
    let (f, _, c) = smooth(x);
    Ok(DiscreteValue { objective: f, violation: (-c).max(0.0), feasible: c >= 0.0, solves: 1 })
}

/// A 21 x 21 grid on [-1, 1]^2 (step 0.1), index i * 21 + j for (x_i, y_j).
fn grid() -> Vec<Vec<f64>> {
    let t = |i: usize| -1.0 + 0.1 * i as f64;
    (0..21).flat_map(|i| (0..21).map(move |j| vec![t(i), t(j)])).collect()
}

/// The 8 grid neighbours.
fn neighbours(index: usize) -> Vec<usize> {
    let (i, j) = ((index / 21) as i64, (index % 21) as i64);
    let mut out = Vec::new();
    for (di, dj) in [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)] {
        let (a, b) = (i + di, j + dj);
        if (0..21).contains(&a) && (0..21).contains(&b) {
            out.push((a * 21 + b) as usize);
        }
    }
    out
}

#[test]
fn rounding_and_local_search_find_the_enumeration_optimum() {
    let points = grid();
    let all = enumerate(&points, |p: &Vec<f64>| discrete_value(p));
    assert_eq!(all.evaluations, 441);
    assert_eq!(all.solves, 441);
    let best = all.best.unwrap();
    // brute force by hand over the feasible candidates
    let by_hand = (0..441)
        .filter(|&i| smooth(&points[i]).2 >= 0.0)
        .fold(None, |b: Option<usize>, i| match b {
            Some(b) if smooth(&points[b]).0 >= smooth(&points[i]).0 => Some(b),
            _ => Some(i),
        })
        .unwrap();
    assert_eq!(best, by_hand);

    let continuous = Fun {
        lower: vec![-1.0; 2],
        upper: vec![1.0; 2],
        constraints: vec!["budget"],
        clusters: vec![],
        f: |x: &[f64]| {
            let (f, g, c) = smooth(x);
            Ok(eval(f, g, vec![(c, vec![-1.0, -1.0])]))
        },
    };
    let sqp = Sqp::new(SqpSettings::default()).unwrap().run(&continuous, &[0.0, 0.0]).unwrap();
    assert!(sqp.feasible && sqp.constraints[0].active, "{:?}", sqp.constraints);
    let local = round_and_search(&points, &sqp.x, None, neighbours, discrete_value).unwrap();
    assert_eq!(local.best, best, "path {:?}", local.path);
    assert_eq!(local.value, all.values[best].clone().unwrap());
    assert!(local.value.objective <= sqp.objective + 1e-12);
    assert!(local.evaluations * 10 < all.evaluations, "{} evaluations", local.evaluations);
    // from a far corner the search walks to the same optimum
    let far = round_and_search(&points, &[-1.0, 1.0], None, neighbours, discrete_value).unwrap();
    assert_eq!(far.best, best);
    assert!(far.path.len() > 5);
}

#[test]
fn ties_go_to_the_lower_index_and_failures_rank_last() {
    let candidates = [0, 1, 2, 3, 4];
    let r = enumerate(&candidates, |&c: &i32| match c {
        0 => Err(EvalFailure::with_solves("diverged", 3)),
        1 => Ok(DiscreteValue { objective: 9.0, violation: 0.5, feasible: false, solves: 1 }),
        _ => Ok(DiscreteValue {
            objective: (c % 2) as f64,
            violation: 0.0,
            feasible: true,
            solves: 1,
        }),
    });
    assert_eq!(r.best, Some(3));
    assert_eq!(r.solves, 7);
    let none = enumerate(&[1], |_| Err::<DiscreteValue, _>(EvalFailure::new("no")));
    assert_eq!(none.best, None);
    assert_eq!(nearest(&[vec![0.0], vec![1.0]], &[0.5], None).unwrap(), 0);
    assert_eq!(nearest(&[], &[0.5], None).unwrap_err(), DiscreteError::NoCandidates);
    let err = round_and_search(&[vec![0.0]], &[0.0], None, |_| vec![7], discrete_value_1d);
    assert_eq!(err.unwrap_err().to_string(), "neighbour 7 of candidate 0 is out of range");
}

fn discrete_value_1d(x: &[f64]) -> Result<DiscreteValue, EvalFailure> {
    Ok(DiscreteValue { objective: -x[0] * x[0], violation: 0.0, feasible: true, solves: 1 })
}

#[test]
fn nelder_mead_reaches_rosenbrock_roughly_and_counts_evaluations() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let counter = AtomicUsize::new(0);
    let base = rosenbrock();
    let p = Fun {
        lower: base.lower.clone(),
        upper: base.upper.clone(),
        constraints: vec![],
        clusters: vec![],
        f: |x: &[f64]| {
            counter.fetch_add(1, Ordering::Relaxed);
            (base.f)(x)
        },
    };
    let r = nelder_mead(&p, &[-1.2, 1.0], &NelderMeadSettings::default()).unwrap();
    assert!((r.x[0] - 1.0).abs() < 1e-3 && (r.x[1] - 1.0).abs() < 2e-3, "{r:?}");
    assert!(r.objective > -1e-6 && r.feasible);
    assert_eq!(r.evaluations, counter.load(Ordering::Relaxed));
    assert_eq!(r.solves, r.evaluations);
    assert!(r.evaluations > 50);
    // the SQP core needs far fewer evaluations on the same problem
    let sqp = Sqp::new(SqpSettings::default()).unwrap().run(&p, &[-1.2, 1.0]).unwrap();
    eprintln!("evaluations: SQP {}, Nelder-Mead {}", sqp.evaluations, r.evaluations);
    assert!(sqp.evaluations * 2 < r.evaluations, "{} vs {}", sqp.evaluations, r.evaluations);
    let bad = NelderMeadSettings { penalty: f64::NAN, ..NelderMeadSettings::default() };
    let err = nelder_mead(&p, &[0.0, 0.0], &bad).unwrap_err();
    assert!(matches!(err, NelderMeadError::Setting { name: "penalty", .. }));
    assert_eq!(p.num_variables(), 2);
}
