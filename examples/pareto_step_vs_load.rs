//! Pareto front of step size against payload for the woven corner: copy this to script a
//! study of your own.
//!
//! By default the study is `problems/studies/corner_step_vs_payload.toml` (three SMA
//! installed lengths x eight payloads, about half a second): the front over all designs,
//! its hypervolume and each front point's design. With the argument `optimized` it is
//! `problems/studies/corner_pareto_step_vs_payload.toml`: the epsilon-constraint front,
//! one SQP optimization of the attachment per payload bound (a few minutes on 2 cores).
//! Results go to `out/pareto_example/` (store, CSV, JSON, plots).
//!
//! Run: `cargo run --release --example pareto_step_vs_load [optimized]`

use activeweave::study::export::export;
use activeweave::study::{run_study, RobotEvaluator, RunOptions, Store, StoreMeta, Study};
use std::path::Path;

fn main() -> anyhow::Result<()> {
    let optimized = std::env::args().nth(1).as_deref() == Some("optimized");
    let file = if optimized {
        "problems/studies/corner_pareto_step_vs_payload.toml"
    } else {
        "problems/studies/corner_step_vs_payload.toml"
    };
    let study = Study::read(Path::new(file))?;
    let out = Path::new("out/pareto_example").join(if optimized { "optimized" } else { "grid" });
    std::fs::create_dir_all(&out)?;
    // A rerun continues the stored study (and refuses one of another study).
    let store =
        Store::create_or_resume(&out.join("study.sqlite"), &StoreMeta::of(&study, "1/1"), true)?;
    let evaluator = RobotEvaluator::new(&study);
    let options = RunOptions { progress: true, ..Default::default() };
    let summary = run_study(&study.points, &evaluator, &store, &options)?;
    println!("{}: {} points computed in {:.1} s", study.name(), summary.computed, summary.seconds);
    let exported = export(&store.rows()?, &study.name(), &study.section.front, &out)?;
    let front = exported.front.ok_or_else(|| anyhow::anyhow!("no point finished"))?;
    println!(
        "front: {} of {} points, hypervolume {:.4} mm x self-weight against ({}, {})",
        front.points.len(),
        front.candidates,
        front.hypervolume,
        front.reference[0],
        front.reference[1]
    );
    println!("| payload (x self-weight) | step (mm) | SMA ends | pre-stretch | load centre (m) |");
    println!("|---|---|---|---|---|");
    for p in &front.points {
        let d = &p.outputs.design;
        let ends: Vec<String> = d.ends.iter().map(|e| format!("{} - {}", e[0], e[1])).collect();
        let stretch: Vec<String> = d.prestretch.iter().map(|s| format!("{s:.3}")).collect();
        println!(
            "| {} | {:.4} | {} | {} | ({}, {}) |",
            p.objectives[0],
            p.objectives[1],
            ends.join("; "),
            stretch.join(", "),
            d.load_centre[0],
            d.load_centre[1]
        );
    }
    println!("wrote {}", out.display());
    Ok(())
}
