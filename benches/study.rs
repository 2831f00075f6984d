//! Study throughput (issue 14): a 70-point step-vs-payload study of the paper's corner
//! (payloads 0, 1, ..., 69 x self-weight, one shared rest shape) run into a fresh SQLite
//! store on 1 and 2 threads, and the store's cost per point (one row written with its JSON)
//! against one point's walk. Prints points per second and the store overhead once, then
//! times them.
//!
//! Run: `cargo bench --bench study` (numbers in docs/performance.md).

use activeweave::scene::DEFAULT_PROBLEM;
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

criterion_group!(benches, bench);
criterion_main!(benches);
