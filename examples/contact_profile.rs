//! Where the time of a contact solve goes (issue 12, item 1 of the friction helper): the
//! corner at refinement `M` with the payload on a level rigid tray, the relaxed shape under
//! load, then one friction half cycle (heating) with the feet `forward = 0.2, backward = 0.8,
//! lateral = 8`; each stage prints its wall time and [`ContactStats`] counters.
//!
//! `cargo run --release --example contact_profile -- [M] [PAYLOAD] [ROBOT]` (defaults 4, 20,
//! corner).

use activeweave::contact::{ContactSettings, ContactStats};
use activeweave::gait::cycle::heated_model;
use activeweave::gait::friction_step_with_tray;
use activeweave::robot::{FrictionSpec, GaitModel, GaitSpec, LoadSpec, Stepper, TrayKind};
use activeweave::scene::Problem;
use activeweave::solve::NewtonSettings;
use std::path::Path;
use std::time::Instant;

fn show(stage: &str, secs: f64, s: &ContactStats) {
    println!(
        "{stage}: {secs:.2} s, increments {}, Newton {}, IP {}, fixed point {}, cuts {}, \
         polished {}, residual {:.2e} N",
        s.increments,
        s.iterations,
        s.program_iterations,
        s.fixed_point_iterations,
        s.step_cuts,
        s.polished_steps,
        s.residual
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let m: usize = args.first().map_or(4, |a| a.parse().expect("refinement"));
    let payload: f64 = args.get(1).map_or(20.0, |a| a.parse().expect("payload"));
    let name = args.get(2).map_or("corner", |s| s.as_str());
    let mut p =
        Problem::read(Path::new(&format!("problems/woven_{name}.toml"))).expect("problem file");
    p.robot = p.robot.with_refinement(m);
    let nodal = p.assemble_robot().expect("robot");
    let load = LoadSpec { tray: TrayKind::Rigid, tray_tilts: Some(false), ..p.load.clone() };
    let robot = nodal.with_load(&load).expect("rigid tray").with_payload(payload).expect("load");
    println!(
        "{name}, m = {m}, payload {payload} x: {} nodes, {} DOFs",
        robot.model.node_count(),
        robot.model.dof_count()
    );
    let gait = GaitSpec {
        model: GaitModel::Friction,
        friction: Some(FrictionSpec::uniform(0.2, 0.8, 8.0)),
        ..p.gait.clone()
    };
    let stepper = Stepper::new(&robot, &gait, &NewtonSettings::default()).expect("stepper");
    let t = Instant::now();
    let (loaded, _) = stepper.loaded().expect("relaxed shape");
    println!("relaxed shape under load: {:.2} s", t.elapsed().as_secs_f64());
    near_ground(&loaded.positions);
    println!("tray nodes {}", robot.tray.as_ref().map_or(0, |t| t.nodes.len()));
    let heated = gait.heated_actuators(robot.model.actuators.len()).expect("heated");
    let hot = heated_model(&robot.model, &heated).expect("hot model");
    let h = robot.frame.heading(&loaded.positions);
    let ground = gait.friction.as_ref().expect("friction").ground(&robot.feet, [h.x, h.y]);
    let settings = ContactSettings { increments: 1, ..robot.contact.clone() };
    let t = Instant::now();
    let heat = friction_step_with_tray(
        &robot.model,
        &hot,
        &loaded.positions,
        &ground,
        None,
        robot.tray.as_ref(),
        &settings,
    )
    .expect("heating");
    show("heating half", t.elapsed().as_secs_f64(), &heat.equilibrium.stats);
    println!(
        "heating fingerprint {:.12e} {:.12e}",
        fingerprint(&heat.equilibrium.positions).0,
        fingerprint(&heat.equilibrium.positions).1
    );
    let active = heat.equilibrium.contacts.iter().filter(|c| c.normal_force > 0.0).count();
    println!("pairs {}, with a normal force {active}", heat.equilibrium.contacts.len());
    let t = Instant::now();
    let cool = friction_step_with_tray(
        &hot,
        &robot.model,
        &heat.equilibrium.positions,
        &ground,
        Some(heat.contacts()),
        robot.tray.as_ref(),
        &settings,
    )
    .expect("cooling");
    show("cooling half", t.elapsed().as_secs_f64(), &cool.equilibrium.stats);
    println!(
        "cooling fingerprint {:.12e} {:.12e}",
        fingerprint(&cool.equilibrium.positions).0,
        fingerprint(&cool.equilibrium.positions).1
    );
}

/// Nodes of `x` within each distance of the ground, and the model size.
#[allow(dead_code)]
fn near_ground(x: &[f64]) {
    let l = activeweave::contact::model_size(x);
    for f in [1e-6, 1e-3, 1e-2, 3e-2, 1e-1] {
        let n = x.chunks_exact(3).filter(|p| p[2] <= f * l).count();
        println!("within {f} L of the ground: {n} nodes (L = {l:.4} m)");
    }
}

/// A fingerprint of a configuration (to compare solver variants).
#[allow(dead_code)]
fn fingerprint(x: &[f64]) -> (f64, f64) {
    let a = x.iter().sum::<f64>();
    let b = x.iter().enumerate().map(|(i, v)| (i % 7) as f64 * v).sum::<f64>();
    (a, b)
}
