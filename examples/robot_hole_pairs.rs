//! The enumeration behind the SMA holes of the modular robots' problem files
//! (`tests/common/holes.rs`): every candidate mirror pair with its step at the problem's
//! payload and at 0 / 20 / 70 x self-weight, sorted by step. The test
//! `problem_files_use_the_best_hole_pair` (tests/test_robot_steps.rs) checks that the problem
//! files use the best one.
//!
//! `cargo run --release --example robot_hole_pairs -- [cube|walker|crawler|dog]`

#[path = "../tests/common/holes.rs"]
mod holes;

use activeweave::robot::{walk, Robot};
use activeweave::scene::Problem;
use holes::{candidate_pairs, hole_refs, with_pair};
use std::path::Path;

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "cube".into());
    let p = Problem::read(Path::new(&format!("problems/woven_{which}.toml"))).expect("problem");
    let weave = p.robot.build().unwrap();
    let base = Robot::assemble(weave.clone(), &[], &p.load, &p.solver.form_finding).unwrap();
    let holes = hole_refs(&weave);
    let mut results = Vec::new();
    for (ha, hb, d) in candidate_pairs(&weave, &base) {
        let r = with_pair(&base, &ha, &hb);
        let at = |q: f64| {
            r.with_payload(q)
                .ok()
                .and_then(|rr| walk(&rr, &p.gait, &p.solver.equilibrium).ok())
                .map_or(f64::NAN, |w| w.motion().step)
        };
        results.push((ha, hb, d, at(p.load.payload), [at(0.0), at(20.0), at(70.0)]));
    }
    results.sort_by(|u, v| v.3.total_cmp(&u.3));
    let forward = results.iter().filter(|r| r.3 > 0.0).count();
    println!(
        "{which}: {} holes, {} pairs within 1 mm of 35.6 mm, {forward} walk forward",
        holes.len(),
        results.len()
    );
    println!(
        "| from | to | rest distance (mm) | step at {} x (mm) | 0 x | 20 x | 70 x | 70/0 |",
        p.load.payload
    );
    for (ha, hb, d, s, t) in &results {
        println!(
            "| {ha} | {hb} | {:.2} | {:.4} | {:.4} | {:.4} | {:.4} | {:.3} |",
            d * 1e3,
            s * 1e3,
            t[0] * 1e3,
            t[1] * 1e3,
            t[2] * 1e3,
            t[2] / t[0]
        );
    }
}
