//! Exports of a store: `results.csv` and `results.json` (every point by index, inputs,
//! status, error, outputs; no wall times, so that a resumed, sharded or differently
//! threaded run exports the same bytes), `step_vs_payload.png/.svg` (a curve per design of
//! the sweep points), and the Pareto front of the ok points (`pareto.json`:
//! objectives, reference, hypervolume, each front point's design; `pareto.png/.svg` with the
//! dominated points faded).

use super::output::PointOutput;
use super::pareto::{hypervolume, non_dominated};
use super::spec::{FrontSpec, PointSpec};
use super::store::PointRow;
use super::StudyError;
use crate::check::short;
use crate::io::csv_field;
use crate::io::plot::{line_plot, scatter_plot, PlotSpec, Series};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One point of the front.
#[derive(Debug, Clone, Serialize)]
pub struct FrontPoint {
    /// Point index.
    pub index: usize,
    /// Its objectives as given (not negated).
    pub objectives: [f64; 2],
    /// Its inputs.
    pub point: PointSpec,
    /// Its outputs (design included).
    pub outputs: PointOutput,
}

/// The Pareto front of a study's ok points.
#[derive(Debug, Clone, Serialize)]
pub struct Front {
    /// Objective names (x, y).
    pub objectives: [String; 2],
    /// Which are minimized.
    pub minimized: [bool; 2],
    /// Reference point of the hypervolume (objective units).
    pub reference: [f64; 2],
    /// Hypervolume of the front against the reference (product of the objectives' units).
    pub hypervolume: f64,
    /// Points with both objectives.
    pub candidates: usize,
    /// The non-dominated points, by increasing x.
    pub points: Vec<FrontPoint>,
}

/// The front of `rows` for `spec` (`None` when no ok point has both objectives).
pub fn front(rows: &[PointRow], spec: &FrontSpec) -> Option<Front> {
    let names = [spec.x.clone(), spec.y.clone()];
    let minimized = names.clone().map(|n| spec.minimize.contains(&n));
    let sign = minimized.map(|m| if m { -1.0 } else { 1.0 });
    let candidates: Vec<(&PointRow, &PointOutput, [f64; 2])> = rows
        .iter()
        .filter_map(|r| {
            let o = r.result.as_ref().ok()?;
            let v = [o.scalar(&names[0])?, o.scalar(&names[1])?];
            v.iter().all(|x| x.is_finite()).then_some((r, o, v))
        })
        .collect();
    if candidates.is_empty() {
        return None;
    }
    let signed: Vec<[f64; 2]> =
        candidates.iter().map(|c| [sign[0] * c.2[0], sign[1] * c.2[1]]).collect();
    let reference = [sign[0] * spec.reference[0], sign[1] * spec.reference[1]];
    let mut points: Vec<FrontPoint> = non_dominated(&signed)
        .into_iter()
        .map(|i| FrontPoint {
            index: candidates[i].0.point.index,
            objectives: candidates[i].2,
            point: candidates[i].0.point.clone(),
            outputs: candidates[i].1.clone(),
        })
        .collect();
    points.sort_by(|a, b| a.objectives[0].total_cmp(&b.objectives[0]).then(a.index.cmp(&b.index)));
    Some(Front {
        objectives: names,
        minimized,
        reference: spec.reference,
        hypervolume: hypervolume(&signed, reference),
        candidates: candidates.len(),
        points,
    })
}

/// `k=v; k=v` of a point's overrides (`skip` left out).
fn overrides_text(p: &PointSpec, skip: Option<&str>) -> String {
    p.overrides
        .iter()
        .filter(|(k, _)| Some(k.as_str()) != skip)
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The CSV text of `rows` (`front` marks the front points).
pub fn csv(rows: &[PointRow], front: &[usize]) -> String {
    let mut out = String::from(
        "index,group,overrides,optimize,epsilon,status,step_mm,payload_multiple,payload_n,\
         loaded_height_mm,eigen_ratio,max_wire_stress_mpa,newton_iterations,newton_increments,\
         sma_ends,prestretch,load_centre_x_m,load_centre_y_m,on_front,error\n",
    );
    let num = |v: Option<f64>| v.map_or_else(String::new, short);
    for r in rows {
        let p = &r.point;
        let eps =
            p.epsilon.map_or_else(String::new, |e| format!("{:?}>={}", e.kind, short(e.value)));
        let mut cells = vec![
            p.index.to_string(),
            csv_field(&p.group),
            csv_field(&overrides_text(p, None)),
            p.optimize.to_string(),
            csv_field(&eps),
        ];
        match &r.result {
            Ok(o) => {
                cells.push("ok".into());
                cells.extend(
                    [
                        "step_mm",
                        "payload_multiple",
                        "payload_n",
                        "loaded_height_mm",
                        "eigen_ratio",
                        "max_wire_stress_mpa",
                        "newton_iterations",
                    ]
                    .map(|n| num(o.scalar(n))),
                );
                cells.push(o.newton_increments.to_string());
                let ends: Vec<String> =
                    o.design.ends.iter().map(|e| format!("{} - {}", e[0], e[1])).collect();
                cells.push(csv_field(&ends.join("; ")));
                cells.push(csv_field(
                    &o.design.prestretch.iter().map(|&v| short(v)).collect::<Vec<_>>().join("; "),
                ));
                cells.push(short(o.design.load_centre[0]));
                cells.push(short(o.design.load_centre[1]));
                cells.push(front.contains(&p.index).to_string());
                cells.push(String::new());
            }
            Err(e) => {
                cells.push("failed".into());
                cells.extend(std::iter::repeat_n(String::new(), 12));
                cells.push("false".into());
                cells.push(csv_field(e));
            }
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// JSON of one row (no wall time).
#[derive(Serialize)]
struct JsonRow<'a> {
    #[serde(flatten)]
    point: &'a PointSpec,
    status: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    outputs: Option<&'a PointOutput>,
}

/// What [`export`] wrote.
#[derive(Debug, Clone)]
pub struct Exported {
    /// Files written.
    pub files: Vec<PathBuf>,
    /// The front, if any.
    pub front: Option<Front>,
}

fn write(path: &Path, text: &str) -> Result<(), StudyError> {
    std::fs::write(path, text).map_err(|source| StudyError::Io {
        action: "write",
        path: path.to_path_buf(),
        source,
    })
}

/// Curves of step against payload: one per design (the sweep points' overrides other than
/// `load.payload`).
fn sweep_series(rows: &[PointRow], name: &str) -> Vec<Series> {
    let mut curves: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.point.group == "sweep") {
        if let Ok(o) = &r.result {
            let label = overrides_text(&r.point, Some("load.payload"));
            curves.entry(label).or_default().push((o.payload_multiple, o.step_m * 1e3));
        }
    }
    curves
        .into_iter()
        .map(|(label, mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series::new(if label.is_empty() { name.to_string() } else { label }, pts)
        })
        .collect()
}

/// An axis label for an output scalar's name.
fn axis_label(name: &str) -> String {
    match name {
        "step_mm" => "step per cycle (mm)".into(),
        "payload_multiple" => "payload (x self-weight)".into(),
        "payload_n" => "payload (N)".into(),
        "loaded_height_mm" => "loaded apex height (mm)".into(),
        "eigen_ratio" => "stiff/flexible eigenvalue ratio".into(),
        "max_wire_stress_mpa" => "hot wire stress (MPa)".into(),
        other => other.into(),
    }
}

/// Writes the exports of `rows` into `dir`.
pub fn export(
    rows: &[PointRow],
    name: &str,
    spec: &FrontSpec,
    dir: &Path,
) -> Result<Exported, StudyError> {
    let front = front(rows, spec);
    let on_front: Vec<usize> =
        front.as_ref().map(|f| f.points.iter().map(|p| p.index).collect()).unwrap_or_default();
    let mut files = Vec::new();
    let path = dir.join("results.csv");
    write(&path, &csv(rows, &on_front))?;
    files.push(path);
    let json: Vec<JsonRow> = rows
        .iter()
        .map(|r| JsonRow {
            point: &r.point,
            status: if r.result.is_ok() { "ok" } else { "failed" },
            error: r.result.as_ref().err().map(String::as_str),
            outputs: r.result.as_ref().ok(),
        })
        .collect();
    let path = dir.join("results.json");
    write(&path, &(serde_json::to_string_pretty(&json)? + "\n"))?;
    files.push(path);
    let series = sweep_series(rows, name);
    if series.iter().any(|s| !s.points.is_empty()) {
        let plot = PlotSpec::new(
            &format!("{name}: step size vs payload"),
            "payload (x self-weight)",
            "step per cycle (mm)",
        );
        for ext in ["png", "svg"] {
            let path = dir.join(format!("step_vs_payload.{ext}"));
            line_plot(&path, &plot, &series)?;
            files.push(path);
        }
    }
    if let Some(f) = &front {
        let path = dir.join("pareto.json");
        write(&path, &(serde_json::to_string_pretty(f)? + "\n"))?;
        files.push(path);
        let on: Vec<(f64, f64)> =
            f.points.iter().map(|p| (p.objectives[0], p.objectives[1])).collect();
        let off: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| !on_front.contains(&r.point.index))
            .filter_map(|r| {
                let o = r.result.as_ref().ok()?;
                Some((o.scalar(&f.objectives[0])?, o.scalar(&f.objectives[1])?))
            })
            .collect();
        let plot = PlotSpec::new(
            &format!("{name}: Pareto front (hypervolume {:.4e})", f.hypervolume),
            &axis_label(&f.objectives[0]),
            &axis_label(&f.objectives[1]),
        );
        let series = [Series::new("dominated", off), Series::new("front", on)];
        for ext in ["png", "svg"] {
            let path = dir.join(format!("pareto.{ext}"));
            scatter_plot(&path, &plot, &series, &[true, false])?;
            files.push(path);
        }
    }
    Ok(Exported { files, front })
}
