//! `activeweave compress [FILE] --to 0.25`: a rigid plate lowered onto the robot and raised
//! again (ground and plate contact), the force-displacement curve per cycle (CSV, PNG, SVG)
//! and the recovery: rest shapes, steps and (`--path`) paths before and after.

use super::output::{ensure_dir, outln, refuse_overwrite, source_name, write_json};
use super::run::{assemble, load_problem, spinner};
use activeweave::check::fixed;
use activeweave::io::plot::{line_plot, path_plot, PlotSpec, Series};
use activeweave::robot::{
    compress_with_progress, path_deviation, paths_before_after, steps_before_after, Compression,
    CompressionSpec, Path as RobotPath, PathDeviation, PlateRecord, Schedule,
};
use anyhow::Context;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Columns of `compression.csv`.
pub const CSV_HEADER: &str = "cycle,direction,plate_height_m,displacement_m,force_n,snapped";

/// Columns of `paths.csv` (`--path`).
pub const PATHS_HEADER: &str =
    "cycle,which,x_before,y_before,heading_before,x_after,y_after,heading_after";

/// Arguments of `compress`.
pub struct CompressArgs<'a> {
    /// Problem file (default: the embedded corner).
    pub file: Option<&'a Path>,
    /// Lowest plate height as a fraction of the rest height.
    pub to: f64,
    /// Down-and-up cycles.
    pub cycles: usize,
    /// Plate increments per stroke.
    pub increments: usize,
    /// `--progress`: every plate step to standard error as it is found.
    pub progress: bool,
    /// `--path`: follow a schedule before and after.
    pub path: bool,
    /// `--schedule`: that schedule (default: the file's `[path] schedule`).
    pub schedule: Option<Schedule>,
    /// `--out DIR`.
    pub out: Option<&'a Path>,
    /// `--json[=FILE]`.
    pub json: Option<&'a Path>,
}

/// What `compress` reports (`--json`).
#[derive(Debug, Serialize)]
struct CompressReport<'a> {
    title: &'a str,
    robot: &'static str,
    #[serde(flatten)]
    compression: &'a Compression,
    step_before_m: f64,
    step_after_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    paths: Option<PathsReport>,
}

/// The paths before and after compression and how far apart they run (`--path`).
#[derive(Debug, Serialize)]
struct PathsReport {
    deviation: PathDeviation,
    before: RobotPath,
    after: RobotPath,
}

/// The `compress` subcommand.
pub fn run(args: CompressArgs) -> anyhow::Result<()> {
    let stems: &[&str] = if args.path { &["compression", "paths"] } else { &["compression"] };
    let outputs: Vec<PathBuf> = args
        .out
        .map(|d| {
            stems
                .iter()
                .flat_map(|s| ["csv", "png", "svg"].map(|e| d.join(format!("{s}.{e}"))))
                .collect()
        })
        .unwrap_or_default();
    let mut all: Vec<&Path> = outputs.iter().map(PathBuf::as_path).collect();
    all.extend(args.json);
    refuse_overwrite(&args.file.into_iter().collect::<Vec<_>>(), &all)?;
    let problem = load_problem(args.file)?;
    let spec = CompressionSpec {
        to: args.to,
        cycles: args.cycles,
        increments: args.increments,
        contact: problem.solver.contact.clone(),
    };
    spec.validate().map_err(anyhow::Error::msg)?;
    let robot = assemble(&problem, args.file)?;
    let newton = &problem.solver.equilibrium;
    let bar = spinner(&format!("compressing to {} of the height, {} cycles", args.to, args.cycles));
    let t0 = std::time::Instant::now();
    let mut on_step = |r: &PlateRecord| {
        let message = format!(
            "cycle {} {}: plate {:.3} mm, force {:.4e} N",
            r.cycle,
            r.stroke.word(),
            r.height * 1e3,
            r.force
        );
        if args.progress {
            let snapped = match r.jump_iterations {
                0 => String::new(),
                n => format!(", {n} in the jump: snapped"),
            };
            eprintln!(
                "{:>8.1} s  {message}  ({} iterations{snapped})",
                t0.elapsed().as_secs_f64(),
                r.iterations
            );
        }
        bar.set_message(format!("compressing: {message}"));
    };
    let c = compress_with_progress(&robot, &spec, newton, &mut on_step)
        .with_context(|| source_name(args.file));
    bar.finish_and_clear();
    let c = c?;
    let bar = spinner("walking before and after");
    let walks = steps_before_after(&robot, &c, &problem.gait, newton);
    bar.finish_and_clear();
    let (before, after) = walks.with_context(|| source_name(args.file))?;
    let paths = if args.path {
        let schedule = args.schedule.clone().unwrap_or_else(|| problem.path.schedule.clone());
        let bar = spinner(&format!("following {schedule} before and after"));
        let paths = paths_before_after(&robot, &c, &problem.gait, &schedule, newton);
        bar.finish_and_clear();
        let (before, after) = paths.with_context(|| source_name(args.file))?;
        Some(PathsReport { deviation: path_deviation(&before, &after), before, after })
    } else {
        None
    };
    let report = CompressReport {
        title: &problem.title,
        robot: problem.robot.kind(),
        compression: &c,
        step_before_m: before.motion().step,
        step_after_m: after.motion().step,
        paths,
    };
    if let Some(dir) = args.out {
        write_files(dir, &c)?;
        if let Some(p) = &report.paths {
            write_paths(dir, p)?;
        }
    }
    match args.json {
        Some(p) => write_json(p, &report)?,
        None => print_summary(&report),
    }
    if let Some(dir) = args.out {
        let also = if report.paths.is_some() { " and paths.csv, .png and .svg" } else { "" };
        eprintln!("wrote compression.csv, .png and .svg{also} to {}", dir.display());
    }
    Ok(())
}

/// The CSV text: [`CSV_HEADER`], then one line per increment (SI units).
fn csv_text(c: &Compression) -> String {
    let mut s = format!("{CSV_HEADER}\n");
    for r in &c.records {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            r.cycle,
            r.stroke.word(),
            r.height,
            r.displacement,
            r.force,
            u8::from(r.snapped)
        );
    }
    s
}

fn write_files(dir: &Path, c: &Compression) -> anyhow::Result<()> {
    ensure_dir(dir)?;
    let csv = dir.join("compression.csv");
    std::fs::write(&csv, csv_text(c)).with_context(|| format!("cannot write {}", csv.display()))?;
    let spec = PlotSpec::new(
        "Compression between plate and ground",
        "plate displacement (mm)",
        "plate force (N)",
    );
    let series: Vec<Series> = (1..=c.spec.cycles)
        .map(|k| {
            let start =
                c.records.iter().filter(|r| r.cycle == 0).map(|r| (r.displacement * 1e3, r.force));
            let points = start
                .chain(
                    c.records
                        .iter()
                        .filter(|r| r.cycle == k)
                        .map(|r| (r.displacement * 1e3, r.force)),
                )
                .collect();
            Series::new(format!("cycle {k}"), points)
        })
        .collect();
    for ext in ["png", "svg"] {
        line_plot(&dir.join(format!("compression.{ext}")), &spec, &series)?;
    }
    Ok(())
}

fn print_summary(r: &CompressReport) {
    let c = r.compression;
    outln!(
        "{}: plate from {} mm to {} mm ({} of the height), {} cycles of {} increments",
        if r.title.is_empty() { "activeweave compress" } else { r.title },
        fixed(c.height * 1e3, 3),
        fixed(c.bottom * 1e3, 3),
        c.spec.to,
        c.spec.cycles,
        c.spec.increments
    );
    outln!("  peak plate force          {:.6e} N", c.peak_force);
    outln!("  recovery (rest shapes)    {:.3e} m (largest node distance)", c.recovery);
    outln!("  recovery (on the ground)  {:.3e} m", c.loaded_recovery);
    outln!("  step before               {} mm", fixed(r.step_before_m * 1e3, 6));
    outln!("  step after                {} mm", fixed(r.step_after_m * 1e3, 6));
    outln!("  step change               {:.3e} m", r.step_after_m - r.step_before_m);
    outln!("  Newton iterations         {}", c.iterations);
    if let Some(p) = &r.paths {
        let d = &p.deviation;
        let end = |path: &RobotPath| {
            path.records.last().map_or_else(
                || "-".to_string(),
                |e| format!("({}, {}) mm", fixed(e.x * 1e3, 4), fixed(e.y * 1e3, 4)),
            )
        };
        outln!("  path ({}, {} cycles)", p.before.schedule, d.cycles);
        outln!("    end before              {}", end(&p.before));
        outln!("    end after               {}", end(&p.after));
        outln!(
            "    deviation               RMS {:.3e} m, largest {:.3e} m, at the end {:.3e} m",
            d.rms,
            d.largest,
            d.end
        );
        outln!("    heading deviation       {:.3e} rad (largest)", d.heading);
    }
    let snaps: Vec<String> = c
        .records
        .iter()
        .filter(|r| r.snapped)
        .map(|r| format!("{} {} at {} mm", r.cycle, r.stroke.word(), fixed(r.height * 1e3, 3)))
        .collect();
    if !snaps.is_empty() {
        outln!(
            "  snaps under the plate     {} (cycle, stroke, plate: {})",
            snaps.len(),
            snaps.join("; ")
        );
    }
}

/// The `paths.csv` text: [`PATHS_HEADER`], then one line per cycle (m, rad).
fn paths_csv(p: &PathsReport) -> String {
    let mut s = format!("{PATHS_HEADER}\n");
    for (b, a) in p.before.records.iter().zip(&p.after.records) {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{}",
            b.cycle, b.which, b.x, b.y, b.heading, a.x, a.y, a.heading
        );
    }
    s
}

fn write_paths(dir: &Path, p: &PathsReport) -> anyhow::Result<()> {
    let csv = dir.join("paths.csv");
    std::fs::write(&csv, paths_csv(p))
        .with_context(|| format!("cannot write {}", csv.display()))?;
    let title = format!("Paths before and after compression: {}", p.before.schedule);
    let spec = PlotSpec::new(&title, "x (mm)", "y (mm)");
    let centres = |path: &RobotPath| -> Vec<(f64, f64)> {
        let mm = path.records.iter().map(|r| (r.x * 1e3, r.y * 1e3));
        std::iter::once((0.0, 0.0)).chain(mm).collect()
    };
    let series = vec![
        Series::new("before compression", centres(&p.before)),
        Series::new("after compression", centres(&p.after)),
    ];
    for ext in ["png", "svg"] {
        path_plot(&dir.join(format!("paths.{ext}")), &spec, &series)?;
    }
    Ok(())
}
