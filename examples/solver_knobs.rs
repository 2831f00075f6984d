//! Solver knobs that should not change a result, checked on the five robots:
//! 1. `solver.form_finding.bar_softening` (continuation in the bar stiffness): rest shape,
//!    pre-stress energy, step at 20 x and Newton iterations for the plain ramp (s = 1,
//!    4 increments) and s = 0.1, 0.01 (1 increment);
//! 2. `gait.actuation_increments` 1 against 4: steps at 0 and 70 x self-weight and the
//!    Newton iterations of the gait.
//!
//! Run: `cargo run --release --example solver_knobs` (prints the markdown tables that
//! docs/validation.md quotes).

use activeweave::robot::walk;
use activeweave::scene::Problem;
use std::path::Path;

const ROBOTS: [&str; 5] = ["corner", "cube", "walker", "crawler", "dog"];

fn problem(robot: &str) -> anyhow::Result<Problem> {
    Ok(Problem::read(Path::new(&format!("problems/woven_{robot}.toml")))?)
}

fn main() -> anyhow::Result<()> {
    println!("| robot | bar_softening | rest apex height (mm) | pre-stress energy (J) | step at 20x (mm) | form-finding iterations |");
    println!("|---|---|---|---|---|---|");
    for robot in ROBOTS {
        for (s, increments) in [(1.0, 4), (0.1, 1), (0.01, 1)] {
            let mut p = problem(robot)?;
            p.solver.form_finding.bar_softening = s;
            p.solver.form_finding.increments = increments;
            p.load.payload = 20.0;
            let r = p.assemble_robot()?;
            let step = walk(&r, &p.gait, &p.solver.equilibrium)?.motion().step;
            println!(
                "| {robot} | {s} | {:.3} | {:.4e} | {:.4} | {} |",
                r.rest.height * 1e3,
                r.rest.energy.total(),
                step * 1e3,
                r.rest.stats.iterations
            );
        }
    }
    println!();
    println!("| robot | payload (x self-weight) | step, 1 increment (mm) | step, 4 increments (mm) | relative difference | gait iterations 1 / 4 |");
    println!("|---|---|---|---|---|---|");
    for robot in ROBOTS {
        let mut p = problem(robot)?;
        let base = p.assemble_robot()?;
        for payload in [0.0, 70.0] {
            let r = base.with_payload(payload)?;
            let mut out = Vec::new();
            for increments in [1, 4] {
                p.gait.actuation_increments = increments;
                let w = walk(&r, &p.gait, &p.solver.equilibrium)?;
                out.push((w.motion().step, w.iterations()));
            }
            let ((s1, i1), (s4, i4)) = (out[0], out[1]);
            println!(
                "| {robot} | {payload} | {:.6} | {:.6} | {:.1e} | {i1} / {i4} |",
                s1 * 1e3,
                s4 * 1e3,
                (s1 - s4).abs() / s4.abs()
            );
        }
    }
    Ok(())
}
