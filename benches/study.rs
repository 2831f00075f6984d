//! Study throughput (issue 14): a 70-point step-vs-payload study of the paper's corner
//! (payloads 0, 1, ..., 69 x self-weight, one shared rest shape) run into a fresh SQLite
//! store on 1 and 2 threads, and the store's cost per point (one row written with its JSON)
//! against one point's walk. Prints points per second and the store overhead once, then
//! times them.
//!
//! Warm starts: the relaxed shape under load along the 70 payloads solved from the rest shape
//! (cold, what every study point does) against from the previous payload's loaded shape
//! (warm); prints the Newton iterations, the largest difference between the two, and the
//! loaded solves' share of a point's walk.
//!
//! Run: `cargo bench --bench study` (numbers in docs/performance.md).

use activeweave::gait::{ground_supports, minimum_slip, relax_on_ground};
use activeweave::robot::{walk, Robot};
use activeweave::scene::DEFAULT_PROBLEM;
use activeweave::solve::{solve_static, NewtonSettings, StaticProblem};
use activeweave::study::{
    run_study, Evaluator, RobotEvaluator, RunOptions, Store, StoreMeta, Study,
};
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn study() -> Study {
    let payloads: Vec<String> = (0..70).map(|p| p.to_string()).collect();
    let text = format!("{DEFAULT_PROBLEM}\n[study]\npayloads = [{}]\n", payloads.join(", "));
    Study::from_toml(&text, Path::new("bench.toml")).expect("study")
}

fn fresh_store(study: &Study, name: &str) -> (Store, PathBuf) {
    let dir = std::env::temp_dir().join(format!("aw-bench-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join(name);
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", path.display()));
    }
    (Store::create(&path, &StoreMeta::of(study, "1/1")).expect("store"), path)
}

fn run(study: &Study, threads: usize) -> activeweave::study::RunSummary {
    let (store, _) = fresh_store(study, &format!("t{threads}.sqlite"));
    let evaluator = RobotEvaluator::new(study);
    let options = RunOptions { threads: Some(threads), ..Default::default() };
    run_study(&study.points, &evaluator, &store, &options).expect("run")
}

fn bench(c: &mut Criterion) {
    let s = study();
    for threads in [1, 2] {
        let r = run(&s, threads);
        println!(
            "{threads} thread(s): {} points in {:.3} s = {:.1} points/s; store {:.2} ms = {:.3}% of \
             the points' solve time",
            r.computed,
            r.seconds,
            r.computed as f64 / r.seconds,
            r.store_seconds * 1e3,
            100.0 * r.store_seconds / r.point_seconds
        );
    }
    let mut g = c.benchmark_group("study_70_points");
    g.sample_size(10);
    for threads in [1, 2] {
        g.bench_function(format!("threads_{threads}"), |b| b.iter(|| run(&s, threads)));
    }
    g.finish();

    // One point's walk (shared rest shape, as in the study) against one row's insert.
    let evaluator = RobotEvaluator::new(&s);
    let point = &s.points[20];
    let output = evaluator.evaluate(point).expect("walk");
    let mut g = c.benchmark_group("study_point");
    g.sample_size(20);
    g.bench_function("walk_20x", |b| b.iter(|| evaluator.evaluate(point).expect("walk")));
    let (store, _) = fresh_store(&s, "insert.sqlite");
    let mut index = 0;
    g.bench_function("store_insert", |b| {
        b.iter(|| {
            let mut p = point.clone();
            p.index = 1000 + index;
            p.group = format!("bench{index}");
            index += 1;
            let t = Instant::now();
            let row =
                activeweave::study::PointRow { point: p, result: Ok(output.clone()), seconds: 0.0 };
            store.insert(&row).expect("insert");
            t.elapsed()
        })
    });
    g.finish();
}

/// The relaxed shapes under load of `robots` (one per payload, in order): cold from the rest
/// shape, or warm from the previous payload's loaded shape and loads.
fn loaded_sweep(robots: &[Robot], newton: &NewtonSettings, warm: bool) -> (Vec<Vec<f64>>, usize) {
    let mut shapes: Vec<Vec<f64>> = Vec::new();
    let mut iterations = 0;
    let mut previous: Option<(&Robot, Vec<f64>)> = None;
    for r in robots {
        let eq = match previous.as_ref().filter(|_| warm) {
            None => relax_on_ground(&r.model, &r.rest.positions, &r.feet, newton).expect("cold").0,
            Some((before, x)) => {
                let (supports, _) = ground_supports(x, &r.feet, &[]);
                let mut problem = StaticProblem::loads_from_zero(&r.model, &supports);
                problem.start = before.model.parameters();
                problem.x0 = x.clone();
                let mut eq = solve_static(&problem, newton).expect("warm");
                minimum_slip(&r.rest.positions, &mut eq.positions, &r.feet, &[]);
                eq
            }
        };
        iterations += eq.stats.iterations;
        previous = Some((r, eq.positions.clone()));
        shapes.push(eq.positions);
    }
    (shapes, iterations)
}

fn warm_starts(c: &mut Criterion) {
    let p = activeweave::scene::Problem::default_corner();
    let base = p.assemble_robot().expect("robot");
    let robots: Vec<Robot> =
        (0..70).map(|m| base.with_payload(m as f64).expect("payload")).collect();
    let newton = &p.solver.equilibrium;
    let (cold, cold_iterations) = loaded_sweep(&robots, newton, false);
    let (warm, warm_iterations) = loaded_sweep(&robots, newton, true);
    let difference = cold
        .iter()
        .zip(&warm)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max);
    let t = Instant::now();
    let walks = robots.iter().map(|r| walk(r, &p.gait, newton).expect("walk").motion().step);
    let walk_seconds = {
        walks.for_each(drop);
        t.elapsed().as_secs_f64()
    };
    let t = Instant::now();
    loaded_sweep(&robots, newton, false);
    let cold_seconds = t.elapsed().as_secs_f64();
    println!(
        "loaded shapes of 70 payloads: {cold_iterations} Newton iterations cold, \
         {warm_iterations} warm; largest difference {difference:.2e} m; the cold loaded solves \
         take {cold_seconds:.3} s of the walks' {walk_seconds:.3} s ({:.1}%)",
        100.0 * cold_seconds / walk_seconds
    );
    let mut g = c.benchmark_group("loaded_sweep_70");
    g.sample_size(10);
    for (name, warm) in [("cold", false), ("warm", true)] {
        g.bench_function(name, |b| b.iter(|| loaded_sweep(&robots, newton, warm)));
    }
    g.finish();
}

criterion_group!(benches, bench, warm_starts);
criterion_main!(benches);
