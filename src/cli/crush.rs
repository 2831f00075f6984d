//! `activeweave crush [FILE] --to 1300`: the payload on a rigid tray ramped to a multiple of
//! the self-weight with ground contact ([`activeweave::robot::crush`]): a table, JSON, a CSV
//! and a PNG/SVG chart of the load against the apex drop.

use super::output::{ensure_dir, outln, refuse_overwrite, source_name, write_json};
use super::run::{assemble, load_problem, spinner};
use activeweave::io::plot::{line_plot, PlotSpec, Series};
use activeweave::io::write_csv;
use activeweave::robot::{crush_with_progress, Crush, CrushPoint, CrushSettings};
use anyhow::Context;
use std::path::{Path, PathBuf};

/// Options of `crush`.
#[derive(Debug, clap::Args)]
pub struct CrushArgs {
    /// Problem file (default: the embedded woven corner).
    pub file: Option<PathBuf>,
    /// Final payload, multiple of the self-weight.
    #[arg(long, default_value_t = 1300.0, allow_hyphen_values = true)]
    pub to: f64,
    /// First payload level, multiple of the self-weight.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub from: f64,
    /// Number of payload levels, geometric from --from to --to.
    #[arg(long, default_value_t = 40, value_name = "N")]
    pub levels: usize,
    /// Let the tray tilt (default: a level, guided tray; a tilting tray on the corner's
    /// single apex tips).
    #[arg(long)]
    pub tilting: bool,
    /// Override the problem's mesh refinement m (woven robots).
    #[arg(long, value_name = "M")]
    pub refinement: Option<usize>,
    /// Print every equilibrium to standard error as it is found (long runs, m = 4).
    #[arg(long)]
    pub progress: bool,
    /// Write crush.csv, crush.png and crush.svg into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// The `crush` subcommand.
pub fn run(args: &CrushArgs, json: Option<&Path>) -> anyhow::Result<()> {
    let file = args.file.as_deref();
    refuse_overwrite(&file.into_iter().collect::<Vec<_>>(), &json.into_iter().collect::<Vec<_>>())?;
    let mut problem = load_problem(file)?;
    if let Some(m) = args.refinement {
        anyhow::ensure!((1..=64).contains(&m), "--refinement {m}: must be in 1..=64");
        problem.robot = problem.robot.with_refinement(m);
    }
    let settings = CrushSettings {
        to: args.to,
        from: args.from,
        levels: args.levels,
        tilts: args.tilting,
        ..CrushSettings::default()
    };
    settings.validate().map_err(anyhow::Error::msg)?;
    let robot = assemble(&problem, file)?;
    let apex = robot.weave.node("apex").unwrap_or(0);
    let bar = spinner(&format!("crushing to {} x self-weight", args.to));
    let t0 = std::time::Instant::now();
    let mut on_point = |p: &CrushPoint| {
        let drop = (robot.rest.positions[3 * apex + 2] - p.apex_height) * 1e3;
        bar.set_message(format!("crushing: {:.2} x, apex drop {drop:.2} mm", p.multiple));
        if args.progress {
            eprintln!(
                "{:>8.1} s  {:>12.4} x  apex drop {drop:>8.3} mm  {:?}",
                t0.elapsed().as_secs_f64(),
                p.multiple,
                p.control
            );
        }
    };
    let result =
        crush_with_progress(&robot, &settings, &mut on_point).with_context(|| source_name(file));
    bar.finish_and_clear();
    let result = result?;
    match json {
        Some(path) => write_json(path, &result)?,
        None => print_table(&source_name(file), &result),
    }
    if let Some(dir) = &args.out {
        write_files(dir, &result)?;
    }
    Ok(())
}

fn print_table(source: &str, c: &Crush) {
    outln!("problem      {source}");
    outln!("self-weight  {:.6e} N; apex at rest {:.3} mm", c.self_weight, c.rest_apex * 1e3);
    outln!(
        "{:>12} {:>10} {:>10} {:>10} {:>10} {:>7} {:>5} {:>8}",
        "payload_x",
        "tray_mm",
        "apex_mm",
        "drop_mm",
        "gap_mm",
        "ground",
        "tray",
        "control"
    );
    for p in &c.points {
        outln!(
            "{:>12.4} {:>10.3} {:>10.3} {:>10.3} {:>10.3} {:>7} {:>5} {:>8}",
            p.multiple,
            p.tray_height * 1e3,
            p.apex_height * 1e3,
            (c.rest_apex - p.apex_height) * 1e3,
            p.min_gap * 1e3,
            p.ground_contacts,
            p.tray_contacts,
            match p.control {
                activeweave::robot::crush::Control::Load => "load",
                activeweave::robot::crush::Control::Displacement => "plate",
            }
        );
    }
    for k in &c.collapses {
        outln!(
            "collapsed at {:.4} x (apex {:.3} mm), crushed equilibrium found at {:.4} x, apex at \
             {:.3} mm",
            k.limit,
            k.limit_apex * 1e3,
            k.crushed_at,
            k.crushed_apex * 1e3
        );
    }
    outln!("carried      {:.4} x self-weight ({} contact solves)", c.carried(), c.solves);
    outln!("end          {}", c.stop.describe());
}

fn write_files(dir: &Path, c: &Crush) -> anyhow::Result<()> {
    ensure_dir(dir)?;
    write_csv(&dir.join("crush.csv"), &Crush::COLUMNS, &c.rows())?;
    let spec = PlotSpec {
        log_y: true,
        ..PlotSpec::new("Crush on the rigid tray", "apex drop (mm)", "payload (x self-weight)")
    };
    let points = c
        .points
        .iter()
        .filter(|p| p.multiple > 0.0)
        .map(|p| ((c.rest_apex - p.apex_height) * 1e3, p.multiple))
        .collect();
    let series = [Series::new("equilibria in order (load and plate control)", points)];
    for ext in ["png", "svg"] {
        line_plot(&dir.join(format!("crush.{ext}")), &spec, &series)?;
    }
    eprintln!("wrote crush.csv, .png and .svg to {}", dir.display());
    Ok(())
}
