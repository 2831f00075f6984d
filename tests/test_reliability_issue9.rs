//! Goal (issue 9): each defect class found by trying activeweave as a new user and by a
//! mutation fuzz, reproduced with its original input and held to the exact new behaviour:
//! 1. `--json` never swallows the next word nor writes over an input;
//! 2. no wrong equilibrium reported as converged (stiff bars, absurd tolerances);
//! 3. no panic or huge allocation from a count;
//! 4. no NaN/inf/nonsense printed as a result (springs, the modes table);
//! 5. no invalid input accepted in silence;
//! 6. messages: no `X: X`, the file named, short numbers.
//!
//! Plus determinism: byte-identical JSON across runs and thread counts.

mod common;

use activeweave::robot::walk;
use activeweave::scene::{Problem, RawModel};
use activeweave::solve::{solve_static, SolveError, StaticProblem};
use common::cli::{activeweave, scratch};
use std::path::Path;

const CORNER: &str = include_str!("../problems/woven_corner.toml");
const TRUSS: &str = include_str!("../problems/von_mises_truss.json");

/// The corner problem with `from` replaced by `to` (which must occur).
fn corner_with(from: &str, to: &str) -> String {
    assert!(CORNER.contains(from), "{from}");
    CORNER.replacen(from, to, 1)
}

/// The error of running a problem text as `activeweave run` does (parse, assemble, walk).
fn run_error(text: &str) -> String {
    let p = match Problem::from_toml(text, Path::new("p.toml")) {
        Ok(p) => p,
        Err(e) => return e.to_string(),
    };
    let robot = match p.assemble_robot() {
        Ok(r) => r,
        Err(e) => return e.to_string(),
    };
    match walk(&robot, &p.gait, &p.solver.equilibrium) {
        Ok(w) => panic!("expected an error, got a step of {} m", w.motion().step),
        Err(e) => e.to_string(),
    }
}

fn solve_raw(text: &str) -> Result<activeweave::solve::Equilibrium, String> {
    let scene = RawModel::from_json(text, Path::new("m.json"))
        .and_then(|m| m.build())
        .map_err(|e| e.to_string())?;
    let problem = StaticProblem::loads_from_zero(&scene.model, &scene.supports);
    solve_static(&problem, &scene.settings).map_err(|e| e.to_string())
}

fn truss_with_k(k: &str) -> String {
    TRUSS.replace("\"k\": 1000.0", &format!("\"k\": {k}"))
}

// ---- 1. --json ----------------------------------------------------------------------

#[test]
fn json_flag_never_takes_the_problem_file_nor_writes_over_an_input() {
    let dir = scratch("json");
    let problem = dir.join("my_corner.toml");
    std::fs::write(&problem, CORNER).unwrap();
    // `--json my_corner.toml`: the report goes to standard output, the file is the input
    let (code, out, err) = activeweave(&["run", "--json", problem.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(serde_json::from_str::<serde_json::Value>(&out).is_ok(), "{out}");
    assert_eq!(std::fs::read_to_string(&problem).unwrap(), CORNER, "the input was changed");
    // `--json=FILE` over the input is refused before any work, for every command
    let model = dir.join("m.json");
    std::fs::write(&model, TRUSS).unwrap();
    for (cmd, input) in [("run", &problem), ("modes", &problem), ("solve", &model)] {
        let i = input.to_str().unwrap();
        let (code, _, err) = activeweave(&[cmd, &format!("--json={i}"), i]);
        assert_eq!(code, 2, "{cmd}");
        assert_eq!(
            err.trim(),
            format!(
                "error: refusing to write {i} over the input file {i}: choose another output path"
            )
        );
    }
    assert_eq!(std::fs::read_to_string(&model).unwrap(), TRUSS);
    assert_eq!(std::fs::read_to_string(&problem).unwrap(), CORNER);
    // `solve --json m.json m.json`: two files for one argument is a usage error
    let (code, _, err) = activeweave(&["solve", "--json", "m.json", "m.json"]);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: unexpected argument 'm.json' found"), "{err}");
    // a sweep's outputs are checked against its inputs too
    let csv = dir.join("step_vs_payload.csv");
    std::fs::write(&csv, "keep").unwrap();
    let (code, _, err) =
        activeweave(&["sweep", csv.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: refusing to write"), "{err}");
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "keep");
}

// ---- 2. wrong equilibria --------------------------------------------------------------

#[test]
fn stiff_bars_that_cannot_resolve_the_load_are_a_typed_error() {
    for k in ["1e16", "1e17"] {
        let scene =
            RawModel::from_json(&truss_with_k(k), Path::new("m.json")).unwrap().build().unwrap();
        let problem = StaticProblem::loads_from_zero(&scene.model, &scene.supports);
        match solve_static(&problem, &scene.settings) {
            Err(SolveError::IllConditioned { residual, load, floor, accuracy }) => {
                // the end of the load path: the whole 40 N (intermediate increments only
                // follow the path)
                assert_eq!(load, 40.0, "k = {k}");
                assert_eq!(accuracy, 1e-3);
                assert!(residual > accuracy * load, "k = {k}: residual {residual}");
                let kmax: f64 = k.parse().unwrap();
                assert!((floor / (8.0 * f64::EPSILON * kmax) - 1.0).abs() < 1e-12);
            }
            other => panic!("k = {k}: expected IllConditioned, got {other:?}"),
        }
    }
}

#[test]
fn stiff_bars_that_can_resolve_the_load_give_the_statics_reactions() {
    // k = 1e13: round-off of 1.8e-2 N, within 1e-3 of the 40 N load; statics: each
    // support carries 20 N vertically, and the reactions balance the load
    let eq = solve_raw(&truss_with_k("1e13")).unwrap();
    let (z0, z1) = (eq.reactions[2], eq.reactions[5]);
    assert!((z0 + z1 - 40.0).abs() < 40.0 * 1e-3, "{z0} + {z1}");
    assert!((z0 - 20.0).abs() < 20.0 * 1e-3 && (z1 - 20.0).abs() < 20.0 * 1e-3);
    assert_eq!(eq.reactions[8], 0.0);
}

#[test]
fn tolerances_out_of_range_are_errors() {
    let raw =
        TRUSS.replace("\"increments\": 4", "\"increments\": 4, \"relative_tolerance\": 1e300");
    assert_eq!(
        solve_raw(&raw).unwrap_err(),
        "solver.relative_tolerance = 1e300 is out of range: 0 < relative_tolerance <= 0.001"
    );
    let raw = TRUSS.replace("\"increments\": 4", "\"increments\": 4, \"absolute_tolerance\": 1");
    assert_eq!(
        solve_raw(&raw).unwrap_err(),
        "solver.absolute_tolerance = 1 is out of range: 0 <= absolute_tolerance <= 0.001"
    );
    let toml = corner_with("increments = 1\n", "increments = 1\nrelative_tolerance = 1e300\n");
    assert_eq!(
        run_error(&toml),
        "solver.form_finding.relative_tolerance = 1e300 is out of range: 0 < relative_tolerance \
         <= 0.001"
    );
    let toml = format!("{CORNER}\n[solver.equilibrium]\npath_tolerance = 0.5\n");
    assert_eq!(
        run_error(&toml),
        "solver.equilibrium.path_tolerance = 0.5 is out of range: 0 < path_tolerance <= 0.01"
    );
}

// ---- 3. counts ---------------------------------------------------------------------------

#[test]
fn huge_counts_are_refused_before_any_allocation() {
    assert_eq!(
        run_error(&corner_with("cycles = 2", "cycles = 9223372036854775807")),
        "gait.cycles = 9223372036854775807 is out of range: 1 <= cycles <= 10000"
    );
    assert_eq!(
        run_error(&corner_with("cycles = 2", "cycles = 1000000000")),
        "gait.cycles = 1000000000 is out of range: 1 <= cycles <= 10000"
    );
    assert_eq!(
        run_error(&corner_with("refinement = 1 ", "refinement = 25 ")),
        "refinement 25 of 75 grid squares gives about 4.69e4 nodes (1.41e5 DOF, about 789 MB of \
         memory and 78 s per run): above the limit of 20000 nodes; lower the refinement or the \
         dimensions"
    );
    for robot in ["cube", "walker", "crawler"] {
        let text = std::fs::read_to_string(format!("problems/woven_{robot}.toml")).unwrap();
        let text = text.replacen("refinement = 1", "refinement = 50", 1);
        let e = run_error(&text);
        assert!(
            e.starts_with("refinement 50 of ") && e.contains("above the limit of 20000 nodes"),
            "{robot}: {e}"
        );
    }
    let dog = std::fs::read_to_string("problems/woven_dog.toml").unwrap();
    assert_eq!(
        run_error(&dog.replacen("body = [6, 6]", "body = [1000, 6]", 1)),
        "body[0] = 1000 is invalid: must be between 1 and 40 grid squares (size limits: \
         docs/problem-format.md)"
    );
}

// ---- 4. nonsense results ----------------------------------------------------------------

fn with_spring(spring: &str) -> String {
    corner_with("mirror = true\n", &format!("mirror = true\nspring = {{ {spring} }}\n"))
}

const PAPER: &str = "shear_modulus = 26.3e9, active_coils = 37, free_length = 0.019";

#[test]
fn unphysical_springs_are_refused() {
    assert_eq!(
        run_error(&with_spring(&format!(
            "{PAPER}, wire_diameter = 3.45e-3, coil_diameter = 3.45e-3"
        ))),
        "actuators[0].spring.coil_diameter: 0.00345 gives a spring index D/d = 1 with \
         wire_diameter = 0.00345 m; it must be at least 3 (the Wahl factor's range; Shigley \
         recommends 4 to 12)"
    );
    assert!(run_error(&with_spring(&format!(
        "{PAPER}, wire_diameter = 5e-3, coil_diameter = 3.45e-3"
    )))
    .starts_with("actuators[0].spring.coil_diameter: 0.00345 gives a spring index D/d = 0.69 "));
    assert_eq!(
        run_error(&with_spring(&format!(
            "{PAPER}, wire_diameter = 1e-120, coil_diameter = 3.45e-3"
        ))),
        "actuators[0].spring.wire_diameter: 1e-120 gives a spring rate or wire stress outside \
         the range of double precision"
    );
    assert_eq!(
        run_error(&corner_with("mirror = true\n", "mirror = true\ninstalled_length = 1e-300\n")),
        "actuators[0].installed_length: 1e-300 must be at least the free length 0.019 m (an \
         extension spring cannot be compressed below its free length)"
    );
}

#[test]
fn the_modes_table_shows_a_dash_for_the_energy_split_of_rigid_modes() {
    let (code, out, err) = activeweave(&["modes", "--count", "30"]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("NaN"), "{out}");
    let rigid: Vec<&str> = out.lines().filter(|l| l.ends_with("rigid")).collect();
    assert_eq!(rigid.len(), 6, "{out}");
    for l in rigid {
        let cols: Vec<&str> = l.split_whitespace().collect();
        assert_eq!((cols[3], cols[4]), ("-", "-"), "{l}");
    }
}

// ---- 5. silent acceptance -----------------------------------------------------------------

#[test]
fn an_empty_model_and_a_model_without_supports_are_named() {
    assert_eq!(
        solve_raw(r#"{"nodes": []}"#).unwrap_err(),
        "invalid model: the model is empty: it has no nodes"
    );
    let free = TRUSS.replace("\"supports\": [", "\"masses\": [], \"_x\": [");
    let free = free.replace("\"_x\"", "\"supports\"").replace(
        "\"supports\": [\n    {\"node\": 0, \"dofs\": \"xyz\"},\n    {\"node\": 1, \"dofs\": \"xyz\"},\n    {\"node\": 2, \"dofs\": \"xy\"}\n  ]",
        "\"supports\": []",
    );
    assert_eq!(
        solve_raw(&free).unwrap_err(),
        "the model has no supports: a static solve needs supports that remove the six \
         rigid-body motions (e.g. a 3-2-1 support: one node xyz, a second two components, a \
         third one)"
    );
    assert_eq!(
        solve_raw(&TRUSS.replace("\"dofs\": \"xy\"", "\"dofs\": \"xx\"")).unwrap_err(),
        "supports[2].dofs: support dofs 'xx' is invalid: use each of the letters x, y, z at most \
         once, e.g. \"xz\""
    );
    let hinge = r#"{"nodes": [[0,0,0],[1,0,0],[0,1,0],[1,1,0.1]],
        "hinges": [{"nodes": [2, 0, 1, 3], "k": 1, "rest_angle": 7.0}],
        "supports": [{"node": 0, "dofs": "xyz"}]}"#;
    assert_eq!(
        solve_raw(hinge).unwrap_err(),
        "invalid model: hinge 0: rest_angle = 7 is invalid (must be in [0, 2 pi) rad; flat is pi)"
    );
}

#[test]
fn a_corner_without_actuators_gets_the_papers_and_other_robots_say_they_have_none() {
    let bare = Problem::from_toml("[robot.corner]\n", Path::new("p.toml")).unwrap();
    let paper = Problem::default_corner();
    assert_eq!(bare.actuators, paper.actuators);
    let step = |p: &Problem| {
        let r = p.assemble_robot().unwrap();
        walk(&r, &p.gait, &p.solver.equilibrium).unwrap().motion().step
    };
    let (a, b) = (step(&bare), step(&paper));
    assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    assert!(b > 3e-4, "{b}");
    // an explicit empty list is no SMA at all
    let none = Problem::from_toml("actuators = []\n[robot.corner]\n", Path::new("p.toml")).unwrap();
    assert!(none.actuators.is_empty());
    assert_eq!(
        run_error("actuators = []\n[robot.corner]\n"),
        "the robot has no SMA actuators, so it cannot step: add an [[actuators]] section (see \
         problems/)"
    );
    assert_eq!(
        run_error("[robot.cube]\n"),
        "the robot has no SMA actuators, so it cannot step: add an [[actuators]] section (see \
         problems/)"
    );
}

#[test]
fn gait_settings_out_of_range_are_errors() {
    let gait = |line: &str| corner_with("[gait]", &format!("[gait]\n{line}"));
    assert_eq!(
        run_error(&gait("actuation_increments = 0")),
        "gait.actuation_increments = 0 is out of range: 1 <= actuation_increments <= 1000"
    );
    assert_eq!(
        run_error(&gait("heated = []")),
        "gait.heated = [] heats no actuator: list at least one actuator index, or omit the key \
         to heat them all"
    );
    assert_eq!(run_error(&gait("heated = [0, 0]")), "gait.heated[1] = 0 repeats an actuator index");
    assert_eq!(
        run_error(&gait("heated = [5]")),
        "gait.heated[0] = 5 is out of range: the robot has 2 actuators (0 to 1)"
    );
    assert_eq!(
        run_error(&corner_with("payload = 20.0", "payload = 1e300")),
        "load.payload = 1e300 is out of range: 0 <= payload <= 1000000"
    );
}

// ---- 6. messages ---------------------------------------------------------------------------

#[test]
fn cli_messages_name_the_file_once() {
    let dir = scratch("messages");
    let empty = dir.join("empty.json");
    std::fs::write(&empty, r#"{"nodes": []}"#).unwrap();
    let (code, _, err) = activeweave(&["solve", empty.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        format!("error: {}: invalid model: the model is empty: it has no nodes", empty.display())
    );
    // a bad value in the second file of a sweep names that file
    let good = dir.join("good.toml");
    let bad = dir.join("bad.toml");
    std::fs::write(&good, CORNER).unwrap();
    std::fs::write(&bad, corner_with("payload = 20.0", "payload = -1")).unwrap();
    let out = dir.join("out");
    let (code, _, err) = activeweave(&[
        "sweep",
        good.to_str().unwrap(),
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        format!(
            "error: {}: load.payload = -1 is out of range: 0 <= payload <= 1000000",
            bad.display()
        )
    );
}

// ---- determinism ---------------------------------------------------------------------------

#[test]
fn results_are_byte_identical_across_runs_and_thread_counts() {
    let p = Problem::default_corner();
    let json = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let r = p.assemble_robot().unwrap();
            let w = walk(&r, &p.gait, &p.solver.equilibrium).unwrap();
            serde_json::to_string(&(&r.rest.positions, &w)).unwrap()
        })
    };
    let one = json(1);
    assert_eq!(one, json(1), "two runs differ");
    for threads in [2, 8] {
        assert!(one == json(threads), "{threads} threads differ from 1");
    }
}
