//! The rigid tray's part of the active-set polish ([`super::polish`]).
//!
//! Its active rows `g_k + dg/dx . d_k + dg/dt . dt = 0` are per-node rows for a given tray
//! step `dt`, and so are the sticking tray pairs' slip rows `T (d_k - W_k dt) = -s_k`; a
//! sliding tray pair's smooth dissipation model adds `N T^T h T` to its node block and
//! `N T^T (g + h (s_k - W_k dt))` to the gradient. Step and multipliers are therefore affine
//! in `dt`: one solve at `dt = 0` and one per tray unknown (same factorization) give them,
//! and the tray's stationarity fixes `dt`: `dPi_t/dt = sum_k N_k dg_k/dt` in `(h, a, b)` and,
//! with friction, `sum_k W_k^T f_k = 0` in the in-plane unknowns.

use super::pairs::Mode;
use super::polish_rows::{
    add_sliding, dissipation_derivatives, expansion_slip, finish_polish, node_block_slots, slip_of,
    solve_rows, NodeRow, PolishInput, Polished, Reject, Row, TrayPolish,
};
use super::tray::{is_length, Pose, TrayData};
use crate::model::Assembler;
use crate::solve::linear::TangentSolver;
use nalgebra::{DMatrix, DVector, Matrix2, Vector2, Vector3};

/// How a tray pair enters the polish.
enum TrayPair {
    /// Not in it (no lagged normal force).
    Off,
    /// Sticking: its two slip rows start at this node row.
    Stick { row: usize },
    /// Sliding: the smooth model `(g, h)` at the expansion slip `s_e`
    /// ([`super::polish_rows::expansion_slip`]), the slip `s0` at the iterate and the
    /// predicted slip `s_qp`.
    Slide {
        g: Vector2<f64>,
        h: Matrix2<f64>,
        s0: Vector2<f64>,
        s_e: Vector2<f64>,
        s_qp: Vector2<f64>,
    },
}

/// `[e_1 . c, e_2 . c]` of the tray's motion `c` above pair `k`'s node.
fn carried_slip(tr: &TrayData, k: usize, dt: &Pose) -> Vector2<f64> {
    let p = &tr.pairs[k];
    let c = tr.carried(p.node, dt);
    Vector2::new(p.basis[0].dot(&c), p.basis[1].dot(&c))
}

/// The unit step of tray unknown `j` (pose component) scaled by `scale`.
fn unit(j: usize, scale: f64) -> Pose {
    let mut u = [0.0; 6];
    u[j] = scale;
    u
}

/// The polish with the tray `tp` (module notes).
#[allow(clippy::too_many_arguments)]
pub(super) fn polish_tray(
    asm: &Assembler,
    lin: &mut TangentSolver,
    values: &mut [f64],
    shift: f64,
    inp: &PolishInput,
    tp: &TrayPolish,
    mut rho: Vec<f64>,
    rows: &[Row],
    mut node_rows: Vec<NodeRow>,
    (sliding, stuck): (&[bool], &[bool]),
) -> Result<Polished, Reject> {
    let (f, l) = (inp.force_scale, inp.length_scale);
    let tr = tp.tray;
    let friction = tr.has_friction();
    let mut index: Vec<usize> = if tr.tray.tilts { vec![0, 1, 2] } else { vec![0] };
    if friction {
        index.extend([3, 4, 5]);
    }
    let nv = index.len();
    let gx = Vector3::from(TrayData::node_gradient(&tp.pose));
    let free_of = |i: usize| [0, 1, 2].map(|c| inp.free.binary_search(&(3 * i + c)).ok());
    let base = node_rows.len();
    let mut active = Vec::new();
    for (k, &i) in tr.tray.nodes.iter().enumerate() {
        let fr = free_of(i);
        let gt = tr.tray_gradient(tp.x, i);
        let gap = tr.gap(tp.x, &tp.pose, i);
        let dx: f64 = (0..3).filter_map(|c| fr[c].map(|f| gx[c] * inp.d[f])).sum();
        let slack = gap + dx + (0..3).map(|j| gt[j] * tp.step[j]).sum::<f64>();
        if tp.normal[k] / f > slack / l {
            active.push((k, gt, gap));
            node_rows.push((i, fr, gx, -gap));
        }
    }
    // the tray pairs: sticking ones as rows, sliding ones by their smooth model
    let np = inp.pairs.len();
    let mut pairs = Vec::with_capacity(tr.pairs.len());
    for (k, p) in tr.pairs.iter().enumerate() {
        let (mode, n) = (inp.modes[np + k], inp.lagged[np + k]);
        let on = mode == Mode::Stuck || (mode == Mode::Friction && n > 0.0);
        if !on {
            pairs.push(TrayPair::Off);
            continue;
        }
        let s0 = tr.slip(k, tp.x, tp.x_ref, &tp.pose, &tp.pose_ref);
        let s_qp = Vector2::from(slip_of(p, inp.d, s0)) - carried_slip(tr, k, &tp.step);
        if mode == Mode::Stuck || s_qp.norm() <= inp.stick_slip {
            pairs.push(TrayPair::Stick { row: node_rows.len() });
            node_rows.push((p.node, p.free, p.basis[0], -s0[0]));
            node_rows.push((p.node, p.free, p.basis[1], -s0[1]));
        } else {
            let s_e = Vector2::from(expansion_slip(s0, s_qp.into(), inp.stick_slip));
            let (g, h) = dissipation_derivatives(p.mu.ok_or(Reject::Inconsistent)?, s_e.into())
                .ok_or(Reject::Inconsistent)?;
            let (s0, slots) = (Vector2::from(s0), node_block_slots(asm, &p.free));
            add_sliding(values, &mut rho, p, &slots, n, (g, h * (s0 - s_e), h));
            pairs.push(TrayPair::Slide { g, h, s0, s_e, s_qp });
        }
    }
    // the data of the solve at the tray step `dt`: gap and stick right-hand sides, gradient
    let with_step = |node_rows: &mut [NodeRow], rho_dt: &mut Vec<f64>, dt: &Pose| {
        for (a, (_, gt, gap)) in active.iter().enumerate() {
            node_rows[base + a].3 = -gap - (0..3).map(|j| gt[j] * dt[j]).sum::<f64>();
        }
        rho_dt.clone_from(&rho);
        for (k, tpair) in pairs.iter().enumerate() {
            let ws = carried_slip(tr, k, dt);
            match tpair {
                TrayPair::Off => {}
                TrayPair::Stick { row } => {
                    let s0 = tr.slip(k, tp.x, tp.x_ref, &tp.pose, &tp.pose_ref);
                    node_rows[*row].3 = -s0[0] + ws[0];
                    node_rows[*row + 1].3 = -s0[1] + ws[1];
                }
                TrayPair::Slide { h, .. } => {
                    let p = &tr.pairs[k];
                    let dg = -(h * ws) * inp.lagged[np + k];
                    for (c, fc) in p.free.iter().enumerate() {
                        if let Some(kk) = *fc {
                            rho_dt[kk] += p.basis[0][c] * dg[0] + p.basis[1][c] * dg[1];
                        }
                    }
                }
            }
        }
    };
    // the friction forces of the tray pairs on the nodes at `(d, nu, dt)` (linear model)
    let forces = |d: &[f64], nu: &[f64], dt: &Pose| -> Vec<Vector3<f64>> {
        pairs
            .iter()
            .enumerate()
            .map(|(k, tpair)| {
                let p = &tr.pairs[k];
                match tpair {
                    TrayPair::Off => Vector3::zeros(),
                    TrayPair::Stick { row } => p.basis[0] * nu[*row] + p.basis[1] * nu[*row + 1],
                    TrayPair::Slide { g, h, s0, s_e, .. } => {
                        let s =
                            Vector2::from(slip_of(p, d, (*s0).into())) - carried_slip(tr, k, dt);
                        let gr = (g + h * (s - s_e)) * inp.lagged[np + k];
                        -(p.basis[0] * gr[0] + p.basis[1] * gr[1])
                    }
                }
            })
            .collect()
    };
    // the in-plane stationarity `sum_k W_k^T f_k`
    let in_plane = |fs: &[Vector3<f64>]| -> [f64; 3] {
        let mut r = [0.0; 3];
        for (p, fk) in tr.pairs.iter().zip(fs) {
            let w = tr.carried_gradient(p.node, fk);
            (0..3).for_each(|c| r[c] += w[c]);
        }
        r
    };
    let scale = |j: usize| if is_length(j) { l } else { 1.0 };
    let mut rho_dt = rho.clone();
    with_step(&mut node_rows, &mut rho_dt, &[0.0; 6]);
    let (d0, nu0) =
        solve_rows(asm, lin, values, shift, &rho_dt, &node_rows).ok_or(Reject::Inconsistent)?;
    let r0 = in_plane(&forces(&d0, &nu0, &[0.0; 6]));
    let mut dd = Vec::with_capacity(nv);
    for &j in &index {
        let sc = scale(j);
        with_step(&mut node_rows, &mut rho_dt, &unit(j, sc));
        let (dj, nuj) =
            solve_rows(asm, lin, values, shift, &rho_dt, &node_rows).ok_or(Reject::Inconsistent)?;
        let rj = in_plane(&forces(&dj, &nuj, &unit(j, sc)));
        let ddj: Vec<f64> = dj.iter().zip(&d0).map(|(a, b)| (a - b) / sc).collect();
        let dnu: Vec<f64> = nuj.iter().zip(&nu0).map(|(a, b)| (a - b) / sc).collect();
        let dr: Vec<f64> = rj.iter().zip(&r0).map(|(a, b)| (a - b) / sc).collect();
        dd.push((ddj, dnu, dr));
    }
    let g = tr.load_gradient(tp.lambda);
    let mut m = DMatrix::<f64>::zeros(nv, nv);
    let mut rhs = DVector::<f64>::zeros(nv);
    for (i, &pi) in index.iter().enumerate() {
        if pi < 3 {
            rhs[i] = g[pi]
                - active.iter().enumerate().map(|(a, r)| r.1[pi] * nu0[base + a]).sum::<f64>();
            for (j, (_, dnu, _)) in dd.iter().enumerate() {
                m[(i, j)] = active.iter().enumerate().map(|(a, r)| r.1[pi] * dnu[base + a]).sum();
            }
        } else {
            rhs[i] = r0[pi - 3];
            for (j, (_, _, dr)) in dd.iter().enumerate() {
                m[(i, j)] = -dr[pi - 3];
            }
        }
    }
    let dt = if friction {
        // the in-plane motion of a tray on one node (or on a line) is undetermined in part:
        // the least-norm solution (the limit of the programs' proximal term), on the system
        // scaled to forces and lengths; it must solve the system, though: with no active
        // row to carry the tray's loads (the stuck predictor's step on the last, zero,
        // normals) the least-squares step drops them and the Newton repeats it unchanged
        let rs: Vec<f64> =
            index.iter().map(|&j| if matches!(j, 1 | 2 | 5) { l } else { 1.0 }).collect();
        let ms = DMatrix::from_fn(nv, nv, |i, j| m[(i, j)] * scale(index[j]) / rs[i]);
        let bs = DVector::from_fn(nv, |i, _| rhs[i] / rs[i]);
        let svd = ms.clone().svd(true, true);
        let smax = svd.singular_values.max();
        let y = svd.solve(&bs, 1e-9 * smax).map_err(|_| Reject::Inconsistent)?;
        if !((&ms * &y - &bs).amax() <= 1e-9 * f.max(bs.amax())) {
            return Err(Reject::Inconsistent);
        }
        DVector::from_fn(nv, |j, _| y[j] * scale(index[j]))
    } else {
        // a tray on too few active rows (a point, or a line of nodes) leaves its
        // stationarity singular: no polish
        let sv = m.clone().svd(false, false).singular_values;
        let (smax, smin) = (sv.max(), sv.min());
        if !(smin > 1e-9 * smax) {
            return Err(Reject::Inconsistent);
        }
        m.lu().solve(&rhs).ok_or(Reject::Inconsistent)?
    };
    if !dt.iter().all(|v| v.is_finite()) {
        return Err(Reject::Inconsistent);
    }
    let mut d = d0;
    let mut nu = nu0;
    for (j, (ddj, dnu, _)) in dd.iter().enumerate() {
        d.iter_mut().zip(ddj).for_each(|(a, b)| *a += b * dt[j]);
        nu.iter_mut().zip(dnu).for_each(|(a, b)| *a += b * dt[j]);
    }
    let mut step = [0.0; 6];
    index.iter().enumerate().for_each(|(j, &pj)| step[pj] = dt[j]);
    let mut tray_normal = vec![0.0; tr.tray.nodes.len()];
    for (a, (k, _, _)) in active.iter().enumerate() {
        tray_normal[*k] = nu[base + a];
    }
    let force_tol = 1e-9 * f;
    for (k, &i) in tr.tray.nodes.iter().enumerate() {
        if tray_normal[k] < -force_tol {
            return Err(Reject::Inconsistent);
        }
        let fr = free_of(i);
        let gt = tr.tray_gradient(tp.x, i);
        let dx: f64 = (0..3).filter_map(|c| fr[c].map(|ff| gx[c] * d[ff])).sum();
        let gap = tr.gap(tp.x, &tp.pose, i) + dx + (0..3).map(|j| gt[j] * step[j]).sum::<f64>();
        if gap < -inp.gap_tolerance {
            return Err(Reject::Inconsistent);
        }
    }
    // the tray pairs' forces: sticking ones admissible, sliding ones keep their direction
    // and carry the exact dissipation gradient at the new slip
    let mut tray_tangential = forces(&d, &nu, &step);
    for (k, tpair) in pairs.iter().enumerate() {
        let (p, n) = (&tr.pairs[k], inp.lagged[np + k]);
        match tpair {
            TrayPair::Off => {}
            TrayPair::Stick { .. } => {
                let admissible = tray_tangential[k].norm()
                    <= n * p.mu.ok_or(Reject::Inconsistent)?[0] * (1.0 + 1e-9) + force_tol;
                if inp.modes[np + k] == Mode::Friction && !admissible {
                    return Err(Reject::Inconsistent);
                }
            }
            TrayPair::Slide { s0, s_qp, .. } => {
                let s = Vector2::from(slip_of(p, &d, (*s0).into())) - carried_slip(tr, k, &step);
                if s.dot(s_qp) <= 0.0 {
                    return Err(Reject::Inconsistent);
                }
                let (gs, _) = dissipation_derivatives(p.mu.ok_or(Reject::Inconsistent)?, s.into())
                    .ok_or(Reject::Inconsistent)?;
                tray_tangential[k] = -(p.basis[0] * gs[0] + p.basis[1] * gs[1]) * n;
            }
        }
    }
    nu.truncate(base);
    let tray = Some((step, tray_normal, tray_tangential));
    finish_polish(inp, rows, d, nu, sliding, stuck, tray)
}
