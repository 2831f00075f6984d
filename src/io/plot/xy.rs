//! x-y charts: [`line_plot`] (markers and lines, optional log y), [`scatter_plot`] (line
//! plot with some series faded to markers) and [`path_plot`] (trajectories in a plane, equal
//! scales on both axes).

use std::path::Path;

use plotters::coord::Shift;
use plotters::drawing::DrawingArea;
use plotters::element::{Circle, EmptyElement, PathElement};
use plotters::prelude::DrawingBackend;
use plotters::style::Color;

use super::axis::{equal_aspect, extent, log_padded, padded, Axis};
use super::canvas::{
    below_title, best_corner, chart_builder, draw_axes, draw_legend, legend_size, render, Figure,
    Target,
};
use super::{color, PlotSpec, Series};
use crate::io::error::IoError;

/// Line plot of `series` (markers joined by lines) with a legend of the series names.
///
/// Axis ranges cover the data with 5 % padding. Non-finite points (and, with
/// `spec.log_y`, points with `y <= 0`) are skipped and break their line. Errors: a bad
/// extension or size, and [`IoError::NoData`] when no drawable point is left.
pub fn line_plot(path: &Path, spec: &PlotSpec, series: &[Series]) -> Result<(), IoError> {
    let target = Target::check(path, spec)?;
    let figure = XyFigure::prepare(spec, series, spec.log_y, false)?;
    render(path, target, &figure)
}

/// [`line_plot`] with the series whose `faded` entry is true drawn as pale markers without
/// lines, behind the others (e.g. dominated points under a Pareto front).
///
/// Errors as [`line_plot`], and [`IoError::LengthMismatch`] when `faded` does not have one
/// entry per series.
pub fn scatter_plot(
    path: &Path,
    spec: &PlotSpec,
    series: &[Series],
    faded: &[bool],
) -> Result<(), IoError> {
    if faded.len() != series.len() {
        return Err(IoError::LengthMismatch {
            array: "faded".into(),
            expected: series.len(),
            found: faded.len(),
        });
    }
    let target = Target::check(path, spec)?;
    let mut figure = XyFigure::prepare(spec, series, spec.log_y, false)?;
    figure.faded = faded.to_vec();
    render(path, target, &figure)
}

/// Trajectories (e.g. robot paths in the ground plane, x and y in m) with equal scales on
/// both axes, so that turns and distances look as they are.
///
/// Same data rules as [`line_plot`]; `spec.log_y` is rejected ([`IoError::InvalidInput`]).
pub fn path_plot(path: &Path, spec: &PlotSpec, paths: &[Series]) -> Result<(), IoError> {
    let target = Target::check(path, spec)?;
    if spec.log_y {
        return Err(IoError::InvalidInput(
            "path_plot draws equal scales on both axes and does not support log_y".into(),
        ));
    }
    let figure = XyFigure::prepare(spec, paths, false, true)?;
    render(path, target, &figure)
}

/// A named curve split into runs of drawable points.
struct Curve<'s> {
    name: &'s str,
    runs: Vec<Vec<(f64, f64)>>,
}

struct XyFigure<'s> {
    spec: &'s PlotSpec,
    curves: Vec<Curve<'s>>,
    x: (f64, f64),
    y: (f64, f64),
    log_y: bool,
    equal_aspect: bool,
    /// Series drawn pale, markers only (empty: none).
    faded: Vec<bool>,
}

impl<'s> XyFigure<'s> {
    fn prepare(
        spec: &'s PlotSpec,
        series: &'s [Series],
        log_y: bool,
        equal_aspect: bool,
    ) -> Result<Self, IoError> {
        let drawable = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && (!log_y || y > 0.0);
        let curves: Vec<Curve> = series
            .iter()
            .map(|s| Curve {
                name: &s.name,
                runs: s
                    .points
                    .split(|p| !drawable(p))
                    .filter(|run| !run.is_empty())
                    .map(<[_]>::to_vec)
                    .collect(),
            })
            .collect();
        let all = || curves.iter().flat_map(|c| c.runs.iter().flatten());
        let (Some(x), Some(y)) = (extent(all().map(|p| p.0)), extent(all().map(|p| p.1))) else {
            return Err(IoError::NoData(if log_y {
                "no series has a finite point with y > 0 for the logarithmic y axis".into()
            } else {
                "no series has a finite point".into()
            }));
        };
        let x = padded(x)?;
        let y = if log_y { log_padded(y)? } else { padded(y)? };
        Ok(Self { spec, curves, x, y, log_y, equal_aspect, faded: Vec::new() })
    }
}

impl XyFigure<'_> {
    /// The points as axis fractions and, for up to 10^4 points, 9 more along each segment
    /// (straight on screen), to find where a legend hides the least.
    fn samples<'a>(&'a self, x: &'a Axis, y: &'a Axis) -> impl Iterator<Item = (f64, f64)> + 'a {
        let runs = || self.curves.iter().flat_map(|c| &c.runs);
        let dense = runs().map(Vec::len).sum::<usize>() <= 10_000;
        runs().flat_map(move |run| {
            let f = move |p: &(f64, f64)| (x.fraction(p.0), y.fraction(p.1));
            let between = run.windows(2).filter(move |_| dense).flat_map(move |w| {
                let (a, b) = (f(&w[0]), f(&w[1]));
                (1..10).map(move |k| {
                    let t = f64::from(k) / 10.0;
                    (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
                })
            });
            run.iter().map(f).chain(between)
        })
    }
}

impl Figure for XyFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), IoError> {
        let area = below_title(root, &self.spec.title)?;
        let mut builder = chart_builder(&area);
        let (x, y) = if self.equal_aspect {
            // Measure the plotting area with a throw-away chart (building draws nothing).
            let probe =
                builder.build_cartesian_2d(Axis::linear((0.0, 1.0)), Axis::linear((0.0, 1.0)))?;
            let (x, y) = equal_aspect(self.x, self.y, probe.plotting_area().dim_in_pixel());
            (Axis::linear(x), Axis::linear(y))
        } else if self.log_y {
            (Axis::linear(self.x), Axis::log10(self.y))
        } else {
            (Axis::linear(self.x), Axis::linear(self.y))
        };
        let mut chart = builder.build_cartesian_2d(x.clone(), y.clone())?;
        draw_axes(&mut chart, self.spec, &|v| x.label(*v), &|v| y.label(*v), true)?;

        let marker = if self.equal_aspect { 2 } else { 3 };
        let faded = |i: usize| self.faded.get(i).copied().unwrap_or(false);
        let order = (0..self.curves.len())
            .filter(|&i| faded(i))
            .chain((0..self.curves.len()).filter(|&i| !faded(i)));
        for i in order {
            let curve = &self.curves[i];
            let c = color(i);
            for run in &curve.runs {
                if faded(i) {
                    let pale = c.mix(0.3);
                    chart
                        .draw_series(run.iter().map(|&p| Circle::new(p, marker, pale.filled())))?;
                    continue;
                }
                // one path per segment: plotters joins a wide polyline with unbounded miters,
                // so a sharp reversal (a compression stroke turning at the plate's lowest
                // point) drew a spike far past its points (plotters-rs/plotters#549)
                let segments =
                    run.windows(2).map(|w| PathElement::new(w.to_vec(), c.stroke_width(2)));
                chart.draw_series(segments)?;
                chart.draw_series(run.iter().map(|&p| Circle::new(p, marker, c.filled())))?;
            }
            if !curve.name.is_empty() && !curve.runs.is_empty() {
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                    .label(curve.name)
                    .legend(move |(px, py)| {
                        let (line, dot) = if faded(i) { (0, c.mix(0.3)) } else { (2, c.to_rgba()) };
                        EmptyElement::at((px, py))
                            + PathElement::new(vec![(-10, 0), (10, 0)], c.stroke_width(line))
                            + Circle::new((0, 0), marker, dot.filled())
                    });
            }
        }
        let names: Vec<&str> = self
            .curves
            .iter()
            .filter(|c| !c.name.is_empty() && !c.runs.is_empty())
            .map(|c| c.name)
            .collect();
        if !names.is_empty() {
            let legend = legend_size(&area, &names)?;
            let plot_px = chart.plotting_area().dim_in_pixel();
            let corner = best_corner(self.samples(&x, &y), legend, plot_px);
            draw_legend(&mut chart, corner)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::{BitMapBackend, IntoDrawingArea};
    use plotters::style::WHITE;

    /// The lowest pixel row drawn in the first series' colour when `points` are plotted as
    /// one unnamed series (no legend) on a 400 x 300 bitmap.
    fn lowest_row(points: Vec<(f64, f64)>) -> usize {
        super::super::canvas::ensure_plot_fonts().unwrap();
        let spec = PlotSpec::new("t", "x", "y");
        let series = [Series::new("", points)];
        let figure = XyFigure::prepare(&spec, &series, false, false).unwrap();
        let (w, h) = (400_usize, 300_usize);
        let mut buf = vec![0_u8; 3 * w * h];
        {
            let root =
                BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32)).into_drawing_area();
            root.fill(&WHITE).unwrap();
            figure.draw(&root).unwrap();
            root.present().unwrap();
        }
        let c = color(0);
        let hit = |i: usize| buf[3 * i..3 * i + 3] == [c.0, c.1, c.2];
        (0..w * h).filter(|&i| hit(i)).map(|i| i / w).max().unwrap()
    }

    #[test]
    fn a_sharp_reversal_draws_no_spike_below_its_points() {
        // a compression stroke: down to the plate's lowest point, force peak, back up
        let stroke: Vec<(f64, f64)> = vec![
            (0.0, 0.0),
            (41.0, 41.0),
            (43.3, 100.0),
            (45.6, 925.0),
            (43.3, 69.6),
            (41.0, 5.1),
            (0.0, 0.0),
        ];
        // the same points in x order (the same axes), whose lines turn gently
        let mut gentle = stroke.clone();
        gentle.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let (sharp, smooth) = (lowest_row(stroke), lowest_row(gentle));
        assert!(sharp <= smooth + 1, "lowest row {sharp} against {smooth} without the reversal");
    }
}
