//! Compression of the woven corner between the ground and a rigid plate (issue 13, item 2):
//! recovery, the step after against the step before, the sign of the plate force, the
//! ground, and the typed error where the solver stops.

mod common;

use activeweave::contact::ContactSettings;
use activeweave::modal::{eigenpairs, ModalSettings};
use activeweave::robot::{
    compress, path_deviation, paths_before_after, steps_before_after, Compression,
    CompressionError, CompressionSpec, Robot, Schedule, Stroke,
};
use activeweave::scene::Problem;
use common::cli::{activeweave, scratch};

fn corner() -> (Problem, Robot) {
    let problem = Problem::default_corner();
    let robot = problem.assemble_robot().expect("corner");
    (problem, robot)
}

/// The plate and ground invariants of every increment: plate force never negative (beyond
/// the force tolerance of the peak), no node below the ground beyond the penetration
/// tolerance, the plate between the rest height and the bottom.
fn check_plate_and_ground(c: &Compression, settings: &ContactSettings) {
    let ftol = 1e-9 * c.peak_force.max(1e-3);
    let ltol = settings.penetration_tolerance * 0.2; // L < 0.2 m for the corner
    for r in &c.records {
        assert!(r.force.is_finite() && r.force >= -ftol, "{r:?}");
        assert!(r.lowest_node >= -ltol, "node below the ground: {r:?}");
        assert!(r.height >= c.bottom - 1e-15 && r.height <= c.height + 1e-15, "{r:?}");
    }
}

/// Those and no foot pulled down (holding the feet on the ground is then consistent).
fn check_records(c: &Compression, settings: &ContactSettings) {
    check_plate_and_ground(c, settings);
    let ftol = 1e-9 * c.peak_force.max(1e-3);
    for r in &c.records {
        assert!(r.least_foot_reaction >= -ftol, "a foot is pulled down: {r:?}");
    }
}

#[test]
fn corner_compressed_to_85_percent_twice_recovers_and_steps_the_same() {
    let (problem, robot) = corner();
    let spec = CompressionSpec { to: 0.85, cycles: 2, increments: 3, ..Default::default() };
    let newton = &problem.solver.equilibrium;
    let c = compress(&robot, &spec, newton).expect("compression to 85 %");
    check_records(&c, &spec.contact);
    assert_eq!(c.records.len(), 1 + 2 * 2 * 3);
    // the plate touches: the force at the bottom is a real load (the m = 1 corner is stiff)
    assert!(c.peak_force > 1.0, "peak force {}", c.peak_force);
    // the plate back at the top carries nothing
    let last = c.records.last().unwrap();
    assert_eq!(last.stroke, Stroke::Up);
    assert!(last.force.abs() <= 1e-9 * c.peak_force, "{last:?}");
    // elastic: both cycles follow the same path (1e-6 of the peak: the Newton tolerance on
    // forces of 1e-9 F, amplified by the path's stiffness)
    let cycle = |k| c.records.iter().filter(move |r| r.cycle == k).map(|r| r.force);
    for (a, b) in cycle(1).zip(cycle(2)) {
        assert!((a - b).abs() <= 1e-6 * c.peak_force, "cycle 1 {a} N, cycle 2 {b} N");
    }
    // recovery to 1e-9 m (measured 1.5e-13 m): the same rest shape
    assert!(c.recovery <= 1e-9, "recovery {:.3e} m", c.recovery);
    assert!(c.loaded_recovery <= 1e-9, "on the ground {:.3e} m", c.loaded_recovery);
    let (before, after) = steps_before_after(&robot, &c, &problem.gait, newton).expect("walks");
    let (s0, s1) = (before.motion().step, after.motion().step);
    assert!(s0 > 1e-4, "the corner steps forward: {s0}");
    assert!((s1 - s0).abs() <= 1e-9, "step before {s0} m, after {s1} m");
    // and steers the same path (measured: 3e-15 m apart)
    let schedule: Schedule = "both*3,left*2".parse().unwrap();
    let (b, a) = paths_before_after(&robot, &c, &problem.gait, &schedule, newton).expect("paths");
    let end = b.records.last().unwrap();
    assert!(end.x.hypot(end.y) > 1e-3, "the path goes somewhere: {end:?}");
    let d = path_deviation(&b, &a);
    assert_eq!(d.cycles, 5);
    assert!(d.largest <= 1e-9 && d.heading <= 1e-9, "{d:?}");
}

/// The free-standing shape `x` of the robot's unloaded model is a stable equilibrium: six
/// rigid modes, then positive eigenvalues.
fn assert_stable(robot: &Robot, x: &[f64], name: &str) {
    let mut free = robot.model.clone();
    free.clear_forces();
    let settings = ModalSettings { count: 8, ..Default::default() };
    let values = eigenpairs(&free, x, &settings).expect("eigenpairs").values;
    let scale = values.last().unwrap().abs();
    assert!(values[..6].iter().all(|v| v.abs() <= 1e-6 * scale), "{name}: {values:?}");
    assert!(values[6] >= 1e-2 * scale, "{name}: {values:?}");
}

/// With plate steps of 0.0375 H the weave under the plate snaps near 0.37 H: the reduced
/// tangent on the active set turns indefinite, no equilibrium continues the branch, and the
/// contact Newton stalls at the saddle (before the snap's jump the run stopped there with a
/// typed error; docs/robustness.md). The jump lands on a stable equilibrium, the record
/// says so, and the run goes on to the quarter height and back. The model's finding on this
/// path, flagged here if it changes: from about half the height on the way down a foot
/// carries a pull (it would lift off; the feet are held on the ground, docs/robustness.md),
/// so only the plate and ground invariants are checked.
#[test]
fn corner_compressed_to_a_quarter_in_small_steps_jumps_the_snap_under_the_plate() {
    let (problem, robot) = corner();
    let spec = CompressionSpec { to: 0.25, cycles: 1, increments: 20, ..Default::default() };
    let c = compress(&robot, &spec, &problem.solver.equilibrium).expect("past the snap");
    check_plate_and_ground(&c, &spec.contact);
    assert_eq!(c.records.len(), 1 + 2 * 20);
    let pulled = c.records.iter().find(|r| r.least_foot_reaction < -1e-9 * c.peak_force);
    let pulled = pulled.expect("no foot pulled down: check all invariants, docs/robustness.md");
    assert!(pulled.height < 0.6 * c.height, "{pulled:?}");
    let snaps: Vec<_> = c.records.iter().filter(|r| r.snapped).collect();
    assert!(!snaps.is_empty(), "no snap: update docs/robustness.md");
    for r in &snaps {
        assert_eq!((r.cycle, r.stroke), (1, Stroke::Down), "{r:?}");
        assert!(r.iterations > r.jump_iterations && r.jump_iterations > 0, "{r:?}");
        // the jump steps along the direction of negative curvature (src/contact/saddle.rs):
        // from the last sub-step before the snap at 22.02 mm, 92 iterations, where the
        // creeping descent takes 276
        assert!(r.jump_iterations < 150, "{r:?}");
    }
    assert_stable(&robot, &c.recovered_rest, "after");
}

/// The same path with a jump of 5 descent iterations (`[solver.contact] snap_iterations`),
/// too few to cross the snap at 22 mm: the compression stops with its typed error, naming
/// the stroke, the last converged plate height and the height it aimed for, and the jump's
/// own failure, never with a state that is not an equilibrium.
#[test]
fn a_snap_whose_jump_does_not_settle_stops_the_compression_typed() {
    let (problem, robot) = corner();
    let contact = ContactSettings { snap_iterations: 5, ..Default::default() };
    let spec = CompressionSpec { to: 0.25, cycles: 1, increments: 20, contact };
    let err = compress(&robot, &spec, &problem.solver.equilibrium).unwrap_err();
    let CompressionError::Contact { cycle, stroke, from, to, residual, .. } = &err else {
        panic!("expected the contact solver's stop, got {err}");
    };
    assert_eq!((*cycle, *stroke), (1, Stroke::Down), "{err}");
    // the snap lies above the plate step's end at 22.02 mm: the sub-steps and then the
    // jump's halvings converge down to 22.04 mm, and the last, shorter jump fails there
    assert!((0.02203..0.02206).contains(from), "{err}");
    assert!((to - 0.022023).abs() < 1e-6 && *to < *from, "{err}");
    assert!(residual.is_some_and(|r| r.is_finite() && r > 0.0), "{err}");
    assert!(err.to_string().contains("after 5 iterations"), "{err}");
}

/// The paper's quarter height, three times, at the default settings (before the step program
/// was tightened to 1e-12 the plate stopped at 0.325 H: a multiplier left on an open gap,
/// docs/robustness.md). Every increment converges. The model's finding, flagged here if it
/// changes: the first cycle leaves the elastic weave on another equilibrium branch, a stable
/// one (the free-standing shape after is not the rest shape, and its lowest elastic
/// eigenvalue is positive), and every later cycle repeats the second.
#[test]
fn corner_compressed_to_a_quarter_three_times_lands_on_a_stable_second_branch() {
    let (problem, robot) = corner();
    let spec = CompressionSpec { to: 0.25, cycles: 3, increments: 10, ..Default::default() };
    let c = compress(&robot, &spec, &problem.solver.equilibrium).expect("to a quarter");
    check_records(&c, &spec.contact);
    assert_eq!(c.records.len(), 1 + 3 * 2 * 10);
    let bottom = c.records.iter().find(|r| r.cycle == 1 && r.height == c.bottom).unwrap();
    assert!(bottom.force >= 0.99 * c.peak_force, "the peak at the bottom: {bottom:?}");
    let last = c.records.last().unwrap();
    assert!(last.force.abs() <= 1e-9 * c.peak_force, "{last:?}");
    let cycle = |k| c.records.iter().filter(move |r| r.cycle == k).map(|r| r.force);
    let apart = cycle(1).zip(cycle(2)).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(apart > 1e-2 * c.peak_force, "cycles 1 and 2 {apart} N apart");
    for (a, b) in cycle(2).zip(cycle(3)) {
        assert!((a - b).abs() <= 1e-6 * c.peak_force, "cycle 2 {a} N, cycle 3 {b} N");
    }
    assert!(c.recovery.is_finite() && c.recovery > 1e-3, "recovery {:.3e} m", c.recovery);
    assert!(c.records.iter().all(|r| !r.snapped), "a jump: update docs/robustness.md");
    assert_stable(&robot, &robot.rest.positions, "rest");
    assert_stable(&robot, &c.recovered_rest, "after");
    // on the second branch the corner walks another path: after ten straight cycles its
    // centre is millimetres from where the rest shape's walk ends (measured: 3.9 mm, RMS
    // 2.5 mm; docs/validation.md)
    let schedule: Schedule = "both*10".parse().unwrap();
    let newton = &problem.solver.equilibrium;
    let (b, a) = paths_before_after(&robot, &c, &problem.gait, &schedule, newton).expect("paths");
    let d = path_deviation(&b, &a);
    assert!(d.end > 1e-3 && d.rms > 5e-4, "{d:?}");
    assert!(d.rms <= d.largest && d.end <= d.largest, "{d:?}");
}

/// The two-legged walker (m = 1) to the quarter height and back: it snaps under the plate
/// at 14.085 mm (0.25 H) and on the way up at 18.31 mm, comes back to its rest shape and
/// walks the same path. Before the exact-tangent steps were damped (docs/theory.md) the
/// last 25 um down to 0.25 H did not converge (typed stop at 14.11 mm). Its rest shape
/// hangs four leg nodes 0.53 mm below the plane of its feet: the ground pushes them up and
/// holds a foot down with 6.5 N (a real foot would lift; docs/robustness.md), so only the
/// plate and ground invariants are checked, not the feet's.
#[test]
fn the_walker_compressed_to_a_quarter_recovers_and_walks_the_same_path() {
    let problem = Problem::read(std::path::Path::new("problems/woven_walker.toml")).unwrap();
    let robot = problem.assemble_robot().expect("walker");
    let spec = CompressionSpec { to: 0.25, cycles: 1, increments: 10, ..Default::default() };
    let newton = &problem.solver.equilibrium;
    let c = compress(&robot, &spec, newton).expect("the walker to a quarter");
    check_plate_and_ground(&c, &spec.contact);
    let pulled = c.records[0].least_foot_reaction;
    assert!((-7.0..-6.0).contains(&pulled), "the held foot at the start: {pulled} N");
    assert!(c.records.iter().any(|r| r.snapped), "the walker snaps under the plate");
    assert!(
        c.recovery <= 1e-9 && c.loaded_recovery <= 1e-9,
        "{} {}",
        c.recovery,
        c.loaded_recovery
    );
    let schedule: Schedule = "both*4".parse().unwrap();
    let (b, a) = paths_before_after(&robot, &c, &problem.gait, &schedule, newton).expect("paths");
    assert!(b.records[3].x > 1e-3, "the walker walks: {:?}", b.records[3]);
    let d = path_deviation(&b, &a);
    assert!(d.largest <= 1e-9 && d.heading <= 1e-9, "{d:?}");
}

/// The closed cube (m = 1) under the plate: past 21.69 mm (0.39 H) a hinge folds a wing onto
/// its axis, the iterates stop at the collapse bound and the residual runs to 1e7 N; the
/// stop is typed and names the hinge (docs/robustness.md).
#[test]
fn the_cube_under_the_plate_stops_typed_at_a_collapsing_hinge() {
    let problem = Problem::read(std::path::Path::new("problems/woven_cube.toml")).unwrap();
    let robot = problem.assemble_robot().expect("cube");
    let spec = CompressionSpec { to: 0.25, cycles: 1, increments: 10, ..Default::default() };
    let err = compress(&robot, &spec, &problem.solver.equilibrium).unwrap_err();
    let CompressionError::Contact { cycle: 1, stroke: Stroke::Down, from, .. } = &err else {
        panic!("{err}");
    };
    assert!((from - 21.6934e-3).abs() < 1e-6, "{err}");
    let text = err.to_string();
    assert!(text.contains("hinge 473 (nodes [79, 74, 96, 69]) is nearly collapsed"), "{text}");
}

#[test]
fn compression_settings_out_of_range_are_typed_errors() {
    let (problem, robot) = corner();
    let newton = &problem.solver.equilibrium;
    for (spec, key) in [
        (CompressionSpec { to: 1.0, ..Default::default() }, "compress.to"),
        (CompressionSpec { to: 0.0, ..Default::default() }, "compress.to"),
        (CompressionSpec { to: f64::NAN, ..Default::default() }, "compress.to"),
        (CompressionSpec { cycles: 0, ..Default::default() }, "compress.cycles"),
        (CompressionSpec { increments: 0, ..Default::default() }, "compress.increments"),
    ] {
        match compress(&robot, &spec, newton) {
            Err(CompressionError::OutOfRange(m)) => assert!(m.contains(key), "{m}"),
            other => panic!("{key}: {:?}", other.map(|c| c.peak_force)),
        }
    }
}

#[test]
fn cli_compress_writes_the_csv_and_the_plots() {
    let dir = scratch("compress");
    let out = dir.to_str().unwrap();
    let (code, stdout, stderr) =
        activeweave(&["compress", "--to", "0.85", "--increments", "2", "--progress", "--out", out]);
    assert_eq!(code, 0, "{stderr}");
    // --progress: one line per plate step (2 down, 2 up) as it is found
    let steps: Vec<&str> = stderr.lines().filter(|l| l.contains(" s  cycle 1 ")).collect();
    assert_eq!(steps.len(), 4, "{stderr}");
    assert!(
        steps[0].contains("cycle 1 down: plate") && steps[3].contains("cycle 1 up: plate"),
        "{stderr}"
    );
    assert!(stdout.contains("peak plate force") && stdout.contains("step after"), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("compression.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "cycle,direction,plate_height_m,displacement_m,force_n,snapped");
    assert_eq!(lines.len(), 1 + 1 + 2 * 2, "{csv}");
    assert!(lines[3].starts_with("1,up,") || lines[3].starts_with("1,down,"), "{csv}");
    for ext in ["png", "svg"] {
        let len = std::fs::metadata(dir.join(format!("compression.{ext}"))).unwrap().len();
        assert!(len > 1000, "compression.{ext} has {len} bytes");
    }
    // --schedule: the paths before and after, their CSV and plot, and the deviation
    let (code, stdout, stderr) = activeweave(&[
        "compress",
        "--to",
        "0.85",
        "--increments",
        "2",
        "--schedule",
        "both*2,right",
        "--out",
        out,
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("path (both*2,right*1, 3 cycles)"), "{stdout}");
    assert!(stdout.contains("deviation               RMS"), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("paths.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "cycle,which,x_before,y_before,heading_before,x_after,y_after,heading_after"
    );
    assert_eq!(lines.len(), 4, "{csv}");
    assert!(lines[3].starts_with("3,right,"), "{csv}");
    for ext in ["png", "svg"] {
        let len = std::fs::metadata(dir.join(format!("paths.{ext}"))).unwrap().len();
        assert!(len > 1000, "paths.{ext} has {len} bytes");
    }
    let (code, _, stderr) = activeweave(&["compress", "--schedule", "both*2,sideways"]);
    assert_ne!(code, 0);
    assert!(stderr.contains("sideways"), "{stderr}");
    let (code, _, stderr) = activeweave(&["compress", "--to", "1.5"]);
    assert_ne!(code, 0);
    assert!(stderr.contains("compress.to = 1.5 is out of range"), "{stderr}");
}
