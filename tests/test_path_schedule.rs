//! Goal: `activeweave path` turns a control schedule into the planar path of the feet centre.
//! Schedules parse with exact errors; on the paper's corner the left schedule's path is the
//! mirror image of the right one's, `both*N` goes straight with `walk`'s steps, paths are
//! deterministic, and the CLI writes the CSV (exact header), JSON, PNG and SVG.

mod common;
use activeweave::robot::{integrate, walk, GaitSpec, Path, Schedule, ScheduleError};
use activeweave::scene::Problem;
use common::cli::{activeweave, scratch};

fn parse_error(s: &str) -> String {
    s.parse::<Schedule>().expect_err(s).to_string()
}

#[test]
fn schedule_parse_errors_are_exact() {
    assert_eq!(
        parse_error(""),
        "the schedule is empty: give items such as \"both*10,left*5,both*10\""
    );
    assert_eq!(
        parse_error("both*2,,left"),
        "schedule item 2 is empty (two commas in a row, or a comma at an end)"
    );
    assert_eq!(
        parse_error("both,"),
        "schedule item 2 is empty (two commas in a row, or a comma at an end)"
    );
    assert_eq!(
        parse_error("both*2,lefft*3"),
        "schedule item 2 'lefft*3': unknown word 'lefft' (use both, left, right, none or rest)"
    );
    assert_eq!(
        parse_error("left*0"),
        "schedule item 1 'left*0': the count is 0 (give 1 or more, or drop the item)"
    );
    for (s, count) in [("left*2.5", "2.5"), ("left*", ""), ("left*-3", "-3"), ("left*x", "x")] {
        assert_eq!(
            parse_error(s),
            format!("schedule item 1 '{s}': the count '{count}' is not a positive whole number")
        );
    }
    assert_eq!(
        parse_error("both*99999999999999999999999"),
        "schedule item 1 'both*99999999999999999999999': the count '99999999999999999999999' \
         is not a positive whole number"
    );
    assert_eq!(
        parse_error("both*6000,none*4001"),
        "the schedule has 10001 cycles, more than the limit of 10000"
    );
    assert_eq!(
        "both*3,left".parse::<Schedule>().map(|s| s.cycles()),
        Ok(4),
        "a missing count is 1"
    );
    assert!(matches!("rest*2".parse::<Schedule>(), Ok(s) if s.to_string() == "none*2"));
    assert!(matches!("both*2*3".parse::<Schedule>(), Err(ScheduleError::BadCount { .. })));
}

#[test]
fn path_section_in_problem_files() {
    let base = activeweave::scene::DEFAULT_PROBLEM;
    let read = |extra: &str| Problem::from_toml(&format!("{base}\n{extra}"), "p.toml".as_ref());
    let p = read("[path]\nschedule = \"left*4, both\"\noutline_every = 2").unwrap();
    assert_eq!(p.path.schedule.to_string(), "left*4,both*1");
    assert_eq!(p.path.outline_every, 2);
    let err = |extra: &str| read(extra).unwrap_err().to_string();
    let e = err("[path]\nschedule = \"left*0\"");
    assert!(e.contains("schedule item 1 'left*0': the count is 0"), "{e}");
    let e = err("[path]\nschedul = \"left\"");
    assert!(e.contains("unknown field `schedul`"), "{e}");
    let e = err("[path]\noutline_every = 0");
    assert!(e.contains("path.outline_every = 0 is out of range"), "{e}");
}

fn corner_path(problem: &Problem, robot: &activeweave::robot::Robot, s: &str) -> Path {
    let schedule: Schedule = s.parse().unwrap();
    integrate(robot, &problem.gait, &schedule, &problem.solver.equilibrium, &mut |_| {}).unwrap()
}

/// The corner is mirror-symmetric about the x-z plane, so the left schedule's path is the
/// right schedule's with y -> -y and heading -> -heading (theta1, theta2 change sign too).
#[test]
fn left_schedule_is_the_mirror_of_the_right_schedule() {
    let problem = Problem::default_corner();
    let robot = problem.assemble_robot().unwrap();
    let left = corner_path(&problem, &robot, "both*2,left*4,both*2");
    let right = corner_path(&problem, &robot, "both*2,right*4,both*2");
    let scale = right.records.iter().map(|r| r.x.hypot(r.y)).fold(0.0, f64::max);
    let turn = right.records.iter().map(|r| r.heading.abs()).fold(0.0, f64::max);
    assert!(scale > 1e-3 && turn > 0.02, "a visible turn: {scale} m, {turn} rad");
    for (l, r) in left.records.iter().zip(&right.records) {
        let close = |a: f64, b: f64, s: f64| (a - b).abs() <= 1e-9 * s;
        assert!(close(l.x, r.x, scale) && close(l.y, -r.y, scale), "{l:?}\n{r:?}");
        assert!(close(l.heading, -r.heading, turn), "{l:?}\n{r:?}");
        assert!(close(l.l1, r.l1, scale) && close(l.step, r.step, scale), "{l:?}\n{r:?}");
        assert!(close(l.theta2, -r.theta2, turn), "{l:?}\n{r:?}");
    }
    assert_eq!(left.left, right.left);
    assert_ne!(left.left, left.right);
    // the right SMA turns right (clockwise): heading decreases, the path bends to -y
    let last = right.records.last().unwrap();
    assert!(last.heading < -0.02 && last.y < 0.0, "{last:?}");
}

/// `both*N` goes straight (y and heading at round-off) with `walk`'s step in every cycle,
/// and the same path twice is bitwise the same.
#[test]
fn both_goes_straight_with_the_walk_step_and_is_deterministic() {
    let problem = Problem::default_corner();
    let robot = problem.assemble_robot().unwrap();
    let path = corner_path(&problem, &robot, "both*4");
    let gait = GaitSpec { cycles: 4, ..problem.gait.clone() };
    let w = walk(&robot, &gait, &problem.solver.equilibrium).unwrap();
    let mut x = 0.0;
    for (r, c) in path.records.iter().zip(&w.cycles) {
        assert_eq!(r.step, c.motion.step, "cycle {}", r.cycle);
        assert_eq!((r.l1, r.theta2), (c.motion.l1, c.motion.theta2));
        x += r.step;
        assert!((r.x - x).abs() < 1e-12 * x, "{r:?}");
        assert!(r.y.abs() < 1e-12 * x && r.heading.abs() < 1e-12, "{r:?}");
    }
    assert!(path.records[3].step > 1e-4, "{:?}", path.records[3]);
    let again = corner_path(&problem, &robot, "both*4");
    assert_eq!(path, again);
    let steer = corner_path(&problem, &robot, "left*2,none,both");
    let steer_again = corner_path(&problem, &robot, "left*2,none,both");
    for (a, b) in steer.records.iter().zip(&steer_again.records) {
        assert_eq!(
            [a.x, a.y, a.heading].map(f64::to_bits),
            [b.x, b.y, b.heading].map(f64::to_bits)
        );
    }
}

#[test]
fn cli_writes_csv_json_png_svg() {
    let dir = scratch("path-out");
    let out = dir.to_str().unwrap();
    let (code, stdout, err) =
        activeweave(&["path", "--schedule", "both*2,left*2,none", "--out", out]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("schedule both*2,left*2,none*1 (5 cycles"), "{stdout}");
    assert!(stdout.contains("left (+y) = "), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("path.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "cycle,which,x,y,heading,l1,theta1,theta2,step");
    assert_eq!(lines.len(), 6, "{csv}");
    assert!(lines[3].starts_with("3,left,") && lines[5].starts_with("5,none,"), "{csv}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("path.json")).unwrap()).unwrap();
    assert_eq!(json["records"].as_array().unwrap().len(), 5);
    assert_eq!(json["records"][2]["which"], "left");
    assert_eq!(json["schedule"], "both*2,left*2,none*1");
    for f in ["path.png", "path.svg"] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 1000, "{f}");
    }
    // --json to standard output replaces the table
    let (code, stdout, err) = activeweave(&["path", "--schedule", "both", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(v["records"][0]["step"].as_f64().unwrap() > 0.0);
}

#[test]
fn cli_errors_are_exact_and_inputs_are_safe() {
    let (code, _, err) = activeweave(&["path", "--schedule", "both*3,sideways"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(
            "schedule item 2 'sideways': unknown word 'sideways' (use both, left, right, none \
             or rest)"
        ),
        "{err}"
    );
    let dir = scratch("path-overwrite");
    let input = dir.join("p.toml");
    std::fs::write(&input, activeweave::scene::DEFAULT_PROBLEM).unwrap();
    let json = format!("--json={}", input.display());
    let (code, _, err) = activeweave(&["path", input.to_str().unwrap(), &json]);
    assert_ne!(code, 0);
    assert!(err.contains("refusing to write"), "{err}");
    assert_eq!(std::fs::read_to_string(&input).unwrap(), activeweave::scene::DEFAULT_PROBLEM);
    let (code, out, _) = activeweave(&["path", "--help"]);
    assert_eq!(code, 0);
    for needle in ["WHICH*COUNT", "+y", "counterclockwise", "none or rest", "path.csv"] {
        assert!(out.contains(needle), "{needle}: {out}");
    }
}
