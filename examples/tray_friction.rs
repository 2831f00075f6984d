//! The rigid tray with and without Coulomb friction on its nodes (issue 12, item 2): the
//! woven corner at a payload (default 20 x self-weight) on the level rigid tray
//! (`load.tray = "rigid"`, `tray_tilts = false`), one gait cycle under the rule and under
//! the gait model `friction` (feet `forward = 0.2, backward = 0.8, lateral = 8`), each with
//! `load.tray_friction = 0` and `= MU` (default 0.5). Steps in mm.
//!
//! `cargo run --release --example tray_friction -- [MU] [PAYLOAD] [ROBOT]` (robot default
//! `corner`; `walker`, `crawler`, `dog` rest a tilting tray on their four top nodes).

use activeweave::robot::{walk_cycles, FrictionSpec, GaitModel, GaitSpec, LoadSpec, TrayKind};
use activeweave::scene::Problem;
use std::path::Path;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mu: f64 = args.first().map_or(0.5, |a| a.parse().expect("MU"));
    let payload: f64 = args.get(1).map_or(20.0, |a| a.parse().expect("PAYLOAD"));
    let name = args.get(2).map_or("corner", |s| s.as_str());
    let p = Problem::read(Path::new(&format!("problems/woven_{name}.toml"))).expect("problem");
    let robot = p.assemble_robot().expect("robot");
    let level = name == "corner";
    let rule = GaitSpec { cycles: 1, ..p.gait.clone() };
    let friction = GaitSpec {
        model: GaitModel::Friction,
        friction: Some(FrictionSpec::uniform(0.2, 0.8, 8.0)),
        ..rule.clone()
    };
    println!(
        "{name}, payload {payload} x, {} rigid tray, one cycle; steps in mm",
        if level { "level" } else { "tilting" }
    );
    println!("| gait | tray_friction = 0 | tray_friction = {mu} | difference (m) | time (s) |");
    println!("|---|---|---|---|---|");
    for (label, gait) in [("rule", &rule), ("friction", &friction)] {
        let t = Instant::now();
        let step = |m: f64| -> Result<f64, String> {
            let load = LoadSpec {
                payload,
                tray: TrayKind::Rigid,
                tray_tilts: Some(!level),
                tray_friction: Some(m),
                ..p.load.clone()
            };
            let r = robot.with_load(&load).map_err(|e| e.to_string())?;
            walk_cycles(&r, gait, &p.solver.equilibrium, 1)
                .map(|w| w.cycles[0].motion.step)
                .map_err(|e| e.to_string())
        };
        let (a, b) = (step(0.0), step(mu));
        let cell = |r: &Result<f64, String>| match r {
            Ok(s) => format!("{:.6}", s * 1e3),
            Err(e) => format!("failed: {e}"),
        };
        let diff = match (&a, &b) {
            (Ok(x), Ok(y)) => format!("{:.1e}", y - x),
            _ => "-".into(),
        };
        println!(
            "| {label} | {} | {} | {diff} | {:.1} |",
            cell(&a),
            cell(&b),
            t.elapsed().as_secs_f64()
        );
    }
}
