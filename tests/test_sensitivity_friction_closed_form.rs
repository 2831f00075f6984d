//! Goal (issue 12, item 7): the adjoint through frictional contact is exact on a model with
//! a closed form, and refuses a degenerate active set with its typed error.
//!
//! Model: two masses on the ground joined by the paper's SMA coil spring (rate `K`,
//! installed length `L_i`, free length `L_f`, stroke `delta = L_i - L_f`), ratchet feet
//! (`mu_f` against forward sliding, `mu_b` backward and sideways). Heating: the rear foot
//! slides forward, the front sticks; cooling: the front slides, the rear sticks. The steady
//! step per cycle is `delta - mu_f (N_1 + N_2) / K` (`src/contact/tests/ratchet.rs`), so
//! `d step / d L_f = -1`, `d / d L_i = 1`, `d / d K = mu_f W / K^2`, `d / d mu_f = -W / K`
//! with `W = N_1 + N_2` the weight. The adjoint runs over the six halves of three cycles
//! (`J` = the rear foot's advance in cycle 3) with the held active sets of
//! `sensitivity::contact`; the normal forces enter through `N = r_z(x)`, so a wrong
//! coupling term, a dropped friction Hessian or a flipped sign all miss these values.

use activeweave::contact::{ContactSettings, FrictionLaw, NodeContact};
use activeweave::gait::{friction_step, Foot, FrictionFoot};
use activeweave::model::{ActiveBar, ActuatorState, CoilSpring, Model, STANDARD_GRAVITY};
use activeweave::sensitivity::contact::HalfLinearization;
use activeweave::sensitivity::design::ModelDirection;
use activeweave::sensitivity::residual::residual_derivative;
use activeweave::sensitivity::SensitivityError;
use nalgebra::Vector3;

const LI: f64 = 0.0356;
const MASSES: [f64; 2] = [0.01, 0.02];

fn walker() -> (Model, Model, CoilSpring) {
    let spring = CoilSpring::paper();
    let mut cold = Model::with_nodes(vec![Vector3::zeros(), Vector3::new(LI, 0.0, 0.0)]);
    cold.actuators.push(ActiveBar::new([0, 1], spring, LI));
    cold.masses = MASSES.to_vec();
    cold.add_gravity(Vector3::new(0.0, 0.0, -STANDARD_GRAVITY));
    let mut hot = cold.clone();
    hot.actuators[0].set_state(ActuatorState::Hot);
    (cold, hot, spring)
}

fn feet(mu_f: f64, mu_b: f64) -> Vec<FrictionFoot> {
    let law = FrictionLaw::Directional {
        forward: Vector3::x(),
        forward_coefficient: mu_f,
        backward_coefficient: mu_b,
        lateral_coefficient: mu_b,
    };
    let foot = |i: usize, n: &str| FrictionFoot {
        foot: Foot { name: n.into(), node: i },
        law: law.clone(),
    };
    vec![foot(0, "rear"), foot(1, "front")]
}

fn direction(rest: f64, rate: f64) -> ModelDirection {
    ModelDirection {
        actuator_rest: vec![rest],
        actuator_rate: vec![rate],
        actuator_ends: vec![[[0.0; activeweave::model::element::ATTACHMENT_CAPACITY]; 2]],
        forces: vec![0.0; 6],
        ..Default::default()
    }
}

#[test]
fn two_mass_walker_step_gradient_is_the_closed_form() {
    let (cold, hot, spring) = walker();
    let (mu_f, mu_b) = (0.1, 0.5);
    let fr = feet(mu_f, mu_b);
    let settings = ContactSettings::default();
    // the chain of states: x_0 (start), then heating and cooling of three cycles
    let mut xs = vec![cold.reference_positions()];
    let mut prev: Option<Vec<NodeContact>> = None;
    for _ in 0..3 {
        let x = xs.last().unwrap().clone();
        let heat = friction_step(&cold, &hot, &x, &fr, prev.as_deref(), &settings).unwrap();
        assert_eq!(heat.sticking(), vec!["front"]);
        let xh = heat.equilibrium.positions.clone();
        let cool = friction_step(&hot, &cold, &xh, &fr, Some(heat.contacts()), &settings).unwrap();
        assert_eq!(cool.sticking(), vec!["rear"]);
        prev = Some(cool.contacts().to_vec());
        xs.push(xh);
        xs.push(cool.equilibrium.positions.clone());
    }
    // parameters: L_f (the hot rest length), L_i (the cold one), K (both), then mu_f
    let dirs = |hot: bool| {
        let (f, i) = if hot { (1.0, 0.0) } else { (0.0, 1.0) };
        [direction(f, 0.0), direction(i, 0.0), direction(0.0, 1.0)]
    };
    let mut xbar = vec![vec![0.0; 6]; xs.len()];
    xbar[6][0] = 1.0;
    xbar[4][0] = -1.0;
    let mut g = [0.0; 4];
    for s in (1..xs.len()).rev() {
        let is_hot = s % 2 == 1;
        let model = if is_hot { &hot } else { &cold };
        let mut lin =
            HalfLinearization::at(model, &xs[s], &xs[s - 1], &fr, &settings, "half").unwrap();
        let adj = lin.adjoint(&xbar[s]);
        for (gk, d) in g.iter_mut().zip(dirs(is_hot)) {
            let dr = residual_derivative(model, &xs[s], &d).unwrap();
            *gk -= adj.multiplier.iter().zip(&dr).map(|(a, b)| a * b).sum::<f64>();
        }
        g[3] += (0..2).map(|foot| lin.coefficient_gradient(&adj, foot, 0)).sum::<f64>();
        let (before, _) = xbar.split_at_mut(s);
        before[s - 1].iter_mut().zip(&adj.reference).for_each(|(a, b)| *a += b);
    }
    let (k, w) = (spring.rate(), (MASSES[0] + MASSES[1]) * STANDARD_GRAVITY);
    let step = xs[6][0] - xs[4][0];
    assert!((step - (LI - spring.free_length - mu_f * w / k)).abs() < 1e-6 * step);
    let exact = [-1.0, 1.0, mu_f * w / (k * k), -w / k];
    for (name, (a, e)) in ["L_f", "L_i", "K", "mu_f"].iter().zip(g.iter().zip(exact)) {
        assert!((a - e).abs() <= 1e-7 * e.abs(), "d step / d {name}: adjoint {a:e}, exact {e:e}");
    }
}

/// The error of [`HalfLinearization::at`] for the walker's hot model at `x` from its
/// reference positions.
fn degenerate_at(x: &[f64], mu_f: f64) -> SensitivityError {
    let (cold, hot, _) = walker();
    let settings = ContactSettings::default();
    let x_ref = cold.reference_positions();
    match HalfLinearization::at(&hot, x, &x_ref, &feet(mu_f, 100.0), &settings, "heating") {
        Err(e) => e,
        Ok(_) => panic!("a degenerate active set was linearized"),
    }
}

#[test]
fn degenerate_active_sets_are_typed_errors() {
    let (cold, _, spring) = walker();
    let x0 = cold.reference_positions();
    let tension = spring.rate() * (LI - spring.free_length);
    let n1 = MASSES[0] * STANDARD_GRAVITY;
    // both feet held at the start: the rear foot carries the spring's pull K delta, exactly
    // its friction limit mu_f N_1
    let e = degenerate_at(&x0, tension / n1);
    assert!(matches!(e, SensitivityError::DegenerateContact { node: 0, .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.starts_with("heating: node 0: sticking at 1.0000000"), "{msg}");
    assert!(
        msg.ends_with(
            "of the friction limit: the contact active set is degenerate, no gradient \
             (relative margin 1e-6)"
        ),
        "{msg}"
    );
    // a rear foot 10 nm ahead: sliding (beyond contact_distance L = 3.6 nm), but by less
    // than 1e-6 L
    let mut x = x0.clone();
    x[0] += 1e-8;
    let msg = degenerate_at(&x, 100.0).to_string();
    assert_eq!(
        msg,
        "heating: node 0: sliding by only 1.000e-8 m: the contact active set is degenerate, \
         no gradient (relative margin 1e-6)"
    );
    // the front foot hovering 10 nm above the ground
    let mut x = x0;
    x[5] = 1e-8;
    let msg = degenerate_at(&x, 100.0).to_string();
    assert_eq!(
        msg,
        "heating: node 1: separated by 1.000e-8 m, within 1e-6 L: the contact active set is \
         degenerate, no gradient (relative margin 1e-6)"
    );
}
