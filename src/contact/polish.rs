//! Active-set polish of a conic step: the exact Newton step of the smooth problem on the
//! active set the interior-point solution identifies.
//!
//! An interior-point method stops at a relative accuracy (Clarabel reaches about 1e-7 in the
//! dual residual when the bar/hinge stiffness ratio is large), and a full step from a nearly
//! converged iterate then spoils the force balance by that much. As OSQP and Clarabel's own
//! users do (Stellato et al. 2020, Math. Prog. Comp. 12, "solution polishing"), the step is
//! recomputed from the identified active set with the sparse Cholesky factorization:
//! * normal contact active where the dual exceeds the slack (`N_j / F > (g_j + n . d_j) / L`);
//! * a frictional pair sticks where its predicted slip `|s_j + T d_j| <= contact_distance L`
//!   (the rows `T d_j = -s_j`), else it slides: its dissipation `N D(s)` is smooth there and
//!   enters with its gradient and Hessian at the iterate's slip (the predicted one where the
//!   iterate's is not on its smooth side: [`super::polish_rows::expansion_slip`])
//!   (`D = N |M s|`, `grad = N M^T M s / |M s|`, `Hess = N (M^T M / |M s| - (M^T M s)(M^T M s)^T / |M s|^3)`,
//!   `M = diag(mu_f or mu_b, mu_l)`, PSD).
//!
//! With `Mt = K + sum T^T Hess T` and the equality rows `C d = e` (active normals, sticking
//! slips), the step is solved by [`super::constrained`]; its multipliers are the normal
//! forces and the sticking friction forces. The polish is kept only if it is consistent (normal forces `>= 0`,
//! sticking forces admissible, sliding nodes keep their side, inactive gaps open); otherwise
//! the interior-point step is used.

use super::pairs::Mode;
use super::polish_rows::{
    add_sliding, dissipation_derivatives, expansion_slip, finish_polish, row, slip_of, solve_rows,
    NodeRow, PolishInput, Polished, Reject, Row,
};
use super::polish_tray::polish_tray;
use super::program::StepOutput;
use crate::model::Assembler;
use crate::solve::linear::TangentSolver;
use nalgebra::Vector2;

/// The step on the active set of the last one, before any conic program: `inp` with a zero
/// step and the last step's normal forces, the tray's too (`None` with friction, or where
/// the polish on that set is not consistent). For a frictionless program with a
/// positive-definite tangent, a consistent polish satisfies its KKT conditions
/// (stationarity on the active rows and of the tray, normal forces `>= 0`, every gap open to
/// the penetration tolerance): it is the program's minimizer (the tray's proximal term of
/// `1e-8 max P_ii` aside), to the round-off of a Cholesky solve rather than to the interior
/// point's tolerance. Near convergence the active set rarely changes, and this
/// skips the interior-point solve, which on a refined weave under the plate (600 pairs in
/// contact, its condensed program dense) costs 30 times the Cholesky solve.
/// Whether that step applies to the solve of `inp` (it has no friction); the step itself is
/// [`polish`] of `inp`.
pub(super) fn on_last_active_set(inp: &PolishInput) -> bool {
    !inp.modes.contains(&Mode::Friction)
}

impl From<Polished> for StepOutput {
    fn from((d, normal, tangential, tray_step, tray_normal, tray_tangential): Polished) -> Self {
        Self { d, normal, tangential, iterations: 0, tray_step, tray_normal, tray_tangential }
    }
}

/// Re-classifications of sliding pairs as sticking that one polish may try.
const MAX_RECLASSIFIED: usize = 4;

/// Polishes the step; `values` hold the (modified) tangent, `shift` its diagonal shift (the
/// polish adds the sliding pairs' dissipation Hessians to them). A pair classified as sliding
/// whose polished slip reverses its forward direction, or stays within the stick distance, has
/// no slip of its own side at the solution of this active set (at rest its friction force
/// would take the direction of a round-off slip): it is classified as sticking and the polish
/// solved again (up to [`MAX_RECLASSIFIED`] pairs), which is consistent where its friction
/// force is then admissible (a foot coming to rest under a slip the interior-point step put
/// just past the stick distance). Without friction (the tray's included), a polish whose held pair
/// pulls or whose free pair penetrates is solved again on the updated set
/// ([`Reject::Update`]), up to `updates` times and never on a set tried before: with a
/// positive-definite tangent a consistent polish is the program's minimizer
/// ([`on_last_active_set`]), so the updates find it without the interior-point solve where
/// the active set changed a little. Returns `None` when no tried active set is consistent.
pub(super) fn polish(
    asm: &Assembler,
    lin: &mut TangentSolver,
    values: &mut [f64],
    shift: f64,
    inp: &PolishInput,
    updates: usize,
) -> Option<Polished> {
    // only frictional pairs slide, so only with them can a retry need the tangent back
    let tangent = inp.modes.contains(&Mode::Friction).then(|| values.to_vec());
    let mut stick = vec![false; inp.pairs.len()];
    let mut tried: Vec<Vec<bool>> = Vec::new();
    let mut active = inp.active.map(<[bool]>::to_vec);
    for _ in 0..=MAX_RECLASSIFIED + updates {
        let input = PolishInput { active: active.as_deref(), ..*inp };
        match polish_on(asm, lin, values, shift, &input, &stick) {
            Ok(p) => return Some(p),
            Err(Reject::Rests(j)) if !stick[j] => {
                stick[j] = true;
                values.copy_from_slice(tangent.as_deref()?);
            }
            // a set tried before would cycle
            Err(Reject::Update(next)) if tried.len() < updates && !tried.contains(&next) => {
                tried.push(next.clone());
                active = Some(next);
            }
            Err(_) => return None,
        }
    }
    None
}

/// The polish on the active set the interior-point step identifies, with the pairs `stick`
/// sticking whatever their predicted slip.
fn polish_on(
    asm: &Assembler,
    lin: &mut TangentSolver,
    values: &mut [f64],
    shift: f64,
    inp: &PolishInput,
    stick: &[bool],
) -> Result<Polished, Reject> {
    let (f, l) = (inp.force_scale, inp.length_scale);
    let mut rho: Vec<f64> = inp.free.iter().map(|&d| inp.grad[d]).collect();
    // constraint rows: (pair, kind) with kind 0 normal, 1/2 stick along e_f/e_l
    let mut rows: Vec<Row> = Vec::new();
    let mut sliding = vec![false; inp.pairs.len()];
    let mut stuck = vec![false; inp.pairs.len()];
    for (j, p) in inp.pairs.iter().enumerate() {
        let slack: f64 =
            inp.gaps[j] + row(p, &p.normal).iter().map(|(k, w)| w * inp.d[*k]).sum::<f64>();
        if inp.active.map_or(inp.normal[j] / f > slack / l, |a| a[j]) {
            rows.push((j, 0, row(p, &p.normal), -inp.gaps[j]));
        }
        let tangential = match inp.modes[j] {
            Mode::Frictionless => false,
            Mode::Stuck => true,
            Mode::Friction => inp.lagged[j] > 0.0,
        };
        if !tangential {
            continue;
        }
        let s_qp = slip_of(p, inp.d, inp.slips[j]);
        let sticks =
            inp.modes[j] == Mode::Stuck || stick[j] || Vector2::from(s_qp).norm() <= inp.stick_slip;
        if sticks {
            stuck[j] = true;
            rows.push((j, 1, row(p, &p.basis[0]), -inp.slips[j][0]));
            rows.push((j, 2, row(p, &p.basis[1]), -inp.slips[j][1]));
            continue;
        }
        let s_e = expansion_slip(inp.slips[j], s_qp, inp.stick_slip);
        let (g, h) = dissipation_derivatives(p.mu.ok_or(Reject::Inconsistent)?, s_e)
            .ok_or(Reject::Inconsistent)?;
        sliding[j] = true;
        let hs = h * (Vector2::from(inp.slips[j]) - Vector2::from(s_e));
        add_sliding(values, &mut rho, p, &inp.slots[j], inp.lagged[j], (g, hs, h));
    }
    let node_rows: Vec<NodeRow> = rows
        .iter()
        .map(|r| {
            let p = &inp.pairs[r.0];
            let w = match r.1 {
                0 => p.normal,
                1 => p.basis[0],
                _ => p.basis[1],
            };
            (p.node, p.free, w, r.3)
        })
        .collect();
    let Some(tp) = &inp.tray else {
        let (d, nu) =
            solve_rows(asm, lin, values, shift, &rho, &node_rows).ok_or(Reject::Inconsistent)?;
        return finish_polish(inp, &rows, d, nu, &sliding, &stuck, None);
    };
    polish_tray(asm, lin, values, shift, inp, tp, rho, &rows, node_rows, (&sliding, &stuck))
}
