use activeweave::robot::{compress, CompressionSpec};
use activeweave::scene::Problem;
use std::time::Instant;
fn main() {
    let m: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let inc: usize = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(8);
    let mut p = Problem::default_corner();
    p.robot = p.robot.with_refinement(m);
    let robot = p.assemble_robot().unwrap();
    println!("nodes {} lowest other {}", robot.model.node_count(), robot.rest.lowest_other_node);
    let it: usize = std::env::args().nth(3).and_then(|s| s.parse().ok()).unwrap_or(60);
    let to: f64 = std::env::args().nth(4).and_then(|s| s.parse().ok()).unwrap_or(0.25);
    let spec = CompressionSpec {
        increments: inc,
        to,
        contact: activeweave::contact::ContactSettings {
            max_iterations: it,
            program_tolerance: std::env::args()
                .nth(5)
                .and_then(|s| s.parse().ok())
                .unwrap_or(activeweave::contact::ContactSettings::default().program_tolerance),
            ..Default::default()
        },
        ..Default::default()
    };
    let t = Instant::now();
    let c = compress(&robot, &spec, &p.solver.equilibrium);
    println!("{:.2} s", t.elapsed().as_secs_f64());
    match c {
        Ok(c) => {
            for r in &c.records {
                println!(
                    "{} {:?} h {:.5} F {:.5e} low {:.3e} it {}",
                    r.cycle, r.stroke, r.height, r.force, r.lowest_node, r.iterations
                );
            }
            println!(
                "peak {} recovery {:.3e} loaded {:.3e} iters {}",
                c.peak_force, c.recovery, c.loaded_recovery, c.iterations
            );
        }
        Err(e) => {
            println!("error: {e}");
            if let activeweave::robot::CompressionError::Contact {
                source: activeweave::contact::ContactError::NotConverged(d),
                ..
            } = &e
            {
                println!("{:?}", d.residuals);
            }
        }
    }
}
