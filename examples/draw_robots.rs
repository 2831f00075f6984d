//! Orthographic line drawings of the five woven robots: trivial, rest and actuated shapes in
//! three views (side x-z, front y-z, top x-y), with the SMAs of the rest shape.
//!
//! Run: `cargo run --release --example draw_robots [robot ...]` (robots: corner, cube, walker,
//! crawler, dog; default all). Each robot's default problem file `problems/woven_<robot>.toml`
//! is assembled and walked with its payload; the actuated shape is the hot shape of the first
//! cycle. Writes `docs/robots/<robot>.png`.

use activeweave::io::plot::ensure_plot_fonts;
use activeweave::robot::{walk, Robot};
use activeweave::scene::Problem;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

const VIEWS: [(&str, usize, usize); 3] =
    [("side (x-z)", 0, 2), ("front (y-z)", 1, 2), ("top (x-y)", 0, 1)];

struct Shape<'a> {
    name: String,
    x: &'a [f64],
    color: RGBColor,
    width: u32,
}

fn draw(
    path: &Path,
    title: &str,
    lines: &[[usize; 2]],
    smas: &[[usize; 2]],
    shapes: &[Shape],
) -> anyhow::Result<()> {
    ensure_plot_fonts()?;
    let (w, h) = (1500u32, 620u32);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE)?;
    let text = |size| TextStyle::from(("sans-serif", size).into_font()).color(&BLACK);
    root.draw(&Text::new(title.to_string(), (20, 12), text(24)))?;
    // one scale for all views: the largest extent of any shape in any direction
    let all = || shapes.iter().flat_map(|s| s.x.chunks(3));
    let lo: Vec<f64> = (0..3).map(|c| all().map(|p| p[c]).fold(f64::INFINITY, f64::min)).collect();
    let hi: Vec<f64> =
        (0..3).map(|c| all().map(|p| p[c]).fold(f64::NEG_INFINITY, f64::max)).collect();
    let extent = (0..3).map(|c| hi[c] - lo[c]).fold(0.0, f64::max).max(1e-9);
    let panel = (w as f64 - 40.0) / 3.0;
    let scale = 0.85 * (panel.min(h as f64 - 140.0)) / extent;
    for (k, (label, a, b)) in VIEWS.iter().enumerate() {
        let x0 = 20.0 + k as f64 * panel;
        let cx = x0 + 0.5 * panel;
        let cy = 60.0 + 0.5 * (h as f64 - 140.0);
        let (ma, mb) = (0.5 * (lo[*a] + hi[*a]), 0.5 * (lo[*b] + hi[*b]));
        let px =
            |p: &[f64]| ((cx + scale * (p[*a] - ma)) as i32, (cy - scale * (p[*b] - mb)) as i32);
        root.draw(&Text::new(label.to_string(), ((x0 + 10.0) as i32, 44), text(18)))?;
        if *b == 2 {
            // ground line z = 0
            let y = (cy - scale * (0.0 - mb)) as i32;
            root.draw(&PathElement::new(
                vec![((x0 + 10.0) as i32, y), ((x0 + panel - 10.0) as i32, y)],
                ShapeStyle::from(&RGBColor(150, 110, 60)).stroke_width(1),
            ))?;
        }
        for s in shapes {
            let style = ShapeStyle::from(&s.color).stroke_width(s.width);
            for l in lines {
                let (p, q) = (&s.x[3 * l[0]..3 * l[0] + 3], &s.x[3 * l[1]..3 * l[1] + 3]);
                root.draw(&PathElement::new(vec![px(p), px(q)], style))?;
            }
        }
        // SMAs on the rest shape (the second shape)
        if let Some(rest) = shapes.get(1) {
            for l in smas {
                let (p, q) = (&rest.x[3 * l[0]..3 * l[0] + 3], &rest.x[3 * l[1]..3 * l[1] + 3]);
                root.draw(&PathElement::new(
                    vec![px(p), px(q)],
                    ShapeStyle::from(&MAGENTA).stroke_width(3),
                ))?;
            }
        }
    }
    // legend and scale bar
    let mut y = h as i32 - 60;
    let mut xl = 30;
    for s in shapes
        .iter()
        .map(|s| (s.name.clone(), s.color))
        .chain([("SMA (rest)".to_string(), MAGENTA)])
    {
        root.draw(&PathElement::new(
            vec![(xl, y), (xl + 40, y)],
            ShapeStyle::from(&s.1).stroke_width(3),
        ))?;
        root.draw(&Text::new(
            s.0.clone(),
            (xl + 50, y),
            text(16).pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
        xl += 60 + 9 * s.0.len() as i32;
    }
    let bar = (0.02 * scale) as i32;
    y += 30;
    root.draw(&PathElement::new(
        vec![(30, y), (30 + bar, y)],
        ShapeStyle::from(&BLACK).stroke_width(3),
    ))?;
    root.draw(&Text::new(
        "20 mm".to_string(),
        (40 + bar, y),
        text(16).pos(Pos::new(HPos::Left, VPos::Center)),
    ))?;
    root.present()?;
    Ok(())
}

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
        let smas: Vec<[usize; 2]> = r.model.actuators.iter().map(|a| a.main_nodes()).collect();
        let shapes = [
            Shape {
                name: "trivial".into(),
                x: &r.rest.trivial_positions,
                color: RGBColor(185, 185, 185),
                width: 1,
            },
            Shape {
                name: "rest".into(),
                x: &r.rest.positions,
                color: RGBColor(31, 119, 180),
                width: 1,
            },
            Shape {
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
        draw(Path::new(&path), &title, &lines, &smas, &shapes)?;
        println!("wrote {path}");
    }
    Ok(())
}
