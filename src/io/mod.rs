//! Results and files at the edge of the toolkit: analyses return plain structs, and this module
//! turns them into files for people and other programs. Nothing here panics on user input:
//! every function validates its arguments first and returns a typed [`IoError`].
//!
//! - [`vtk`]: legacy ASCII VTK PolyData (bars, panels, mode shapes) for ParaView;
//! - [`plot`]: PNG/SVG charts (line plots, stacked bars, trajectories), fonts embedded;
//! - [`table`]: CSV tables of numbers;
//! - [`json`]: JSON result files through serde;
//! - [`error`]: the error type [`IoError`].

pub mod error;
pub mod json;
mod number;
pub mod plot;
pub mod table;
pub mod vtk;

pub use error::IoError;
pub use json::{read_json, to_json_string, write_json};
pub use plot::{bar_chart, ensure_plot_fonts, line_plot, path_plot, BarStack, PlotSpec, Series};
pub use table::{csv_string, quote as csv_field, write_csv};
pub use vtk::{vtk_string, write_vtk, VtkData, VtkMesh};
