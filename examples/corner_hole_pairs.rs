//! Brute-force ground truth for SMA placement on the woven corner: every mirror pair of
//! attachment holes whose rest-shape distance is within 1.5 mm of the paper's installed
//! length (35.6 mm), with its step at 20 x self-weight under the stick-slip rule.
//! Run: `cargo run --release --example corner_hole_pairs` (a markdown table, best first).

use activeweave::model::node_position;
use activeweave::robot::{walk, ActuatorSpec, HoleRef, Robot};
use activeweave::scene::Problem;
use rayon::prelude::*;

fn main() -> anyhow::Result<()> {
    faer::set_global_parallelism(faer::Par::Seq);
    let problem = Problem::default_corner();
    let base =
        Robot::assemble(problem.robot.build()?, &[], &problem.load, &problem.solver.form_finding)?;
    let x = &base.rest.positions;
    let n = 5;
    let mut refs = Vec::new();
    for f in &base.weave.faces {
        for i in 0..=n {
            for j in 0..=n {
                if let Some(node) = f.grid_node(i, j) {
                    if base.weave.set("holes")?.contains(&node)
                        && !refs.iter().any(|(m, _): &(usize, HoleRef)| *m == node)
                    {
                        refs.push((node, HoleRef::grid(&f.name, i, j)));
                    }
                }
            }
        }
    }
    let mut pairs = Vec::new();
    for (a, (na, ra)) in refs.iter().enumerate() {
        for (nb, rb) in &refs[a + 1..] {
            let d = (node_position(x, *na) - node_position(x, *nb)).norm();
            let (pa, pb) = (node_position(x, *na), node_position(x, *nb));
            // one SMA of each mirror pair: the one on the +y side (or straddling the plane)
            if (d - 0.0356).abs() < 1.5e-3 && pa.y + pb.y > 1e-9 {
                pairs.push((ra.clone(), rb.clone(), d));
            }
        }
    }
    let mut rows: Vec<(String, f64, f64)> = pairs
        .par_iter()
        .filter_map(|(a, b, d)| {
            let spec = ActuatorSpec {
                from: a.clone(),
                to: b.clone(),
                mirror: true,
                spring: activeweave::model::CoilSpring::paper(),
                installed_length: None,
                pad: 0.0,
            };
            let weave = problem.robot.build().ok()?;
            let robot =
                Robot::assemble(weave, &[spec], &problem.load, &problem.solver.form_finding)
                    .ok()?;
            let step = walk(&robot, &problem.gait, &problem.solver.equilibrium)
                .map(|w| w.motion().step)
                .unwrap_or(f64::NAN);
            Some((format!("{a} - {b}"), *d, step))
        })
        .collect();
    rows.sort_by(|p, q| q.2.total_cmp(&p.2));
    println!("| holes (face [i, j]) | rest distance (mm) | step at 20x (mm) |");
    println!("|---|---|---|");
    for (name, d, s) in rows {
        println!("| {name} | {:.2} | {:+.4} |", d * 1e3, s * 1e3);
    }
    Ok(())
}
