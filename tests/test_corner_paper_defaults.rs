//! Goal: the paper's woven corner (Tu & Filipov) end to end with the embedded default problem.
//! Model: 15 ribbons 135 x 13 x 0.2159 mm, 5 x 5 faces, two mirror SMAs (K = 146.4 N/m),
//! 10 g, payload 20 x self-weight, stick-slip rule (front sticks while heating, back feet
//! while cooling). Checks: SMA law, rest shape stays a corner, free-free rest shape has exactly
//! six rigid modes, form-finding independent of the ramp, step forward, invariance under
//! rigid motion and mirror, the stick-slip closure, and the step-vs-payload trend; every row
//! of the corner table of docs/validation.md at its printed precision (the shape and the
//! step are regression values of this model: the paper gives no number for them).

mod common;

use activeweave::gait::{actuation_cycle, GaitSettings, StickSlipRule};
use activeweave::model::{ActiveBar, ActuatorState, Assembler, CoilSpring, DofMap};
use activeweave::robot::{walk, Robot};
use activeweave::scene::{Problem, RobotSpec};
use activeweave::solve::NewtonSettings;
use activeweave::weave::{build_corner, CornerSpec, Diagonals, PAPER_CORNER_MASS};
use common::doc;
use nalgebra::{Rotation3, Vector3};

fn default_robot(problem: &Problem) -> Robot {
    let weave = problem.robot.build().unwrap();
    Robot::assemble(weave, &problem.actuators, &problem.load, &problem.solver.form_finding).unwrap()
}

fn step_of(problem: &Problem, robot: &Robot) -> f64 {
    walk(robot, &problem.gait, &problem.solver.equilibrium).unwrap().motion().step
}

const CORNER_TABLE: &str = "| quantity | paper / formula | computed |";

#[test]
fn sma_rate_pull_and_cold_force() {
    let s = CoilSpring::paper();
    // the paper's numbers: 146.4 N/m and 2.43 N at 35.6 mm
    assert!((s.rate() - 146.4).abs() < 0.05);
    assert!((s.pull_at(35.6e-3) - 2.43).abs() < 5e-3);
    let x = [0.0, 0.0, 0.0, 0.0356, 0.0, 0.0];
    let mut a = ActiveBar::new([0, 1], s, 0.0356);
    assert_eq!(a.tension(&x), 0.0);
    a.set_state(ActuatorState::Hot);
    assert!((a.tension(&x) - 2.43).abs() < 5e-3);
    // Wahl factor against its tabulated values (spring index C = 6, 8, 10: 1.2525, 1.1840,
    // 1.1448), and the wire stress against the torsion of a straight wire, 16 T / (pi d^3)
    // with torque T = F D / 2, which the Wahl factor corrects for curvature and direct shear
    for (c, k_w) in [(6.0, 1.2525), (8.0, 1.1840), (10.0, 1.1448)] {
        let spring = CoilSpring { coil_diameter: c * s.wire_diameter, ..s };
        assert!((spring.wahl_factor() - k_w).abs() < 5e-5, "C = {c}: {}", spring.wahl_factor());
    }
    let torque = 2.43 * s.coil_diameter / 2.0;
    let straight = 16.0 * torque / (std::f64::consts::PI * s.wire_diameter.powi(3));
    let tau = s.shear_stress(2.43);
    assert!((tau / s.wahl_factor() - straight).abs() < 1e-9 * straight, "{tau} vs {straight}");
    // the table's rows
    let row = doc::row_starting(CORNER_TABLE, "SMA rate");
    doc::assert_cell_has(&row[2], &format!("{:.2} N/m", s.rate()), "SMA rate");
    let row = doc::row_starting(CORNER_TABLE, "hot pull at 35.6 mm");
    doc::assert_cell_has(&row[2], &format!("{:.2} N (", s.pull_at(35.6e-3)), "hot pull");
}

#[test]
fn corner_table_of_the_docs() {
    let problem = Problem::default_corner();
    let robot = default_robot(&problem);
    let r = &robot.rest;
    // ribbon mass: 15 ribbons by hand, to 1e-12
    let by_hand = 15.0 * 135e-3 * 13e-3 * 0.2159e-3 * 1390.0;
    let bare = build_corner(&CornerSpec { extra_mass: 0.0, ..Default::default() }).unwrap();
    let ribbons = bare.model.total_mass();
    assert!((ribbons - by_hand).abs() <= 1e-12 * by_hand, "{ribbons} vs {by_hand}");
    let row = doc::row_starting(CORNER_TABLE, "ribbon mass");
    doc::assert_cell_has(&row[2], &format!("{:.3} g (1e-12)", ribbons * 1e3), "ribbon mass");
    // robot mass: an input (the paper's 10 g); the test is where the 2.10 g that is not
    // ribbon goes: only onto the tray nodes, equally
    assert_eq!(robot.loads.mass, robot.model.total_mass());
    assert!((robot.loads.mass - PAPER_CORNER_MASS).abs() <= 1e-15);
    let tray = robot.weave.set("tray").unwrap();
    let extra = PAPER_CORNER_MASS - ribbons;
    for (n, (m, m0)) in robot.model.masses.iter().zip(&bare.model.masses).enumerate() {
        let expected = if tray.contains(&n) { extra / tray.len() as f64 } else { 0.0 };
        assert!((m - m0 - expected).abs() <= 1e-15, "node {n}: {m} vs {m0} + {expected}");
    }
    let row = doc::row(CORNER_TABLE, "robot mass");
    doc::assert_cell_has(&row[2], &format!("{:.2} g (input", robot.loads.mass * 1e3), "mass");
    doc::assert_cell_has(&row[2], &format!("{:.2} g of ribbon", ribbons * 1e3), "mass");
    doc::assert_cell_has(&row[2], &format!("{:.2} g of SMAs", extra * 1e3), "mass");
    // the installed SMAs at the default holes
    assert_eq!(robot.actuators.len(), 2);
    let a = &robot.actuators[0];
    let mirror = &robot.actuators[1];
    assert!((a.installed_length - mirror.installed_length).abs() < 1e-12 * a.installed_length);
    let row = doc::row_starting(CORNER_TABLE, "hot pull at 35.6 mm");
    doc::assert_cell_has(
        &row[2],
        &format!("{:.2} N at the default holes' {:.2} mm", a.hot_pull, a.installed_length * 1e3),
        "hot pull at the holes",
    );
    let row = doc::row_starting(CORNER_TABLE, "wire shear stress");
    let (paper, pull) = (CoilSpring::paper(), CoilSpring::paper().pull_at(35.6e-3));
    let at_paper = format!("{:.0} MPa at {pull:.2} N", paper.shear_stress(pull) * 1e-6);
    doc::assert_cell_has(&row[2], &at_paper, "stress at the paper's pull");
    let at_holes =
        format!("{:.0} MPa at the default holes' {:.2} N", a.hot_stress * 1e-6, a.hot_pull);
    doc::assert_cell_has(&row[2], &at_holes, "stress at the default holes");
    // the bar/hinge stiffness ratio that sets the conditioning (docs/validation.md, "Extreme
    // stiffness ratios": "1.1e4 for the corner")
    let ratio = format!("({:.1e} for the corner", robot.weave.calibration.bar_hinge_ratio);
    assert!(doc::validation_doc().replace('\n', " ").contains(&ratio), "{ratio}");
    // the rest shape (regression values)
    let row = doc::row_starting(CORNER_TABLE, "rest apex height");
    doc::assert_cell_has(&row[0], &format!("{:.2} mm", r.trivial_height * 1e3), "trivial height");
    let big_l = 5.0 * 13e-3;
    assert!((r.trivial_height - 2.0 * big_l / 3f64.sqrt()).abs() < 1e-12, "trivial height by hand");
    doc::assert_cell_has(&row[2], &format!("{:.2} mm", r.height * 1e3), "rest apex height");
    let row = doc::row_starting(CORNER_TABLE, "foot triangle side");
    doc::assert_cell_has(
        &row[0],
        &format!("trivial {:.1} mm", r.trivial_foot_triangle[0] * 1e3),
        "trivial feet",
    );
    assert!(
        (r.trivial_foot_triangle[0] - big_l * 2f64.sqrt()).abs() < 1e-12,
        "trivial feet by hand"
    );
    doc::assert_cell_has(&row[2], &format!("{:.1} mm", r.foot_triangle[0] * 1e3), "foot triangle");
    let [fa, fb, fc] = r.foot_triangle;
    assert!((fa - fb).abs() < 1e-9 * fa && (fb - fc).abs() < 1e-9 * fa, "{:?}", r.foot_triangle);
    doc::assert_cell_has(&row[2], "three-fold symmetric to 1e-9", "foot triangle");
    // the step at 20 x self-weight (regression values) and the straight gait
    let w = walk(&robot, &problem.gait, &problem.solver.equilibrium).unwrap();
    assert_eq!(problem.load.payload, 20.0);
    let row = doc::row_starting(CORNER_TABLE, "step at 20 x self-weight");
    let (periodic, first) = (w.motion().step, w.cycles[0].motion.step);
    assert!(periodic > 0.0, "forward");
    doc::assert_cell_has(&row[2], &format!("{:+.4} mm per cycle", periodic * 1e3), "step");
    doc::assert_cell_has(&row[2], &format!("first cycle {:.3} mm", first * 1e3), "first step");
    let row = doc::row_starting(CORNER_TABLE, "theta2 of the symmetric gait");
    doc::assert_cell_has(&row[2], "below 1e-13 rad", "theta2");
    for c in &w.cycles {
        assert!(c.motion.theta2.abs() < 1e-13, "theta2 {:e}", c.motion.theta2);
    }
}

#[test]
fn rest_shape_is_a_prestressed_corner_with_six_rigid_modes() {
    let problem = Problem::default_corner();
    let robot = default_robot(&problem);
    let r = &robot.rest;
    // pre-stressed (the values of the shape: `corner_table_of_the_docs`)
    assert!(r.energy.strain() > 0.0);
    // free-free Hessian at the rest shape (no SMAs, no load)
    let model = &robot.weave.model;
    let asm = Assembler::new(model, DofMap::all_free(model.dof_count()));
    let mut v = asm.new_values();
    asm.hessian(model, &r.positions, &mut v).unwrap();
    let ev = asm.dense(&v).self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    let mut ev: Vec<f64> = ev.to_vec();
    ev.sort_by(f64::total_cmp);
    let top = *ev.last().unwrap();
    let zeros = ev.iter().filter(|e| e.abs() < 1e-9 * top).count();
    assert_eq!(zeros, 6, "lowest eigenvalues {:?}", &ev[..9]);
    assert!(ev[6] > 1e-7 * top, "first elastic eigenvalue {} vs top {top}", ev[6]);
    let row = doc::row(CORNER_TABLE, "free-free rest shape");
    doc::assert_cell_has(&row[2], &format!("exactly {zeros}"), "rigid modes");
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max)
}

#[test]
fn form_finding_is_independent_of_the_ramp() {
    // the problem file form-finds by bar-stiffness continuation (bar_softening = 0.01)
    let mut problem = Problem::default_corner();
    assert_eq!(problem.solver.form_finding.bar_softening, 0.01);
    let softened = default_robot(&problem);
    assert_eq!(softened.rest.stats.bar_softening, 0.01, "the continuation fell back");
    problem.solver.form_finding.increments = 9;
    let finer = default_robot(&problem);
    // the plain rest-angle ramp of the true model, in 4 and 9 increments
    problem.solver.form_finding.bar_softening = 1.0;
    let plain9 = default_robot(&problem);
    problem.solver.form_finding.increments = 4;
    let plain4 = default_robot(&problem);
    assert_eq!(plain4.rest.stats.bar_softening, 1.0);
    let x = &softened.rest.positions;
    for (name, other) in [("softened, 9", &finer), ("plain, 9", &plain9), ("plain, 4", &plain4)] {
        let d = max_difference(x, &other.rest.positions);
        assert!(d < 1e-9, "{name} increments: rest shapes differ by {d} m");
    }
    // the continuation's point: fewer Newton iterations for the same shape
    // (measured: 16 against 32)
    let (fast, slow) = (softened.rest.stats.iterations, plain4.rest.stats.iterations);
    assert!(fast < slow, "softened {fast} vs plain {slow} iterations");
    // and the same at m = 2 (the refined bench case)
    let mut problem = Problem::default_corner();
    if let RobotSpec::Corner(spec) = &mut problem.robot {
        spec.refinement = 2;
    }
    let softened = default_robot(&problem);
    problem.solver.form_finding.bar_softening = 1.0;
    problem.solver.form_finding.increments = 4;
    let plain = default_robot(&problem);
    let d = max_difference(&softened.rest.positions, &plain.rest.positions);
    assert!(d < 1e-9, "m = 2: rest shapes differ by {d} m");
}

#[test]
fn default_corner_steps_forward_and_is_invariant() {
    let problem = Problem::default_corner();
    let robot = default_robot(&problem);
    let step = step_of(&problem, &robot);
    assert!(step > 0.0, "step {step}");
    let row = doc::row_starting(CORNER_TABLE, "step invariant under rigid motion");
    doc::assert_cell_has(&row[2], "to 1e-8 relative", "invariance");
    // rigid motion and mirror image of the generated geometry
    let rot = Rotation3::from_euler_angles(0.4, -0.9, 2.2);
    for transform in [0, 1] {
        let mut weave = problem.robot.build().unwrap();
        for p in &mut weave.model.nodes {
            *p = if transform == 0 {
                rot * *p + Vector3::new(0.3, -0.1, 0.2)
            } else {
                Vector3::new(-p.x, p.y, p.z)
            };
        }
        let moved =
            Robot::assemble(weave, &problem.actuators, &problem.load, &problem.solver.form_finding)
                .unwrap();
        let s = step_of(&problem, &moved);
        assert!((s - step).abs() < 1e-8 * step.abs(), "transform {transform}: step {s} vs {step}");
    }
}

#[test]
fn stick_slip_closure_exerts_no_force_and_is_gauge_independent() {
    let problem = Problem::default_corner();
    let robot = default_robot(&problem);
    let w = walk(&robot, &problem.gait, &problem.solver.equilibrium).unwrap();
    assert!(
        w.cycles.iter().all(|c| c.gauge_reaction < 1e-9),
        "gauge reactions {:?}",
        w.cycles.iter().map(|c| c.gauge_reaction).collect::<Vec<_>>()
    );
    let row = doc::row_starting(CORNER_TABLE, "gauge reaction of the stick-slip closure");
    doc::assert_cell_has(&row[2], "below 1e-9 N", "gauge reaction");
    // the same cycle with the robot turned by 70 degrees: the solver's gauge lands on another
    // foot component, the minimum-slip closure gives the same motion
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 70f64.to_radians());
    let turn = |x: &[f64]| -> Vec<f64> {
        x.chunks(3)
            .flat_map(|p| {
                let q = rot * Vector3::new(p[0], p[1], p[2]);
                [q.x, q.y, q.z]
            })
            .collect()
    };
    let mut model = robot.model.clone();
    model.nodes = model.nodes.iter().map(|p| rot * p).collect();
    let settings = GaitSettings {
        newton: problem.solver.equilibrium.clone(),
        actuation_increments: problem.gait.actuation_increments,
    };
    let heated: Vec<usize> = (0..model.actuators.len()).collect();
    let a = actuation_cycle(
        &robot.model,
        &w.loaded.positions,
        &robot.feet,
        &robot.frame,
        &StickSlipRule::corner(),
        &heated,
        &settings,
    )
    .unwrap();
    let b = actuation_cycle(
        &model,
        &turn(&w.loaded.positions),
        &robot.feet,
        &robot.frame,
        &StickSlipRule::corner(),
        &heated,
        &settings,
    )
    .unwrap();
    assert!((a.motion.step - b.motion.step).abs() < 1e-9, "{:?} vs {:?}", a.motion, b.motion);
    // the default orientation to 1e-13 rad (`corner_table_of_the_docs`), turned to 1e-12
    assert!(
        a.motion.theta2.abs() < 1e-13 && b.motion.theta2.abs() < 1e-12,
        "a symmetric gait goes straight: {:?} vs {:?}",
        a.motion,
        b.motion
    );
}

#[test]
fn step_falls_with_payload() {
    let problem = Problem::default_corner();
    let robot = default_robot(&problem);
    let mut steps = Vec::new();
    for p in [0.0, 35.0, 70.0] {
        let r = robot.with_payload(p).unwrap();
        steps.push(step_of(&problem, &r));
    }
    assert!(steps[0] > steps[1] && steps[1] > steps[2] && steps[2] > 0.0, "{steps:?}");
    // The paper sees the step fall by about 2/3 from 0 to 70 x self-weight; this model falls
    // further (docs/validation.md explains why). Guard the model's own trend: it still walks
    // forward at 70 x, and most of the drop happens by 35 x.
    assert!(steps[0] - steps[1] > steps[1] - steps[2], "{steps:?}");
}

#[test]
fn newton_settings_reach_the_solver() {
    // a budget of one iteration per increment cannot find the rest shape
    let mut problem = Problem::default_corner();
    problem.solver.form_finding =
        NewtonSettings { max_iterations: 1, min_step: 0.1, ..Default::default() };
    let weave = problem.robot.build().unwrap();
    let err =
        Robot::assemble(weave, &problem.actuators, &problem.load, &problem.solver.form_finding)
            .unwrap_err();
    assert_eq!(
        err.to_string(),
        "form-finding: Newton did not converge: reached lambda = 0.000000 of the load path, step \
         6.25e-2; no convergence after 1 iterations, last residual 1.613e0 N at \
         node 34, last increment 5.563e-2 m"
    );
}

#[test]
fn an_asymmetric_rest_shape_is_named_when_mirroring_the_smas() {
    // the two-diagonal corner is multistable: the plain ramp in too few increments can reach
    // an asymmetric rest shape (measured: 2 and 3 increments), and the mirrored SMA then has
    // no hole to go to
    let mut problem = Problem::default_corner();
    if let RobotSpec::Corner(spec) = &mut problem.robot {
        spec.diagonals = Diagonals::Two;
    }
    problem.solver.form_finding.bar_softening = 1.0;
    let mut errors = Vec::new();
    for increments in 1..=3 {
        problem.solver.form_finding.increments = increments;
        problem.solver.form_finding.max_step = 1.0 / increments as f64;
        if let Err(e) = problem.assemble_robot() {
            errors.push((increments, e.to_string()));
        }
    }
    // docs/validation.md: "its plain ramp in two or three increments even reaches an
    // asymmetric shape, which the mirrored SMAs report as an error naming the hole"
    let message = "actuators[0].mirror: the rest shape is not mirror-symmetric (about the x-z \
                   plane) at xy [0, 3] (node 18): the mirror-image SMA would not be its mirror \
                   image (a multistable weave can form-find to an asymmetric equilibrium; see \
                   docs/validation.md, \"Solver knobs\")";
    assert_eq!(errors, [(2, message.to_string()), (3, message.to_string())]);
    problem.solver.form_finding.max_step = 1.0;
    // four increments follow a symmetric branch; the bar-stiffness continuation reaches
    // another symmetric rest shape of lower pre-stress energy (docs/validation.md)
    problem.solver.form_finding.increments = 4;
    let plain = problem.assemble_robot().unwrap().rest;
    problem.solver.form_finding.bar_softening = 0.01;
    problem.solver.form_finding.increments = 1;
    let softened = problem.assemble_robot().unwrap().rest;
    assert!((plain.height - softened.height).abs() > 1e-3, "the same rest shape");
    let (e_plain, e_soft) = (plain.energy.total(), softened.energy.total());
    assert!(e_soft < e_plain, "pre-stress energy {e_soft} (softened) vs {e_plain} (plain)");
}

/// `assert_cell_has` reads whole tokens (issue 32): the mode count "6" is not found in "16".
#[test]
fn the_doc_helper_matches_whole_tokens() {
    use common::doc::has_token;
    assert!(has_token("6 rigid modes", "6"));
    assert!(!has_token("16 rigid modes", "6"));
    assert!(!has_token("0.325 mm", "0.32"));
    assert!(!has_token("1.6", "6"));
    assert!(has_token("step 0.3225 mm.", "0.3225 mm"));
    assert!(has_token("(0.3225)", "0.3225"));
    assert!(!has_token("60.75", "0.75"));
    assert!(has_token("2.43 N (2.42 N)", "2.43 N ("));
}
