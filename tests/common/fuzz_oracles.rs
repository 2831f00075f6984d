//! Metamorphic oracles of the fuzz (issue 32, item 6): transformations of an accepted input
//! whose result is known from the input's own result.
//!
//! - **Mirror.** A robot symmetric about a vertical x-z plane (checked on its placed rest
//!   shape, SMAs, loads and sticking feet) runs `left` where its mirror image runs `right`:
//!   the path of a schedule and of its mirror image are mirror images (y, heading, theta1,
//!   theta2 change sign; x, L1 and the step do not).
//! - **Millimetres.** A raw model in consistent units N, mm, t, s is the same problem: with
//!   lengths times s = 1000, the energies (J -> N mm) are times s, so in
//!   `1/2 k (L - L0)^2` the bar rate is `k / s` (N/mm), in `1/2 k (theta - theta0)^2` the
//!   hinge rate is `k s` (N mm/rad), in `f . u` the forces stay in N, and `m g` stays in N
//!   with the mass in t (`/ s`) and gravity in mm/s^2 (`* s`). Displacements and bar lengths
//!   come back times s, hinge moments and energies times s, forces and angles unchanged.
//! - **Permutation.** Bars, hinges, masses, supports and loads listed in another order give
//!   the same displacements and reactions, element results permuted.
//! - **Rigid motion.** Nodes moved by `x -> R x + t` with loads and gravity rotated give
//!   displacements and reactions rotated by R. Supports fix axis components, so R is a
//!   signed permutation (axis letters relabelled) times a turn about z by any angle where
//!   every support fixes x and y together or neither, else by none.
//!
//! Tolerances. Newton stops at a residual below `relative_tolerance` (rtol, default 1e-9)
//! of the force scale; the two solves of an oracle are the same iteration in exact
//! arithmetic, so they differ by round-off and by the residual each stops at, amplified by
//! the conditioning of the tangent. We allow `TOLERANCE_FACTOR * rtol` of each quantity's
//! scale (the largest displacement or reaction, the model size for lengths, 1 rad for
//! angles): a condition number of 1e4 between two converged answers.

use activeweave::model::model_size;
use activeweave::scene::Problem;
use nalgebra::{Matrix3, Vector3};
use rand::seq::SliceRandom;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use std::path::Path;

/// Allowed relative difference, in units of the solver's relative tolerance.
pub const TOLERANCE_FACTOR: f64 = 1e4;

/// The default `relative_tolerance` of the Newton settings.
const DEFAULT_RTOL: f64 = 1e-9;

/// The relative tolerance of an oracle on `model` (its `solver.relative_tolerance`).
pub fn tolerance(model: &Value) -> f64 {
    TOLERANCE_FACTOR * model["solver"]["relative_tolerance"].as_f64().unwrap_or(DEFAULT_RTOL)
}

/// The robot of a problem text is symmetric about a vertical x-z plane: its placed rest
/// shape, SMA ends, rates and installed lengths, forces, masses and sticking feet map onto
/// themselves (to 1e-6 of the size) under `y -> 2 c - y`, c the mean y of the nodes.
pub fn mirror_symmetric(name: &str, text: &str) -> bool {
    let Ok(problem) = Problem::from_toml(text, Path::new(name)) else { return false };
    let gait = &problem.gait;
    if gait.heated.is_some() || gait.friction.is_some() {
        return false;
    }
    let Ok(robot) = problem.assemble_robot() else { return false };
    let m = &robot.model;
    let x = m.reference_positions();
    let tol = 1e-6 * model_size(&x);
    let c = m.nodes.iter().map(|p| p.y).sum::<f64>() / m.nodes.len() as f64;
    let mirror = |p: Vector3<f64>| Vector3::new(p.x, 2.0 * c - p.y, p.z);
    let find = |q: Vector3<f64>| m.nodes.iter().position(|r| (r - q).norm() <= tol);
    let Some(image) = m.nodes.iter().map(|p| find(mirror(*p))).collect::<Option<Vec<_>>>() else {
        return false;
    };
    let fscale = m.forces.iter().fold(0.0_f64, |a, f| a.max(f.abs())) * 1e-6;
    let loads = (0..m.nodes.len()).all(|i| {
        let f = |n: usize| Vector3::new(m.forces[3 * n], m.forces[3 * n + 1], m.forces[3 * n + 2]);
        let g = f(i);
        (Vector3::new(g.x, -g.y, g.z) - f(image[i])).norm() <= fscale
            && (m.masses[i] - m.masses[image[i]]).abs() <= 1e-9 * m.masses[i].abs().max(1e-30)
    });
    let ends = |a: &activeweave::model::ActiveBar| {
        [
            a.ends[0].position(&x),
            a.ends[1].position(&x),
            Vector3::new(a.rate(), a.installed_length, 0.0),
        ]
    };
    let smas: Vec<_> = m.actuators.iter().map(ends).collect();
    let paired = smas.iter().all(|[a, b, k]| {
        let (a, b) = (mirror(*a), mirror(*b));
        smas.iter().any(|[p, q, l]| {
            let same = |u: Vector3<f64>, v: Vector3<f64>| (u - v).norm() <= tol;
            ((same(a, *p) && same(b, *q)) || (same(a, *q) && same(b, *p)))
                && (k - l).norm() <= 1e-9 * k.norm()
        })
    });
    let closed = |names: &[String]| {
        let node = |n: &str| robot.feet.iter().find(|f| f.name == n).map(|f| f.node);
        let set: Vec<Option<usize>> = names.iter().map(|n| node(n)).collect();
        set.iter().all(|n| n.is_some_and(|n| set.contains(&Some(image[n]))))
    };
    loads && paired && closed(&gait.heating) && closed(&gait.cooling)
}

/// The path of [`crate::fuzz_run::MIRRORED`] (`b`) is the mirror image of the path of
/// [`crate::fuzz_run::SCHEDULE`] (`a`), to `tol` of the feet's span (lengths) and of 1 rad.
pub fn mirrored_paths(a: &Value, b: &Value, tol: f64) -> Result<(), String> {
    let feet = |v: &Value| -> Vec<[f64; 2]> {
        let list = v["feet"].as_array().cloned().unwrap_or_default();
        list.iter().map(|f| [num(&f[1][0]), num(&f[1][1])]).collect()
    };
    let span = feet(a).iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
    let (lt, at) = (tol * span.max(1e-3), tol);
    for p in feet(a) {
        if !feet(b).iter().any(|q| (p[0] - q[0]).abs() <= lt && (p[1] + q[1]).abs() <= lt) {
            return Err(format!("foot {p:?} has no mirror image in {:?}", feet(b)));
        }
    }
    let (ra, rb) = (records(a), records(b));
    if ra.len() != rb.len() {
        return Err(format!("{} cycles against {} mirrored", ra.len(), rb.len()));
    }
    let swap = |w: &str| match w {
        "left" => "right".to_string(),
        "right" => "left".to_string(),
        w => w.to_string(),
    };
    for (p, q) in ra.iter().zip(&rb) {
        let cycle = &p["cycle"];
        if swap(p["which"].as_str().unwrap_or("")) != q["which"].as_str().unwrap_or("") {
            return Err(format!("cycle {cycle}: {} against {}", p["which"], q["which"]));
        }
        let mut checks = vec![("x", 1.0, lt), ("y", -1.0, lt), ("heading", -1.0, at)];
        checks.extend([("l1", 1.0, lt), ("theta2", -1.0, at), ("step", 1.0, lt)]);
        if num(&p["l1"]) > 1e3 * lt {
            checks.push(("theta1", -1.0, at));
        }
        for (key, sign, t) in checks {
            let (u, v) = (num(&p[key]), num(&q[key]));
            if !close(u, sign * v, t) {
                return Err(format!(
                    "cycle {cycle}: {key} {u:e} against {v:e} mirrored (tolerance {t:e})"
                ));
            }
        }
    }
    Ok(())
}

/// `|u - v| <= t`, false where either is NaN (a missing number).
fn close(u: f64, v: f64, t: f64) -> bool {
    (u - v).abs() <= t
}

fn records(v: &Value) -> Vec<Value> {
    v["records"].as_array().cloned().unwrap_or_default()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn vec3(v: &Value) -> Option<Vector3<f64>> {
    Some(Vector3::new(v.get(0)?.as_f64()?, v.get(1)?.as_f64()?, v.get(2)?.as_f64()?))
}

fn arr(v: Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

/// How the result of a transformed raw model follows from the original's.
#[derive(Debug, Clone)]
pub struct Expect {
    /// What the transformation was (for messages).
    pub what: String,
    /// Length scale: displacements and bar lengths times this.
    pub length: f64,
    /// Hinge moments and energies times this.
    pub energy: f64,
    /// Rotation of displacements and reactions.
    pub rotation: Matrix3<f64>,
    /// Bar `j` of the transformed model is bar `bars[j]` of the original.
    pub bars: Vec<usize>,
    /// Hinge `j` of the transformed model is hinge `hinges[j]` of the original.
    pub hinges: Vec<usize>,
}

impl Expect {
    fn identity(what: &str, model: &Value) -> Self {
        let n = |k: &str| model[k].as_array().map_or(0, Vec::len);
        Expect {
            what: what.into(),
            length: 1.0,
            energy: 1.0,
            rotation: Matrix3::identity(),
            bars: (0..n("bars")).collect(),
            hinges: (0..n("hinges")).collect(),
        }
    }
}

/// Every number of `v` finite (a transformation that overflows is not applied).
fn finite(v: &Value) -> bool {
    match v {
        Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        Value::Array(a) => a.iter().all(finite),
        Value::Object(o) => o.values().all(finite),
        _ => true,
    }
}

/// Applies `f` to `model[list][i][key]` for every entry that has it.
fn each(model: &mut Value, list: &str, key: &str, f: &dyn Fn(&Value) -> Value) {
    if let Some(items) = model.get_mut(list).and_then(Value::as_array_mut) {
        for item in items {
            if let Some(v) = item.get_mut(key) {
                *v = f(v);
            }
        }
    }
}

/// The model in N, mm, t, s (module docs); `None` with SMAs (their spring data carry their
/// own units and ranges) or where a number overflows.
pub fn to_millimetres(model: &Value) -> Option<(Value, Expect)> {
    const S: f64 = 1000.0;
    if model["actuators"].as_array().is_some_and(|a| !a.is_empty()) {
        return None;
    }
    let mut m = model.clone();
    let times = |s: f64| move |v: &Value| v.as_f64().map_or(v.clone(), |x| json!(x * s));
    let each3 = |s: f64| move |v: &Value| vec3(v).map_or(v.clone(), |p| arr(p * s));
    if let Some(nodes) = m.get_mut("nodes").and_then(Value::as_array_mut) {
        nodes.iter_mut().for_each(|p| *p = each3(S)(p));
    }
    each(&mut m, "bars", "k", &times(1.0 / S));
    each(&mut m, "bars", "rest_length", &times(S));
    each(&mut m, "hinges", "k", &times(S));
    each(&mut m, "masses", "mass", &times(1.0 / S));
    if let Some(g) = m.get_mut("gravity") {
        *g = each3(S)(g);
    }
    let mut e = Expect::identity("millimetres", model);
    (e.length, e.energy) = (S, S);
    finite(&m).then_some((m, e))
}

/// Shuffles the element lists of the model (and its masses, supports and loads).
pub fn permuted(model: &Value, rng: &mut ChaCha8Rng) -> (Value, Expect) {
    let mut m = model.clone();
    let mut e = Expect::identity("permuted elements", model);
    e.bars.shuffle(rng);
    e.hinges.shuffle(rng);
    let reorder = |m: &mut Value, key: &str, order: &[usize]| {
        if let Some(list) = m.get(key).and_then(Value::as_array).cloned() {
            m[key] = Value::Array(order.iter().map(|&i| list[i].clone()).collect());
        }
    };
    reorder(&mut m, "bars", &e.bars.clone());
    reorder(&mut m, "hinges", &e.hinges.clone());
    for key in ["actuators", "masses", "supports", "loads"] {
        let mut order: Vec<usize> = (0..m[key].as_array().map_or(0, Vec::len)).collect();
        order.shuffle(rng);
        reorder(&mut m, key, &order);
    }
    (m, e)
}

/// The model moved by a random rigid motion (module docs); `None` where a support names
/// another letter than x, y, z or a number overflows.
pub fn rigid_motion(model: &Value, rng: &mut ChaCha8Rng) -> Option<(Value, Expect)> {
    let mut axes = [0usize, 1, 2];
    axes.shuffle(rng);
    let mut p = Matrix3::zeros();
    for (i, &a) in axes.iter().enumerate() {
        p[(a, i)] = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
    }
    if p.determinant() < 0.0 {
        p.column_mut(2).neg_mut();
    }
    let mut m = model.clone();
    let mut free_turn = true;
    for s in m["supports"].as_array_mut().into_iter().flatten() {
        let dofs = s["dofs"].as_str()?.to_string();
        let relabelled: Option<String> = dofs
            .chars()
            .map(|c| "xyz".find(c.to_ascii_lowercase()).map(|i| ['x', 'y', 'z'][axes[i]]))
            .collect();
        let relabelled = relabelled?;
        free_turn &= relabelled.contains('x') == relabelled.contains('y');
        s["dofs"] = json!(relabelled);
    }
    let turn = if free_turn { rng.gen_range(0.0..std::f64::consts::TAU) } else { 0.0 };
    let r = *nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), turn).matrix() * p;
    let x: Vec<f64> =
        m["nodes"].as_array()?.iter().filter_map(vec3).flat_map(|v| [v.x, v.y, v.z]).collect();
    let size = if x.is_empty() { 1.0 } else { model_size(&x) };
    let t = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)) * size;
    if let Some(nodes) = m.get_mut("nodes").and_then(Value::as_array_mut) {
        nodes.iter_mut().for_each(|q| *q = vec3(q).map_or(q.clone(), |v| arr(r * v + t)));
    }
    let rotate = |v: &Value| vec3(v).map_or(v.clone(), |f| arr(r * f));
    each(&mut m, "loads", "force", &rotate);
    if let Some(g) = m.get_mut("gravity") {
        *g = rotate(g);
    }
    let mut e = Expect::identity(&format!("rigid motion (turn {turn:.3} rad, t = {t:?})"), model);
    e.rotation = r;
    finite(&m).then_some((m, e))
}

/// The result `b` of the transformed model is what `e` predicts from the result `a`, to
/// the relative tolerance `tol`.
pub fn same_solve(a: &Value, b: &Value, e: &Expect, tol: f64) -> Result<(), String> {
    let list = |v: &Value, k: &str| v[k].as_array().cloned().unwrap_or_default();
    let vectors =
        |v: &Value, k: &str| -> Vec<Vector3<f64>> { list(v, k).iter().filter_map(vec3).collect() };
    let scale = |v: &[Vector3<f64>]| v.iter().map(|u| u.norm()).fold(0.0, f64::max);
    let fail = |what: String| Err(format!("{}: {what}", e.what));
    let (ua, ub) = (vectors(a, "displacements"), vectors(b, "displacements"));
    let size = model_size(
        &vectors(a, "positions").iter().flat_map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
    );
    let ut = tol * scale(&ua).max(1e-9 * size) * e.length;
    if ua.len() != ub.len() {
        return fail(format!("{} displacements against {}", ua.len(), ub.len()));
    }
    for (i, (u, v)) in ua.iter().zip(&ub).enumerate() {
        if (e.rotation * u * e.length - v).norm() > ut {
            return fail(format!("node {i} displaced {u:?}, transformed {v:?} (tolerance {ut:e})"));
        }
    }
    let reactions = |v: &Value| -> Vec<(i64, Vector3<f64>)> {
        let mut r: Vec<_> = list(v, "reactions")
            .iter()
            .filter_map(|r| Some((r["node"].as_i64()?, vec3(&r["force"])?)))
            .collect();
        r.sort_by_key(|p| p.0);
        r
    };
    let (ra, rb) = (reactions(a), reactions(b));
    let rt = tol * ra.iter().map(|p| p.1.norm()).fold(1e-9, f64::max);
    if ra.len() != rb.len()
        || ra.iter().zip(&rb).any(|(p, q)| p.0 != q.0 || (e.rotation * p.1 - q.1).norm() > rt)
    {
        return fail(format!("reactions {ra:?} against {rb:?} (tolerance {rt:e})"));
    }
    let elements = |k: &str, keys: [(&str, f64); 2], order: &[usize]| -> Result<(), String> {
        let (la, lb) = (list(a, k), list(b, k));
        for (j, &i) in order.iter().enumerate() {
            for (key, s) in keys {
                let (u, v) = (num(&la[i][key]) * s, num(&lb[j][key]));
                let t = tol
                    * list(a, k).iter().map(|x| num(&x[key]).abs() * s).fold(1e-9 * s, f64::max);
                if !close(u, v, t) {
                    return Err(format!(
                        "{}: {k} {i} {key} {u:e} against {v:e} (tolerance {t:e})",
                        e.what
                    ));
                }
            }
        }
        Ok(())
    };
    elements("bars", [("length", e.length), ("tension", 1.0)], &e.bars)?;
    elements("hinges", [("angle", 1.0), ("moment", e.energy)], &e.hinges)?;
    let energies = ["bars", "hinges", "actuators", "external"];
    let et =
        tol * energies.iter().map(|k| num(&a["energy"][k]).abs()).fold(1e-12, f64::max) * e.energy;
    for k in energies {
        let (u, v) = (num(&a["energy"][k]) * e.energy, num(&b["energy"][k]));
        if !close(u, v, et) {
            return fail(format!("energy of the {k} {u:e} against {v:e} (tolerance {et:e})"));
        }
    }
    Ok(())
}
