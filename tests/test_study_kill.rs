//! Goal (issue 32, item 4): the study store survives a real kill. `activeweave study` on 30
//! corner walks (two pre-stretches x 15 payloads, two threads) is killed by
//! SIGKILL at moments drawn from a fixed-seed RNG, resumed with `--resume` and killed again,
//! twenty times on the same store, then resumed to the end. After every kill the rows
//! stored so far are rows of the uninterrupted run. Every row of the final store (all
//! columns but the wall time `seconds` and the timestamp `finished_at`) and of its `meta`
//! table equals the uninterrupted run's, byte for byte, and so do the exports. Each kill is
//! classified by the rows stored when it landed (before the run stored its first point; mid
//! run, some but not all rows stored, so a point was in flight; during the exports of a run
//! with nothing left to compute; after the process had finished) and the distribution is
//! printed (`--nocapture`). A second test kills runs while they create their store.

mod common;
use common::cli::{scratch, study_files};
use rand::{Rng, SeedableRng};
use rusqlite::types::Value;
use rusqlite::{Connection, OpenFlags};
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const STUDY: &str = "problem = \"corner.toml\"\n[study]\nname = \"kill test\"\n\
                     payloads = [0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70]\n\
                     [study.grid]\n\"actuators[0].installed_length\" = [0.035, 0.036]\n";
const POINTS: usize = 30;
const KILLS: usize = 20;

/// Columns that record when and how long, not what: left out of the comparison.
const CLOCK_COLUMNS: [&str; 2] = ["seconds", "finished_at"];

/// The store at `path`, opened read-only (so that the test never checkpoints a killed
/// run's WAL before the resumed run sees it).
fn open(path: &Path) -> Connection {
    Connection::open_with_flags(path, OpenFlags::SQLITE_OPEN_READ_ONLY)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Rows in `points` (0 while the store or its table does not exist yet).
fn stored(path: &Path) -> usize {
    if !path.exists() {
        return 0;
    }
    open(path)
        .query_row("SELECT count(*) FROM points", [], |r| r.get::<_, i64>(0))
        .map_or(0, |n| n as usize)
}

/// Every row of `table` in `order`, each column as `name=value` (SQLite's value, exact),
/// the clock columns left out.
fn dump(conn: &Connection, table: &str, order: &str) -> Vec<String> {
    let mut stmt = conn.prepare(&format!("SELECT * FROM {table} ORDER BY {order}")).unwrap();
    let names: Vec<String> = stmt.column_names().iter().map(|s| s.to_string()).collect();
    let rows = stmt
        .query_map([], |r| {
            let cells = names
                .iter()
                .enumerate()
                .filter(|(_, n)| !CLOCK_COLUMNS.contains(&n.as_str()))
                .map(|(i, n)| Ok(format!("{n}={:?}", r.get::<_, Value>(i)?)))
                .collect::<rusqlite::Result<Vec<_>>>()?;
            Ok(cells.join(" | "))
        })
        .unwrap();
    rows.collect::<rusqlite::Result<_>>().unwrap()
}

/// The store's `meta` and `points` rows, canonically ordered.
fn contents(path: &Path) -> Vec<String> {
    let conn = open(path);
    let check: String = conn.query_row("PRAGMA integrity_check", [], |r| r.get(0)).unwrap();
    assert_eq!(check, "ok", "{}", path.display());
    let mut all = dump(&conn, "meta", "key");
    all.extend(dump(&conn, "points", "idx"));
    all
}

fn study(file: &str, out: &Path, resume: bool) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_activeweave"));
    c.args(["study", file, "--out", &out.display().to_string(), "--threads", "2"]);
    if resume {
        c.arg("--resume");
    }
    c.stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

/// Where one kill landed.
#[derive(Debug)]
struct Kill {
    after_ms: u64,
    rows_before: usize,
    rows_after: usize,
    killed: bool,
}

impl Kill {
    fn mid_run(&self) -> bool {
        self.killed && self.rows_after > self.rows_before && self.rows_after < POINTS
    }
}

/// The uninterrupted run, its store polled: seconds to its first row, to its last row, to
/// its end.
fn timed_run(file: &str, out: &Path) -> [f64; 3] {
    let store = out.join("study.sqlite");
    let t = Instant::now();
    let mut child = study(file, out, false).spawn().unwrap();
    let (mut first, mut last) = (None, None);
    while child.try_wait().unwrap().is_none() {
        let n = stored(&store);
        if n > 0 {
            first.get_or_insert(t.elapsed());
        }
        if n == POINTS {
            last.get_or_insert(t.elapsed());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let end = t.elapsed();
    [first.unwrap_or(end), last.unwrap_or(end), end].map(|d| d.as_secs_f64())
}

#[test]
fn a_study_killed_and_resumed_twenty_times_stores_the_uninterrupted_rows() {
    let clock = Instant::now();
    let dir = scratch("study-kill");
    let file = study_files(&dir, STUDY);
    let (whole, killed) = (dir.join("whole"), dir.join("killed"));

    let [first, last, end] = timed_run(&file, &whole);
    let reference = contents(&whole.join("study.sqlite"));
    assert_eq!(reference.len(), 6 + POINTS, "{reference:#?}");
    assert_eq!(reference.iter().filter(|r| r.contains("status=Text(\"ok\")")).count(), POINTS);

    // A run stores its first row after about `first` and `n` more after about
    // `(last - first) n / POINTS`. Kill `k` lands at a fraction U(0.1, 1) of the time to
    // store `n` = 2 r / (KILLS - k + 1) rows (`r` missing; twice an even split over the
    // runs left), so that the kills spread over the run's startup and all its points.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(32);
    let store = killed.join("study.sqlite");
    let mut kills = Vec::new();
    for k in 0..KILLS {
        let rows_before = stored(&store);
        let slice = 2.0 * (POINTS - rows_before) as f64 / (KILLS - k + 1) as f64;
        let after = rng.gen_range(0.1..1.0) * (first + (last - first) * slice / POINTS as f64);
        let mut child = study(&file, &killed, k > 0).spawn().unwrap();
        std::thread::sleep(Duration::from_secs_f64(after));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
        }
        // A run may still end by itself between the check and the kill.
        let out = child.wait_with_output().unwrap();
        let killed_now = out.status.signal() == Some(9);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(killed_now || out.status.success(), "run {k}: {}: {err}", out.status);
        if store.exists() {
            let conn = open(&store);
            let partial = dump(&conn, "points", "idx");
            assert!(partial.iter().all(|r| reference.contains(r)), "run {k}: {partial:#?}");
        }
        let after_ms = (1e3 * after) as u64;
        kills.push(Kill { after_ms, rows_before, rows_after: stored(&store), killed: killed_now });
    }
    let resumed = study(&file, &killed, true).output().unwrap();
    assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));

    let mid = kills.iter().filter(|k| k.mid_run()).count();
    let early = kills
        .iter()
        .filter(|k| k.killed && k.rows_after == k.rows_before && k.rows_before < POINTS)
        .count();
    let exports = kills.iter().filter(|k| k.killed && k.rows_before == POINTS).count();
    let finished = kills.iter().filter(|k| !k.killed).count();
    println!(
        "uninterrupted run: first row {first:.2} s, last row {last:.2} s, end {end:.2} s; \
         kills (ms after spawn, rows before -> at the kill): {:?}",
        kills.iter().map(|k| (k.after_ms, k.rows_before, k.rows_after)).collect::<Vec<_>>()
    );
    println!(
        "{mid} mid-run (some but not all rows stored), {early} before the run's first row, \
         {exports} in the exports (every row stored), {finished} after the process had \
         finished; test {:.1} s",
        clock.elapsed().as_secs_f64()
    );
    assert!(KILLS - finished >= 5, "at least 5 real kills: {kills:?}");
    assert!(mid >= 3, "at least 3 kills while points were in flight: {kills:?}");

    assert_eq!(contents(&store), reference);
    for f in ["results.csv", "results.json", "pareto.json"] {
        let read = |d: &Path| std::fs::read(d.join(f)).unwrap();
        assert!(read(&killed) == read(&whole), "{f} differs");
    }
}

/// What a killed run left at `path`: no file, a database without tables, or a store.
fn left(path: &Path) -> &'static str {
    if !path.exists() {
        return "no file";
    }
    // Read-write: a read-only reader cannot open a WAL database that has no `-shm` yet.
    let conn = Connection::open_with_flags(path, OpenFlags::SQLITE_OPEN_READ_WRITE).unwrap();
    let tables: i64 =
        conn.query_row("SELECT count(*) FROM sqlite_master", [], |r| r.get(0)).unwrap();
    if tables == 0 {
        "no tables"
    } else {
        "a store"
    }
}

#[test]
fn a_study_killed_in_its_first_20_ms_resumes() {
    // Kills in the first 20 ms, mostly while the store is being created: `--resume` used to
    // refuse a store left without tables (tests/test_study_store.rs, issue32_...). Whatever a
    // kill left, the resumed run stores its point.
    let dir = scratch("study-kill-early");
    let file = study_files(&dir, STUDY);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut found = Vec::new();
    for k in 0..12 {
        let out = dir.join(format!("run{k}"));
        let after = Duration::from_micros(rng.gen_range(500..20_000));
        let mut child = study(&file, &out, false).spawn().unwrap();
        std::thread::sleep(after);
        child.kill().unwrap();
        assert_eq!(child.wait().unwrap().signal(), Some(9), "run {k} ended by SIGKILL");
        let store = out.join("study.sqlite");
        found.push((after.as_micros(), left(&store)));
        let resumed = study(&file, &out, true).args(["--limit", "1"]).output().unwrap();
        assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
        assert!(stored(&store) >= 1);
    }
    // How many land inside the creation depends on the machine (8 to 10 of 12 on the shared
    // 2-core machine): a count to read, not a condition; the store left without tables is
    // tested deterministically in tests/test_study_store.rs.
    println!("kills (us after spawn, what they left): {found:?}");
}
