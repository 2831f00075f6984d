//! Failure survey of SMA placements on the woven corner: every `STRIDE`-th mirror pair of
//! grid holes (all pairs, no length filter), the paper's spring, walked at the default 20 x
//! self-weight with the stick-slip rule, m = 1; failures grouped by named reason.
//! Run: `cargo run --release --example heating_snap_survey -- [STRIDE] [plain|positive|negative|all]`
//! (default 20; `plain` without `limit_points`; `positive` or `negative`: with the branch
//! chosen at bifurcations, `[solver.equilibrium] bifurcation`; `all`: at the defaults, over
//! every unordered pair of the 108 face references `(face, i, j)`, i, j in 0..=5 on each of
//! the three faces: 5778 pairs, a node on a fold counted once per face, the same hole twice
//! and pairs too close for the spring included, as the survey counts them). Every
//! failure's full message goes to stderr.

use activeweave::model::{node_position, CoilSpring};
use activeweave::robot::{install, walk, ActuatorSpec, HoleRef, Robot};
use activeweave::scene::Problem;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// The named reason of a failure: the error text up to its first number.
fn reason(e: &str) -> String {
    let cut = e.find(|c: char| c.is_ascii_digit()).unwrap_or(e.len());
    e[..cut.min(90)].trim_end().to_string()
}

fn main() -> anyhow::Result<()> {
    faer::set_global_parallelism(faer::Par::Seq);
    let stride: usize = std::env::args().nth(1).map_or(Ok(20), |s| s.parse())?;
    let mut problem = Problem::default_corner();
    // `-- STRIDE plain`: the load-controlled Newton only (the default of the solver)
    let mode = std::env::args().nth(2).unwrap_or_default();
    let all = mode == "all";
    problem.solver.equilibrium.limit_points = mode != "plain";
    problem.solver.equilibrium.bifurcation = match mode.as_str() {
        "positive" => activeweave::solve::BranchChoice::Positive,
        "negative" => activeweave::solve::BranchChoice::Negative,
        _ => activeweave::solve::BranchChoice::Stop,
    };
    let base =
        Robot::assemble(problem.robot.build()?, &[], &problem.load, &problem.solver.form_finding)?;
    let x = &base.rest.positions;
    let holes = base.weave.set("holes")?;
    let mut refs: Vec<(usize, HoleRef)> = Vec::new();
    for f in &base.weave.faces {
        for i in 0..=5 {
            for j in 0..=5 {
                if let Some(node) = f.grid_node(i, j) {
                    let fresh =
                        all || (holes.contains(&node) && !refs.iter().any(|(m, _)| *m == node));
                    if fresh {
                        refs.push((node, HoleRef::grid(&f.name, i, j)));
                    }
                }
            }
        }
    }
    let mut pairs = Vec::new();
    for (a, (na, ra)) in refs.iter().enumerate() {
        for (nb, rb) in &refs[a + 1..] {
            let (pa, pb) = (node_position(x, *na), node_position(x, *nb));
            if all || pa.y + pb.y > 1e-9 {
                pairs.push((ra.clone(), rb.clone()));
            }
        }
    }
    let total = pairs.len();
    eprintln!("{} holes", refs.len());
    let sample: Vec<_> = pairs.into_iter().step_by(stride).collect();
    let t0 = std::time::Instant::now();
    let outcomes: Vec<(String, Result<f64, String>)> = sample
        .par_iter()
        .map(|(a, b)| {
            let spec = ActuatorSpec {
                from: a.clone(),
                to: b.clone(),
                mirror: true,
                spring: CoilSpring::paper(),
                installed_length: None,
                pad: 0.0,
            };
            let mut r = base.clone();
            let step = install(&mut r.model, &r.weave, &r.rest.positions, &[spec])
                .map_err(|e| format!("install: {e}"))
                .and_then(|installed| {
                    r.actuators = installed;
                    walk(&r, &problem.gait, &problem.solver.equilibrium)
                        .map(|w| w.motion().step)
                        .map_err(|e| e.to_string())
                });
            (format!("{a} - {b}"), step)
        })
        .collect();
    let mut classes: BTreeMap<String, (usize, String)> = BTreeMap::new();
    for (name, o) in &outcomes {
        let key = match o {
            Ok(_) => "ok".to_string(),
            Err(e) => {
                eprintln!("{name}: {e}");
                reason(e)
            }
        };
        classes.entry(key).or_insert((0, name.clone())).0 += 1;
    }
    println!(
        "{} of {total} mirror pairs (every {stride}th), {:.1} s",
        sample.len(),
        t0.elapsed().as_secs_f64()
    );
    println!("| outcome | pairs | share | example |");
    println!("|---|---|---|---|");
    for (k, (n, ex)) in &classes {
        println!("| {k} | {n} | {:.1} % | {ex} |", 100.0 * *n as f64 / sample.len() as f64);
    }
    Ok(())
}
