//! `activeweave modes [FILE]`: free-free eigenmodes of a robot at its rest shape: table of
//! eigenvalues, energy split and z participation; flexible and stiff modes, their ratio and
//! suggestions; VTK mode shapes and PNG/SVG charts.

use super::output::outln;
use super::output::{ensure_dir, refuse_overwrite, source_name, write_json};
use super::run::{assemble, load_problem};
use activeweave::io::plot::{bar_chart, line_plot, BarStack, PlotSpec, Series};
use activeweave::io::vtk::{write_vtk, VtkData, VtkMesh};
use activeweave::robot::{rest_modes, Robot, RobotModes, StiffRule};
use anyhow::Context;
use std::path::Path;

/// Options of the `modes` subcommand.
pub struct ModesArgs<'a> {
    /// Problem file.
    pub file: Option<&'a Path>,
    /// Modes to compute (None: default).
    pub count: Option<usize>,
    /// Stiff-mode rule.
    pub rule: StiffRule,
    /// JSON output.
    pub json: Option<&'a Path>,
    /// VTK folder.
    pub vtk: Option<&'a Path>,
    /// Plot folder.
    pub plots: Option<&'a Path>,
}

/// The `modes` subcommand.
pub fn run(args: ModesArgs) -> anyhow::Result<()> {
    refuse_overwrite(
        &args.file.into_iter().collect::<Vec<_>>(),
        &args.json.into_iter().collect::<Vec<_>>(),
    )?;
    let problem = load_problem(args.file)?;
    let robot = assemble(&problem, args.file)?;
    let m = rest_modes(&robot, args.count, args.rule).with_context(|| source_name(args.file))?;
    if let Some(dir) = args.vtk {
        write_mode_shapes(dir, &robot, &m)?;
    }
    if let Some(dir) = args.plots {
        write_plots(dir, &m)?;
    }
    match args.json {
        Some(path) => write_json(path, &m)?,
        None => print_table(&m),
    }
    Ok(())
}

fn print_table(m: &RobotModes) {
    let a = &m.analysis;
    outln!("mode  eigenvalue (N/m)  cluster  bars %  hinges %  z part.  load proj.");
    for s in &a.modes {
        // rigid modes store no energy: their split is undefined, shown as a dash
        let percent = |v: f64| match v.is_finite() {
            true => format!("{:.1}", 100.0 * v),
            false => "-".to_string(),
        };
        let (bars, hinges) = s
            .fractions
            .as_ref()
            .map_or(("-".to_string(), "-".to_string()), |f| (percent(f.bars), percent(f.hinges)));
        let lp = s.load_projection.map_or("-".to_string(), |p| format!("{p:.3}"));
        let tag = if s.rigid { "  rigid" } else { "" };
        outln!(
            "{:>4}  {:>16.6e}  {:>7}  {:>6}  {:>8}  {:>7.3}  {:>10}{tag}",
            s.mode,
            s.eigenvalue,
            s.cluster,
            bars,
            hinges,
            s.z_participation,
            lp
        );
    }
    let f = &a.flexible;
    let st = &a.stiff;
    outln!("rigid modes      {}", a.rigid_count);
    outln!(
        "flexible mode    {} (multiplicity {}), eigenvalue {:.6e}",
        f.first_mode,
        f.multiplicity,
        f.eigenvalue
    );
    outln!("stiff mode       {} (multiplicity {}, rule {}, score {:.3}, window {:?}), eigenvalue {:.6e}", st.first_mode, st.multiplicity, st.rule, st.score, st.window, st.eigenvalue);
    outln!("stiff/flexible   {:.1}", a.stiff_to_flexible_ratio);
    for s in &m.actuator_suggestions {
        outln!(
            "actuator holes   nodes {:?} (distance {:.2} mm, score {:.3e})",
            s.nodes,
            s.distance * 1e3,
            s.score
        );
    }
    for s in &m.load_suggestions {
        outln!("load node        {} (score {:.3})", s.node, s.score);
    }
}

fn write_mode_shapes(dir: &Path, robot: &Robot, m: &RobotModes) -> anyhow::Result<()> {
    ensure_dir(dir)?;
    let x = &robot.rest.positions;
    let points: Vec<[f64; 3]> = x.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
    let lines: Vec<[usize; 2]> = robot.weave.model.bars.iter().map(|b| b.nodes).collect();
    let mesh = VtkMesh { points: &points, lines: &lines, triangles: &robot.weave.triangles };
    let mut data = VtkData::new();
    for s in &m.analysis.modes {
        let phi = m.analysis.mode(s.mode)?;
        data = data.with_point_vectors(
            format!("mode_{}", s.mode),
            phi.chunks(3).map(|v| [v[0], v[1], v[2]]).collect(),
        );
    }
    write_vtk(&dir.join("modes.vtk"), "eigenmodes at the rest shape", &mesh, &data)?;
    eprintln!(
        "wrote {} mode shapes to {}",
        m.analysis.modes.len(),
        dir.join("modes.vtk").display()
    );
    Ok(())
}

fn write_plots(dir: &Path, m: &RobotModes) -> anyhow::Result<()> {
    ensure_dir(dir)?;
    let a = &m.analysis;
    let elastic: Vec<_> = a.modes.iter().filter(|s| !s.rigid && s.fractions.is_some()).collect();
    let categories: Vec<String> = elastic.iter().map(|s| s.mode.to_string()).collect();
    let stacks = [
        BarStack::new(
            "stretching (bars)",
            elastic
                .iter()
                .map(|s| s.fractions.as_ref().map_or(0.0, |f| f.bars + f.actuators))
                .collect(),
        ),
        BarStack::new(
            "bending/twisting (hinges)",
            elastic.iter().map(|s| s.fractions.as_ref().map_or(0.0, |f| f.hinges)).collect(),
        ),
    ];
    let spectrum: Vec<(f64, f64)> = elastic.iter().map(|s| (s.mode as f64, s.eigenvalue)).collect();
    let marked = |first: usize, mult: usize| -> Vec<(f64, f64)> {
        spectrum
            .iter()
            .copied()
            .filter(|(k, _)| (*k as usize) >= first && (*k as usize) < first + mult)
            .collect()
    };
    let series = [
        Series::new("eigenvalues", spectrum.clone()),
        Series::new(
            format!("flexible (mode {})", a.flexible.first_mode),
            marked(a.flexible.first_mode, a.flexible.multiplicity),
        ),
        Series::new(
            format!("stiff (mode {}), ratio {:.0}", a.stiff.first_mode, a.stiff_to_flexible_ratio),
            marked(a.stiff.first_mode, a.stiff.multiplicity),
        ),
    ];
    for ext in ["png", "svg"] {
        let spec =
            PlotSpec::new("Strain-energy split per mode", "mode", "fraction of strain energy");
        bar_chart(&dir.join(format!("energy_split.{ext}")), &spec, &categories, &stacks)?;
        let spec = PlotSpec {
            log_y: true,
            ..PlotSpec::new(
                "Eigenvalue spectrum (free-free, rest shape)",
                "mode",
                "eigenvalue (N/m)",
            )
        };
        line_plot(&dir.join(format!("spectrum.{ext}")), &spec, &series)?;
    }
    eprintln!("wrote energy_split and spectrum plots to {}", dir.display());
    Ok(())
}
