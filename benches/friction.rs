//! One actuation cycle of the gait model `friction` against one of the stick-slip rule on the
//! woven corner (m = 1 and 4, from the same relaxed shape under the problem file's load), and
//! a 50-cycle path under the rule (issue 12, benchmark). Friction coefficients 0.2, 0.8, 8
//! (docs/friction.md: the rule's sticking pattern holds unloaded and at 20 x, so payload 0
//! here). Run: `cargo bench --bench friction`.

use activeweave::robot::{integrate, FrictionSpec, GaitModel, GaitSpec, Schedule, Stepper};
use activeweave::scene::Problem;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::time::Duration;

fn bench(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut group = c.benchmark_group("gait_cycle");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(100));
    for m in [1usize, 4] {
        let mut p = Problem::default_corner();
        p.robot = p.robot.with_refinement(m);
        let robot = p.assemble_robot().expect("robot").with_payload(0.0).expect("payload");
        let friction = GaitSpec {
            model: GaitModel::Friction,
            friction: Some(FrictionSpec::uniform(0.2, 0.8, 8.0)),
            ..p.gait.clone()
        };
        let heated: Vec<usize> = (0..robot.model.actuators.len()).collect();
        for (name, gait) in [("rule", &p.gait), ("friction", &friction)] {
            let stepper = Stepper::new(&robot, gait, &p.solver.equilibrium).expect("stepper");
            let (loaded, _) = stepper.loaded().expect("loaded");
            group.bench_with_input(BenchmarkId::new(name, m), &m, |b, _| {
                b.iter(|| stepper.cycle(&loaded.positions, &heated).expect("cycle").motion.step)
            });
        }
    }
    group.finish();
    let mut group = c.benchmark_group("path");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(100));
    let p = Problem::default_corner();
    let robot = p.assemble_robot().expect("robot");
    let schedule: Schedule = "both*50".parse().expect("schedule");
    group.bench_function("rule_50_cycles", |b| {
        b.iter(|| {
            let path = integrate(&robot, &p.gait, &schedule, &p.solver.equilibrium, &mut |_| {})
                .expect("path");
            path.records.len()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
