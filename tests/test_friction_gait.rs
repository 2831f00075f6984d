//! Goal: the gait model `friction` (`[gait] model = "friction"`) on the paper's corner (m = 1,
//! 20 x self-weight, the problem file `problems/woven_corner.toml`), beside the stick-slip
//! rule. Checks: with ratchet-like feet (mu_f = 0.2, mu_b = mu_l = 0.8) the feet stick
//! exactly as the paper's rule says (front while heating, back feet while cooling) and the
//! step agrees with the rule's up to the friction work (bounded below); with equal
//! coefficients the rule is reported broken; bad friction input gives the exact error.
//! Measured numbers: docs/friction.md.

use activeweave::contact::ContactStatus;
use activeweave::robot::{
    walk, FrictionSpec, FrictionSpecError, GaitModel, GaitSpec, Robot, RobotError, Stepper,
};
use activeweave::scene::{Problem, SceneError};
use std::path::Path;

fn corner() -> (Problem, Robot) {
    let p = Problem::read(Path::new("problems/woven_corner.toml")).unwrap();
    let r = p.assemble_robot().unwrap();
    (p, r)
}

fn friction_gait(p: &Problem, mu: [f64; 3]) -> GaitSpec {
    GaitSpec {
        model: GaitModel::Friction,
        friction: Some(FrictionSpec::uniform(mu[0], mu[1], mu[2])),
        cycles: 1,
        ..p.gait.clone()
    }
}

#[test]
fn ratchet_feet_stick_as_the_rule_and_step_as_the_rule() {
    let (p, robot) = corner();
    let t = std::time::Instant::now();
    let rule =
        walk(&robot, &GaitSpec { cycles: 1, ..p.gait.clone() }, &p.solver.equilibrium).unwrap();
    let t_rule = t.elapsed();
    let t = std::time::Instant::now();
    let gait = friction_gait(&p, [0.2, 0.8, 0.8]);
    let fric = walk(&robot, &gait, &p.solver.equilibrium).unwrap();
    let t_fric = t.elapsed();
    let c = &fric.cycles[0];
    let halves = c.friction.as_ref().expect("the friction model records the feet");
    println!("rule {:?} in {t_rule:?}; friction {:?} in {t_fric:?}", rule.motion(), fric.motion());
    for f in halves.heating.iter().chain(&halves.cooling) {
        println!("  {f:?}");
    }
    assert_eq!(halves.heating_sticking(), vec!["front"]);
    assert_eq!(halves.cooling_sticking(), vec!["back_left", "back_right"]);
    assert!(halves.follows(&p.gait.heating, &p.gait.cooling));
    assert!(rule.cycles[0].friction.is_none());
    let (s_rule, s_fric) = (rule.motion().step, fric.motion().step);
    println!("step rule {s_rule:.6e} m, friction {s_fric:.6e} m, ratio {:.4}", s_fric / s_rule);
    assert!(s_fric > 0.0 && s_fric < s_rule, "friction costs stroke: {s_fric} vs {s_rule}");
    assert!(fric.motion().theta2.abs() < 1e-6, "a symmetric gait goes straight");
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
    assert!(!halves.follows(&p.gait.heating, &p.gait.cooling));
    assert!(halves.heating.iter().all(|f| f.status != ContactStatus::Separated));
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
    let mut gait = friction_gait(&p, [0.2, 0.8, 0.8]);
    gait.friction.as_mut().unwrap().feet.insert("tail".into(), Default::default());
    let err = Stepper::new(&robot, &gait, &p.solver.equilibrium).unwrap_err();
    assert!(matches!(err, RobotError::Friction(FrictionSpecError::UnknownFoot { .. })));
    assert_eq!(
        err.to_string(),
        "gait.friction.feet.tail: unknown foot (the robot's feet are [\"back_left\", \
         \"back_right\", \"front\"])"
    );
}
