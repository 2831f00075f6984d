//! `activeweave solve FILE`: equilibrium of a raw JSON model.

use super::output::outln;
use super::output::write_json;
use activeweave::io::vtk::{write_vtk, VtkData, VtkMesh};
use activeweave::model::Model;
use activeweave::report::SolveReport;
use activeweave::scene::RawModel;
use activeweave::solve::{solve_static, StaticProblem};
use anyhow::Context;
use std::path::Path;
use std::time::Instant;

/// Solves the model in `file` and reports.
pub fn run(file: &Path, json: Option<&Path>, vtk: Option<&Path>) -> anyhow::Result<()> {
    super::output::refuse_overwrite(&[file], &json.into_iter().collect::<Vec<_>>())?;
    let name = || file.display().to_string();
    let scene = RawModel::read(file).and_then(|m| m.build()).with_context(name)?;
    let t0 = Instant::now();
    let problem = StaticProblem::loads_from_zero(&scene.model, &scene.supports);
    let eq = solve_static(&problem, &scene.settings).with_context(name)?;
    let elapsed = t0.elapsed();
    let supported: Vec<usize> = scene.supports.list.iter().map(|s| s.node).collect();
    let report = SolveReport::new(&scene.model, &eq, &supported);
    if let Some(dir) = vtk {
        write_shapes(dir, &scene.model, &eq.positions)?;
    }
    match json {
        Some(path) => write_json(path, &report)?,
        None => print_summary(file, &report, elapsed.as_secs_f64()),
    }
    Ok(())
}

fn print_summary(file: &Path, r: &SolveReport, seconds: f64) {
    let umax = r
        .displacements
        .iter()
        .map(|d| (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())
        .fold(0.0_f64, f64::max);
    let tmax = r.bars.iter().map(|b| b.tension.abs()).fold(0.0_f64, f64::max);
    outln!("model            {}", file.display());
    outln!("nodes            {}", r.positions.len());
    outln!(
        "elements         {} bars, {} hinges, {} active bars",
        r.bars.len(),
        r.hinges.len(),
        r.actuators.len()
    );
    outln!("max displacement {umax:.6e} m");
    outln!("max |bar force|  {tmax:.6e} N");
    outln!(
        "strain energy    {:.6e} J (bars {:.3e}, hinges {:.3e}, active {:.3e})",
        r.energy.strain(),
        r.energy.bars,
        r.energy.hinges,
        r.energy.actuators
    );
    outln!(
        "newton           {} increments, {} iterations, residual {:.2e} N (scale {:.2e} N)",
        r.stats.increments,
        r.stats.iterations,
        r.stats.residual,
        r.stats.force_scale
    );
    outln!("time             {:.3} ms", seconds * 1e3);
    for rx in &r.reactions {
        outln!(
            "reaction node {:<4} [{:+.6e}, {:+.6e}, {:+.6e}] N",
            rx.node,
            rx.force[0],
            rx.force[1],
            rx.force[2]
        );
    }
}

/// Reference and deformed shapes (bars and active bars as lines) with displacements.
fn write_shapes(dir: &Path, model: &Model, x: &[f64]) -> anyhow::Result<()> {
    super::output::ensure_dir(dir)?;
    let lines: Vec<[usize; 2]> = model
        .bars
        .iter()
        .map(|b| b.nodes)
        .chain(model.actuators.iter().map(|a| a.main_nodes()))
        .collect();
    let reference: Vec<[f64; 3]> = model.nodes.iter().map(|p| [p.x, p.y, p.z]).collect();
    let deformed: Vec<[f64; 3]> = x.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
    let disp: Vec<[f64; 3]> = deformed
        .iter()
        .zip(&reference)
        .map(|(d, r)| [d[0] - r[0], d[1] - r[1], d[2] - r[2]])
        .collect();
    for (name, points) in [("reference", &reference), ("deformed", &deformed)] {
        let mesh = VtkMesh { points, lines: &lines, triangles: &[] };
        let data = VtkData::new().with_point_vectors("displacement", disp.clone());
        write_vtk(&dir.join(format!("{name}.vtk")), name, &mesh, &data)?;
    }
    eprintln!("wrote reference.vtk and deformed.vtk to {}", dir.display());
    Ok(())
}
