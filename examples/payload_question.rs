//! The payload question (issue 12, item 5): step against payload, 0 to 70 x self-weight, for
//! the five robots with the payload on a rigid tray resting on the `tray` nodes by contact
//! (`load.tray = "rigid"`, tray mass 0: the generators already lump the tray's mass on the
//! tray nodes) and frictional feet (gait model `friction`, `forward = 0.2, backward = 0.8,
//! lateral = 8`, the coefficients under which docs/friction.md finds the corner's rule
//! holding unloaded). For comparison each row also has the rule's step with today's nodal
//! payload and with the rigid tray. Each point is the problem file's walk (2 cycles, the
//! step of the second); a point that fails prints its typed error.
//!
//! `cargo run --release --example payload_question -- [--level] [--mu F,B,L] [--body MU]
//! [--payloads P,P,..] [M] [ROBOT ...]` (refinement `M`, default 1; robots default `corner
//! walker crawler dog cube`; `--level`: a level tray that cannot tilt, `load.tray_tilts =
//! false`; `--body`: Coulomb friction of every other node on the ground,
//! `gait.friction.body`, default frictionless; `--payloads`: the payload levels, default 0,
//! 10, ..., 70).

use activeweave::robot::{walk, FrictionSpec, GaitModel, GaitSpec, LoadSpec, TrayKind};
use activeweave::scene::Problem;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// The default friction coefficients `(forward, backward, lateral)` of the feet.
const MU: [f64; 3] = [0.2, 0.8, 8.0];

fn cell(r: Result<f64, String>) -> String {
    match r {
        Ok(s) => format!("{:.4}", s * 1e3),
        Err(e) => format!("failed: {e}"),
    }
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let level = args.first().is_some_and(|a| a == "--level");
    if level {
        args.remove(0);
    }
    let mut mu = MU;
    if args.first().is_some_and(|a| a == "--mu") {
        let v: Vec<f64> = args[1].split(',').map(|x| x.parse().expect("mu")).collect();
        mu = [v[0], v[1], v[2]];
        args.drain(0..2);
    }
    let mut body = None;
    if args.first().is_some_and(|a| a == "--body") {
        body = Some(args[1].parse::<f64>().expect("body friction"));
        args.drain(0..2);
    }
    let mut payloads: Vec<f64> = (0..=7).map(|i| 10.0 * i as f64).collect();
    if args.first().is_some_and(|a| a == "--payloads") {
        payloads = args[1].split(',').map(|x| x.parse().expect("payload")).collect();
        args.drain(0..2);
    }
    let m: usize = args.first().map_or(1, |a| a.parse().expect("refinement"));
    let robots: Vec<String> = if args.len() > 1 {
        args[1..].to_vec()
    } else {
        ["corner", "walker", "crawler", "dog", "cube"].map(String::from).to_vec()
    };
    let kind = if level { "level" } else { "tilting" };
    let rest = body.map_or("frictionless".to_string(), |b| format!("mu = {b}"));
    println!(
        "refinement m = {m}; {kind} tray; feet mu_f, mu_b, mu_l = {mu:?}; body {rest}; steps in mm"
    );
    println!("| robot | payload (x) | rule, nodal | rule, rigid tray | friction, nodal | friction, rigid tray | time (s) |");
    println!("|---|---|---|---|---|---|---|");
    for name in &robots {
        let mut p =
            Problem::read(Path::new(&format!("problems/woven_{name}.toml"))).expect("problem file");
        p.robot = p.robot.with_refinement(m);
        let nodal = p.assemble_robot().expect("robot");
        let rigid_load =
            LoadSpec { tray: TrayKind::Rigid, tray_tilts: Some(!level), ..p.load.clone() };
        let rigid = nodal.with_load(&rigid_load).expect("rigid tray");
        let friction = GaitSpec {
            model: GaitModel::Friction,
            friction: Some(FrictionSpec { body, ..FrictionSpec::uniform(mu[0], mu[1], mu[2]) }),
            ..p.gait.clone()
        };
        for &payload in &payloads {
            let t = Instant::now();
            let step = |robot: &activeweave::robot::Robot, gait: &GaitSpec| {
                let r = robot.with_payload(payload).map_err(|e| e.to_string())?;
                walk(&r, gait, &p.solver.equilibrium).map_err(|e| e.to_string())
            };
            let a = step(&nodal, &p.gait).map(|w| w.motion().step);
            let b = step(&rigid, &p.gait).map(|w| w.motion().step);
            let d = step(&nodal, &friction).map(|w| w.motion().step);
            let c = step(&rigid, &friction);
            println!(
                "| {name} | {payload} | {} | {} | {} | {} | {:.1} |",
                cell(a),
                cell(b),
                cell(d),
                cell(c.map(|w| w.motion().step)),
                t.elapsed().as_secs_f64()
            );
            std::io::stdout().flush().ok();
        }
    }
}
