//! Where the woven corner's pipeline spends its Newton iterations and time: the bench's
//! pipeline (form-finding, relaxed shape under load, one actuation cycle) with the counters
//! of every stage, then the best time of `runs` repetitions.
//!
//! Run: `cargo run --release --example profile_corner -- [runs] [refinement]`
//! (defaults 30 and 1; docs/performance.md quotes its tables).

use activeweave::robot::{walk, GaitSpec};
use activeweave::scene::{Problem, RobotSpec};
use activeweave::solve::SolveStats;
use std::time::Instant;

fn line(stage: &str, s: &SolveStats) {
    println!(
        "| {stage} | {} | {} | {} | {} |",
        s.increments, s.iterations, s.factorizations, s.modified_tangent_steps
    );
}

fn main() -> anyhow::Result<()> {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().map_or(Ok(30), |a| a.parse())?;
    let refinement: usize = args.next().map_or(Ok(1), |a| a.parse())?;
    let mut problem = Problem::default_corner();
    if let RobotSpec::Corner(spec) = &mut problem.robot {
        spec.refinement = refinement;
    }
    let gait = GaitSpec { cycles: 1, ..problem.gait.clone() };
    let mut best = (f64::MAX, f64::MAX);
    for run in 0..runs.max(1) {
        let t = Instant::now();
        let robot = problem.assemble_robot()?;
        let t1 = t.elapsed().as_secs_f64();
        let w = walk(&robot, &gait, &problem.solver.equilibrium)?;
        let t2 = t.elapsed().as_secs_f64() - t1;
        best = (best.0.min(t1), best.1.min(t2));
        if run == 0 {
            println!("| stage | increments | Newton iterations | factorizations | modified-tangent steps |");
            println!("|---|---|---|---|---|");
            line("form-finding", &robot.rest.stats);
            line("relaxed shape under load", &w.loaded.stats);
            for c in &w.cycles {
                line("heating half", &c.actuated.stats);
                line("cooling half", &c.relaxed.stats);
            }
            println!("\nstep of the cycle: {:.6e} m", w.motion().step);
        }
    }
    println!(
        "best of {runs}: {:.2} ms form-finding, {:.2} ms loading and one cycle",
        best.0 * 1e3,
        best.1 * 1e3
    );
    Ok(())
}
