//! Mutation fuzzing of the input files (issue 9): take a problem file or a raw model from
//! `problems/`, mutate it as a typo would (delete, duplicate or swap lines, replace a number
//! by 0, -1, 1e300, nan, inf or 2^63 - 1, flip a character), run it through the library as
//! the CLI does, and classify the outcome. Every input must end, within a time bound, in a
//! result whose numbers are all finite or in a typed error with a message; a panic, a
//! non-finite number in a result, an empty message or a time-out is a defect.

use activeweave::report::SolveReport;
use activeweave::robot::walk;
use activeweave::scene::{Problem, RawModel};
use activeweave::solve::{solve_static, StaticProblem};
use proptest::prelude::*;
use std::path::Path;
use std::sync::mpsc;
use std::time::Duration;

/// The number replacements of the issue.
pub const NUMBERS: [&str; 7] = ["0", "-1", "1e300", "nan", "inf", "9223372036854775807", "-0"];

/// One edit of a text; positions are taken modulo the count of lines, number tokens,
/// replacements or characters.
#[derive(Debug, Clone)]
pub enum Mutation {
    /// Delete a line.
    Delete(usize),
    /// Duplicate a line.
    Duplicate(usize),
    /// Swap two lines.
    Swap(usize, usize),
    /// Replace the k-th number token by one of [`NUMBERS`].
    Number(usize, usize),
    /// Replace a character by a printable ASCII one.
    Flip(usize, char),
}

/// A strategy for 1 to 3 mutations.
pub fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    let one = prop_oneof![
        1 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::Duplicate),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::Swap(a, b)),
        3 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::Number(a, b)),
        1 => (any::<usize>(), proptest::char::range(' ', '~'))
            .prop_map(|(a, c)| Mutation::Flip(a, c)),
    ];
    proptest::collection::vec(one, 1..=3)
}

/// Byte ranges of the number tokens of `text` (digits with sign, point and exponent).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if !starts {
            i += 1;
            continue;
        }
        let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
        let mut j = i;
        while j < b.len() && (b[j].is_ascii_digit() || b".eE".contains(&b[j])) {
            if b"eE".contains(&b[j]) && j + 1 < b.len() && b[j + 1] == b'-' {
                j += 1;
            }
            j += 1;
        }
        spans.push((start, j));
        i = j;
    }
    spans
}

/// `text` with the mutations applied in order.
pub fn apply(text: &str, edits: &[Mutation]) -> String {
    let mut text = text.to_string();
    for m in edits {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let n = lines.len();
        match *m {
            Mutation::Delete(i) if n > 0 => {
                lines.remove(i % n);
            }
            Mutation::Duplicate(i) if n > 0 => {
                lines.insert(i % n, lines[i % n].clone());
            }
            Mutation::Swap(a, b) if n > 0 => lines.swap(a % n, b % n),
            Mutation::Number(k, v) => {
                let spans = number_spans(&text);
                if !spans.is_empty() {
                    let (s, e) = spans[k % spans.len()];
                    text.replace_range(s..e, NUMBERS[v % NUMBERS.len()]);
                }
                continue;
            }
            Mutation::Flip(k, c) if !text.is_empty() => {
                let chars: Vec<(usize, char)> = text.char_indices().collect();
                let (at, old) = chars[k % chars.len()];
                text.replace_range(at..at + old.len_utf8(), &c.to_string());
                continue;
            }
            _ => {}
        }
        text = lines.join("\n") + "\n";
    }
    text
}

/// What an input ended in.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// A result with every number finite.
    Result,
    /// A typed error with this message.
    Error(String),
}

/// Every number in `value` is finite (serde_json writes NaN and infinities as `null`; the
/// results checked here have no optional fields).
fn finite_json(value: &serde_json::Value) -> bool {
    match value {
        serde_json::Value::Null => false,
        serde_json::Value::Array(a) => a.iter().all(finite_json),
        serde_json::Value::Object(o) => o.values().all(finite_json),
        serde_json::Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        _ => true,
    }
}

fn checked<T: serde::Serialize>(what: &str, value: &T) -> Result<(), String> {
    let json = serde_json::to_value(value).map_err(|e| format!("{what}: {e}"))?;
    if finite_json(&json) {
        Ok(())
    } else {
        Err(format!("{what} holds a non-finite number"))
    }
}

/// Runs a problem file (`.toml`) or a raw model (`.json`) as `run` / `solve` do.
/// `Err` is a defect (non-finite result or empty message); typed errors are `Ok(Error)`.
pub fn evaluate(name: &str, text: &str) -> Result<Outcome, String> {
    let error = |e: String| {
        if e.trim().is_empty() {
            Err("an error without a message".to_string())
        } else {
            Ok(Outcome::Error(e))
        }
    };
    if name.ends_with(".json") {
        let scene = match RawModel::from_json(text, Path::new(name)).and_then(|m| m.build()) {
            Ok(s) => s,
            Err(e) => return error(e.to_string()),
        };
        let problem = StaticProblem::loads_from_zero(&scene.model, &scene.supports);
        return match solve_static(&problem, &scene.settings) {
            Ok(eq) => {
                let supported: Vec<usize> = scene.supports.list.iter().map(|s| s.node).collect();
                checked("solve report", &SolveReport::new(&scene.model, &eq, &supported))
                    .map(|_| Outcome::Result)
            }
            Err(e) => error(e.to_string()),
        };
    }
    let problem = match Problem::from_toml(text, Path::new(name)) {
        Ok(p) => p,
        Err(e) => return error(e.to_string()),
    };
    let robot = match problem.assemble_robot() {
        Ok(r) => r,
        Err(e) => return error(e.to_string()),
    };
    checked("rest shape", &robot.rest)?;
    checked("actuators", &robot.actuators)?;
    match walk(&robot, &problem.gait, &problem.solver.equilibrium) {
        Ok(w) => {
            checked("walk", &w)?;
            checked("motion", &w.motion()).map(|_| Outcome::Result)
        }
        Err(e) => error(e.to_string()),
    }
}

/// [`evaluate`] on its own thread, with panics caught and a time bound.
pub fn evaluate_bounded(name: &str, text: &str, bound: Duration) -> Result<Outcome, String> {
    let (tx, rx) = mpsc::channel();
    let (n, t) = (name.to_string(), text.to_string());
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(|| evaluate(&n, &t));
        let _ = tx.send(r.unwrap_or_else(|p| {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(format!("panic: {msg}"))
        }));
    });
    rx.recv_timeout(bound).unwrap_or_else(|_| Err(format!("no answer within {bound:?}")))
}

/// The seed files: every problem file and raw model in `problems/`.
pub fn seeds() -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = std::fs::read_dir("problems")
        .expect("problems/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "json"))
        .map(|p| (p.display().to_string(), std::fs::read_to_string(&p).expect("readable")))
        .collect();
    out.sort();
    out
}

/// Counters of a fuzz run.
#[derive(Debug, Default)]
pub struct Tally {
    /// Inputs tried.
    pub inputs: usize,
    /// Inputs that ended in a result.
    pub results: usize,
    /// Inputs that ended in a typed error.
    pub errors: usize,
}

/// Runs `cases` mutated inputs with a fixed `seed`; panics with the (shrunk) input on the
/// first defect.
pub fn run(cases: u32, seed: u8, bound: Duration) -> Tally {
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let seeds = seeds();
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let tally = std::cell::RefCell::new(Tally::default());
    let strategy = (0..seeds.len(), mutations());
    let result = runner.run(&strategy, |(file, edits)| {
        let (name, text) = &seeds[file];
        let mutated = apply(text, &edits);
        let outcome = evaluate_bounded(name, &mutated, bound);
        let mut t = tally.borrow_mut();
        t.inputs += 1;
        match outcome {
            Ok(Outcome::Result) => t.results += 1,
            Ok(Outcome::Error(_)) => t.errors += 1,
            Err(defect) => {
                return Err(TestCaseError::fail(format!("{name}: {defect}\n---\n{mutated}")))
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("fuzz defect: {e}");
    }
    tally.into_inner()
}
