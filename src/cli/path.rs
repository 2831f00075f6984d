//! `activeweave path [FILE] --schedule S`: the planar path a control schedule produces, cycle
//! by cycle (the file's gait model), as a table, JSON, CSV and a PNG/SVG plot with the foot triangle
//! every few cycles.

use super::output::{ensure_dir, outln, refuse_overwrite, source_name, write_json};
use super::run::{assemble, load_problem};
use activeweave::check::fixed;
use activeweave::io::plot::{path_plot, PlotSpec, Series};
use activeweave::robot::{integrate, Path as RobotPath, Pose, Schedule};
use anyhow::Context;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Columns of `path.csv`.
pub const CSV_HEADER: &str = "cycle,which,x,y,heading,l1,theta1,theta2,step";

/// Arguments of `path`.
pub struct PathArgs<'a> {
    /// Problem file (default: the embedded corner).
    pub file: Option<&'a Path>,
    /// Schedule overriding the file's `[path] schedule`.
    pub schedule: Option<Schedule>,
    /// `--json[=FILE]`.
    pub json: Option<&'a Path>,
    /// `--out DIR`.
    pub out: Option<&'a Path>,
}

/// What `path` reports (also `path.json` and `--json`).
#[derive(Debug, Serialize)]
struct PathReport<'a> {
    title: &'a str,
    robot: &'static str,
    payload_multiple: f64,
    payload_n: f64,
    outline_every: usize,
    seconds: f64,
    #[serde(flatten)]
    path: &'a RobotPath,
}

/// The `path` subcommand.
pub fn run(args: PathArgs) -> anyhow::Result<()> {
    let outputs: Vec<PathBuf> = args
        .out
        .map(|d| ["csv", "json", "png", "svg"].map(|e| d.join(format!("path.{e}"))).to_vec())
        .unwrap_or_default();
    let mut all: Vec<&Path> = outputs.iter().map(PathBuf::as_path).collect();
    all.extend(args.json);
    refuse_overwrite(&args.file.into_iter().collect::<Vec<_>>(), &all)?;
    let problem = load_problem(args.file)?;
    let schedule = args.schedule.unwrap_or_else(|| problem.path.schedule.clone());
    let robot = assemble(&problem, args.file)?;
    let bar = indicatif::ProgressBar::new(schedule.cycles() as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:30} cycle {pos}/{len} {msg} ({elapsed})")
    {
        bar.set_style(style);
    }
    bar.set_message(schedule.to_string());
    let t0 = Instant::now();
    let path =
        integrate(&robot, &problem.gait, &schedule, &problem.solver.equilibrium, &mut |_| {
            bar.inc(1)
        })
        .with_context(|| source_name(args.file));
    bar.finish_and_clear();
    let path = path?;
    let report = PathReport {
        title: &problem.title,
        robot: problem.robot.kind(),
        payload_multiple: robot.loads.payload_multiple,
        payload_n: robot.loads.payload,
        outline_every: problem.path.outline_every,
        seconds: t0.elapsed().as_secs_f64(),
        path: &path,
    };
    if let Some(dir) = args.out {
        write_files(dir, &report)?;
    }
    match args.json {
        Some(p) => write_json(p, &report)?,
        None => print_table(&report),
    }
    if let Some(dir) = args.out {
        eprintln!("wrote path.csv, path.json, path.png and path.svg to {}", dir.display());
    }
    Ok(())
}

/// The CSV text: [`CSV_HEADER`], then one line per cycle (SI units: m, rad).
fn csv_text(path: &RobotPath) -> String {
    let mut s = format!("{CSV_HEADER}\n");
    for r in &path.records {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            r.cycle, r.which, r.x, r.y, r.heading, r.l1, r.theta1, r.theta2, r.step
        );
    }
    s
}

/// The centre path (with the start) and the foot triangles at the start, every
/// `every` cycles and at the end, in mm; triangles are closed and separated by NaN breaks.
fn plot_series(path: &RobotPath, every: usize) -> Vec<Series> {
    let mm = |p: [f64; 2]| (p[0] * 1e3, p[1] * 1e3);
    let poses: Vec<Pose> =
        std::iter::once(Pose::default()).chain(path.records.iter().map(|r| r.pose())).collect();
    let centre = poses.iter().map(|p| mm([p.x, p.y])).collect();
    let mut outlines = Vec::new();
    let last = poses.len() - 1;
    for (k, pose) in poses.iter().enumerate() {
        if k % every.max(1) == 0 || k == last {
            let feet = path.outline(pose);
            outlines.extend(feet.iter().chain(feet.first()).map(|&p| mm(p)));
            outlines.push((f64::NAN, f64::NAN));
        }
    }
    vec![
        Series::new("centre of the feet", centre),
        Series::new(format!("foot triangle every {every} cycles"), outlines),
    ]
}

fn write_files(dir: &Path, report: &PathReport) -> anyhow::Result<()> {
    ensure_dir(dir)?;
    let csv = dir.join("path.csv");
    std::fs::write(&csv, csv_text(report.path))
        .with_context(|| format!("cannot write {}", csv.display()))?;
    write_json(&dir.join("path.json"), report)?;
    let title = format!("Path of {}: {}", report.robot, report.path.schedule);
    let spec = PlotSpec::new(&title, "x (mm)", "y (mm)");
    let series = plot_series(report.path, report.outline_every);
    for ext in ["png", "svg"] {
        path_plot(&dir.join(format!("path.{ext}")), &spec, &series)?;
    }
    Ok(())
}

fn print_table(r: &PathReport) {
    let p = r.path;
    outln!(
        "{}: schedule {} ({} cycles, payload {} x self-weight = {:.4} N)",
        if r.title.is_empty() { "activeweave path" } else { r.title },
        p.schedule,
        p.records.len(),
        r.payload_multiple,
        r.payload_n
    );
    let side = |a: Option<usize>| a.map_or_else(|| "-".to_string(), |i| i.to_string());
    outln!(
        "  SMAs heated: both = {:?}, left (+y) = {}, right (-y) = {}",
        p.both,
        side(p.left),
        side(p.right)
    );
    outln!(
        "{:>6} {:>6} {:>10} {:>10} {:>12} {:>9} {:>9} {:>10} {:>9}",
        "cycle",
        "which",
        "x (mm)",
        "y (mm)",
        "heading(rad)",
        "L1 (mm)",
        "theta1",
        "theta2",
        "step (mm)"
    );
    for c in &p.records {
        outln!(
            "{:>6} {:>6} {:>10} {:>10} {:>12} {:>9} {:>9} {:>10} {:>9}",
            c.cycle,
            c.which.word(),
            fixed(c.x * 1e3, 4),
            fixed(c.y * 1e3, 4),
            fixed(c.heading, 5),
            fixed(c.l1 * 1e3, 4),
            fixed(c.theta1, 4),
            fixed(c.theta2, 5),
            fixed(c.step * 1e3, 4)
        );
    }
    outln!(
        "  ({:.1} ms; angles in rad: theta1 counterclockwise, theta2 clockwise)",
        r.seconds * 1e3
    );
}
