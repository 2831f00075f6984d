use activeweave::robot::{walk, GaitSpec};
use activeweave::scene::Problem;
use std::time::Instant;
fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut problem = Problem::default_corner();
    if let Ok(m) = std::env::var("M") {
        if let activeweave::scene::RobotSpec::Corner(s) = &mut problem.robot {
            s.refinement = m.parse().unwrap();
        }
    }
    let ai: usize = std::env::var("AI")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(problem.gait.actuation_increments);
    let gait = GaitSpec { cycles: 1, actuation_increments: ai, ..problem.gait.clone() };
    if let Ok(c) = std::env::var("CHORD") {
        let c: usize = c.parse().unwrap();
        problem.solver.form_finding.chord_steps = c;
        problem.solver.equilibrium.chord_steps = c;
    }
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut best = (f64::MAX, f64::MAX);
    for _ in 0..n {
        let t = Instant::now();
        let robot = problem.assemble_robot().expect("robot");
        let t1 = t.elapsed().as_secs_f64();
        let w = walk(&robot, &gait, &problem.solver.equilibrium).expect("walk");
        let t2 = t.elapsed().as_secs_f64() - t1;
        best = (best.0.min(t1), best.1.min(t2));
        if n == 1 {
            let s = &robot.rest.stats;
            println!(
                "form: inc {} it {} fact {} shifted {} cuts {} log {:?}",
                s.increments,
                s.iterations,
                s.factorizations,
                s.shifted_factorizations,
                s.step_cuts,
                s.increment_log
            );
            let s = &w.loaded.stats;
            println!(
                "load: inc {} it {} fact {} log {:?}",
                s.increments, s.iterations, s.factorizations, s.increment_log
            );
            for c in &w.cycles {
                for s in [&c.actuated.stats, &c.relaxed.stats] {
                    println!(
                        "half: inc {} it {} fact {} log {:?}",
                        s.increments, s.iterations, s.factorizations, s.increment_log
                    );
                }
            }
            println!("step {:.6e}", w.motion().step);
        }
    }
    println!("best: form {:.2} ms, walk {:.2} ms", best.0 * 1e3, best.1 * 1e3);
}
