//! Gait model `friction` (building block): one quasi-static actuation step with frictional
//! feet, where which feet stick follows from the forces instead of a rule.
//!
//! The robot stands on the ground `z >= 0` (every node; the feet carry the given friction
//! laws, every other node the body's law, frictionless unless `gait.friction.body`) under
//! its loads; the actuators' stress-free lengths are ramped from their values in `from` to
//! those in `to` (e.g. cold to hot). No supports are needed: the frictional feet hold the
//! in-plane rigid motions, contact and the loads the vertical ones. See [`crate::contact`]
//! and `docs/theory.md`.

use super::supports::Foot;
use crate::contact::{
    solve_contact_with_tray, ContactEquilibrium, ContactError, ContactProblem, ContactSettings,
    ContactStatus, FrictionLaw, NodeContact, Obstacle, RigidTray,
};
use crate::model::Model;
use crate::solve::{StaticProblem, Supports};
use serde::Serialize;

/// A foot and its friction law.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionFoot {
    /// The foot.
    pub foot: Foot,
    /// Its friction law on the ground.
    pub law: FrictionLaw,
}

/// The ground under a robot: the feet's friction laws and the law of every other node.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundFriction {
    /// The feet and their laws.
    pub feet: Vec<FrictionFoot>,
    /// The law of every node that is not a foot.
    pub body: FrictionLaw,
}

impl GroundFriction {
    /// Friction at the feet only (the rest of the weave frictionless).
    pub fn feet_only(feet: &[FrictionFoot]) -> Self {
        Self { feet: feet.to_vec(), body: FrictionLaw::Frictionless }
    }

    /// The ground obstacle `z >= 0` with these laws.
    pub fn obstacle(&self) -> Obstacle {
        let ground = Obstacle::ground().with_friction(self.body.clone());
        self.feet.iter().fold(ground, |o, f| o.with_node_friction(f.foot.node, f.law.clone()))
    }
}

/// The state of a foot after a step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FootState {
    /// Foot name.
    pub name: String,
    /// Foot node.
    pub node: usize,
    /// Sticking, sliding or lifted off (separated).
    pub status: ContactStatus,
    /// Normal ground reaction, N.
    pub normal_force: f64,
    /// Friction force on the foot, N.
    pub friction_force: [f64; 3],
    /// Slip of the foot over the step, m.
    pub slip: [f64; 3],
}

/// One actuation step with frictional feet.
#[derive(Debug, Clone)]
pub struct FrictionStep {
    /// The equilibrium at the end of the step.
    pub equilibrium: ContactEquilibrium,
    /// The feet, in the order given.
    pub feet: Vec<FootState>,
}

impl FrictionStep {
    /// Names of the feet that stuck during the step.
    pub fn sticking(&self) -> Vec<&str> {
        let st = self.feet.iter().filter(|f| f.status == ContactStatus::Sticking);
        st.map(|f| f.name.as_str()).collect()
    }

    /// The contacts to pass as `previous` to the next step (its first lagged normals).
    pub fn contacts(&self) -> &[NodeContact] {
        &self.equilibrium.contacts
    }
}

/// One quasi-static step from configuration `x0` (an equilibrium of `from`, or any start on
/// or above the ground): the parameters (stress-free lengths and loads) are ramped from
/// those of `from` to those of `to`. `previous` are the contacts of the step before (their
/// normal forces start the lagged-normal iteration).
pub fn friction_step(
    from: &Model,
    to: &Model,
    x0: &[f64],
    feet: &[FrictionFoot],
    previous: Option<&[NodeContact]>,
    settings: &ContactSettings,
) -> Result<FrictionStep, ContactError> {
    friction_step_with_tray(
        from,
        to,
        x0,
        &GroundFriction::feet_only(feet),
        previous,
        None,
        settings,
    )
}

/// [`friction_step`] on the ground `ground` (the body's law too), with a rigid loading tray
/// on the robot (its loads constant) if any.
pub fn friction_step_with_tray(
    from: &Model,
    to: &Model,
    x0: &[f64],
    ground: &GroundFriction,
    previous: Option<&[NodeContact]>,
    tray: Option<&RigidTray>,
    settings: &ContactSettings,
) -> Result<FrictionStep, ContactError> {
    let supports = Supports::none();
    let obstacles = [ground.obstacle()];
    let statics =
        StaticProblem { model: to, supports: &supports, start: from.parameters(), x0: x0.to_vec() };
    let problem = ContactProblem { statics, obstacles: &obstacles, previous };
    let equilibrium = solve_contact_with_tray(&problem, tray, settings)?;
    let feet = ground
        .feet
        .iter()
        .map(|f| {
            let c = equilibrium.contact(0, f.foot.node);
            FootState {
                name: f.foot.name.clone(),
                node: f.foot.node,
                status: c.map_or(ContactStatus::Separated, |c| c.status),
                normal_force: c.map_or(0.0, |c| c.normal_force),
                friction_force: c.map_or([0.0; 3], |c| c.friction_force),
                slip: c.map_or([0.0; 3], |c| c.slip),
            }
        })
        .collect();
    Ok(FrictionStep { equilibrium, feet })
}

#[cfg(test)]
mod tests {
    //! A two-foot walker driven by the paper's SMA coil spring (rate `K`, installed length
    //! `L_i`, free length `L_f`, stroke `delta = L_i - L_f`), ratchet feet (`mu_f` against
    //! forward sliding, `mu_b` backward). Heating contracts the spring: the rear foot slides
    //! forward, the front sticks (the paper's rule for the heating half); cooling extends it:
    //! the front slides, the rear sticks. The steady step per cycle is
    //! `delta - mu_f (N_1 + N_2) / K` (derivation in `src/contact/tests/ratchet.rs`).
    use super::*;
    use crate::model::{ActiveBar, ActuatorState, CoilSpring, STANDARD_GRAVITY};
    use nalgebra::Vector3;

    /// The walker's cold and hot models, the spring and its installed length.
    fn walker() -> (Model, Model, CoilSpring, f64) {
        let spring = CoilSpring::paper();
        let li = 0.0356;
        spring.check_installed(li).expect("the paper's installation");
        let mut cold = Model::with_nodes(vec![Vector3::zeros(), Vector3::new(li, 0.0, 0.0)]);
        cold.actuators.push(ActiveBar::new([0, 1], spring, li));
        cold.masses = vec![0.01, 0.02];
        cold.add_gravity(Vector3::new(0.0, 0.0, -STANDARD_GRAVITY));
        let mut hot = cold.clone();
        hot.actuators[0].set_state(ActuatorState::Hot);
        (cold, hot, spring, li)
    }

    /// The body's law is the law of every node that is not a foot: the walker's front node
    /// with `body = Coulomb 0.5` heats exactly as when it is a foot with that law (it
    /// sticks, the rear foot slides forward), and without it the front node slides back.
    #[test]
    fn the_body_law_acts_on_every_node_that_is_not_a_foot() {
        let (cold, hot, _, _) = walker();
        let ratchet = FrictionLaw::Directional {
            forward: Vector3::x(),
            forward_coefficient: 0.1,
            backward_coefficient: 0.5,
            lateral_coefficient: 0.5,
        };
        let body = FrictionLaw::Coulomb { coefficient: 0.5 };
        let foot = |node, name: &str, law: &FrictionLaw| FrictionFoot {
            foot: Foot { name: name.to_string(), node },
            law: law.clone(),
        };
        let x = cold.reference_positions();
        let settings = ContactSettings::default();
        let heat = |ground: &GroundFriction| {
            friction_step_with_tray(&cold, &hot, &x, ground, None, None, &settings)
                .expect("heating")
                .equilibrium
                .positions
        };
        let both = GroundFriction::feet_only(&[foot(0, "rear", &ratchet), foot(1, "front", &body)]);
        let rear = [foot(0, "rear", &ratchet)];
        let on_body = heat(&GroundFriction { feet: rear.to_vec(), body });
        let frictionless = heat(&GroundFriction::feet_only(&rear));
        let declared = heat(&both);
        let front_x = |p: &[f64]| p[3];
        assert!(on_body.iter().zip(&declared).all(|(a, b)| (a - b).abs() < 1e-12));
        assert!(declared[0] > 1e-3 && (front_x(&declared) - x[3]).abs() < 1e-9, "{declared:?}");
        assert!(front_x(&frictionless) < x[3] - 1e-3, "{frictionless:?}");
    }

    #[test]
    fn sma_walker_sticks_and_steps_as_the_ratchet_closed_form() {
        let (cold, hot, spring, li) = walker();
        let (mu_f, mu_b) = (0.1, 0.5);
        let law = FrictionLaw::Directional {
            forward: Vector3::x(),
            forward_coefficient: mu_f,
            backward_coefficient: mu_b,
            lateral_coefficient: mu_b,
        };
        let feet: Vec<FrictionFoot> = ["rear", "front"]
            .iter()
            .enumerate()
            .map(|(i, n)| FrictionFoot {
                foot: Foot { name: n.to_string(), node: i },
                law: law.clone(),
            })
            .collect();
        let settings = ContactSettings::default();
        let mut x = cold.reference_positions();
        let mut prev: Option<Vec<NodeContact>> = None;
        let mut rear = vec![x[0]];
        for _ in 0..3 {
            let heat =
                friction_step(&cold, &hot, &x, &feet, prev.as_deref(), &settings).expect("heating");
            assert_eq!(heat.sticking(), vec!["front"]);
            let cool = friction_step(
                &hot,
                &cold,
                &heat.equilibrium.positions,
                &feet,
                Some(heat.contacts()),
                &settings,
            )
            .expect("cooling");
            assert_eq!(cool.sticking(), vec!["rear"]);
            x = cool.equilibrium.positions.clone();
            prev = Some(cool.contacts().to_vec());
            rear.push(x[0]);
        }
        let n = 0.03 * STANDARD_GRAVITY;
        let delta = li - spring.free_length;
        let expected = delta - mu_f * n / spring.rate();
        for c in 2..=3 {
            let step = rear[c] - rear[c - 1];
            assert!((step - expected).abs() <= 1e-6 * expected, "cycle {c}: {step} vs {expected}");
        }
    }
}

/// The feet's states in each half of a friction cycle (which stuck, slid or lifted off).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrictionHalves {
    /// At the end of heating (the status covers the slip over the whole half).
    pub heating: Vec<FootState>,
    /// At the end of cooling.
    pub cooling: Vec<FootState>,
    /// Every contact at the end of cooling: `previous` of the next cycle (not written out).
    #[serde(skip)]
    pub end_contacts: Vec<NodeContact>,
}

fn names(feet: &[FootState], status: ContactStatus) -> Vec<&str> {
    feet.iter().filter(|f| f.status == status).map(|f| f.name.as_str()).collect()
}

impl FrictionHalves {
    /// Names of the feet that stuck while heating.
    pub fn heating_sticking(&self) -> Vec<&str> {
        names(&self.heating, ContactStatus::Sticking)
    }

    /// Names of the feet that stuck while cooling.
    pub fn cooling_sticking(&self) -> Vec<&str> {
        names(&self.cooling, ContactStatus::Sticking)
    }

    /// Whether the feet stuck exactly as the rule `(heating, cooling)` says (as sets of
    /// names), and every other foot slid.
    pub fn follows(&self, heating: &[String], cooling: &[String]) -> bool {
        let same = |states: &[FootState], rule: &[String]| {
            states.iter().all(|f| {
                let stuck = f.status == ContactStatus::Sticking;
                let slid = f.status == ContactStatus::Sliding;
                if rule.contains(&f.name) {
                    stuck
                } else {
                    slid
                }
            })
        };
        same(&self.heating, heating) && same(&self.cooling, cooling)
    }
}
