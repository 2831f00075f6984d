//! The design optimizer against exhaustive enumeration on the same candidates (issue 11):
//! the paper's corner at 70 x self-weight, both SMA ends free within a square of the paper's
//! holes (81 hole pairs), the eigenvalue-gap, wire-stress, pre-stretch and end-distance
//! constraints on. Prints walks and equilibrium states of each method once, then times
//! them:
//! * `sqp_holes`: 2-start SQP, rounded to holes and polished by the neighbour search;
//! * `enumerate`: every hole pair.
//!
//! Run: `cargo bench --bench optimize` (numbers in docs/performance.md).

use activeweave::design::{optimize, RobotDesign};
use activeweave::scene::optimize::Method;
use activeweave::scene::Problem;
use criterion::{criterion_group, criterion_main, Criterion};

fn study() -> Problem {
    let text = std::fs::read_to_string("problems/optimize_corner.toml").expect("problem");
    let mut p =
        Problem::from_toml(&text, std::path::Path::new("optimize_corner.toml")).expect("toml");
    let spec = p.optimize.as_mut().expect("[optimize]");
    spec.starts = 2;
    spec.holes = true;
    for (v, [lo, hi]) in
        spec.variables.iter_mut().zip([[0.0, 2.0], [2.0, 4.0], [0.0, 2.0], [1.0, 3.0]])
    {
        v.lower = Some(lo);
        v.upper = Some(hi);
    }
    p
}

fn bench(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let design = RobotDesign::new(&study()).expect("design");
    for method in [Method::Sqp, Method::Enumerate] {
        let r = optimize(&design, method, &|_, _| {}).expect("search");
        println!(
            "{method:?}: best {:.6} mm at {:?}, {} walks, {} equilibrium states, {:.2} s",
            r.best.objective, r.best.variables, r.evaluations, r.solves, r.seconds
        );
    }
    let mut group = c.benchmark_group("optimize");
    group.sample_size(10);
    group.bench_function("sqp_holes", |b| {
        b.iter(|| optimize(&design, Method::Sqp, &|_, _| {}).expect("sqp"))
    });
    group.bench_function("enumerate", |b| {
        b.iter(|| optimize(&design, Method::Enumerate, &|_, _| {}).expect("enumerate"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
