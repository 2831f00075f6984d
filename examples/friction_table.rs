//! The friction gait model against the stick-slip rule on the paper's corner (m = 1): one
//! cycle per row of friction coefficients, the feet that stuck in each half and the step
//! against the rule's (docs/friction.md).
//!
//! `cargo run --release --example friction_table -- PAYLOAD [MU_F,MU_B,MU_L ...]`
//! (payload in multiples of the self-weight, default 0; default rows: the table of the docs).

use activeweave::robot::{walk_cycles, FrictionSpec, GaitModel, GaitSpec};
use activeweave::scene::Problem;
use std::path::Path;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let payload: f64 = args.first().map_or(0.0, |a| a.parse().expect("payload"));
    let rows: Vec<[f64; 3]> = if args.len() > 1 {
        args[1..]
            .iter()
            .map(|r| {
                let v: Vec<f64> = r.split(',').map(|x| x.parse().expect("mu")).collect();
                [v[0], v[1], v[2]]
            })
            .collect()
    } else {
        vec![
            [0.2, 0.8, 0.8],
            [0.2, 0.8, 4.0],
            [0.2, 0.8, 6.0],
            [0.2, 0.8, 8.0],
            [0.05, 0.8, 8.0],
            [0.5, 0.8, 8.0],
            [0.2, 2.0, 8.0],
            [0.5, 0.5, 0.5],
            [2.0, 2.0, 2.0],
        ]
    };
    let p = Problem::read(Path::new("problems/woven_corner.toml")).expect("problem");
    let robot = p.assemble_robot().expect("robot").with_payload(payload).expect("payload");
    let t = Instant::now();
    // one cycle of each model from the same loaded state (the table's subject; a friction
    // gait's periodic orbit can take tens of cycles, docs/friction.md)
    let rule = walk_cycles(&robot, &p.gait, &p.solver.equilibrium, 1).expect("rule");
    let t_rule = t.elapsed().as_secs_f64();
    let s_rule = rule.cycles[0].motion.step;
    println!("payload {payload} x self-weight; rule step {:.4} mm ({t_rule:.3} s)", s_rule * 1e3);
    println!("| mu_f | mu_b | mu_l | stick heating | stick cooling | rule holds | step (mm) | step / rule | time (s) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for mu in rows {
        let gait = GaitSpec {
            model: GaitModel::Friction,
            friction: Some(FrictionSpec::uniform(mu[0], mu[1], mu[2])),
            cycles: 1,
            ..p.gait.clone()
        };
        let t = Instant::now();
        match walk_cycles(&robot, &gait, &p.solver.equilibrium, 1) {
            Ok(w) => {
                let dt = t.elapsed().as_secs_f64();
                let h = w.cycles[0].friction.as_ref().expect("friction");
                let s = w.cycles[0].motion.step;
                println!(
                    "| {} | {} | {} | {} | {} | {} | {:.4} | {:.3} | {dt:.1} |",
                    mu[0],
                    mu[1],
                    mu[2],
                    h.heating_sticking().join(", "),
                    h.cooling_sticking().join(", "),
                    if h.follows(&p.gait.heating, &p.gait.cooling) { "yes" } else { "no" },
                    s * 1e3,
                    s / s_rule,
                );
            }
            Err(e) => println!("| {} | {} | {} | failed: {e} |", mu[0], mu[1], mu[2]),
        }
    }
}
