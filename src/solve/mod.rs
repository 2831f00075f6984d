//! Equilibrium solvers: supports, the sparse tangent factorization, Newton-Raphson with line
//! search, and the load path with adaptive increments and bar-stiffness continuation.

pub mod arc_length;
pub mod bifurcation;
pub(crate) mod degenerate;
pub mod equilibrium;
pub mod linear;
pub(crate) mod negative_curvature;
pub mod newton;
pub mod path;
pub mod settings;
pub mod snap;
pub mod supports;

pub use arc_length::{
    follow_branch, follow_path, LoadPath, PathControl, PathError, PathSettings, PathStop,
};
pub use equilibrium::{Diagnostics, Equilibrium, SolveError, SolveStats, StaticProblem};
pub use path::solve_static;
pub use settings::{BranchChoice, NewtonSettings};
pub use snap::solve_through_limit_points;
pub use supports::{parse_dofs, Support, SupportError, Supports};
