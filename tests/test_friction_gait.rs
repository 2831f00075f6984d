//! Goal: the gait model `friction` (`[gait] model = "friction"`) on the paper's corner (m = 1,
//! unloaded, the problem file `problems/woven_corner.toml` at payload 0), beside the stick-slip
//! rule. Checks: with ratchet-like feet (mu_f = 0.2, mu_b = 0.8, mu_l = 8) the feet stick
//! exactly as the paper's rule says (front while heating, back feet while cooling) and the
//! step agrees with the rule's up to the friction work (bounded below); with equal
//! coefficients the rule is reported broken; one SMA steers and the mirror SMA gives the
//! mirror motion; a path's cycles are a walk's; bad friction input gives the exact error.
//! Measured numbers: docs/friction.md.

use activeweave::contact::ContactStatus;
use activeweave::gait::{minimum_slip, PlanarMotion, StickSlipRule};
use activeweave::model::ActuatorState;
use activeweave::robot::{
    integrate, walk, walk_cycles, FrictionSpec, FrictionSpecError, GaitModel, GaitSpec, Robot,
    RobotError, Schedule, Stepper,
};
use activeweave::scene::{Problem, SceneError};
use activeweave::solve::{solve_static, NewtonSettings, StaticProblem, Supports};
use nalgebra::Vector3;
use std::path::Path;

/// The paper's corner (m = 1) of the problem file, unloaded (payload 0, self-weight only):
/// the regime of the ratchet feet where the paper's rule holds.
fn corner() -> (Problem, Robot) {
    let p = Problem::read(Path::new("problems/woven_corner.toml")).unwrap();
    let r = p.assemble_robot().unwrap().with_payload(0.0).unwrap();
    (p, r)
}

/// The node on the mirror plane `y = 0` of `x` farthest from the front foot (not a foot).
fn mirror_node(robot: &Robot, x: &[f64]) -> usize {
    let front = robot.feet.iter().find(|f| f.name == "front").unwrap().node;
    let feet: Vec<usize> = robot.feet.iter().map(|f| f.node).collect();
    let d = |n: usize| (x[3 * n] - x[3 * front]).hypot(x[3 * n + 1] - x[3 * front + 1]);
    (0..x.len() / 3)
        .filter(|&n| !feet.contains(&n) && x[3 * n + 1].abs() < 1e-12)
        .max_by(|&a, &b| d(a).total_cmp(&d(b)))
        .unwrap()
}

/// The rule's supports (sticking feet fixed, sliding feet held on the ground) with the spin
/// about the single sticking foot removed by fixing `y` of a node on the mirror plane, which
/// a mirror-symmetric cycle does not move: its reaction vanishes by symmetry even under the
/// sliding feet's in-plane friction loads (the rule's own gauge on a sliding foot's tangent
/// would carry part of them).
fn mirror_gauged_supports(robot: &Robot, x: &[f64], stick: &[usize]) -> Supports {
    let mut s = Supports::none();
    for (i, f) in robot.feet.iter().enumerate() {
        s = s.fix(f.node, if stick.contains(&i) { [true; 3] } else { [false, false, true] });
    }
    if stick.len() == 1 {
        s = s.fix(mirror_node(robot, x), [false, true, false]);
    }
    s
}

/// The rule's cycle with the sliding feet loaded by the friction forces `f` (per foot, in
/// the order of `robot.feet`) the friction model found: heating loads the feet that slide
/// while heating, cooling those that slide while cooling. One SMA-ramp increment per half
/// in both models makes each friction force constant over its half (the dissipation is
/// measured from the half's start), so this is the friction model's cycle exactly when the
/// same feet stick: what remains of the difference to the rule is the elastic response to
/// the friction forces, the friction work.
fn rule_with_friction_loads(
    robot: &Robot,
    x0: &[f64],
    rule: &StickSlipRule,
    f: [&[[f64; 3]]; 2],
    newton: &NewtonSettings,
) -> PlanarMotion {
    let cold = robot.model.clone();
    let mut hot = cold.clone();
    for a in &mut hot.actuators {
        a.set_state(ActuatorState::Hot);
    }
    let names = |half: &[String]| -> Vec<usize> {
        half.iter().map(|n| robot.feet.iter().position(|f| &f.name == n).unwrap()).collect()
    };
    let halves = [(hot, names(&rule.heating)), (cold.clone(), names(&rule.cooling))];
    let mut from = cold;
    let mut x = x0.to_vec();
    for (k, (mut target, stick)) in halves.into_iter().enumerate() {
        for (i, foot) in robot.feet.iter().enumerate() {
            if !stick.contains(&i) {
                target.add_force(foot.node, Vector3::from(f[k][i]));
            }
        }
        let supports = mirror_gauged_supports(robot, &x, &stick);
        let problem = StaticProblem {
            model: &target,
            supports: &supports,
            start: from.parameters(),
            x0: x.clone(),
        };
        let mut eq = solve_static(&problem, newton).unwrap();
        if stick.len() == 1 {
            let g = mirror_node(robot, &x);
            println!("mirror gauge reaction {:.3e} N", eq.reactions[3 * g + 1]);
        }
        minimum_slip(&x, &mut eq.positions, &robot.feet, &stick);
        x = eq.positions;
        from = target;
    }
    PlanarMotion::between(&robot.frame, x0, &x)
}

fn friction_gait(p: &Problem, mu: [f64; 3]) -> GaitSpec {
    GaitSpec {
        model: GaitModel::Friction,
        friction: Some(FrictionSpec::uniform(mu[0], mu[1], mu[2])),
        cycles: 1,
        ..p.gait.clone()
    }
}

/// Ratchet feet in the rule's regime: `mu_f` low (the sliding feet go forward), `mu_b` high
/// (the front foot holds while heating), `mu_l` high enough that the back feet hold the
/// corner's inward spring-back while cooling (with `mu_l = 0.8` of the contact tests the back
/// feet slide back inward: docs/friction.md), yet not so high that the SMAs cannot spread
/// them while heating.
const RATCHET: [f64; 3] = [0.2, 0.8, 8.0];

#[test]
fn ratchet_feet_stick_as_the_rule_and_step_as_the_rule() {
    let (p, robot) = corner();
    let t = std::time::Instant::now();
    // one cycle of each model from the same loaded state (the friction gait's orbit is
    // another matter: its steps shrink for tens of cycles, docs/friction.md)
    let rule = walk_cycles(&robot, &p.gait, &p.solver.equilibrium, 1).unwrap();
    let t_rule = t.elapsed();
    let t = std::time::Instant::now();
    let gait = friction_gait(&p, RATCHET);
    let fric = walk_cycles(&robot, &gait, &p.solver.equilibrium, 1).unwrap();
    let t_fric = t.elapsed();
    let c = &fric.cycles[0];
    let halves = c.friction.as_ref().expect("the friction model records the feet");
    let (rule_motion, fric_motion) = (rule.cycles[0].motion, fric.cycles[0].motion);
    println!("rule {rule_motion:?} in {t_rule:?}; friction {fric_motion:?} in {t_fric:?}");
    for f in halves.heating.iter().chain(&halves.cooling) {
        println!("  {f:?}");
    }
    assert_eq!(halves.heating_sticking(), vec!["front"]);
    assert_eq!(halves.cooling_sticking(), vec!["back_left", "back_right"]);
    assert!(halves.follows(&p.gait.heating, &p.gait.cooling));
    assert!(rule.cycles[0].friction.is_none());
    let (s_rule, s_fric) = (rule_motion.step, fric_motion.step);
    let force = |h: &[activeweave::gait::FootState]| -> Vec<[f64; 3]> {
        h.iter().map(|f| f.friction_force).collect()
    };
    let (fh, fc) = (force(&halves.heating), force(&halves.cooling));
    let rule_spec =
        StickSlipRule { heating: p.gait.heating.clone(), cooling: p.gait.cooling.clone() };
    let loaded = rule_with_friction_loads(
        &robot,
        &fric.loaded.positions,
        &rule_spec,
        [&fh, &fc],
        &p.solver.equilibrium,
    );
    println!(
        "step rule {s_rule:.6e} m, friction {s_fric:.6e} m (ratio {:.6}), rule + friction \
         loads {:.6e} m (relative difference {:.2e})",
        s_fric / s_rule,
        loaded.step,
        (loaded.step - s_fric).abs() / s_fric
    );
    let st = |e: &activeweave::solve::Equilibrium| (e.stats.increments, e.stats.step_cuts);
    println!("increments, cuts: heating {:?}, cooling {:?}", st(&c.actuated), st(&c.relaxed));
    let touching: Vec<(usize, f64)> = halves
        .end_contacts
        .iter()
        .filter(|k| k.normal_force > 0.0 || k.gap < 1e-6)
        .map(|k| (k.node, k.normal_force))
        .collect();
    println!("in contact at the end: {touching:?}");
    assert_eq!(touching.len(), 3, "only the feet touch the ground");
    assert_eq!((st(&c.actuated), st(&c.relaxed)), ((1, 0), (1, 0)), "one increment per half");
    // the friction model is the rule plus the elastic response to the sliding feet's friction
    // forces (measured: 1.1e-7 relative, the solvers' tolerances)
    assert!((loaded.step - s_fric).abs() <= 1e-6 * s_fric, "{} vs {s_fric}", loaded.step);
    // that response is the whole difference to the rule: +1.03 % here (+22.1 um from the
    // back feet's friction while heating, -11.4 um from the front foot's while cooling)
    let rel = (s_fric - s_rule) / s_rule;
    assert!((rel - 0.0103).abs() < 5e-4, "friction vs rule {rel:.4e}");
    // which half's friction does what
    let zero = vec![[0.0; 3]; fh.len()];
    let (x0, newton) = (&fric.loaded.positions, &p.solver.equilibrium);
    let heat_only = rule_with_friction_loads(&robot, x0, &rule_spec, [&fh, &zero], newton).step;
    let cool_only = rule_with_friction_loads(&robot, x0, &rule_spec, [&zero, &fc], newton).step;
    println!(
        "friction loads while heating only: {:+.3e} m, while cooling only: {:+.3e} m",
        heat_only - s_rule,
        cool_only - s_rule
    );
    assert!(cool_only < s_rule && heat_only > s_rule);
    assert!(fric_motion.theta2.abs() < 1e-6, "a symmetric gait goes straight");
}

/// The dog (m = 1) at 40 x its self-weight, nodal payload, ratchet feet, two cycles. In the
/// first (from the frictionless relaxed shape) the back feet slide forward while heating and
/// every foot sticks while cooling, so the cooled dog keeps the friction's stresses; in the
/// second every foot sticks in both halves and the step is exactly zero: the friction that
/// grows with the payload stops the dog (its step falls from 2.93 mm unloaded to 0.70 mm at
/// 30 x, docs/validation.md). Until the polish classified a sliding foot whose polished slip
/// reverses as sticking (and expanded a sliding foot's dissipation at its own slip), the
/// contact Newton stalled in the first heating half at 99.8 % of the SMA ramp, where the back
/// feet's slip per increment is a few times the stick distance.
#[test]
fn the_dog_at_forty_times_its_weight_stops_under_friction() {
    let p = Problem::read(Path::new("problems/woven_dog.toml")).unwrap();
    let robot = p.assemble_robot().unwrap().with_payload(40.0).unwrap();
    let gait = GaitSpec { cycles: 2, ..friction_gait(&p, RATCHET) };
    let fric = walk(&robot, &gait, &p.solver.equilibrium).unwrap();
    let sticking = |c: usize| {
        let halves = fric.cycles[c].friction.as_ref().expect("the friction model records the feet");
        [halves.heating_sticking(), halves.cooling_sticking()].map(|mut v| {
            v.sort_unstable();
            v.join(" ")
        })
    };
    let all = "back_left back_right front_left front_right";
    assert_eq!(sticking(0), ["front_left front_right", all]);
    assert_eq!(sticking(1), [all, all]);
    assert!(fric.cycles[0].motion.step > 1e-4, "{:?}", fric.cycles[0].motion);
    assert!(fric.motion().step.abs() < 1e-12, "{:?}", fric.motion());
}

/// The refined corner (m = 4, 1261 nodes) at 10 x its self-weight, nodal payload, ratchet
/// feet, two cycles: it converges, and from the second cycle every foot sticks in both
/// halves (step 0, as the corner at m = 1 from 10 x; docs/validation.md). In the second
/// heating half the side feet stand on the edge of their friction cone (forward force 0.987
/// of `mu_f N`). Two defects stalled it: the polish kept a foot classified as sliding whose
/// polished slip came to rest (6.7e-12 m, far inside the stick distance), so its friction
/// force took the direction of that round-off slip (residual 1.29 N after a step of 1e-11 m),
/// and the fixed point on the lagged normals alternated between sticking and a slip just
/// past the stick distance, whose normals differ by 6.4e-8 N, above `fixed_point_tolerance`
/// (1e-8 of N) but within what that distance resolves (`fixed_point_resolution`).
#[test]
fn the_refined_corner_at_ten_times_its_weight_stops_under_friction() {
    let mut p = Problem::read(Path::new("problems/woven_corner.toml")).unwrap();
    p.robot = p.robot.with_refinement(4);
    let robot = p.assemble_robot().unwrap().with_payload(10.0).unwrap();
    let gait = GaitSpec { cycles: 2, ..friction_gait(&p, RATCHET) };
    let fric = walk(&robot, &gait, &p.solver.equilibrium).unwrap();
    let halves = fric.cycles[1].friction.as_ref().expect("the friction model records the feet");
    for mut feet in [halves.heating_sticking(), halves.cooling_sticking()] {
        feet.sort_unstable();
        assert_eq!(feet.join(" "), "back_left back_right front");
    }
    assert!(fric.motion().step.abs() < 1e-12, "{:?}", fric.motion());
}

#[test]
fn friction_paths_steer_as_mirror_images() {
    let (p, robot) = corner();
    let gait = friction_gait(&p, RATCHET);
    let path = |s: &str| {
        let schedule: Schedule = s.parse().unwrap();
        integrate(&robot, &gait, &schedule, &p.solver.equilibrium, &mut |_| {}).unwrap()
    };
    let (left, right) = (path("left*1"), path("right*1"));
    let (l, r) = (&left.records[0], &right.records[0]);
    println!("left {l:?}\nright {r:?}");
    let scale = l.l1;
    assert!(scale > 1e-5 && l.theta2.abs() > 1e-6, "one SMA turns the corner: {l:?}");
    assert!((l.x - r.x).abs() < 1e-6 * scale && (l.y + r.y).abs() < 1e-6 * scale);
    assert!((l.theta2 + r.theta2).abs() < 1e-6 * l.theta2.abs());
    assert!(l.heading > 0.0, "heating the left SMA turns the unloaded corner left");
}

#[test]
fn friction_path_cycles_chain_like_walk() {
    // two `both` cycles of a path are the two cycles of a walk (the same previous contacts)
    let (p, robot) = corner();
    let gait = friction_gait(&p, RATCHET);
    let schedule: Schedule = "both*2".parse().unwrap();
    let both = integrate(&robot, &gait, &schedule, &p.solver.equilibrium, &mut |_| {}).unwrap();
    let w = walk_cycles(&robot, &gait, &p.solver.equilibrium, 2).unwrap();
    for (rec, c) in both.records.iter().zip(&w.cycles) {
        assert!((rec.step - c.motion.step).abs() < 1e-12, "{} vs {}", rec.step, c.motion.step);
    }
}

#[test]
fn equal_coefficients_break_the_rule() {
    let (p, robot) = corner();
    let fric = walk(&robot, &friction_gait(&p, [0.5; 3]), &p.solver.equilibrium).unwrap();
    let halves = fric.cycles[0].friction.as_ref().unwrap();
    for f in halves.heating.iter().chain(&halves.cooling) {
        println!("  {} {:?} N = {:.4} slip {:?}", f.name, f.status, f.normal_force, f.slip);
    }
    println!("step {:?}", fric.motion());
    // every foot slides in both halves: nothing holds the front while heating
    assert!(!halves.follows(&p.gait.heating, &p.gait.cooling));
    assert!(halves.heating_sticking().is_empty() && halves.cooling_sticking().is_empty());
    assert!(halves.heating.iter().all(|f| f.status == ContactStatus::Sliding));
    assert!(fric.motion().step.abs() < 0.05 * 9.73e-4, "the corner barely moves");
}

#[test]
fn the_documented_friction_syntax_parses() {
    let doc = std::fs::read_to_string("docs/friction.md").unwrap();
    let block = doc.split("```toml\n").nth(1).unwrap().split("```").next().unwrap();
    let text = format!("[robot.corner]\nribbons_per_group = 5\n{block}");
    let p = Problem::from_toml(&text, Path::new("docs/friction.md")).unwrap();
    assert_eq!(p.gait.model, GaitModel::Friction);
    // and writes back to the same problem (e.g. `activeweave optimize --write-problem`)
    let again = Problem::from_toml(&toml::to_string(&p).unwrap(), Path::new("w.toml")).unwrap();
    assert_eq!(again.gait, p.gait);
    let f = p.gait.friction.unwrap();
    assert_eq!(f.coefficients("front"), [0.2, 1.0, 8.0]);
    assert_eq!(f.coefficients("back_left"), [0.2, 0.8, 8.0]);
    assert_eq!(f.body, Some(0.0));
    let rule = Problem::from_toml("[robot.corner]\nribbons_per_group = 5\n", Path::new("t.toml"));
    assert_eq!(rule.unwrap().gait.model, GaitModel::Rule, "the rule is the default");
}

fn problem_error(gait: &str) -> String {
    let text = format!("[robot.corner]\nribbons_per_group = 5\n[gait]\n{gait}\n");
    Problem::from_toml(&text, Path::new("t.toml")).unwrap_err().to_string()
}

#[test]
fn bad_friction_input_gives_the_exact_error() {
    let base = "model = \"friction\"\n";
    assert_eq!(
        problem_error(&format!("{base}friction = {{ forward = -0.1, backward = 0.8, lateral = 0.8 }}")),
        "gait.friction.forward = -0.1 is out of range: a friction coefficient must be finite and >= 0"
    );
    assert_eq!(
        problem_error(&format!(
            "{base}friction = {{ forward = 0.2, backward = 0.8, lateral = nan }}"
        )),
        "gait.friction.lateral = NaN is out of range: a friction coefficient must be finite and >= 0"
    );
    assert_eq!(
        problem_error(&format!(
            "{base}friction = {{ forward = 0.2, backward = 0.8, lateral = 0.8, feet = {{ front = {{ backward = inf }} }} }}"
        )),
        "gait.friction.feet.front.backward = inf is out of range: a friction coefficient must be finite and >= 0"
    );
    assert_eq!(
        problem_error(&format!(
            "{base}friction = {{ forward = 0.2, backward = 0.8, lateral = 0.8, body = -0.5 }}"
        )),
        "gait.friction.body = -0.5 is out of range: a friction coefficient must be finite and >= 0"
    );
    assert_eq!(
        problem_error(base),
        "gait.model = \"friction\" needs the feet's friction coefficients: add gait.friction = \
         { forward = 0.2, backward = 0.8, lateral = 0.8 }"
    );
    assert_eq!(
        problem_error("friction = { forward = 0.2, backward = 0.8, lateral = 0.8 }"),
        "gait.friction is given but gait.model = \"rule\" has no friction: set gait.model = \
         \"friction\" or remove gait.friction"
    );
    let e = problem_error("model = \"coulomb\"");
    assert!(e.contains("unknown variant `coulomb`, expected `rule` or `friction`"), "{e}");
    let e = problem_error(&format!("{base}friction = {{ forward = 0.2, backward = 0.8 }}"));
    assert!(e.contains("missing field `lateral`"), "{e}");
    // typed: the scene error carries the friction error
    let text = format!(
        "[robot.corner]\nribbons_per_group = 5\n[gait]\n{base}friction = {{ forward = -1, \
         backward = 0, lateral = 0 }}\n"
    );
    let err = Problem::from_toml(&text, Path::new("t.toml")).unwrap_err();
    assert!(matches!(
        err,
        SceneError::Friction(FrictionSpecError::Coefficient { ref key, value })
            if key == "gait.friction.forward" && value == -1.0
    ));
}

#[test]
fn a_friction_entry_for_an_unknown_foot_is_an_error() {
    let (p, robot) = corner();
    let mut gait = friction_gait(&p, RATCHET);
    gait.friction.as_mut().unwrap().feet.insert("tail".into(), Default::default());
    let err = Stepper::new(&robot, &gait, &p.solver.equilibrium).unwrap_err();
    assert!(matches!(err, RobotError::Friction(FrictionSpecError::UnknownFoot { .. })));
    assert_eq!(
        err.to_string(),
        "gait.friction.feet.tail: unknown foot (the robot's feet are [\"back_left\", \
         \"back_right\", \"front\"])"
    );
}

/// The unloaded cube on ratchet feet (docs/validation.md, "Why the unloaded cube stalls"): its
/// rest shape is a pillow whose bottom bulges 3.5 mm below the feet, and on the ground it
/// first balances on the bulge's lowest node, 12, a saddle of the energy (the exact tangent
/// is indefinite there). The plain contact descent creeps along the tipping mode and stops
/// typed; with steps along the direction of negative curvature (`[solver.contact]
/// negative_curvature = true`, the frictional pairs in contact held in the mode) the cube
/// tips onto its bulge and comes to rest on at least three bulge nodes with every foot in
/// the air: the model's cube cannot stand on its feet unloaded.
#[test]
fn the_unloaded_cube_tips_onto_its_bulge_with_negative_curvature_steps() {
    let mut p = Problem::read(Path::new("problems/woven_cube.toml")).unwrap();
    let gait = GaitSpec { cycles: 1, ..friction_gait(&p, RATCHET) };
    let balanced = p.assemble_robot().unwrap().with_payload(0.0).unwrap();
    let err = walk(&balanced, &gait, &p.solver.equilibrium).unwrap_err().to_string();
    assert!(
        err.contains("1 node(s) in contact (12)")
            && err.contains("the exact tangent was indefinite at every iterate"),
        "{err}"
    );
    p.solver.contact.negative_curvature = true;
    let robot = p.assemble_robot().unwrap().with_payload(0.0).unwrap();
    let tipped = walk(&robot, &gait, &p.solver.equilibrium).unwrap();
    let x = &tipped.cycles[0].actuated.positions;
    let z = |i: usize| x[3 * i + 2];
    let feet: Vec<usize> = robot.feet.iter().map(|f| f.node).collect();
    for &f in &feet {
        assert!(z(f) > 1e-4, "foot node {f} at z = {:e} m", z(f));
    }
    let resting: Vec<usize> =
        (0..x.len() / 3).filter(|&i| z(i).abs() < 1e-9 && !feet.contains(&i)).collect();
    assert!(resting.len() >= 3 && resting.contains(&12), "{resting:?}");
    assert!((0..x.len() / 3).all(|i| z(i) > -1e-9), "no node below the ground");
}
