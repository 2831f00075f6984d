//! Goal: the study store and runner keep every point exactly once: a study stopped by a
//! point limit and resumed exports the same as an uninterrupted run, with each point
//! evaluated once; shards merged equal the unsharded run; a store of another study is
//! refused with the exact message; a reader sees consistent rows while a study writes (WAL);
//! a failing or panicking point is stored as failed and the study goes on; a store whose
//! creation was killed (no tables yet) is created anew by `--resume`. A cheap fake
//! evaluator stands in for the walks (tests/test_study_cli.rs runs the real ones).

mod common;
use activeweave::scene::DEFAULT_PROBLEM;
use activeweave::study::export::csv;
use activeweave::study::{
    run_study, Evaluator, PointOutput, PointSpec, RunOptions, Shard, Store, StoreMeta, Study,
    StudyError,
};
use common::cli::scratch;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// A corner problem with a `[study]` section of `section` (TOML lines).
fn study(section: &str) -> Study {
    let text = format!("{DEFAULT_PROBLEM}\n[study]\n{section}\n");
    Study::from_toml(&text, Path::new("inline.toml")).expect("valid study")
}

/// 3 pre-stretches x 7 payloads = 21 points.
fn grid_study() -> Study {
    study(
        "payloads = [0, 10, 20, 30, 40, 50, 60]\n\
         [study.grid]\n\"actuators[0].installed_length\" = [0.034, 0.035, 0.036]",
    )
}

/// Step `installed_length / (1 + payload)`, failing where told; counts its calls.
#[derive(Default)]
struct Fake {
    calls: AtomicUsize,
    evaluated: Mutex<Vec<usize>>,
    fail: Vec<usize>,
    panic: Vec<usize>,
    sleep_ms: u64,
}

impl Evaluator for Fake {
    fn evaluate(&self, p: &PointSpec) -> Result<PointOutput, String> {
        self.calls.fetch_add(1, Ordering::SeqCst);
        self.evaluated.lock().unwrap().push(p.index);
        std::thread::sleep(std::time::Duration::from_millis(self.sleep_ms));
        if self.fail.contains(&p.index) {
            return Err(format!("fake failure at point {}", p.index));
        }
        assert!(!self.panic.contains(&p.index), "fake panic at point {}", p.index);
        let get = |key: &str| {
            p.overrides
                .iter()
                .find(|(k, _)| k == key)
                .and_then(|(_, v)| v.as_float().or(v.as_integer().map(|i| i as f64)))
        };
        let payload = get("load.payload").unwrap_or(20.0);
        let length = get("actuators[0].installed_length").unwrap_or(0.035);
        Ok(PointOutput {
            step_m: length / (1.0 + payload),
            payload_multiple: payload,
            payload_n: 0.098 * payload,
            newton_iterations: p.index,
            ..Default::default()
        })
    }
}

fn options(threads: usize, limit: Option<usize>, shard: Shard) -> RunOptions {
    RunOptions { shard, threads: Some(threads), limit, progress: false }
}

fn full(threads: usize) -> RunOptions {
    options(threads, None, Shard::default())
}

fn export_csv(store: &Store) -> String {
    csv(&store.rows().unwrap(), &[])
}

#[test]
fn limit_then_resume_equals_an_uninterrupted_run_and_computes_no_point_twice() {
    let s = grid_study();
    let dir = scratch("study-resume");
    let meta = StoreMeta::of(&s, "1/1");

    let whole = Store::create(&dir.join("whole.sqlite"), &meta).unwrap();
    let fake = Fake::default();
    run_study(&s.points, &fake, &whole, &full(2)).unwrap();
    assert_eq!(fake.calls.load(Ordering::SeqCst), 21);

    let path = dir.join("resumed.sqlite");
    let fake = Fake::default();
    let first = Store::create_or_resume(&path, &meta, false).unwrap();
    let a = run_study(&s.points, &fake, &first, &options(2, Some(8), Shard::default())).unwrap();
    assert_eq!((a.computed, a.remaining), (8, 13));
    drop(first);
    let again = Store::create_or_resume(&path, &meta, true).unwrap();
    let b = run_study(&s.points, &fake, &again, &options(2, Some(5), Shard::default())).unwrap();
    assert_eq!((b.already_stored, b.computed, b.remaining), (8, 5, 8));
    let c = run_study(&s.points, &fake, &again, &full(2)).unwrap();
    assert_eq!((c.already_stored, c.computed, c.remaining), (13, 8, 0));
    let d = run_study(&s.points, &fake, &again, &full(2)).unwrap();
    assert_eq!(d.computed, 0);

    assert_eq!(fake.calls.load(Ordering::SeqCst), 21, "every point evaluated exactly once");
    let mut seen = fake.evaluated.lock().unwrap().clone();
    seen.sort_unstable();
    assert_eq!(seen, (0..21).collect::<Vec<_>>());
    assert_eq!(again.rows().unwrap().len(), 21);
    assert_eq!(export_csv(&again), export_csv(&whole));
    // A new study at an existing store needs --resume.
    assert_eq!(
        Store::create_or_resume(&path, &meta, false).unwrap_err().to_string(),
        format!(
            "{} already exists: pass --resume to continue that study, or choose another --out",
            path.display()
        )
    );
}

#[test]
fn shards_merged_equal_the_unsharded_run() {
    let s = grid_study();
    let dir = scratch("study-shards");
    let whole = Store::create(&dir.join("whole.sqlite"), &StoreMeta::of(&s, "1/1")).unwrap();
    run_study(&s.points, &Fake::default(), &whole, &full(1)).unwrap();
    let mut paths = Vec::new();
    let mut sizes = Vec::new();
    for k in 1..=4 {
        let shard = Shard { k, n: 4 };
        let path = dir.join(format!("shard{k}.sqlite"));
        let store = Store::create(&path, &StoreMeta::of(&s, &shard.to_string())).unwrap();
        let r = run_study(&s.points, &Fake::default(), &store, &options(2, None, shard)).unwrap();
        sizes.push(r.computed);
        assert!(store.finished().unwrap().iter().all(|i| i % 4 == k - 1));
        paths.push(path);
    }
    assert_eq!(sizes, vec![6, 5, 5, 5]);
    let merged = Store::merge(&paths, &dir.join("merged.sqlite")).unwrap();
    assert_eq!(export_csv(&merged), export_csv(&whole));
    assert_eq!(merged.meta().unwrap().shard, "1/1");
    // Merging a shard twice is refused before the output is created.
    let twice = [paths[0].clone(), paths[0].clone()];
    let out = dir.join("twice.sqlite");
    assert_eq!(
        Store::merge(&twice, &out).unwrap_err().to_string(),
        format!("point 0 is stored in both {0} and {0}: merge each shard once", paths[0].display())
    );
    assert!(!out.exists());
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let s = grid_study();
    let dir = scratch("study-threads");
    let one = Store::create(&dir.join("one.sqlite"), &StoreMeta::of(&s, "1/1")).unwrap();
    run_study(&s.points, &Fake::default(), &one, &full(1)).unwrap();
    let two = Store::create(&dir.join("two.sqlite"), &StoreMeta::of(&s, "1/1")).unwrap();
    run_study(&s.points, &Fake { sleep_ms: 1, ..Default::default() }, &two, &full(2)).unwrap();
    assert_eq!(export_csv(&one), export_csv(&two));
}

#[test]
fn a_store_of_another_study_is_refused_with_the_exact_message() {
    let a = grid_study();
    let b = study("payloads = [0, 10]");
    let dir = scratch("study-other");
    let path = dir.join("study.sqlite");
    Store::create(&path, &StoreMeta::of(&a, "1/1")).unwrap();
    let err = Store::create_or_resume(&path, &StoreMeta::of(&b, "1/1"), true).unwrap_err();
    assert!(matches!(err, StudyError::OtherStudy { .. }));
    assert_eq!(
        err.to_string(),
        format!(
            "{} holds another study (study \"inline\" {}, shard 1/1); this one is study \
             \"inline\" {}, shard 1/1: refusing to mix them",
            path.display(),
            &a.hash[..12],
            &b.hash[..12]
        )
    );
    // Another shard of the same study is refused too, and so is merging two studies.
    let err = Store::create_or_resume(&path, &StoreMeta::of(&a, "2/3"), true).unwrap_err();
    assert!(err.to_string().contains("shard 1/1); this one is"), "{err}");
    let other = dir.join("other.sqlite");
    Store::create(&other, &StoreMeta::of(&b, "1/1")).unwrap();
    let err = Store::merge(&[path.clone(), other.clone()], &dir.join("m.sqlite")).unwrap_err();
    assert!(err.to_string().starts_with(&format!("{} holds another study", other.display())));
    assert_ne!(a.hash, b.hash);
    assert_eq!(a.hash, grid_study().hash, "the hash is a function of the study");
}

#[test]
fn a_reader_sees_consistent_rows_while_the_study_writes() {
    let s = grid_study();
    let dir = scratch("study-wal");
    let path = dir.join("study.sqlite");
    let store = Store::create(&path, &StoreMeta::of(&s, "1/1")).unwrap();
    let done = std::sync::atomic::AtomicBool::new(false);
    let snapshots = std::thread::scope(|scope| {
        let reader = scope.spawn(|| {
            let reader = Store::open(&path).unwrap();
            let mut counts = Vec::new();
            loop {
                let finished = done.load(Ordering::SeqCst);
                let rows = reader.rows().expect("a consistent snapshot");
                for r in &rows {
                    let o = r.result.as_ref().expect("every stored row is complete");
                    assert_eq!(o.newton_iterations, r.point.index);
                }
                counts.push(rows.len());
                if finished {
                    return counts;
                }
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
        });
        let fake = Fake { sleep_ms: 10, ..Default::default() };
        run_study(&s.points, &fake, &store, &full(2)).unwrap();
        done.store(true, Ordering::SeqCst);
        reader.join().unwrap()
    });
    assert!(snapshots.windows(2).all(|w| w[0] <= w[1]), "{snapshots:?}");
    assert!(snapshots.iter().any(|&n| 0 < n && n < 21), "read mid-way: {snapshots:?}");
    assert_eq!(snapshots.last(), Some(&21));
}

#[test]
fn a_failing_point_is_stored_as_failed_and_the_study_goes_on() {
    let s = grid_study();
    let dir = scratch("study-fail");
    let store = Store::create(&dir.join("study.sqlite"), &StoreMeta::of(&s, "1/1")).unwrap();
    let fake = Fake { fail: vec![3], panic: vec![7], ..Default::default() };
    let r = run_study(&s.points, &fake, &store, &full(2)).unwrap();
    assert_eq!((r.computed, r.failed, r.remaining), (21, 2, 0));
    let rows = store.rows().unwrap();
    assert_eq!(rows[3].result, Err("fake failure at point 3".to_string()));
    assert_eq!(rows[7].result, Err("panicked: fake panic at point 7".to_string()));
    assert_eq!(rows.iter().filter(|r| r.result.is_ok()).count(), 19);
    let text = export_csv(&store);
    let line = text.lines().nth(4).unwrap();
    assert!(
        line.starts_with("3,sweep,")
            && line.ends_with(",failed,,,,,,,,,,,,,false,fake failure at point 3"),
        "{line}"
    );
}

#[test]
fn issue32_a_store_whose_creation_was_killed_is_created_anew_by_resume() {
    // A kill while `study` creates its store leaves an empty file or a database with only
    // its (WAL) header and no tables; `--resume` used to refuse both as "not a study store".
    let s = grid_study();
    let meta = StoreMeta::of(&s, "1/1");
    let dir = scratch("study-blank");
    let empty = dir.join("empty.sqlite");
    std::fs::write(&empty, b"").unwrap();
    let header = dir.join("header.sqlite");
    let c = rusqlite::Connection::open(&header).unwrap();
    c.pragma_update(None, "journal_mode", "WAL").unwrap();
    drop(c);
    for path in [&empty, &header] {
        let fresh = Store::create_or_resume(path, &meta, false).unwrap_err();
        assert!(matches!(fresh, StudyError::StoreExists { .. }), "{fresh}");
        let store = Store::create_or_resume(path, &meta, true).unwrap();
        assert_eq!(store.meta().unwrap(), meta);
        let r = run_study(&s.points, &Fake::default(), &store, &full(1)).unwrap();
        assert_eq!((r.computed, r.remaining), (21, 0));
        drop(store);
        let again = Store::create_or_resume(path, &meta, true).unwrap();
        assert_eq!(again.rows().unwrap().len(), 21, "resumed as a store, not created anew");
    }
    // A database with tables that is not a store is still refused.
    let other = dir.join("other.sqlite");
    let c = rusqlite::Connection::open(&other).unwrap();
    c.execute_batch("CREATE TABLE t (x INTEGER)").unwrap();
    drop(c);
    let err = Store::create_or_resume(&other, &meta, true).unwrap_err().to_string();
    assert!(err.contains("not a study store: no `activeweave-study-1` schema"), "{err}");
}
