//! Shared builders for the integration tests.
#![allow(dead_code)]

pub mod cli;
pub mod doc;
pub mod holes;
pub mod payload;

use activeweave::design::{optimize, DesignReport, RobotDesign};
use activeweave::model::Model;
use activeweave::robot::{walk, Robot};
use activeweave::scene::optimize::Method;
use activeweave::scene::Problem;
use std::path::Path;

/// The four modular robots with problem files `problems/woven_<name>.toml`.
pub const MODULAR_ROBOTS: [&str; 4] = ["cube", "walker", "crawler", "dog"];

/// The problem file `problems/woven_<robot>.toml`.
pub fn robot_problem(robot: &str) -> Problem {
    Problem::read(Path::new(&format!("problems/woven_{robot}.toml"))).unwrap()
}

/// `problems/optimize_corner.toml`: the paper's corner with its `[optimize]` section.
pub fn optimize_corner() -> Problem {
    let text = std::fs::read_to_string("problems/optimize_corner.toml").unwrap();
    Problem::from_toml(&text, Path::new("optimize_corner.toml")).unwrap()
}

/// The design problem of `problem` and its search by `method`.
pub fn optimized(problem: &Problem, method: Method) -> (RobotDesign, DesignReport) {
    let design = RobotDesign::new(problem).unwrap();
    let report = optimize(&design, method, &|_, _| {}).unwrap();
    (design, report)
}

/// `problem` with the first SMA's ends at the face coordinates `from` and `to`.
pub fn with_ends(problem: &Problem, from: [f64; 2], to: [f64; 2]) -> Problem {
    let mut p = problem.clone();
    p.actuators[0].from.at = from;
    p.actuators[0].to.at = to;
    p
}

/// The periodic step of `robot` walking with `problem`'s gait and solver settings, m.
pub fn step_of(problem: &Problem, robot: &Robot) -> f64 {
    walk(robot, &problem.gait, &problem.solver.equilibrium).unwrap().motion().step
}

/// A triangulated `n x n` sheet of squares of side `side` (1e3 N/m bars, 1e-2 N m/rad
/// hinges, `model::sample::sheet`) with out-of-plane wobble: every node moved along z by
/// `wobble * side * U(-1, 1)` drawn from `seed`, stress-free in that shape.
pub fn sheet(n: usize, side: f64, wobble: f64, seed: u64) -> Model {
    use rand::{Rng, SeedableRng};
    let mut model = activeweave::model::sample::sheet(n, side, 0.0, 1e3, 1e-2);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for p in &mut model.nodes {
        p.z += wobble * side * rng.gen_range(-1.0..1.0);
    }
    let x = model.reference_positions();
    model.set_rest_state_to(&x).expect("a wobbled sheet has well-formed hinges");
    model
}

/// Dense symmetric eigenvalues (ascending) of a faer matrix.
pub fn eigenvalues(m: &faer::Mat<f64>) -> Vec<f64> {
    let e = m.self_adjoint_eigenvalues(faer::Side::Lower).expect("eigen");
    let mut v: Vec<f64> = e.to_vec();
    v.sort_by(f64::total_cmp);
    v
}
