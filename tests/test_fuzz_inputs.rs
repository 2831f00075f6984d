//! Goal (issue 9): no input file makes activeweave panic, hang, or report a non-finite
//! number as a result. Model: the problem files and raw models of `problems/`, mutated as
//! typos would (delete, duplicate or swap lines; a number replaced by 0, -1, 1e300, nan,
//! inf, 2^63 - 1 or -0; a character flipped), run as `run` and `solve` run them. Each
//! input must end within the bound in a result with finite numbers or in a typed error
//! with a message (`common/fuzz.rs`). The short run is part of the suite; the long one is
//! ignored and its counts and throughput are in docs/robustness.md.

#[path = "common/fuzz.rs"]
mod fuzz;

use std::time::{Duration, Instant};

/// Time bound of one input (a mutated refinement may legitimately run for seconds).
const BOUND: Duration = Duration::from_secs(120);

#[test]
fn mutated_inputs_end_in_a_result_or_a_typed_error() {
    let t = fuzz::run(48, 9, BOUND);
    assert_eq!(t.inputs, 48);
    assert!(t.results > 0 && t.errors > 0, "{t:?}: both outcomes must occur");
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

/// `cargo test --release --test test_fuzz_inputs -- --ignored --nocapture` (docs/robustness.md).
#[test]
#[ignore]
fn long_fuzz_run() {
    let cases = std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(3000);
    let start = Instant::now();
    let t = fuzz::run(cases, 1, BOUND);
    let s = start.elapsed().as_secs_f64();
    println!(
        "fuzz: {} inputs, {} results, {} typed errors, 0 defects in {s:.1} s ({:.1} inputs/s)",
        t.inputs,
        t.results,
        t.errors,
        t.inputs as f64 / s
    );
}
