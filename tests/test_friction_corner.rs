//! The friction gait on the woven corner (m = 1): a scale check of the contact solver on a
//! real robot (under a second), and the statics of the feet it finds. The whole cycle
//! (the gait model `friction`) is tested in `tests/test_friction_gait.rs`: with these
//! coefficients the back feet slide back inward while cooling, the rule needs `mu_l >= 6`
//! (docs/friction.md).

use activeweave::contact::{ContactSettings, ContactStatus, FrictionLaw};
use activeweave::gait::{friction_step, FrictionFoot};
use activeweave::model::{ActuatorState, STANDARD_GRAVITY};
use activeweave::robot::{ActuatorSpec, LoadSpec, Robot};
use activeweave::solve::NewtonSettings;
use activeweave::weave::{build_corner, CornerSpec};
use nalgebra::Vector3;

#[test]
fn corner_heating_with_ratchet_feet_sticks_the_front_foot() {
    let weave = build_corner(&CornerSpec::default()).expect("corner");
    let load = LoadSpec { payload: 0.0, gravity: true, ..Default::default() };
    let robot =
        Robot::assemble(weave, &[ActuatorSpec::paper_corner()], &load, &NewtonSettings::default())
            .expect("robot");
    let law = FrictionLaw::Directional {
        forward: Vector3::x(),
        forward_coefficient: 0.2,
        backward_coefficient: 0.8,
        lateral_coefficient: 0.8,
    };
    let feet: Vec<FrictionFoot> =
        robot.feet.iter().map(|f| FrictionFoot { foot: f.clone(), law: law.clone() }).collect();
    let settings = ContactSettings { increments: 4, ..Default::default() };
    let cold = robot.model.clone();
    let mut unloaded = cold.clone();
    unloaded.clear_forces();
    let t = std::time::Instant::now();
    let x0 = cold.reference_positions();
    let rest = friction_step(&unloaded, &cold, &x0, &feet, None, &settings).expect("loading");
    eprintln!("loading: {:?}, {:?}, stats {:?}", t.elapsed(), rest.feet, rest.equilibrium.stats);
    let mut hot = cold.clone();
    for a in &mut hot.actuators {
        a.set_state(ActuatorState::Hot);
    }
    let t = std::time::Instant::now();
    let heat = friction_step(
        &cold,
        &hot,
        &rest.equilibrium.positions,
        &feet,
        Some(rest.contacts()),
        &settings,
    )
    .expect("heating");
    eprintln!(
        "heating: {:?}, sticking {:?}, stats {:?}",
        t.elapsed(),
        heat.sticking(),
        heat.equilibrium.stats
    );
    for f in &heat.feet {
        eprintln!("  {f:?}");
    }
    // the front foot sticks, the back feet slide outward and forward (1.0 and 1.3 mm),
    // mirror images of each other about the corner's plane of symmetry to the solve's
    // resolution, 1e-9 of the model size (0.1 m)
    assert_eq!(heat.sticking(), ["front"]);
    let foot = |name: &str| heat.feet.iter().find(|f| f.name == name).expect(name);
    let (left, right) = (foot("back_left"), foot("back_right"));
    assert!(left.status == ContactStatus::Sliding && right.status == ContactStatus::Sliding);
    assert!(left.slip[0] > 1e-4 && left.slip[1] > 1e-4, "{left:?}");
    let mirrored = [right.slip[0], -right.slip[1]];
    for (a, b) in left.slip.iter().zip(mirrored) {
        assert!((a - b).abs() <= 1e-10, "{left:?} against {right:?}");
    }
    // the unloaded corner stands on its feet: the normal forces carry its weight, and the
    // friction forces, the only horizontal loads, balance
    let weight = robot.loads.mass * STANDARD_GRAVITY;
    let normal: f64 = heat.feet.iter().map(|f| f.normal_force).sum();
    assert!((normal - weight).abs() <= 1e-9 * weight, "{normal} N against {weight} N");
    for axis in [0, 1] {
        let f: f64 = heat.feet.iter().map(|f| f.friction_force[axis]).sum();
        assert!(f.abs() <= 1e-9 * weight, "horizontal friction {f} N along {axis}");
    }
}
