//! The payload question (issue 12, item 5): step against payload, 0 to 70 x self-weight, for
//! the five robots with the payload on a rigid tray resting on the `tray` nodes by contact
//! (`load.tray = "rigid"`, tray mass 0: the generators already lump the tray's mass on the
//! tray nodes) and frictional feet (gait model `friction`, `forward = 0.2, backward = 0.8,
//! lateral = 8`, the coefficients under which docs/friction.md finds the corner's rule
//! holding unloaded). For comparison each row also has the rule's step with today's nodal
//! payload and with the rigid tray. Each point is the problem file's walk to its periodic orbit
//! (the mean step over the period); a point that fails prints its short form
//! (`tests/common/payload.rs`, shared with the test that reads the doc's table).
//!
//! `cargo run --release --example payload_question -- [--level] [--mu F,B,L] [--body MU]
//! [--payloads P,P,..] [M] [ROBOT ...]` (refinement `M`, default 1; robots default `corner
//! walker crawler dog cube`; `--level`: a level tray that cannot tilt, `load.tray_tilts =
//! false`; `--body`: Coulomb friction of every other node on the ground,
//! `gait.friction.body`, default frictionless; `--payloads`: the payload levels, default 0,
//! 10, ..., 70).

#[path = "../tests/common/payload.rs"]
mod payload;

use payload::{cells, Setup, MU};
use std::io::Write;
use std::time::Instant;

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
        let setup = Setup { robot: name.clone(), m, level, mu, body };
        let label = if level { format!("{name} (level tray)") } else { name.clone() };
        for &payload in &payloads {
            let t = Instant::now();
            let [a, b, c, d] = cells(&setup, payload);
            let s = t.elapsed().as_secs_f64();
            println!("| {label} | {payload} | {a} | {b} | {c} | {d} | {s:.1} |");
            std::io::stdout().flush().ok();
        }
    }
}
