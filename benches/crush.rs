//! The crush of the woven corner (issue 13): the payload on a level rigid tray ramped from
//! 1 to 1300 x self-weight over 40 geometric levels with ground contact, at m = 1 (form-
//! finding outside the timing). Run: `cargo bench --bench crush`.

use activeweave::robot::{crush, CrushSettings, CrushStop};
use activeweave::scene::Problem;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let robot = Problem::default_corner().assemble_robot().expect("corner");
    let settings = CrushSettings::default();
    let mut group = c.benchmark_group("crush");
    group.sample_size(10);
    group.bench_function("corner_m1_1300x", |b| {
        b.iter(|| {
            let r = crush(&robot, &settings).expect("crush");
            assert_eq!(r.stop, CrushStop::Reached);
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
