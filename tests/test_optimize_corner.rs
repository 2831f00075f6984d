//! Goal (issue 11): the design optimizer on the paper's corner at 70 x self-weight. The
//! SQP's rounded-and-polished hole pair is the optimum of the exhaustive enumeration of the
//! same candidates (step within 1e-6 relative) and honours every constraint; the continuous
//! optimum walks at least as far as the best hole pair; an infeasible start is brought to
//! feasibility with the constraint active; the optimized design written as a problem file
//! reproduces its step; the result is the same on 1 and 2 threads; bad sections are named.

mod common;
use common::optimized;

use activeweave::design::{write_design, RobotDesign};
use activeweave::robot::walk;
use activeweave::scene::optimize::Method;
use activeweave::scene::Problem;

/// The study of `problems/optimize_corner.toml` with the ends within one square of the
/// paper's holes (3 x 3 x 3 x 3 = 81 hole pairs) and `starts` SQP starts.
fn study(starts: usize, holes: bool) -> Problem {
    let mut p = common::optimize_corner();
    let spec = p.optimize.as_mut().unwrap();
    spec.starts = starts;
    spec.holes = holes;
    for (v, [lo, hi]) in
        spec.variables.iter_mut().zip([[0.0, 2.0], [2.0, 4.0], [0.0, 2.0], [1.0, 3.0]])
    {
        v.lower = Some(lo);
        v.upper = Some(hi);
    }
    p
}

#[test]
fn rounded_sqp_optimum_is_the_enumeration_optimum() {
    let (_, enumeration) = optimized(&study(2, false), Method::Enumerate);
    let (_, rounded) = optimized(&study(2, true), Method::Sqp);
    let (_, continuous) = optimized(&study(2, false), Method::Sqp);
    let (e, r) = (&enumeration.best, &rounded.best);
    assert!(e.feasible && r.feasible);
    assert!(
        (r.objective - e.objective).abs() <= 1e-6 * e.objective.abs(),
        "rounded SQP {} at {:?} vs enumeration {} at {:?}",
        r.objective,
        r.variables,
        e.objective,
        e.variables
    );
    assert!(r.variables.iter().all(|(_, v)| v.fract() == 0.0), "holes: {:?}", r.variables);
    assert!(continuous.best.feasible);
    assert!(
        continuous.best.objective >= e.objective,
        "{} < {}",
        continuous.best.objective,
        e.objective
    );
    // every constraint holds at the result and is reported as it is
    for c in &r.constraints {
        assert!(c.value >= -1e-8, "{}: {}", c.name, c.value);
        assert_eq!(c.active, c.value.abs() <= 1e-6);
    }
    assert!(enumeration.evaluations == 81 && enumeration.start.objective < e.objective);
}

#[test]
fn an_infeasible_start_is_brought_to_feasibility() {
    // the paper's pair is 35.5 mm apart: ask for 40 mm
    let mut p = study(1, false);
    p.optimize.as_mut().unwrap().constraints.min_end_distance = 0.04;
    let (_, report) = optimized(&p, Method::Sqp);
    assert!(!report.start.feasible);
    let distance = report.start.constraints.iter().find(|c| c.name == "end distance[0]").unwrap();
    assert!(distance.value < 0.0, "{}", distance.value);
    assert!(report.best.feasible, "{:?}", report.best.constraints);
    let after = report.best.constraints.iter().find(|c| c.name == "end distance[0]").unwrap();
    assert!(after.value >= -1e-8);
}

#[test]
fn the_written_problem_reproduces_the_optimized_step() {
    let (design, report) = optimized(&study(1, false), Method::Sqp);
    let written = write_design(&design, &report).unwrap();
    let text = toml::to_string(&written).unwrap();
    let back = Problem::from_toml(&text, std::path::Path::new("optimized.toml")).unwrap();
    let robot = back.assemble_robot().unwrap();
    let w = walk(&robot, &back.gait, &back.solver.equilibrium).unwrap();
    let step = 1e3 * w.motion().step;
    assert!(
        (step - report.best.objective).abs() <= 1e-9 * step.abs().max(1.0),
        "{step} vs {}",
        report.best.objective
    );
}

#[test]
fn the_same_design_on_one_and_two_threads() {
    let result = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let (_, r) = optimized(&study(2, false), Method::Sqp);
            serde_json::to_string(&(r.best, r.history)).unwrap()
        })
    };
    assert_eq!(result(1), result(2));
}

#[test]
fn bad_sections_are_named() {
    let mut p = study(1, false);
    p.optimize.as_mut().unwrap().variables[0].name = "stiffness".into();
    let e = RobotDesign::new(&p).unwrap_err().to_string();
    assert_eq!(
        e,
        "optimize.variables[0].name: unknown parameter 'stiffness' (parameters: free_length[0], \
         free_length_fixed_coils[0], installed_length[0], wire_diameter[0], coil_diameter[0], \
         from[0].u, from[0].v, to[0].u, to[0].v, load_centre[x], load_centre[y])"
    );
    let mut p = study(1, false);
    p.optimize.as_mut().unwrap().variables[1].lower = Some(3.5);
    let e = RobotDesign::new(&p).unwrap_err().to_string();
    assert_eq!(
        e,
        "optimize.variables[1]: the problem file's value 3 lies outside the bounds [3.5, 4]"
    );
    let mut p = study(1, false);
    p.optimize = None;
    let e = RobotDesign::new(&p).unwrap_err().to_string();
    assert_eq!(e, "the problem file has no [optimize] section (see docs/problem-format.md)");
}

/// The eigenvalue-gap constraint as reported at the result is the gap computed afresh:
/// `(lambda_s - r max lambda_flex) / lambda_s0`, and it is flagged active exactly when it is
/// within the active tolerance; a ratio no design in the bounds reaches is reported
/// infeasible by name.
#[test]
fn the_eigen_gap_constraint_is_reported_as_it_is() {
    use activeweave::sensitivity::eigen_gap;
    let mut p = study(1, false);
    p.optimize.as_mut().unwrap().constraints.eigen_gap = 24000.0;
    let (design, report) = optimized(&p, Method::Sqp);
    assert!(report.best.feasible);
    let name = "eigen gap (stiff >= 24000 x flexible)";
    let reported = report.best.constraints.iter().find(|c| c.name == name).unwrap();
    let x: Vec<f64> = report.best.variables.iter().map(|v| v.1).collect();
    let (reference, scale) = design.stiff_reference.clone().unwrap();
    let gap = eigen_gap(&design.robot_at(&x).unwrap(), &[], Some(&reference)).unwrap();
    let largest = gap.flexible.iter().fold(f64::MIN, |m, v| m.max(*v));
    let margin = (gap.stiff - 24000.0 * largest) / scale;
    assert!((reported.value - margin).abs() <= 1e-9, "{} vs {margin}", reported.value);
    assert!(reported.value >= -1e-8);
    assert_eq!(reported.active, reported.value.abs() <= 1e-6);
    // 1e6 x: the start is infeasible and so is every design the search finds
    let mut p = study(1, false);
    p.optimize.as_mut().unwrap().constraints.eigen_gap = 1e6;
    let (_, report) = optimized(&p, Method::Sqp);
    assert!(!report.best.feasible);
    let violated: Vec<&str> = report
        .best
        .constraints
        .iter()
        .filter(|c| c.value < -1e-8)
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(violated, ["eigen gap (stiff >= 1000000 x flexible)"]);
}

/// The stability constraint at the heaviest payload is the loaded margin of the result over
/// the start's margin without payload, less the fraction asked for.
#[test]
fn the_stability_constraint_is_reported_as_it_is() {
    use activeweave::sensitivity::Functional;
    let mut p = study(1, false);
    p.optimize.as_mut().unwrap().constraints.min_stability = 0.5;
    let (design, report) = optimized(&p, Method::Sqp);
    let reference = design.unloaded_margin.unwrap();
    let x: Vec<f64> = report.best.variables.iter().map(|v| v.1).collect();
    let robot = design.robot_at(&x).unwrap().with_payload(70.0).unwrap();
    let w = walk(&robot, &p.gait, &p.solver.equilibrium).unwrap();
    let margin = Functional::StabilityMargin.of(&robot, &p.gait, &w);
    let reported =
        report.best.constraints.iter().find(|c| c.name == "stability margin at 70 x").unwrap();
    assert!(
        (reported.value - (margin / reference - 0.5)).abs() <= 1e-9,
        "{} vs {margin}",
        reported.value
    );
    assert!(report.best.feasible);
}

/// The CLI writes the report, the plots, the shapes and the optimized problem file, which
/// `run` accepts; it refuses to write over its input.
#[test]
fn the_cli_writes_every_output() {
    use common::cli::{activeweave, scratch};
    let dir = scratch("optimize_cli");
    let (json, problem) = (dir.join("report.json"), dir.join("optimized.toml"));
    let out = dir.join("out");
    let (code, _, err) = activeweave(&[
        "optimize",
        "problems/optimize_corner.toml",
        "--starts",
        "1",
        &format!("--json={}", json.display()),
        "--write-problem",
        problem.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(
        report["best"]["objective"].as_f64().unwrap()
            > report["start"]["objective"].as_f64().unwrap()
    );
    for f in [
        "convergence.png",
        "convergence.svg",
        "violation.svg",
        "start.vtk",
        "best.vtk",
        "design.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let (code, text, err) = activeweave(&["run", problem.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("SMA 0"), "{text}");
    let (code, _, err) = activeweave(&[
        "optimize",
        "problems/optimize_corner.toml",
        "--write-problem",
        "problems/optimize_corner.toml",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("refusing to write"), "{err}");
}

/// The target: on 300 hole pairs, the SQP (one start from the paper's pair, stopped
/// at a hundredth of each range, rounded and polished) finds the enumeration's optimum with
/// 10 x fewer walks (measured: 30 against 300). In equilibrium states the ratio is 7.9
/// (164 against 1289): since a walk runs to its periodic orbit, the designs near the optimum
/// take three cycles where most pairs take two (before, every walk took two: 110 against
/// 1235), so the 10 x target in states is missed, and this test says by how much.
#[test]
fn ten_times_fewer_solves_than_enumeration_for_the_same_hole_pair() {
    let text = std::fs::read_to_string("problems/optimize_corner_holes.toml").unwrap();
    let p = Problem::from_toml(&text, std::path::Path::new("optimize_corner_holes.toml")).unwrap();
    let (_, sqp) = optimized(&p, Method::Sqp);
    let (_, enumeration) = optimized(&p, Method::Enumerate);
    assert_eq!(enumeration.evaluations, 300);
    assert_eq!(sqp.best.variables, enumeration.best.variables);
    assert!(
        (sqp.best.objective - enumeration.best.objective).abs()
            <= 1e-6 * enumeration.best.objective
    );
    assert!(
        10 * sqp.evaluations <= enumeration.evaluations,
        "{} vs {} walks",
        sqp.evaluations,
        enumeration.evaluations
    );
    assert_eq!((sqp.evaluations, sqp.solves, enumeration.solves), (30, 164, 1289));
}
