//! One full compression cycle of the woven corner (plate from the top of the rest shape to
//! `to` of its height and back, ground and plate contact; issue 13, benchmark) at m = 1:
//! to 0.85 H in 3 plate steps per stroke, and to the paper's quarter height in 10 (before
//! the step program's default went from 1e-10 to 1e-12 that stopped at 0.325 H,
//! docs/robustness.md).
//! m = 4 (1261 nodes) is timed by `cargo run --release --example compress_probe -- 4 3 60
//! 0.85` (one run; docs/performance.md).
//! Run: `cargo bench --bench compression`.

use activeweave::robot::{compress, CompressionSpec};
use activeweave::scene::Problem;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::time::Duration;

fn bench(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut group = c.benchmark_group("compression_cycle");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(100));
    let m = 1;
    let mut p = Problem::default_corner();
    p.robot = p.robot.with_refinement(m);
    let robot = p.assemble_robot().expect("robot");
    let spec = CompressionSpec { to: 0.85, cycles: 1, increments: 3, ..Default::default() };
    let newton = p.solver.equilibrium.clone();
    group.bench_with_input(BenchmarkId::new("corner_to_0.85", m), &m, |b, _| {
        b.iter(|| compress(&robot, &spec, &newton).map(|c| c.peak_force).ok())
    });
    let quarter = CompressionSpec { to: 0.25, cycles: 1, increments: 10, ..Default::default() };
    group.bench_with_input(BenchmarkId::new("corner_to_0.25", m), &m, |b, _| {
        b.iter(|| compress(&robot, &quarter, &newton).map(|c| c.peak_force).ok())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
