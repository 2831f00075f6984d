//! The paper's corner optimized: where to attach the SMA pair for the largest step at 20 x
//! and at 70 x self-weight, and for the largest worst-case step over [0, 70] x, each
//! re-evaluated at refinement m = 4. Copy this to start a study of your own.
//!
//! Run: `cargo run --release --example optimize_corner` (about a minute on 2 cores).

use activeweave::design::{optimize, verify_refinement, RobotDesign};
use activeweave::scene::optimize::{Aggregate, Method};
use activeweave::scene::Problem;

fn main() -> anyhow::Result<()> {
    let text = std::fs::read_to_string("problems/optimize_corner.toml")?;
    let base = Problem::from_toml(&text, std::path::Path::new("problems/optimize_corner.toml"))?;
    // walks run inside rayon's parallel starts: faer sequential inside them
    faer::set_global_parallelism(faer::Par::Seq);
    println!("| study | start step (mm) | optimized (mm) | design (from u, v; to u, v) | walks | s | m = 4: start -> optimized (mm) |");
    println!("|---|---|---|---|---|---|---|");
    for (label, payloads, aggregate) in [
        ("20 x", vec![20.0], Aggregate::Worst),
        ("70 x", vec![70.0], Aggregate::Worst),
        ("worst of 0, 70 x", vec![0.0, 70.0], Aggregate::Worst),
    ] {
        let mut problem = base.clone();
        let spec = problem.optimize.as_mut().expect("the file has an [optimize] section");
        spec.payloads = payloads;
        spec.aggregate = aggregate;
        let design = RobotDesign::new(&problem)?;
        let report = optimize(&design, Method::Sqp, &|_, _| {})?;
        let fine = verify_refinement(&design, &report, 4)?;
        let x: Vec<String> = report.best.variables.iter().map(|v| format!("{:.3}", v.1)).collect();
        println!(
            "| {label} | {:.4} | {:.4} | {} | {} | {:.1} | {:.3} -> {:.3} |",
            report.start.objective,
            report.best.objective,
            x.join(", "),
            report.evaluations,
            report.seconds,
            fine.start,
            fine.best
        );
    }
    Ok(())
}
