//! The `[gait]` keys of the friction gait model: `model = "friction"` and the feet's friction
//! coefficients, with their checks.
//!
//! Every foot carries the direction-dependent Coulomb law of [`FrictionLaw::Directional`]:
//! the dissipation of a slip `s = (s_f, s_l)` (along the robot's centreline `h`, back to
//! front, and across it) under the normal force `N` is
//!
//! ```text
//! D(s) = N sqrt((mu_f s_f^+)^2 + (mu_b s_f^-)^2 + (mu_l s_l)^2)
//! ```
//!
//! so `mu_f` (`forward`) resists a foot sliding forward, `mu_b` (`backward`) sliding back and
//! `mu_l` (`lateral`) sideways. The forward direction is the centreline at the start of each
//! cycle (ratchet feet turn with the robot). `forward = backward = lateral = mu` is isotropic
//! Coulomb friction.

use crate::contact::FrictionLaw;
use crate::gait::{Foot, FrictionFoot, GroundFriction};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use thiserror::Error;

/// Which model decides the feet that stick in a cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GaitModel {
    /// The paper's stick-slip rule (`gait.heating`, `gait.cooling`): cheap, the default.
    #[default]
    Rule,
    /// Frictional feet on the ground: the forces decide which feet stick
    /// ([`crate::gait::friction_cycle`]).
    Friction,
}

/// Friction coefficients of the feet: one set for all feet, optionally replaced per foot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// `mu_f`: resists sliding forward.
    pub forward: f64,
    /// `mu_b`: resists sliding backward.
    pub backward: f64,
    /// `mu_l`: resists sliding sideways.
    pub lateral: f64,
    /// Per-foot coefficients by foot name (a key left out keeps the robot's value).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub feet: BTreeMap<String, FootFriction>,
    /// Isotropic Coulomb coefficient of every other node on the ground (the weave's body:
    /// e.g. the cube's bulging bottom); `None`: frictionless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<f64>,
}

/// Coefficients of one foot; a missing key keeps the value of [`FrictionSpec`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootFriction {
    /// `mu_f` of this foot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forward: Option<f64>,
    /// `mu_b` of this foot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub backward: Option<f64>,
    /// `mu_l` of this foot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lateral: Option<f64>,
}

/// A `[gait]` friction input that cannot be used.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FrictionSpecError {
    /// `model = "friction"` without coefficients.
    #[error(
        "gait.model = \"friction\" needs the feet's friction coefficients: add gait.friction = \
         {{ forward = 0.2, backward = 0.8, lateral = 0.8 }}"
    )]
    Missing,
    /// Coefficients given to the rule gait, which has no friction.
    #[error(
        "gait.friction is given but gait.model = \"rule\" has no friction: set gait.model = \
         \"friction\" or remove gait.friction"
    )]
    Unused,
    /// A coefficient that is negative or not finite.
    #[error("{key} = {value} is out of range: a friction coefficient must be finite and >= 0")]
    Coefficient {
        /// Key (e.g. `gait.friction.feet.front.forward`).
        key: String,
        /// Value.
        value: f64,
    },
    /// A per-foot entry naming no foot of the robot.
    #[error("gait.friction.feet.{name}: unknown foot (the robot's feet are {known:?})")]
    UnknownFoot {
        /// The name.
        name: String,
        /// Known names.
        known: Vec<String>,
    },
}

fn check(key: String, value: f64) -> Result<(), FrictionSpecError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(FrictionSpecError::Coefficient { key, value })
    }
}

impl FrictionSpec {
    /// The same coefficients on every foot.
    pub fn uniform(forward: f64, backward: f64, lateral: f64) -> Self {
        Self { forward, backward, lateral, feet: BTreeMap::new(), body: None }
    }

    /// Every coefficient finite and `>= 0` (the robot-wide ones first, then the feet's in
    /// name order).
    pub fn validate(&self) -> Result<(), FrictionSpecError> {
        let robot =
            [("forward", self.forward), ("backward", self.backward), ("lateral", self.lateral)];
        for (k, v) in robot {
            check(format!("gait.friction.{k}"), v)?;
        }
        if let Some(v) = self.body {
            check("gait.friction.body".into(), v)?;
        }
        for (name, f) in &self.feet {
            let keys = [("forward", f.forward), ("backward", f.backward), ("lateral", f.lateral)];
            for (k, v) in keys {
                if let Some(v) = v {
                    check(format!("gait.friction.feet.{name}.{k}"), v)?;
                }
            }
        }
        Ok(())
    }

    /// `[mu_f, mu_b, mu_l]` of the foot `name`.
    pub fn coefficients(&self, name: &str) -> [f64; 3] {
        let f = self.feet.get(name).cloned().unwrap_or_default();
        [
            f.forward.unwrap_or(self.forward),
            f.backward.unwrap_or(self.backward),
            f.lateral.unwrap_or(self.lateral),
        ]
    }

    /// Checks that every per-foot entry names one of `feet`.
    pub fn check_feet(&self, feet: &[Foot]) -> Result<(), FrictionSpecError> {
        match self.feet.keys().find(|n| !feet.iter().any(|f| &f.name == *n)) {
            Some(name) => Err(FrictionSpecError::UnknownFoot {
                name: name.clone(),
                known: feet.iter().map(|f| f.name.clone()).collect(),
            }),
            None => Ok(()),
        }
    }

    /// The law of every node that is not a foot: Coulomb with `body`, else frictionless.
    pub fn body_law(&self) -> FrictionLaw {
        match self.body {
            Some(coefficient) if coefficient > 0.0 => FrictionLaw::Coulomb { coefficient },
            _ => FrictionLaw::Frictionless,
        }
    }

    /// The ground under `feet`: their laws ([`Self::laws`]) and the body's.
    pub fn ground(&self, feet: &[Foot], heading: [f64; 2]) -> GroundFriction {
        GroundFriction { feet: self.laws(feet, heading), body: self.body_law() }
    }

    /// The feet with their laws, `forward` along the unit ground-plane direction
    /// `heading` (the centreline).
    pub fn laws(&self, feet: &[Foot], heading: [f64; 2]) -> Vec<FrictionFoot> {
        feet.iter()
            .map(|f| {
                let [mu_f, mu_b, mu_l] = self.coefficients(&f.name);
                FrictionFoot {
                    foot: f.clone(),
                    law: FrictionLaw::Directional {
                        forward: Vector3::new(heading[0], heading[1], 0.0),
                        forward_coefficient: mu_f,
                        backward_coefficient: mu_b,
                        lateral_coefficient: mu_l,
                    },
                }
            })
            .collect()
    }
}
