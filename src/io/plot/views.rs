//! Orthographic line drawings of bar & hinge shapes in three views (side x-z, front y-z,
//! top x-y) at one scale, with the ground line, segments drawn on top (the SMAs), a legend
//! and a 20 mm scale bar. PNG only (a bitmap of 1500 x 620 px).

use super::canvas::ensure_plot_fonts;
use crate::io::error::IoError;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

const VIEWS: [(&str, usize, usize); 3] =
    [("side (x-z)", 0, 2), ("front (y-z)", 1, 2), ("top (x-y)", 0, 1)];

/// One shape: flattened positions drawn along `lines`.
pub struct ViewShape<'a> {
    /// Legend entry.
    pub name: String,
    /// Flattened node positions, m.
    pub x: &'a [f64],
    /// Line colour.
    pub color: RGBColor,
    /// Line width, px.
    pub width: u32,
}

/// Segments drawn over the shapes (e.g. SMAs between interpolated end points), m.
pub struct ViewSegments {
    /// Legend entry.
    pub name: String,
    /// End points.
    pub segments: Vec<[[f64; 3]; 2]>,
    /// Colour.
    pub color: RGBColor,
}

fn drawing(e: impl std::fmt::Display) -> IoError {
    IoError::InvalidInput(format!("drawing failed: {e}"))
}

/// Draws `shapes` (each along the node pairs `lines`) and `segments` into the PNG `path`.
pub fn robot_views(
    path: &Path,
    title: &str,
    lines: &[[usize; 2]],
    shapes: &[ViewShape],
    segments: &[ViewSegments],
) -> Result<(), IoError> {
    if path.extension().and_then(|e| e.to_str()) != Some("png") {
        return Err(IoError::InvalidInput(format!(
            "{}: robot views are PNG files",
            path.display()
        )));
    }
    let n = shapes.iter().map(|s| s.x.len()).min().unwrap_or(0) / 3;
    if let Some(l) = lines.iter().find(|l| l[0] >= n || l[1] >= n) {
        return Err(IoError::InvalidInput(format!("line {l:?} names a node beyond {n}")));
    }
    ensure_plot_fonts()?;
    let (w, h) = (1500u32, 620u32);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing)?;
    let text = |size| TextStyle::from(("sans-serif", size).into_font()).color(&BLACK);
    root.draw(&Text::new(title.to_string(), (20, 12), text(24))).map_err(drawing)?;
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
        root.draw(&Text::new(label.to_string(), ((x0 + 10.0) as i32, 44), text(18)))
            .map_err(drawing)?;
        if *b == 2 {
            let y = (cy - scale * (0.0 - mb)) as i32;
            let ground = ShapeStyle::from(&RGBColor(150, 110, 60)).stroke_width(1);
            root.draw(&PathElement::new(
                vec![((x0 + 10.0) as i32, y), ((x0 + panel - 10.0) as i32, y)],
                ground,
            ))
            .map_err(drawing)?;
        }
        for s in shapes {
            let style = ShapeStyle::from(&s.color).stroke_width(s.width);
            for l in lines {
                let (p, q) = (&s.x[3 * l[0]..3 * l[0] + 3], &s.x[3 * l[1]..3 * l[1] + 3]);
                root.draw(&PathElement::new(vec![px(p), px(q)], style)).map_err(drawing)?;
            }
        }
        for s in segments {
            for [p, q] in &s.segments {
                let style = ShapeStyle::from(&s.color).stroke_width(3);
                root.draw(&PathElement::new(vec![px(p), px(q)], style)).map_err(drawing)?;
            }
        }
    }
    let mut y = h as i32 - 60;
    let mut xl = 30;
    let legend = shapes
        .iter()
        .map(|s| (s.name.clone(), s.color))
        .chain(segments.iter().map(|s| (s.name.clone(), s.color)));
    for (name, color) in legend {
        root.draw(&PathElement::new(
            vec![(xl, y), (xl + 40, y)],
            ShapeStyle::from(&color).stroke_width(3),
        ))
        .map_err(drawing)?;
        root.draw(&Text::new(
            name.clone(),
            (xl + 50, y),
            text(16).pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(drawing)?;
        xl += 60 + 9 * name.len() as i32;
    }
    let bar = (0.02 * scale) as i32;
    y += 30;
    root.draw(&PathElement::new(
        vec![(30, y), (30 + bar, y)],
        ShapeStyle::from(&BLACK).stroke_width(3),
    ))
    .map_err(drawing)?;
    root.draw(&Text::new(
        "20 mm".to_string(),
        (40 + bar, y),
        text(16).pos(Pos::new(HPos::Left, VPos::Center)),
    ))
    .map_err(drawing)?;
    root.present().map_err(drawing)?;
    Ok(())
}
