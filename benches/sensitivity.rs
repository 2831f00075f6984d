//! Cost of the adjoint gradient of the step against the step evaluation itself (issue 10):
//! for the corner at m = 1, 2, 4 (rest shape assembled once, as an optimizer would):
//! * `walk`: one evaluation of the step (loading and two cycles);
//! * `walk_and_step_gradient`: the same walk plus the adjoint gradient of the step alone
//!   with respect to every parameter of `Parameter::all` (issue 10's target);
//! * `walk_and_gradient`: the same walk plus the adjoint gradient of the ten state
//!   functionals (step, L1, theta1, theta2, front and back advance, apex height, SMA pull and
//!   stress, energy; the two eigenvalue functionals need eigen solves of their own) with
//!   respect to every parameter (free length with coupled and with fixed coils, installed
//!   length, wire and coil diameters, the four face coordinates of the SMA ends, payload, load
//!   centre x and y);
//! * `central_differences`: the step's gradient by central differences (two walks per
//!   parameter; one-sided, with one extra walk, at a bound or a kink).
//!
//! * `friction_walk`, `friction_walk_and_gradient` (m = 1): the same for the gait model
//!   `friction` (20 x self-weight, `mu = 0.02, 0.8, 8`, where the paper's rule holds; two
//!   cycles), the adjoint through the contact halves with their active sets held.
//!
//! Run: `cargo bench --bench sensitivity` (ratios in docs/performance.md); the friction
//! case alone: `cargo bench --bench sensitivity -- friction`.

use activeweave::robot::{walk, FrictionSpec, GaitModel};
use activeweave::scene::{Problem, RobotSpec};
use activeweave::sensitivity::design::Side;
use activeweave::sensitivity::{gait_gradient, Functional, Parameter};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn bench(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut group = c.benchmark_group("sensitivity");
    group.sample_size(10);
    for m in [1usize, 2, 4] {
        let mut problem = Problem::default_corner();
        if let RobotSpec::Corner(spec) = &mut problem.robot {
            spec.refinement = m;
        }
        let robot = problem.assemble_robot().expect("robot");
        let params = Parameter::all(&robot);
        let (gait, newton) = (&problem.gait, &problem.solver.equilibrium);
        group.bench_with_input(BenchmarkId::new("walk", m), &m, |b, _| {
            b.iter(|| walk(&robot, gait, newton).expect("walk").motion().step)
        });
        group.bench_with_input(BenchmarkId::new("walk_and_step_gradient", m), &m, |b, _| {
            b.iter(|| {
                gait_gradient(&robot, gait, newton, &params, &[Functional::Step]).expect("gradient")
            })
        });
        group.bench_with_input(BenchmarkId::new("walk_and_gradient", m), &m, |b, _| {
            b.iter(|| {
                gait_gradient(&robot, gait, newton, &params, &Functional::STATES).expect("gradient")
            })
        });
        group.bench_with_input(BenchmarkId::new("central_differences", m), &m, |b, _| {
            b.iter(|| {
                params
                    .iter()
                    .map(|p| {
                        let v = p.value(&robot);
                        let h = 1e-4 * v.abs().max(1.0);
                        let step = |x: f64| {
                            let r = p.apply(&robot, x).expect("apply");
                            walk(&r, gait, newton).expect("walk").motion().step
                        };
                        // one-sided at a bound or a kink (an SMA end on a grid line)
                        match p.side(&robot) {
                            Side::Forward => (step(v + h) - step(v)) / h,
                            Side::Backward => (step(v) - step(v - h)) / h,
                            Side::Central if v - h < p.lower_bound() => (step(v + h) - step(v)) / h,
                            Side::Central => (step(v + h) - step(v - h)) / (2.0 * h),
                        }
                    })
                    .collect::<Vec<_>>()
            })
        });
    }
    let mut problem = Problem::default_corner();
    problem.gait.model = GaitModel::Friction;
    problem.gait.friction = Some(FrictionSpec::uniform(0.02, 0.8, 8.0));
    let robot = problem.assemble_robot().expect("robot");
    let params = Parameter::all(&robot);
    let (gait, newton) = (&problem.gait, &problem.solver.equilibrium);
    group.bench_function("friction_walk/1", |b| {
        b.iter(|| walk(&robot, gait, newton).expect("walk").motion().step)
    });
    group.bench_function("friction_walk_and_gradient/1", |b| {
        b.iter(|| {
            gait_gradient(&robot, gait, newton, &params, &Functional::STATES).expect("gradient")
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
