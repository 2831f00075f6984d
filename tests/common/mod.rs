//! Shared builders for the integration tests.
#![allow(dead_code)]

pub mod cli;

use activeweave::model::Model;
use activeweave::robot::{walk, Robot};
use activeweave::scene::Problem;
use std::path::Path;

/// The four modular robots with problem files `problems/woven_<name>.toml`.
pub const MODULAR_ROBOTS: [&str; 4] = ["cube", "walker", "crawler", "dog"];

/// The problem file `problems/woven_<robot>.toml`.
pub fn robot_problem(robot: &str) -> Problem {
    Problem::read(Path::new(&format!("problems/woven_{robot}.toml"))).unwrap()
}

/// The periodic step of `robot` walking with `problem`'s gait and solver settings, m.
pub fn step_of(problem: &Problem, robot: &Robot) -> f64 {
    walk(robot, &problem.gait, &problem.solver.equilibrium).unwrap().motion().step
}

/// A 1e3 N/m bar, 1e-2 N m/rad hinge sheet with out-of-plane wobble (see `model::sample`).
pub fn sheet(n: usize, side: f64, wobble: f64, _seed: u64) -> Model {
    activeweave::model::sample::sheet(n, side, wobble, 1e3, 1e-2)
}

/// Dense symmetric eigenvalues (ascending) of a faer matrix.
pub fn eigenvalues(m: &faer::Mat<f64>) -> Vec<f64> {
    let e = m.self_adjoint_eigenvalues(faer::Side::Lower).expect("eigen");
    let mut v: Vec<f64> = e.to_vec();
    v.sort_by(f64::total_cmp);
    v
}
