//! # activeweave
//!
//! Design optimization of active 3D woven robots (Tu & Filipov, "Active 3D weaves for
//! load-bearing and damage-resilient locomotion") with a reduced-order bar & hinge model:
//! find the equilibrium `x*` that makes the total potential energy stationary,
//!
//! ```text
//! grad Pi(x*) = 0,  Pi(x) = sum_bars 1/2 k (L - L0)^2 + sum_hinges 1/2 k (theta - theta0)^2 - f . u
//! ```
//!
//! and derive from it shapes, step sizes, eigenmodes and their sensitivities.
//! Data flows one way: problem file (`scene`) -> `model` -> analysis (`solve`, ...) -> report (`io`).
//! SI units everywhere (m, N, Pa, kg, s, rad).
#![warn(missing_docs)]
// `!(x > 0.0)` is used on purpose: it is true for NaN, which must be rejected too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod check;
pub mod contact;
pub mod design;
pub mod gait;
pub mod io;
pub mod modal;
pub mod model;
pub mod numeric;
pub mod optimize;
pub mod report;
pub mod robot;
pub mod scene;
pub mod sensitivity;
pub mod solve;
pub mod study;
pub mod weave;
