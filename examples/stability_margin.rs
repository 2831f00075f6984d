//! Stability margin of the woven corner standing under the tray load: the lowest eigenvalue of
//! the supported tangent at the loaded equilibrium and its exact derivative with respect to
//! the payload (`d lambda/dp = phi^T dK[du/dp] phi`, `K du/dp = df/dp`), for mesh refinements
//! 1 and 2 and payloads of 0 to 60 x self-weight.
//!
//! Run: `cargo run --release --example stability_margin [min_refinement [max_refinement
//! [payload_step]]]` (default 1 2 10; payloads 0 to 60 x self-weight). Above 1500 free DOFs the margin comes from the sparse subspace iteration.

use activeweave::gait::ground_supports;
use activeweave::model::Assembler;
use activeweave::robot::Robot;
use activeweave::scene::{Problem, RobotSpec};
use activeweave::sensitivity::eigen::{stability_margin, TangentChange};
use activeweave::solve::linear::{Factorization, TangentSolver};
use activeweave::solve::{solve_static, StaticProblem};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |i: usize, default: usize| std::env::args().nth(i).map_or(Ok(default), |s| s.parse());
    let min_m: usize = arg(1, 1)?;
    let max_m: usize = arg(2, 2.max(min_m))?;
    let step: f64 = std::env::args().nth(3).map_or(Ok(10.0), |s| s.parse())?;
    let payloads: Vec<f64> =
        (0..).map(|i| i as f64 * step).take_while(|&p| p <= 60.0 + 1e-9).collect();
    println!("refinement  payload  free_dofs  margin_N_per_m  dmargin_dp_N_per_m  next_N_per_m");
    for m in min_m..=max_m {
        let started = std::time::Instant::now();
        let mut problem = Problem::default_corner();
        if let RobotSpec::Corner(spec) = &mut problem.robot {
            spec.refinement = m;
        }
        let weave = problem.robot.build()?;
        let base = Robot::assemble(
            weave,
            &problem.actuators,
            &problem.load,
            &problem.solver.form_finding,
        )?;
        let x0 = base.model.reference_positions();
        let (supports, _) = ground_supports(&x0, &base.feet, &[]);
        let dofs = supports.dof_map(&base.model);
        let tray = base.weave.set("tray")?.to_vec();
        for &payload in &payloads {
            let robot = base.with_payload(payload)?;
            let mut p = StaticProblem::loads_from_zero(&robot.model, &supports);
            p.x0 = x0.clone();
            let eq = match solve_static(&p, &problem.solver.equilibrium) {
                Ok(eq) => eq,
                Err(e) => {
                    println!("{m:10}  {payload:7.1}  no equilibrium: {e}");
                    break;
                }
            };
            let x = eq.positions;
            let margin = stability_margin(&robot.model, &x, &dofs, 1e-8)?;
            // du/dp = K^-1 df/dp on the free DOFs (sparse Cholesky of the supported tangent)
            let asm = Assembler::new(&robot.model, dofs.clone());
            let mut values = asm.new_values();
            asm.hessian(&robot.model, &x, &mut values)?;
            let mut solver = TangentSolver::new(&asm)?;
            if solver.factorize(&asm, &values, 0.0)? != Factorization::PositiveDefinite {
                println!("{m:10}  {payload:7.1}  tangent not positive definite");
                break;
            }
            let mut df = vec![0.0; robot.model.dof_count()];
            for &t in &tray {
                df[3 * t + 2] = -robot.loads.self_weight / tray.len() as f64;
            }
            let mut du_free = dofs.restrict(&df);
            solver.solve_in_place(&mut du_free);
            let mut du = vec![0.0; df.len()];
            dofs.add_expanded(&mut du, &du_free, 1.0);
            let d = margin.derivative(&robot.model, &x, &TangentChange::state(du))?.values[0];
            println!(
                "{m:10}  {payload:7.1}  {:9}  {:14.6e}  {:18.6e}  {:12.6e}",
                dofs.free_count(),
                margin.value(),
                d,
                margin.next.unwrap_or(f64::NAN)
            );
        }
        eprintln!("refinement {m}: {:.1} s", started.elapsed().as_secs_f64());
    }
    Ok(())
}
