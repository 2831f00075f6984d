//! Goal (issue 12, item 7): adjoint gradients through the gait model `friction` are exact
//! where the active set (sticking, sliding, separated feet) does not change.

use activeweave::robot::{FrictionSpec, GaitModel, Robot};
use activeweave::scene::Problem;
use activeweave::sensitivity::check::{central_difference_with, judge, Status};
use activeweave::sensitivity::{gait_gradient, Functional, Parameter};
use std::path::Path;

fn friction_corner(mu: [f64; 3], payload: f64) -> (Problem, Robot) {
    let mut p = Problem::read(Path::new("problems/woven_corner.toml")).unwrap();
    p.gait.model = GaitModel::Friction;
    p.gait.friction = Some(FrictionSpec::uniform(mu[0], mu[1], mu[2]));
    p.gait.cycles = 1;
    let r = p.assemble_robot().unwrap().with_payload(payload).unwrap();
    (p, r)
}

#[test]
#[ignore]
fn probe() {
    let v: Vec<f64> = std::env::var("PROBE").unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    let (p, r) = friction_corner([v[0], v[1], v[2]], v[3]);
    let params = Parameter::all(&r);
    for q in &params { eprintln!("{} = {}", q.name, q.value(&r)); }
    let fs = [Functional::Step, Functional::L1, Functional::SmaPull];
    let t = std::time::Instant::now();
    let g = gait_gradient(&r, &p.gait, &p.solver.equilibrium, &params, &fs).unwrap();
    eprintln!("gradient {:?}", t.elapsed());
    for (k, q) in params.iter().enumerate() {
        if !["payload", "from[0].v", "installed_length[0]"].contains(&q.name.as_str()) { continue; }
        let fd = central_difference_with(&r, &p.gait, &p.solver.equilibrium, q, &fs, &[1e-3, 1e-4]);
        for (f, func) in fs.iter().enumerate() {
            eprintln!("{} {}: adjoint {:e} fd {:e} note {:?} -> {:?}", q.name, func.name(), g.gradient[f][k], fd[f].value, fd[f].note, judge(g.gradient[f][k], &fd[f], 1e-6));
        }
    }
}
