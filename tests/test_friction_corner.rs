//! The friction gait on the woven corner (m = 1): a scale check of the contact solver on a
//! real robot (ignored by default: it form-finds the corner first; run with
//! `cargo test --release --test test_friction_corner -- --ignored --nocapture`). The whole cycle
//! (the gait model `friction`) is tested in `tests/test_friction_gait.rs`: with these
//! coefficients the back feet slide back inward while cooling, the rule needs `mu_l >= 6`
//! (docs/friction.md).

use activeweave::contact::{ContactSettings, FrictionLaw};
use activeweave::gait::{friction_step, FrictionFoot};
use activeweave::model::ActuatorState;
use activeweave::robot::{ActuatorSpec, LoadSpec, Robot};
use activeweave::solve::NewtonSettings;
use activeweave::weave::{build_corner, CornerSpec};
use nalgebra::Vector3;

#[test]
#[ignore]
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
}
