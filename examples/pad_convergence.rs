//! Mesh convergence of the woven corner's step with point and pad-bonded SMA ends: the
//! periodic step at refinements 1 to 6, payloads 0 and 20 x self-weight, `pad = 0` (a point
//! end) and a 5 mm square bonded pad (issue 31, item 2).
//! Run: `cargo run --release --example pad_convergence` (prints a markdown table).

use activeweave::robot::walk;
use activeweave::scene::Problem;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let pads = [0.0, 0.005];
    let payloads = [0.0, 20.0];
    println!(
        "| m | DOF | payload | step, pad 0 (mm) | step, pad 5 mm (mm) | pad / point | time (s) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for m in 1..=6 {
        for &payload in &payloads {
            let mut steps = Vec::new();
            let mut dof = 0;
            let t = Instant::now();
            for &pad in &pads {
                let mut problem = Problem::default_corner();
                problem.robot = problem.robot.with_refinement(m);
                problem.load.payload = payload;
                problem.actuators.iter_mut().for_each(|a| a.pad = pad);
                let robot = problem.assemble_robot()?;
                dof = robot.model.dof_count();
                let step = match walk(&robot, &problem.gait, &problem.solver.equilibrium) {
                    Ok(w) => format!("{:.4}", w.motion().step * 1e3),
                    Err(e) => format!("({e})"),
                };
                steps.push(step);
            }
            let ratio = match (steps[0].parse::<f64>(), steps[1].parse::<f64>()) {
                (Ok(a), Ok(b)) if a != 0.0 => format!("{:.3}", b / a),
                _ => "-".into(),
            };
            println!(
                "| {m} | {dof} | {payload} | {} | {} | {ratio} | {:.2} |",
                steps[0],
                steps[1],
                t.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}
