//! Charts for scripts and docs: line plots, stacked bar charts and x-y trajectories.
//!
//! The output format follows the file extension: `.png` (bitmap) or `.svg` (vector); anything
//! else is [`IoError::UnsupportedExtension`]. Text is drawn with the DejaVu Sans font embedded
//! by the `dejavu` crate, so nothing outside cargo (no fontconfig, no system fonts) is needed.
//! All data are validated, and axis ranges computed, before any file is created.
//!
//! - [`line_plot`]: markers and lines per [`Series`], legend, optional log y axis;
//! - [`scatter_plot`]: the same with some series faded to pale markers;
//! - [`bar_chart`]: one stacked bar per category from [`BarStack`] layers;
//! - [`path_plot`]: trajectories in a plane with equal scales on both axes;
//! - [`robot_views`]: three orthographic views of shapes with their SMAs (PNG).

mod axis;
mod bars;
mod canvas;
#[cfg(test)]
mod tests;
mod views;
mod xy;

use plotters::style::RGBColor;

use super::error::IoError;

pub use bars::bar_chart;
pub use canvas::ensure_plot_fonts;
pub use views::{robot_views, ViewSegments, ViewShape};
pub use xy::{line_plot, path_plot, scatter_plot};

/// Smallest accepted figure size (px): below it, labels no longer fit.
pub const MIN_SIZE_PX: (u32, u32) = (200, 150);
/// Largest accepted figure width and height (px).
pub const MAX_SIZE_PX: u32 = 8192;

/// Title, axis labels, size and scale of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// Title above the chart (none if empty).
    pub title: String,
    /// Label of the horizontal axis, with its unit, e.g. `load (N)`.
    pub x_label: String,
    /// Label of the vertical axis, with its unit.
    pub y_label: String,
    /// Figure width in pixels.
    pub width: u32,
    /// Figure height in pixels.
    pub height: u32,
    /// Logarithmic (base 10) y axis; only [`line_plot`] supports it.
    pub log_y: bool,
}

impl Default for PlotSpec {
    /// Untitled 800 x 600 chart with linear axes.
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            width: 800,
            height: 600,
            log_y: false,
        }
    }
}

impl PlotSpec {
    /// An 800 x 600 chart with the given title and axis labels.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// The figure size in pixels, checked against [`MIN_SIZE_PX`] and [`MAX_SIZE_PX`].
    pub fn checked_size(&self) -> Result<(u32, u32), IoError> {
        let (w, h) = (self.width, self.height);
        let (wmin, hmin) = MIN_SIZE_PX;
        if w < wmin || h < hmin || w > MAX_SIZE_PX || h > MAX_SIZE_PX {
            return Err(IoError::InvalidInput(format!(
                "plot size {w}x{h} px is outside {wmin}x{hmin} to {MAX_SIZE_PX}x{MAX_SIZE_PX} px"
            )));
        }
        Ok((w, h))
    }
}

/// One named curve: `(x, y)` points in drawing order. Non-finite points are skipped and break
/// the line there.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend entry (series with an empty name get none).
    pub name: String,
    /// The points, in drawing order.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A series from a name and points.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self { name: name.into(), points }
    }
}

/// One layer of a stacked bar chart: a value per category (e.g. the bending fraction of the
/// strain energy of each mode).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BarStack {
    /// Legend entry (layers with an empty name get none).
    pub name: String,
    /// One value per category; non-finite values are drawn as missing.
    pub values: Vec<f64>,
}

impl BarStack {
    /// A layer from a name and one value per category.
    pub fn new(name: impl Into<String>, values: Vec<f64>) -> Self {
        Self { name: name.into(), values }
    }
}

/// The `i`-th color of the (Tableau 10) cycle used for series and layers.
pub(crate) fn color(i: usize) -> RGBColor {
    const PALETTE: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    PALETTE[i % PALETTE.len()]
}
