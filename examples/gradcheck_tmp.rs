use activeweave::scene::Problem;
use activeweave::sensitivity::{check::central_difference, gait_gradient, Functional, Parameter};
fn main() {
    let mut p = Problem::default_corner();
    p.solver.equilibrium.relative_tolerance = 1e-13;
    p.solver.equilibrium.path_tolerance = 1e-9;
    let args: Vec<String> = std::env::args().collect();
    if args.len() > 1 {
        p.gait.heated = Some(vec![0]);
    }
    for payload in [0.0, 20.0, 70.0] {
        let robot = p.assemble_robot().unwrap().with_payload(payload).unwrap();
        let params = Parameter::all(&robot);
        let g = gait_gradient(&robot, &p.gait, &p.solver.equilibrium, &params, &Functional::ALL)
            .unwrap();
        for (k, par) in params.iter().enumerate() {
            let fd =
                central_difference(&robot, &p.gait, &p.solver.equilibrium, par, &Functional::ALL);
            for (f, func) in Functional::ALL.iter().enumerate() {
                let a = g.gradient[f][k];
                let d = fd[f].value;
                println!("{payload:>4} {:<20} {:<7} adj {a:+.9e} fd {d:+.9e} rel {:.1e} h {:.0e} agr {:.0e}", par.name, func.name(), (a-d).abs()/a.abs().max(d.abs()).max(1e-300), fd[f].step, fd[f].agreement);
            }
        }
    }
}
