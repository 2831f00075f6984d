//! Goal: the table "Paths before and after" of docs/validation.md at its printed precision:
//! each robot compressed between the ground and a plate (10 plate steps down and up, one
//! cycle), then the path of a schedule before and after (`activeweave compress FILE --to H
//! --increments 10 --path`). The ends of both paths in mm to four decimals; the deviation in
//! mm to one decimal where the robot does not recover, else below the bound the doc prints
//! (round-off: the shape after is the rest shape to 1e-13 m). The m = 4 row (12 min) is the
//! one not read here.

mod common;

use activeweave::robot::{compress, path_deviation, paths_before_after, CompressionSpec, Schedule};
use common::doc;
use common::robot_problem;

const TABLE: &str = "| robot | compression | path end before (mm) |";

/// Round-off bound of a recovered path's deviation (the doc's cells say `< 1e-9 m`).
const RECOVERED: f64 = 1e-9;

/// A path's end `(x, y)` in mm, as the table prints it.
fn end(path: &activeweave::robot::Path) -> String {
    let last = path.records.last().expect("cycles");
    // a coordinate that rounds to zero prints unsigned (its sign is round-off)
    let mm = |v: f64| format!("{:.4}", v * 1e3).replace("-0.0000", "0.0000");
    format!("({}, {})", mm(last.x), mm(last.y))
}

/// The table's row for `robot` (first cell) compressed to `to` x H (second cell's start),
/// against the compression and the paths of `schedule` (the file's `[path]` when `None`).
fn row(first: &str, robot: &str, to: f64, schedule: Option<&str>) {
    let rows = doc::table(TABLE);
    let cut = format!("{to} H, 1 cycle");
    let row = rows
        .iter()
        .find(|r| r[0] == first && r[1].starts_with(&cut))
        .unwrap_or_else(|| panic!("docs/validation.md: no row {first:?} {cut:?}: {rows:?}"));
    let p = robot_problem(robot);
    let r = p.assemble_robot().expect("robot");
    let spec = CompressionSpec { to, cycles: 1, increments: 10, ..Default::default() };
    let newton = &p.solver.equilibrium;
    let c = compress(&r, &spec, newton).expect("compression");
    let schedule: Schedule = schedule.map_or(p.path.schedule.clone(), |s| s.parse().unwrap());
    let (before, after) = paths_before_after(&r, &c, &p.gait, &schedule, newton).expect("paths");
    let d = path_deviation(&before, &after);
    let what = format!("paths table, {first} at {to} H");
    assert_eq!([&row[2], &row[3]], [&end(&before), &end(&after)], "{what}");
    if d.largest <= RECOVERED {
        for k in [4, 5] {
            doc::assert_cell_has(&row[k], "< 1e-9 m", &what);
        }
    } else {
        doc::assert_cell_has(&row[4], &format!("{:.1} mm", d.rms * 1e3), &what);
        let largest = format!("{:.1} mm (heading {:.2} rad)", d.largest * 1e3, d.heading);
        doc::assert_cell_has(&row[5], &largest, &what);
    }
}

#[test]
fn corner_to_85_percent_recovers_its_path() {
    row("corner m = 1", "corner", 0.85, Some("both*3,left*2"));
}

#[test]
fn corner_to_a_quarter_walks_another_path() {
    row("corner m = 1", "corner", 0.25, None);
}

#[test]
fn walker_to_a_quarter_recovers_its_path() {
    row("walker m = 1", "walker", 0.25, Some("both*10"));
}

#[test]
fn crawler_to_a_quarter_recovers_its_path() {
    row("crawler m = 1", "crawler", 0.25, Some("both*10"));
}
