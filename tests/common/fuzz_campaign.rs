//! A fuzz campaign (issue 32, item 6): seeded cases through the binary (`fuzz_run.rs`),
//! the metamorphic oracles (`fuzz_oracles.rs`) on every accepted one, and a tally whose
//! defects name the file, command, edits, what went wrong and the input itself.

use crate::fuzz::{self, Mutation, Seed};
use crate::fuzz_oracles as oracle;
use crate::fuzz_run::{invoke, Cmd, Outcome, MIRRORED, SCHEDULE};
use activeweave::scene::Problem;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::time::Duration;

/// Counters of a campaign.
#[derive(Debug, Default)]
pub struct Tally {
    /// Inputs tried (one command each).
    pub inputs: usize,
    /// Inputs that ended in a result.
    pub results: usize,
    /// Inputs that ended in a typed error.
    pub errors: usize,
    /// Metamorphic comparisons made (each one more child process).
    pub oracle_checks: usize,
    /// What went wrong, one entry per defective input.
    pub defects: Vec<String>,
}

/// Runs `text` (the seed `seed` after `edits`) under `cmd` and, if it is accepted, through
/// the oracles that apply to it.
pub fn check(
    seed: &Seed,
    edits: &[Mutation],
    cmd: Cmd,
    rng: &mut ChaCha8Rng,
    bound: Duration,
    t: &mut Tally,
) {
    let text = fuzz::apply(&seed.text, edits);
    t.inputs += 1;
    let found = match invoke(cmd, &seed.name, &text, SCHEDULE, bound) {
        Err(d) => Err(d),
        Ok(Outcome::Error(_)) => {
            t.errors += 1;
            Ok(())
        }
        Ok(Outcome::Result(v)) => {
            t.results += 1;
            oracles(seed, &text, cmd, &v, rng, bound, t)
        }
    };
    if let Err(d) = found {
        let input = if edits.is_empty() { String::new() } else { format!("\n---\n{text}---") };
        let defect = format!("{} under {cmd:?}, edits {edits:?}: {d}{input}", seed.name);
        eprintln!("fuzz defect: {defect}");
        t.defects.push(defect);
    }
}

/// The oracles of an accepted input whose result is `v`.
fn oracles(
    seed: &Seed,
    text: &str,
    cmd: Cmd,
    v: &serde_json::Value,
    rng: &mut ChaCha8Rng,
    bound: Duration,
    t: &mut Tally,
) -> Result<(), String> {
    let again = |text: &str, schedule: &str, t: &mut Tally| {
        t.oracle_checks += 1;
        match invoke(cmd, &seed.name, text, schedule, bound)? {
            Outcome::Result(w) => Ok(w),
            Outcome::Error(e) => {
                Err(format!("accepted, but its transformed input is refused: {e}"))
            }
        }
    };
    match cmd {
        Cmd::Path if oracle::mirror_symmetric(&seed.name, text) => {
            let rtol = Problem::from_toml(text, Path::new(&seed.name))
                .map_err(|e| e.to_string())?
                .solver
                .equilibrium
                .relative_tolerance;
            let w = again(text, MIRRORED, t).map_err(|e| format!("mirrored schedule: {e}"))?;
            oracle::mirrored_paths(v, &w, oracle::TOLERANCE_FACTOR * rtol)
        }
        Cmd::Solve => {
            let model: serde_json::Value =
                serde_json::from_str(text).map_err(|e| format!("accepted, not JSON: {e}"))?;
            let tol = oracle::tolerance(&model);
            let transformed = [
                oracle::to_millimetres(&model),
                Some(oracle::permuted(&model, rng)),
                oracle::rigid_motion(&model, rng),
            ];
            for (m, e) in transformed.into_iter().flatten() {
                let w =
                    again(&m.to_string(), SCHEDULE, t).map_err(|d| format!("{}: {d}", e.what))?;
                oracle::same_solve(v, &w, &e, tol)?;
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

/// Every seed under every command it runs under (without the slow ones if `quick`).
pub fn unmutated(quick: bool, bound: Duration) -> Tally {
    let mut t = Tally::default();
    let mut rng = fuzz::rng(0);
    for seed in fuzz::seeds() {
        for cmd in Cmd::for_seed(&seed.name, &seed.text) {
            if !(quick && cmd.slow_on(&seed.name)) {
                check(&seed, &[], cmd, &mut rng, bound, &mut t);
            }
        }
    }
    t
}

/// `cases` mutated inputs drawn from `seed`: a seed file, a command it runs under (without
/// the slow ones if `quick`) and 1 to 3 edits each.
pub fn mutated(cases: usize, seed: u64, quick: bool, bound: Duration) -> Tally {
    let seeds = fuzz::seeds();
    let mut rng = fuzz::rng(seed);
    let mut t = Tally::default();
    for _ in 0..cases {
        let s = seeds.choose(&mut rng).expect("seed files");
        let cmds: Vec<Cmd> = Cmd::for_seed(&s.name, &s.text)
            .into_iter()
            .filter(|c| !(quick && c.slow_on(&s.name)))
            .collect();
        let cmd = *cmds.choose(&mut rng).expect("a command");
        let edits = fuzz::mutations(&mut rng);
        check(s, &edits, cmd, &mut rng, bound, &mut t);
    }
    t
}
