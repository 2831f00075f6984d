//! Numerical tools shared by the tests and the analyses: central finite differences, the
//! reference every analytic derivative of the crate (element kernels, assembly, and the
//! coming sensitivities) is checked against.

pub mod finite_difference;
pub mod richardson;
