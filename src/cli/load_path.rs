//! `activeweave solve FILE --path generalized|displacement`: the load path of a raw model
//! traced through limit points (load factor against one displacement), as a table, a CSV and
//! a PNG/SVG chart.

use super::output::{ensure_dir, outln};
use activeweave::io::plot::{line_plot, PlotSpec, Series};
use activeweave::io::write_csv;
use activeweave::scene::RawModel;
use activeweave::solve::{follow_path, LoadPath, PathSettings, StaticProblem};
use anyhow::Context;
use std::path::Path;

/// The constraint of `--path`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PathKind {
    /// Generalized displacement control (MGDCM): passes load limit points and snap-through.
    Generalized,
    /// Displacement control of `--dof`: passes load limit points, not snap-back.
    Displacement,
}

/// Options of a traced load path.
#[derive(Debug, clap::Args)]
pub struct PathArgs {
    /// Trace the load path through limit points instead of solving at the full load.
    #[arg(long, value_enum, value_name = "CONTROL")]
    pub path: Option<PathKind>,
    /// The DOF recorded (and controlled by `--path displacement`), `NODE:AXIS`, e.g. `2:z`
    /// (default: the free DOF with the largest load).
    #[arg(long, value_name = "NODE:AXIS")]
    pub dof: Option<String>,
    /// First load-factor increment (generalized), or displacement per step in m with its
    /// sign (displacement).
    #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
    pub step: f64,
    /// Stop when the load factor reaches this value.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub lambda_end: f64,
    /// Stop when the recorded displacement exceeds this magnitude, m.
    #[arg(long, default_value_t = 1e3)]
    pub max_displacement: f64,
    /// Write load_path.csv, load_path.png and load_path.svg into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
}

/// `NODE:AXIS` as a DOF index `3 node + axis`.
fn parse_dof(s: &str) -> anyhow::Result<usize> {
    let bad = || anyhow::anyhow!("--dof {s:?}: expected NODE:AXIS with AXIS x, y or z, e.g. 2:z");
    let (node, axis) = s.split_once(':').ok_or_else(bad)?;
    let node: usize = node.trim().parse().map_err(|_| bad())?;
    let axis = ["x", "y", "z"].iter().position(|a| *a == axis.trim()).ok_or_else(bad)?;
    Ok(3 * node + axis)
}

/// Traces the path of the model in `file` and reports.
pub fn run(file: &Path, kind: PathKind, args: &PathArgs) -> anyhow::Result<()> {
    let name = || file.display().to_string();
    let scene = RawModel::read(file).and_then(|m| m.build()).with_context(name)?;
    let model = &scene.model;
    let dof = match &args.dof {
        Some(s) => parse_dof(s)?,
        None => {
            let fixed = scene.supports.fixed_mask(model.node_count());
            (0..model.dof_count())
                .filter(|&d| !fixed[d])
                .max_by(|&a, &b| model.forces[a].abs().total_cmp(&model.forces[b].abs()))
                .context("the model has no free DOF")?
        }
    };
    let base = match kind {
        PathKind::Generalized => PathSettings::generalized(args.step, dof),
        PathKind::Displacement => PathSettings::displacement(dof, args.step),
    };
    let settings =
        PathSettings { lambda_end: args.lambda_end, control_limit: args.max_displacement, ..base };
    let problem = StaticProblem::loads_from_zero(model, &scene.supports);
    let path = follow_path(&problem, &settings).with_context(name)?;
    print_table(file, dof, &path);
    if let Some(dir) = &args.out {
        write_files(dir, dof, &path)?;
    }
    Ok(())
}

fn print_table(file: &Path, dof: usize, path: &LoadPath) {
    let axis = ["x", "y", "z"][dof % 3];
    outln!("model        {}", file.display());
    outln!("recorded dof node {} {axis}", dof / 3);
    outln!("points       {} (stop: {:?})", path.points.len(), path.stop);
    for &i in &path.limit_points {
        let p = &path.points[i];
        outln!("limit point  lambda = {:.6} at displacement {:.6e} m", p.lambda, p.displacement);
    }
    outln!(
        "{:>5} {:>14} {:>16} {:>6} {:>7}",
        "point",
        "lambda",
        "displacement_m",
        "iters",
        "stable"
    );
    for (i, p) in path.points.iter().enumerate() {
        outln!(
            "{i:>5} {:>14.6e} {:>16.6e} {:>6} {:>7}",
            p.lambda,
            p.displacement,
            p.iterations,
            if p.stable { "yes" } else { "no" }
        );
    }
}

fn write_files(dir: &Path, dof: usize, path: &LoadPath) -> anyhow::Result<()> {
    ensure_dir(dir)?;
    write_csv(&dir.join("load_path.csv"), &LoadPath::COLUMNS, &path.rows())?;
    let axis = ["x", "y", "z"][dof % 3];
    let spec = PlotSpec::new(
        "Load path",
        &format!("displacement of node {} {axis} (m)", dof / 3),
        "load factor lambda",
    );
    let points = path.points.iter().map(|p| (p.displacement, p.lambda)).collect();
    let series = [Series::new("equilibrium path", points)];
    for ext in ["png", "svg"] {
        line_plot(&dir.join(format!("load_path.{ext}")), &spec, &series)?;
    }
    eprintln!("wrote load_path.csv, .png and .svg to {}", dir.display());
    Ok(())
}
