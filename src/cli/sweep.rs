//! `activeweave sweep [FILE...]`: step size against payload for one or more robots, as one
//! CSV (a row per robot and payload) and one plot with a curve per robot.

use super::output::{ensure_dir, outln, refuse_overwrite, source_name};
use super::run::{assemble, load_problem};
use activeweave::io::plot::{line_plot, PlotSpec, Series};
use activeweave::robot::step_vs_payload;
use anyhow::Context;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The `sweep` subcommand.
pub fn run(files: &[PathBuf], out: &Path) -> anyhow::Result<()> {
    let sources: Vec<Option<&Path>> = if files.is_empty() {
        vec![None]
    } else {
        files.iter().map(|f| Some(f.as_path())).collect()
    };
    let inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    let outputs: Vec<PathBuf> =
        ["csv", "png", "svg"].iter().map(|e| out.join(format!("step_vs_payload.{e}"))).collect();
    refuse_overwrite(&inputs, &outputs.iter().map(PathBuf::as_path).collect::<Vec<_>>())?;
    let mut csv = String::from("robot,payload_multiple,payload_n,step_m,loaded_apex_height_m\n");
    let mut series = Vec::new();
    for source in sources {
        let problem = load_problem(source)?;
        let name = source
            .and_then(|p| p.file_stem())
            .map_or_else(|| "woven_corner".to_string(), |s| s.to_string_lossy().into_owned());
        let robot = assemble(&problem, source)?;
        let bar = indicatif::ProgressBar::new_spinner()
            .with_message(format!("{name}: {} payloads", problem.sweep.payloads.len()));
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        let points = step_vs_payload(
            &robot,
            &problem.sweep.payloads,
            &problem.gait,
            &problem.solver.equilibrium,
        );
        bar.finish_and_clear();
        let mut curve = Vec::new();
        for (p, r) in problem.sweep.payloads.iter().zip(&points) {
            match r {
                Ok(pt) => {
                    outln!(
                        "{name}: payload {:>5.1} x self-weight ({:.4} N): step {} mm",
                        pt.payload_multiple,
                        pt.payload,
                        activeweave::check::fixed(pt.step * 1e3, 4)
                    );
                    writeln!(
                        csv,
                        "{name},{},{},{},{}",
                        pt.payload_multiple, pt.payload, pt.step, pt.loaded_height
                    )?;
                    curve.push((pt.payload_multiple, pt.step * 1e3));
                }
                Err(e) => {
                    outln!("{}: payload {p:>5.1} x self-weight: failed: {e}", source_name(source))
                }
            }
        }
        series.push(Series::new(name, curve));
    }
    ensure_dir(out)?;
    let path = out.join("step_vs_payload.csv");
    std::fs::write(&path, csv).with_context(|| format!("cannot write {}", path.display()))?;
    let spec =
        PlotSpec::new("Step size vs payload", "payload (x self-weight)", "step per cycle (mm)");
    for ext in ["png", "svg"] {
        line_plot(&out.join(format!("step_vs_payload.{ext}")), &spec, &series)?;
    }
    outln!("wrote {} and step_vs_payload.png/.svg", path.display());
    Ok(())
}
