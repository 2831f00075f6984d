//! Orthographic line drawings of the five woven robots: trivial, rest and actuated shapes in
//! three views (side x-z, front y-z, top x-y), with the SMAs of the rest shape.
//!
//! Run: `cargo run --release --example draw_robots [robot ...]` (robots: corner, cube, walker,
//! crawler, dog; default all). Each robot's default problem file `problems/woven_<robot>.toml`
//! is assembled and walked with its payload; the actuated shape is the hot shape of the first
//! cycle. Writes `docs/robots/<robot>.png`.

use activeweave::io::plot::{robot_views, ViewSegments, ViewShape};
use activeweave::robot::{walk, Robot};
use activeweave::scene::Problem;
use plotters::style::{RGBColor, MAGENTA};
use std::path::Path;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let robots: Vec<String> = if args.is_empty() {
        ["corner", "cube", "walker", "crawler", "dog"].iter().map(|s| s.to_string()).collect()
    } else {
        args
    };
    std::fs::create_dir_all("docs/robots")?;
    for robot in robots {
        let problem = Problem::read(Path::new(&format!("problems/woven_{robot}.toml")))?;
        let r = Robot::assemble(
            problem.robot.build()?,
            &problem.actuators,
            &problem.load,
            &problem.solver.form_finding,
        )?;
        let w = walk(&r, &problem.gait, &problem.solver.equilibrium)?;
        let actuated = &w.cycles.first().expect("one cycle").actuated.positions;
        let lines: Vec<[usize; 2]> = r.model.bars.iter().map(|b| b.nodes).collect();
        let smas = ViewSegments {
            name: "SMA (rest)".into(),
            segments: r
                .model
                .actuators
                .iter()
                .map(|a| a.end_positions(&r.rest.positions).map(|p| [p.x, p.y, p.z]))
                .collect(),
            color: MAGENTA,
        };
        let shapes = [
            ViewShape {
                name: "trivial".into(),
                x: &r.rest.trivial_positions,
                color: RGBColor(185, 185, 185),
                width: 1,
            },
            ViewShape {
                name: "rest".into(),
                x: &r.rest.positions,
                color: RGBColor(31, 119, 180),
                width: 1,
            },
            ViewShape {
                name: format!("actuated ({} x self-weight)", problem.load.payload),
                x: actuated,
                color: RGBColor(214, 39, 40),
                width: 1,
            },
        ];
        let title = format!(
            "{}: {} nodes, {:.1} g, step {:.4} mm at {} x self-weight",
            problem.title,
            r.model.node_count(),
            r.loads.mass * 1e3,
            w.motion().step * 1e3,
            problem.load.payload
        );
        let path = format!("docs/robots/{robot}.png");
        robot_views(Path::new(&path), &title, &lines, &shapes, &[smas])?;
        println!("wrote {path}");
    }
    Ok(())
}
