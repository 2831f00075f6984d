//! The pieces of the active-set polish ([`super::polish`]): its input, the constraint rows
//! of the pairs, the constrained solve and the consistency checks of its result.

use super::constrained::{solve_constrained, NodeConstraints};
use super::pairs::{Mode, Pair};
use super::tray::{Pose, TrayData};
use crate::model::Assembler;
use crate::solve::linear::TangentSolver;
use nalgebra::{Matrix2, Vector2, Vector3};

/// Value slots of the node block `(row comp a, col comp b)` of a node with these free
/// indices, in the assembler's pattern.
pub(super) fn node_block_slots(
    asm: &Assembler,
    free: &[Option<usize>; 3],
) -> [[Option<usize>; 3]; 3] {
    let s = asm.symbolic();
    let mut out = [[None; 3]; 3];
    for (b, fb) in free.iter().enumerate() {
        let Some(col) = *fb else { continue };
        let range = s.col_ptr()[col]..s.col_ptr()[col + 1];
        for (a, fa) in free.iter().enumerate() {
            if let Some(row) = *fa {
                out[a][b] = range.clone().find(|&k| s.row_idx()[k] == row);
            }
        }
    }
    out
}

/// Dissipation gradient and Hessian in the slip coordinates at `s` (per unit `N`), or
/// `None` where `D` is not smooth (`M s = 0`).
pub fn dissipation_derivatives(mu: [f64; 3], s: [f64; 2]) -> Option<(Vector2<f64>, Matrix2<f64>)> {
    let m0 = if s[0] >= 0.0 { mu[0] } else { mu[1] };
    let mm = Vector2::new(m0 * m0, mu[2] * mu[2]);
    let ms = Vector2::new(m0 * s[0], mu[2] * s[1]).norm();
    if !(ms > 0.0) {
        return None;
    }
    let g = Vector2::new(mm[0] * s[0], mm[1] * s[1]) / ms;
    let h = Matrix2::from_diagonal(&mm) / ms - g * g.transpose() / ms;
    Some((g, h))
}

/// The slip at which a sliding pair's dissipation is expanded in the polish: the iterate's
/// own slip `s0` where `D` is smooth there on the predicted slip's side (`|s0| >` the stick
/// distance, the same sign of the forward slip), so that the polished steps are Newton
/// steps of the smooth problem; else (the first iterate of an increment, `s0 = 0`, or a
/// reversal) the interior-point step's predicted slip `s_qp`. Expanded at `s_qp` alone, the
/// model's second-order error at the polished slip stays in the residual wherever the
/// interior-point prediction is off (the dog at 50 x plateaued at 3.8e-4 N so).
pub(super) fn expansion_slip(s0: [f64; 2], s_qp: [f64; 2], stick_slip: f64) -> [f64; 2] {
    if Vector2::from(s0).norm() > stick_slip && s0[0] * s_qp[0] > 0.0 {
        s0
    } else {
        s_qp
    }
}

/// Everything the polish needs about the conic step.
#[derive(Clone, Copy)]
pub(super) struct PolishInput<'a> {
    pub pairs: &'a [Pair],
    pub slots: &'a [[[Option<usize>; 3]; 3]],
    pub modes: &'a [Mode],
    pub lagged: &'a [f64],
    pub grad: &'a [f64],
    pub free: &'a [usize],
    /// Gaps and slips at the iterate.
    pub gaps: &'a [f64],
    pub slips: &'a [[f64; 2]],
    /// The interior-point step and its normal forces.
    pub d: &'a [f64],
    pub normal: &'a [f64],
    pub force_scale: f64,
    pub length_scale: f64,
    pub stick_slip: f64,
    pub gap_tolerance: f64,
    /// The pairs whose normal rows the polish holds, where an active-set update chose them
    /// ([`super::polish::polish`]); `None`: those the step's forces and gaps identify.
    pub active: Option<&'a [bool]>,
    /// The rigid tray, if any.
    pub tray: Option<TrayPolish<'a>>,
}

/// The tray's part of the polish: its pose at the iterate and the interior-point step.
#[derive(Clone, Copy)]
pub(super) struct TrayPolish<'a> {
    pub tray: &'a TrayData,
    pub x: &'a [f64],
    pub pose: Pose,
    pub lambda: f64,
    /// Interior-point tray step and tray normal forces.
    pub step: Pose,
    pub normal: &'a [f64],
    /// The slip reference of the tray pairs: the increment's start and the tray's pose there.
    pub x_ref: &'a [f64],
    pub pose_ref: Pose,
}

/// A constraint row: pair, kind (0 normal, 1 and 2 sticking along `e_f`, `e_l`), its
/// entries over the free DOFs and its right-hand side.
pub(super) type Row = (usize, u8, Vec<(usize, f64)>, f64);

/// The polished step: `(d, normal forces, friction forces, tray step, tray normal forces)`.
pub(super) type Polished =
    (Vec<f64>, Vec<f64>, Vec<Vector3<f64>>, Pose, Vec<f64>, Vec<Vector3<f64>>);

/// A constraint row on one node for the grouping: node, free index per component, the
/// row's vector and its right-hand side.
pub(super) type NodeRow = (usize, [Option<usize>; 3], Vector3<f64>, f64);

/// Groups the rows by node and solves the constrained step; the multiplier of every row.
pub(super) fn solve_rows(
    asm: &Assembler,
    lin: &mut TangentSolver,
    values: &[f64],
    shift: f64,
    rho: &[f64],
    rows: &[NodeRow],
) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut groups: Vec<(usize, NodeConstraints, Vec<usize>)> = Vec::new();
    for (ri, (node, free, w, rhs)) in rows.iter().enumerate() {
        let comps: Vec<usize> = (0..3).filter(|&c| free[c].is_some()).collect();
        if comps.is_empty() {
            continue;
        }
        let vec: Vec<f64> = comps.iter().map(|&c| w[c]).collect();
        let g = match groups.iter().position(|g| g.0 == *node) {
            Some(g) => g,
            None => {
                let f = comps.iter().filter_map(|&c| free[c]).collect();
                groups.push((*node, NodeConstraints { free: f, rows: Vec::new() }, Vec::new()));
                groups.len() - 1
            }
        };
        groups[g].1.rows.push((vec, *rhs));
        groups[g].2.push(ri);
    }
    let (mut ncs, mut owners) = (Vec::with_capacity(groups.len()), Vec::new());
    for (_, nc, o) in groups {
        ncs.push(nc);
        owners.push(o);
    }
    let (d, nus) = solve_constrained(asm, lin, values, shift, rho, &ncs)?;
    let mut nu = vec![0.0; rows.len()];
    for (o, n) in owners.iter().zip(&nus) {
        for (&ri, v) in o.iter().zip(n) {
            nu[ri] = *v;
        }
    }
    Some((d, nu))
}

pub(super) fn slip_of(p: &Pair, d: &[f64], s: [f64; 2]) -> [f64; 2] {
    let mut out = s;
    for (c, f) in p.free.iter().enumerate() {
        if let Some(k) = *f {
            out[0] += p.basis[0][c] * d[k];
            out[1] += p.basis[1][c] * d[k];
        }
    }
    out
}

pub(super) fn row(p: &Pair, w: &Vector3<f64>) -> Vec<(usize, f64)> {
    p.free
        .iter()
        .enumerate()
        .filter_map(|(c, f)| f.map(|k| (k, w[c])))
        .filter(|e| e.1 != 0.0)
        .collect()
}

/// Adds a sliding pair's smooth dissipation model to the tangent `values` and the gradient
/// `rho` on the free DOFs: gradient `N T^T (g + h (s0 - s_e))` at `d = 0` (`hs`, with `g`, `h`
/// at the expansion slip `s_e`) and Hessian `N T^T h T` on the node block (`slots`).
pub(super) fn add_sliding(
    values: &mut [f64],
    rho: &mut [f64],
    p: &Pair,
    slots: &[[Option<usize>; 3]; 3],
    n: f64,
    (g, hs, h): (Vector2<f64>, Vector2<f64>, Matrix2<f64>),
) {
    let gx = n * (g + hs);
    let t = [p.basis[0], p.basis[1]];
    for (c, fc) in p.free.iter().enumerate() {
        let Some(k) = *fc else { continue };
        rho[k] += t[0][c] * gx[0] + t[1][c] * gx[1];
        for b in 0..3 {
            if let Some(slot) = slots[c][b] {
                let mut v = 0.0;
                for a1 in 0..2 {
                    for b1 in 0..2 {
                        v += t[a1][c] * h[(a1, b1)] * t[b1][b];
                    }
                }
                values[slot] += n * v;
            }
        }
    }
}

/// Why a polish is not consistent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Reject {
    /// The sliding pair's polished slip reverses its forward direction or comes to rest
    /// within the stick distance: the pair has no slip of the side it was expanded on.
    Rests(usize),
    /// Another check fails (a pulling normal force, a penetrating gap, an inadmissible
    /// sticking force, a singular system).
    Inconsistent,
    /// Frictionless pairs (and a frictionless tray, if any) whose polished normal force pulls
    /// or whose gap penetrates: the pairs to hold next (the held pairs that push, and the free pairs that
    /// penetrate), the primal-dual active-set update.
    Update(Vec<bool>),
}

/// The primal-dual active-set update of a frictionless polish (Hintermüller, Ito & Kunisch
/// 2002, SIAM J. Optim. 13): where a held pair pulls (`N_j < -tol`) or a free pair
/// penetrates (`g_j + n . d_j < -gap_tolerance`), the next set holds the held pairs that push
/// and the free pairs that penetrate; `None` where neither happens.
fn update(
    inp: &PolishInput,
    rows: &[Row],
    d: &[f64],
    normal: &[f64],
    tol: f64,
) -> Option<Vec<bool>> {
    let mut held = vec![false; inp.pairs.len()];
    rows.iter().filter(|r| r.1 == 0).for_each(|r| held[r.0] = true);
    let mut changed = false;
    for (j, p) in inp.pairs.iter().enumerate() {
        let gap: f64 = inp.gaps[j] + row(p, &p.normal).iter().map(|(k, w)| w * d[*k]).sum::<f64>();
        let next = if held[j] { normal[j] >= -tol } else { gap < -inp.gap_tolerance };
        changed |= next != held[j];
        held[j] = next;
    }
    changed.then_some(held)
}

/// The forces of the polished step from the multipliers, and its consistency checks.
pub(super) fn finish_polish(
    inp: &PolishInput,
    rows: &[Row],
    d: Vec<f64>,
    nu: Vec<f64>,
    sliding: &[bool],
    stuck: &[bool],
    tray: Option<(Pose, Vec<f64>, Vec<Vector3<f64>>)>,
) -> Result<Polished, Reject> {
    let f = inp.force_scale;
    let np = inp.pairs.len();
    let (mut normal, mut tangential) = (vec![0.0; np], vec![Vector3::zeros(); np]);
    for (r, n) in rows.iter().zip(&nu) {
        let p = &inp.pairs[r.0];
        match r.1 {
            0 => normal[r.0] = *n,
            1 => tangential[r.0] += p.basis[0] * *n,
            _ => tangential[r.0] += p.basis[1] * *n,
        }
    }
    let force_tol = 1e-9 * f;
    let frictionless_tray = inp.tray.is_none_or(|t| !t.tray.has_friction());
    if frictionless_tray && inp.modes.iter().all(|m| *m == Mode::Frictionless) {
        if let Some(next) = update(inp, rows, &d, &normal, force_tol) {
            return Err(Reject::Update(next));
        }
    }
    for (j, p) in inp.pairs.iter().enumerate() {
        if normal[j] < -force_tol {
            return Err(Reject::Inconsistent);
        }
        let gap: f64 = inp.gaps[j] + row(p, &p.normal).iter().map(|(k, w)| w * d[*k]).sum::<f64>();
        if gap < -inp.gap_tolerance {
            return Err(Reject::Inconsistent);
        }
        if sliding[j] {
            let s_new = slip_of(p, &d, inp.slips[j]);
            let s_qp = slip_of(p, inp.d, inp.slips[j]);
            // at rest (|s| <= stick distance) the friction force has no direction of its
            // own: the slip's is that of a round-off, far from the expansion point
            if s_new[0] * s_qp[0] < 0.0 || Vector2::from(s_new).norm() <= inp.stick_slip {
                return Err(Reject::Rests(j));
            }
            let mu = p.mu.ok_or(Reject::Inconsistent)?;
            let (g, _) = dissipation_derivatives(mu, s_new).ok_or(Reject::Inconsistent)?;
            tangential[j] = -(p.basis[0] * g[0] + p.basis[1] * g[1]) * inp.lagged[j];
        } else if stuck[j] && inp.modes[j] == Mode::Friction {
            // admissible: the resistance -f lies in the half-ellipses of radius N
            let mu = p.mu.ok_or(Reject::Inconsistent)?;
            let (rf, rl) = (-p.basis[0].dot(&tangential[j]), -p.basis[1].dot(&tangential[j]));
            let mf = if rf >= 0.0 { mu[0] } else { mu[1] };
            let q = |r: f64, m: f64| {
                if r == 0.0 {
                    0.0
                } else if m > 0.0 {
                    r / m
                } else {
                    f64::INFINITY
                }
            };
            if q(rf, mf).hypot(q(rl, mu[2])) > inp.lagged[j] * (1.0 + 1e-9) + force_tol {
                return Err(Reject::Inconsistent);
            }
        }
    }
    let (ts, tn, tt) = tray.unwrap_or(([0.0; 6], Vec::new(), Vec::new()));
    Ok((d, normal, tangential, ts, tn, tt))
}
