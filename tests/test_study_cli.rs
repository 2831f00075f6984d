//! Goal: `activeweave study` and `activeweave merge` on the real corner walks: a run stopped
//! by --limit and resumed exports the same bytes as an uninterrupted run with every point
//! computed once; shards merged export the same as the unsharded run; 1 and 2 threads give
//! the same results; a store of another study is refused with the exact message; the
//! picture of the front's extreme designs is drawn by `study` (and after a merge by `study
//! --resume`).

mod common;
use activeweave::study::Store;
use common::cli::{activeweave, scratch, study_files};
use std::path::Path;

const STUDY: &str = "problem = \"corner.toml\"\n[study]\nname = \"cli test\"\n\
                     payloads = [0, 20, 40]\n[study.grid]\n\
                     \"actuators[0].installed_length\" = [0.035, 0.036]\n";

fn run(args: &[&str]) -> String {
    let (code, out, err) = activeweave(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    out
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The number in `computed N points`.
fn computed(out: &str) -> usize {
    let rest = out.split("computed ").nth(1).expect("summary line");
    rest.split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn resume_shards_and_threads_give_the_same_exports() {
    let dir = scratch("study-cli");
    let file = study_files(&dir, STUDY);
    let out = |name: &str| dir.join(name).display().to_string();

    let whole = run(&["study", &file, "--out", &out("whole"), "--threads", "2"]);
    assert_eq!(computed(&whole), 6);
    assert!(whole.contains("rest shapes form-found: 2"), "{whole}");
    let reference_csv = read(&dir.join("whole/results.csv"));
    let reference_json = read(&dir.join("whole/results.json"));
    assert_eq!(reference_csv.lines().count(), 7);
    assert!(reference_csv.lines().skip(1).all(|l| l.contains(",ok,")), "{reference_csv}");
    for f in [
        "step_vs_payload.png",
        "step_vs_payload.svg",
        "pareto.json",
        "pareto.png",
        "pareto_designs.png",
    ] {
        assert!(dir.join("whole").join(f).is_file(), "{f}");
    }
    let png = std::fs::read(dir.join("whole/pareto_designs.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");

    // Stopped twice by --limit, then resumed to the end.
    let a = run(&["study", &file, "--out", &out("resumed"), "--limit", "2"]);
    assert!(a.contains("4 points left: run again with --resume"), "{a}");
    assert!(!dir.join("resumed/results.csv").exists(), "no export before the end");
    let b = run(&["study", &file, "--out", &out("resumed"), "--resume", "--limit", "3"]);
    let c = run(&["study", &file, "--out", &out("resumed"), "--resume"]);
    assert_eq!((computed(&a), computed(&b), computed(&c)), (2, 3, 1));
    let store = Store::open(&dir.join("resumed/study.sqlite")).unwrap();
    assert_eq!(store.rows().unwrap().len(), 6);
    assert_eq!(read(&dir.join("resumed/results.csv")), reference_csv);
    assert_eq!(read(&dir.join("resumed/results.json")), reference_json);

    // One thread.
    run(&["study", &file, "--out", &out("one"), "--threads", "1"]);
    assert_eq!(read(&dir.join("one/results.json")), reference_json);

    // Two shards into one folder, merged.
    let s1 = run(&["study", &file, "--out", &out("shards"), "--shard", "1/2"]);
    assert!(s1.contains("shard 1/2 complete"), "{s1}");
    run(&["study", &file, "--out", &out("shards"), "--shard", "2/2"]);
    let shards = dir.join("shards");
    let merged = run(&[
        "merge",
        &shards.join("study-1-of-2.sqlite").display().to_string(),
        &shards.join("study-2-of-2.sqlite").display().to_string(),
        "-o",
        &out("merged"),
    ]);
    assert!(merged.contains("6 of 6 points"), "{merged}");
    assert_eq!(read(&dir.join("merged/results.csv")), reference_csv);
    assert_eq!(read(&dir.join("merged/results.json")), reference_json);
    // The extreme designs need the study file: merge says so, `study --resume` draws them.
    assert!(merged.contains("the extreme designs are drawn from the study file"), "{merged}");
    assert!(!dir.join("merged/pareto_designs.png").exists());
    let drawn = run(&["study", &file, "--out", &out("merged"), "--resume"]);
    assert_eq!(computed(&drawn), 0);
    assert!(dir.join("merged/pareto_designs.png").is_file(), "{drawn}");
    assert_eq!(read(&dir.join("merged/results.csv")), reference_csv);

    // Another study at the same folder is refused, with or without --resume.
    let other = dir.join("other.toml");
    std::fs::write(&other, STUDY.replace("[0, 20, 40]", "[0, 20]")).unwrap();
    let other = other.display().to_string();
    let (code, _, err) = activeweave(&["study", &other, "--out", &out("whole"), "--resume"]);
    assert_eq!(code, 2);
    let store = dir.join("whole/study.sqlite").display().to_string();
    assert!(err.contains(&format!("{store} holds another study (study \"cli test\" ")), "{err}");
    assert!(err.contains("shard 1/1: refusing to mix them"), "{err}");
    let (code, _, err) = activeweave(&["study", &file, "--out", &out("whole")]);
    assert_eq!(code, 2);
    assert!(
        err.contains(&format!(
            "{store} already exists: pass --resume to continue that study, or choose another --out"
        )),
        "{err}"
    );
}

#[test]
fn a_bad_shard_is_refused_by_the_argument_parser() {
    let (code, _, err) = activeweave(&["study", "x.toml", "--out", "o", "--shard", "3/2"]);
    assert_eq!(code, 2);
    assert!(err.contains("--shard 3/2: expected K/N with 1 <= K <= N, e.g. 2/8"), "{err}");
}

#[test]
fn a_study_without_fidelity_axes_is_refused_by_fidelity_before_any_point_runs() {
    let dir = scratch("study-cli-no-fidelity");
    let file = study_files(&dir, STUDY);
    let out = dir.join("out");
    let (code, _, err) = activeweave(&["fidelity", &file, "--out", &out.display().to_string()]);
    assert_eq!(code, 2, "{err}");
    let expected = format!(
        "{file}: no [[study.fidelity]] axes, so no fidelity table (run it with `activeweave \
         study {file} --out DIR`)"
    );
    assert!(err.contains(&expected), "{err}");
    assert!(!out.join("study.sqlite").exists() && !out.join("fidelity.md").exists());
}
