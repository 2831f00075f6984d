//! Design sensitivities. Exact derivatives of the assembled tangent `K = d^2 Pi/dx^2` along a
//! motion of the configuration (`dK[v]`, the third derivative of the energy) and with respect
//! to element parameters (`tangent_derivative`), and on top of them the derivatives of
//! eigenvalues of the free-free or supported tangent (`eigen`): `dlambda = phi^T K' phi` for a
//! simple eigenvalue, the cluster matrix `Phi^T K' Phi` whose eigenvalues are the directional
//! derivatives of a repeated one, the stability margin under load (lowest eigenvalue of the
//! supported tangent at an equilibrium) and mode tracking across designs by modal assurance
//! criterion, with `K' = dK/dp + dK[du/dp]`.

pub mod eigen;
pub mod tangent_derivative;
