//! Goal (issues 9 and 32): no input file makes the `activeweave` binary panic, hang, or
//! report a non-finite number or a wrong result. Model: the problem files and raw models
//! of `problems/`, mutated as typos would (delete, duplicate or swap lines; a number
//! replaced by 0, -1, 1e300, nan, inf, 2^63 - 1 or -0; a character flipped), each run as a
//! child process, killed at a wall-clock bound, under one of `run`, `solve`, `modes`,
//! `path`, `compress --to 0.85`, `crush --to 100`, `optimize` (one SQP iteration) and a
//! two-point `study`. Each input must end in a result with finite numbers or in a typed
//! error with a message, and an accepted input must pass the metamorphic oracles
//! (`common/fuzz_oracles.rs`: mirror-image schedules give mirror-image paths; a raw model in
//! millimetres, with its elements permuted, or moved rigidly gives the same result). The
//! short runs are part of the suite; the long one is ignored, and its counts and throughput
//! are in docs/robustness.md.

#[path = "common/fuzz.rs"]
mod fuzz;
#[path = "common/fuzz_campaign.rs"]
mod fuzz_campaign;
#[path = "common/fuzz_oracles.rs"]
mod fuzz_oracles;
#[path = "common/fuzz_run.rs"]
mod fuzz_run;

use fuzz_campaign::Tally;
use fuzz_run::{invoke, Cmd, Outcome, MIRRORED, SCHEDULE};
use serde_json::Value;
use std::time::{Duration, Instant};

/// Wall-clock bound of one child (the dog under the plate takes 36 s unmutated on this
/// 2-core machine alone, over 120 s beside two builds).
const BOUND: Duration = Duration::from_secs(300);

/// Mutated cases of the suite's short run.
const SHORT_CASES: usize = 200;

const TRUSS: &str = include_str!("../problems/von_mises_truss.json");

fn no_defects(t: &Tally) {
    assert!(t.defects.is_empty(), "{} defects:\n{}", t.defects.len(), t.defects.join("\n\n"));
}

#[test]
fn every_seed_is_accepted_by_every_command_and_passes_the_oracles() {
    let t = fuzz_campaign::unmutated(true, BOUND);
    no_defects(&t);
    assert_eq!(t.results, t.inputs, "{t:?}: every seed file is a valid input");
    // mirror on the 8 symmetric robots' paths, 3 transformations of each of 2 raw models
    assert_eq!(t.oracle_checks, 8 + 3 * 2, "{t:?}");
}

#[test]
fn mutated_inputs_end_in_a_result_or_a_typed_error_and_pass_the_oracles() {
    let t = fuzz_campaign::mutated(SHORT_CASES, 32, true, BOUND);
    println!("{t:?}");
    no_defects(&t);
    assert_eq!(t.inputs, SHORT_CASES);
    assert!(t.results > 0 && t.errors > 0 && t.oracle_checks > 0, "{t:?}: all must occur");
}

/// The truss's result through the binary.
fn solve(model: &Value) -> Value {
    match invoke(Cmd::Solve, "truss.json", &model.to_string(), SCHEDULE, BOUND) {
        Ok(Outcome::Result(v)) => v,
        other => panic!("{other:?}"),
    }
}

#[test]
fn each_raw_model_oracle_catches_a_wrong_transformation() {
    let model: Value = serde_json::from_str(TRUSS).unwrap();
    let tol = fuzz_oracles::tolerance(&model);
    let base = solve(&model);
    let mut rng = fuzz::rng(7);
    let (mm, e_mm) = fuzz_oracles::to_millimetres(&model).unwrap();
    let (perm, e_perm) = fuzz_oracles::permuted(&model, &mut rng);
    let (moved, e_moved) = fuzz_oracles::rigid_motion(&model, &mut rng).unwrap();
    for (m, e) in [(&mm, &e_mm), (&perm, &e_perm), (&moved, &e_moved)] {
        fuzz_oracles::same_solve(&base, &solve(m), e, tol).unwrap();
        // the same transformation with the load 1e-4 larger: caught
        let mut wrong = m.clone();
        let f = wrong["loads"][0]["force"].as_array_mut().unwrap();
        f.iter_mut().for_each(|x| *x = serde_json::json!(x.as_f64().unwrap() * (1.0 + 1e-4)));
        let err = fuzz_oracles::same_solve(&base, &solve(&wrong), e, tol).unwrap_err();
        assert!(err.starts_with(&e.what), "{err}");
    }
    // millimetres with the bar rates left in N/m (the truss's bars give no rest lengths)
    let mut stiff = mm.clone();
    stiff["bars"] = model["bars"].clone();
    assert!(fuzz_oracles::same_solve(&base, &solve(&stiff), &e_mm, tol).is_err());
}

#[test]
fn the_mirror_oracle_catches_a_schedule_that_is_not_mirrored() {
    let seed = "problems/woven_corner.toml";
    let text = std::fs::read_to_string(seed).unwrap();
    assert!(fuzz_oracles::mirror_symmetric(seed, &text));
    let path = |s| match invoke(Cmd::Path, seed, &text, s, BOUND) {
        Ok(Outcome::Result(v)) => v,
        other => panic!("{other:?}"),
    };
    let (a, b) = (path(SCHEDULE), path(MIRRORED));
    fuzz_oracles::mirrored_paths(&a, &b, 1e-5).unwrap();
    // the path of the schedule itself, relabelled as its mirror image: caught at y
    let mut same = a.clone();
    for r in same["records"].as_array_mut().unwrap() {
        r["which"] = b["records"][r["cycle"].as_u64().unwrap() as usize - 1]["which"].clone();
    }
    let err = fuzz_oracles::mirrored_paths(&a, &same, 1e-5).unwrap_err();
    assert!(err.starts_with("cycle 2: y "), "{err}");
    // a payload off the mirror plane breaks the symmetry the oracle needs
    let off = text.replace("gravity = true", "gravity = true\ncentre = [0.0, 0.005]");
    assert!(!fuzz_oracles::mirror_symmetric(seed, &off));
}

#[test]
fn a_child_past_the_bound_is_killed_and_reaped() {
    let text = std::fs::read_to_string("problems/woven_dog.toml").unwrap();
    let start = Instant::now();
    let r = invoke(Cmd::Compress, "woven_dog.toml", &text, SCHEDULE, Duration::from_millis(300));
    assert_eq!(r.unwrap_err(), "no answer within 300ms (killed)");
    assert!(start.elapsed() < Duration::from_secs(5), "{:?}", start.elapsed());
}

#[test]
fn mutations_do_what_they_say() {
    use fuzz::{apply, Mutation};
    let text = "a = 1\nb = -2.5e-3\nc = [3, 4]\n";
    assert_eq!(apply(text, &[Mutation::Delete(3)]), "b = -2.5e-3\nc = [3, 4]\n");
    assert_eq!(
        apply(text, &[Mutation::Duplicate(2)]),
        "a = 1\nb = -2.5e-3\nc = [3, 4]\nc = [3, 4]\n"
    );
    assert_eq!(apply(text, &[Mutation::Swap(0, 2)]), "c = [3, 4]\nb = -2.5e-3\na = 1\n");
    // number tokens: 1, -2.5e-3, 3, 4; replacements: 0, -1, 1e300, nan, inf, 2^63 - 1, -0
    assert_eq!(apply(text, &[Mutation::Number(1, 0)]), "a = 1\nb = 0\nc = [3, 4]\n");
    assert_eq!(apply(text, &[Mutation::Number(3, 4)]), "a = 1\nb = -2.5e-3\nc = [3, inf]\n");
    assert_eq!(apply(text, &[Mutation::Flip(0, 'x')]), "x = 1\nb = -2.5e-3\nc = [3, 4]\n");
}

/// `FUZZ_CASES=N cargo test --release --test test_fuzz_inputs long_fuzz_run -- --ignored
/// --nocapture` (default 2000 cases, every command on every seed; docs/robustness.md).
#[test]
#[ignore = "about 10 minutes: FUZZ_CASES=N cargo test --release --test test_fuzz_inputs long_fuzz_run -- --ignored --nocapture"]
fn long_fuzz_run() {
    let cases = std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000);
    let start = Instant::now();
    let u = fuzz_campaign::unmutated(false, BOUND);
    let t = fuzz_campaign::mutated(cases, 1, false, BOUND);
    let s = start.elapsed().as_secs_f64();
    let inputs = u.inputs + t.inputs;
    println!(
        "fuzz: {} seed inputs ({} results), {} mutated ({} results, {} typed errors), \
         {} oracle checks, {} defects in {s:.1} s ({:.2} inputs/s)",
        u.inputs,
        u.results,
        t.inputs,
        t.results,
        t.errors,
        u.oracle_checks + t.oracle_checks,
        u.defects.len() + t.defects.len(),
        inputs as f64 / s
    );
    let mut all = u.defects;
    all.extend(t.defects);
    assert!(all.is_empty(), "{} defects:\n{}", all.len(), all.join("\n\n"));
    assert_eq!(t.inputs, cases);
}
