//! Designs in pictures: the rest shapes of one or more robots in three orthographic views
//! (`crate::io::plot::robot_views`), each with its SMAs between their end points and its
//! payload as a vertical mark at the load centre on the tray. Used for the optimizer's
//! start-vs-best picture and for the extreme designs of a study's Pareto front.

use crate::io::plot::{robot_views, ViewSegments, ViewShape};
use crate::io::IoError;
use crate::robot::Robot;
use plotters::style::RGBColor;
use std::path::Path;

/// Line colours of the shapes (first: grey, then the plot palette's blue, green, red).
const SHAPE_COLORS: [RGBColor; 4] =
    [RGBColor(185, 185, 185), RGBColor(31, 119, 180), RGBColor(44, 160, 44), RGBColor(214, 39, 40)];

/// Colours of the SMAs and payload marks of the same designs.
const SMA_COLORS: [RGBColor; 4] =
    [RGBColor(255, 127, 14), RGBColor(255, 0, 255), RGBColor(23, 190, 207), RGBColor(140, 86, 75)];

/// The SMAs of `robot` as segments between their end points in the rest shape, m.
pub fn sma_segments(robot: &Robot) -> Vec<[[f64; 3]; 2]> {
    robot
        .model
        .actuators
        .iter()
        .map(|a| a.end_positions(&robot.rest.positions).map(|p| [p.x, p.y, p.z]))
        .collect()
}

/// The payload as a vertical segment ending on the tray at the load centre: the tray nodes'
/// mean ground-plane position plus `load.centre`, at the tray's highest node, one fifth of
/// the robot's height long; `None` without a payload.
pub fn payload_mark(robot: &Robot) -> Option<[[f64; 3]; 2]> {
    if !(robot.loads.payload > 0.0) {
        return None;
    }
    let tray = robot.weave.set("tray").ok().filter(|t| !t.is_empty())?;
    let x = &robot.rest.positions;
    let n = tray.len() as f64;
    let cx = tray.iter().map(|&i| x[3 * i]).sum::<f64>() / n + robot.load.centre[0];
    let cy = tray.iter().map(|&i| x[3 * i + 1]).sum::<f64>() / n + robot.load.centre[1];
    let top = tray.iter().map(|&i| x[3 * i + 2]).fold(f64::NEG_INFINITY, f64::max);
    let height = x.chunks(3).map(|p| p[2]).fold(f64::NEG_INFINITY, f64::max);
    Some([[cx, cy, top + 0.2 * height], [cx, cy, top]])
}

/// Draws the rest shapes of `designs` (name, robot) over each other into the PNG `path`, each
/// with its SMAs and payload mark. The robots must share their bars (one weave, other SMAs,
/// pre-stretch or load placement); at most four. A name `label: details` shows `label` on
/// the shape's legend entry and the whole name on its SMAs'.
pub fn design_views(path: &Path, title: &str, designs: &[(&str, &Robot)]) -> Result<(), IoError> {
    let Some((_, first)) = designs.first() else {
        return Err(IoError::InvalidInput("no design to draw".into()));
    };
    if designs.len() > SHAPE_COLORS.len() {
        return Err(IoError::InvalidInput(format!(
            "{} designs in one picture: at most {}",
            designs.len(),
            SHAPE_COLORS.len()
        )));
    }
    let lines: Vec<[usize; 2]> = first.model.bars.iter().map(|b| b.nodes).collect();
    if let Some((name, _)) = designs
        .iter()
        .find(|(_, r)| !r.model.bars.iter().map(|b| b.nodes).eq(lines.iter().copied()))
    {
        return Err(IoError::InvalidInput(format!(
            "design \"{name}\" has other bars than \"{}\": draw different meshes separately",
            designs[0].0
        )));
    }
    let shapes: Vec<ViewShape> = designs
        .iter()
        .zip(SHAPE_COLORS)
        .map(|((name, r), color)| ViewShape {
            name: format!("{} (rest)", name.split(':').next().unwrap_or(name)),
            x: &r.rest.positions,
            color,
            width: 1,
        })
        .collect();
    let segments: Vec<ViewSegments> = designs
        .iter()
        .zip(SMA_COLORS)
        .map(|((name, r), color)| ViewSegments {
            name: format!("{name}: SMAs, payload"),
            segments: sma_segments(r).into_iter().chain(payload_mark(r)).collect(),
            color,
        })
        .collect();
    robot_views(path, title, &lines, &shapes, &segments)
}
