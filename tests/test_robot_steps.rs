//! Goal: the modular robots (woven cube, walker, crawler, dog) walk with their problem files.
//! Checks: a forward, straight step for every robot; invariance of the cube's step under its
//! symmetries; the step at 0, 20 and 70 x self-weight (compared with the paper's fall to
//! about 1/3 in the report this test prints); the same steps with one or four SMA-ramp
//! increments (the five robots).
//! `problem_files_use_the_best_hole_pair` checks that the problem files use the best SMA
//! holes of the enumeration; `cargo run --release --example robot_hole_pairs -- dog` prints its table.

mod common;

use activeweave::robot::{resolve_hole, walk, ActuatorSpec, HoleRef, Robot};
use activeweave::scene::{Problem, RobotSpec};
use activeweave::weave::{build_cube, CubeSpec, Weave};
use common::holes::{candidate_pairs, with_pair};
use common::{robot_problem as problem, step_of, MODULAR_ROBOTS as ROBOTS};
use nalgebra::Vector3;
use std::collections::HashMap;

fn assemble(problem: &Problem) -> Robot {
    problem.assemble_robot().unwrap()
}

#[test]
fn each_robot_steps_forward_with_its_problem_file() {
    for robot in ROBOTS {
        let p = problem(robot);
        let r = assemble(&p);
        assert_eq!(r.actuators.len(), 2, "{robot}: a mirror pair of SMAs");
        let w = walk(&r, &p.gait, &p.solver.equilibrium).unwrap();
        let m = w.motion();
        assert!(m.step > 1e-7, "{robot}: step {}", m.step);
        assert!(
            m.theta2.abs() < 1e-9 && m.theta1.abs() < 1e-6,
            "{robot}: a symmetric gait goes straight: {m:?}"
        );
        // the periodic cycle repeats the first one closely
        let s: Vec<f64> = w.cycles.iter().map(|c| c.motion.step).collect();
        assert!((s[1] - s[0]).abs() < 0.05 * s[0].abs(), "{robot}: cycles {s:?}");
        println!(
            "{robot}: step {:.4} mm at {} x self-weight ({:.2} g)",
            m.step * 1e3,
            p.load.payload,
            r.loads.mass * 1e3
        );
    }
}

/// The node permutation of a lattice map `f` of the generated geometry onto itself.
fn image_of(w: &Weave, f: &dyn Fn(Vector3<f64>) -> Vector3<f64>) -> Vec<usize> {
    let h = 0.5 * w.calibration.square_side / w.calibration.refinement as f64;
    let key = |p: Vector3<f64>| -> [i64; 3] { p.map(|c| (c / h).round() as i64).into() };
    let map: HashMap<[i64; 3], usize> =
        w.model.nodes.iter().enumerate().map(|(i, p)| (key(*p), i)).collect();
    w.model.nodes.iter().map(|p| map[&key(f(*p))]).collect()
}

/// A grid-corner hole at `node` (any face that has it).
fn hole_at(w: &Weave, node: usize) -> HoleRef {
    for f in &w.faces {
        for j in 0..=f.squares[1] {
            for i in 0..=f.squares[0] {
                if f.grid_node(i, j) == Some(node) {
                    return HoleRef::grid(&f.name, i, j);
                }
            }
        }
    }
    panic!("node {node} is not a grid corner");
}

#[test]
fn cube_is_invariant_under_its_symmetries() {
    // The cube's mesh, stiffnesses and masses are invariant under the axis permutations and the
    // mirrors x -> L - x, ... that preserve the splice rule. Carrying the whole problem (feet,
    // tray, apex, SMA holes) along such a symmetry stands the cube on another face or turns it
    // round; the step must not change.
    let p = problem("cube");
    let base = assemble(&p);
    let step = step_of(&p, &base);
    let w = p.robot.build().unwrap();
    let big_l = match &p.robot {
        RobotSpec::Cube(c) => c.face_side(),
        _ => unreachable!(),
    };
    type Map = Box<dyn Fn(Vector3<f64>) -> Vector3<f64>>;
    let maps: [(&str, Map); 4] = [
        (
            "three-fold rotation (x, y, z) -> (z, x, y)",
            Box::new(|q: Vector3<f64>| Vector3::new(q.z, q.x, q.y)),
        ),
        (
            "half turn about the vertical",
            Box::new(move |q: Vector3<f64>| Vector3::new(big_l - q.x, big_l - q.y, q.z)),
        ),
        (
            "central inversion",
            Box::new(move |q: Vector3<f64>| Vector3::new(big_l - q.x, big_l - q.y, big_l - q.z)),
        ),
        ("mirror y -> L - y", Box::new(move |q: Vector3<f64>| Vector3::new(q.x, big_l - q.y, q.z))),
    ];
    for (name, f) in &maps {
        let image = image_of(&w, f.as_ref());
        // the symmetry maps elements onto elements of the same stiffness and masses onto masses
        let bars: HashMap<[usize; 2], f64> =
            w.model.bars.iter().map(|b| (b.nodes, b.stiffness)).collect();
        for b in &w.model.bars {
            let [a, c] = b.nodes.map(|n| image[n]);
            assert!(
                (bars[&[a.min(c), a.max(c)]] - b.stiffness).abs() <= 1e-12 * b.stiffness,
                "{name}: bar"
            );
        }
        // ribbon masses (splice overlaps included) are invariant; the tray's kit moves with the tray
        let bare = build_cube(&CubeSpec { extra_mass: 0.0, ..Default::default() }).unwrap();
        for (i, &mass) in bare.model.masses.iter().enumerate() {
            assert!(
                (bare.model.masses[image[i]] - mass).abs() <= 1e-12 * mass,
                "{name}: mass at node {i}"
            );
        }
        let mut moved = w.clone();
        for (i, &mass) in w.model.masses.iter().enumerate() {
            moved.model.masses[image[i]] = mass;
        }
        for nodes in moved.sets.values_mut() {
            *nodes = nodes.iter().map(|&n| image[n]).collect();
            nodes.sort_unstable();
        }
        let actuators: Vec<ActuatorSpec> = p
            .actuators
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let key = format!("actuators[{i}]");
                let from = image[resolve_hole(&w, &a.from, &key).unwrap()];
                let to = image[resolve_hole(&w, &a.to, &key).unwrap()];
                ActuatorSpec { from: hole_at(&w, from), to: hole_at(&w, to), ..a.clone() }
            })
            .collect();
        let r = Robot::assemble(moved, &actuators, &p.load, &p.solver.form_finding).unwrap();
        let s = step_of(&p, &r);
        assert!((s - step).abs() < 1e-6 * step.abs() + 1e-12, "{name}: step {s} vs {step}");
    }
}

const ROBOT_TABLE: &str = "| robot | nodes / bars / hinges | mass |";

/// A step as the robot table prints it: mm, three decimals (four below 0.01 mm).
fn step_mm(step: f64) -> String {
    let mm = step * 1e3;
    if mm.abs() < 0.01 {
        format!("{mm:.4}")
    } else {
        format!("{mm:.3}")
    }
}

#[test]
fn step_size_from_0_to_70_times_self_weight() {
    // The paper: the step of every robot falls by about 2/3 from 0 to 70 x self-weight.
    // This model: the corner's falls further, the legged robots step further under load
    // (their payload runs down the legs and softens the leg bending that the SMAs drive), the
    // closed cube hardly changes (docs/validation.md). The robot table of the docs, row by
    // row at its printed precision (regression values of this model).
    for robot in ["corner", "cube", "walker", "crawler", "dog"] {
        let p = problem(robot);
        let r = assemble(&p);
        let steps: Vec<f64> =
            [0.0, 20.0, 70.0].iter().map(|&x| step_of(&p, &r.with_payload(x).unwrap())).collect();
        assert!(steps.iter().all(|&s| s > 0.0), "{robot}: {steps:?}");
        let ratio = steps[2] / steps[0];
        let m = &r.model;
        let got = [
            format!("{} / {} / {}", m.node_count(), m.bars.len(), m.hinges.len()),
            format!("{:.1} g", r.loads.mass * 1e3),
            step_mm(steps[0]),
            step_mm(steps[1]),
            step_mm(steps[2]),
            format!("{ratio:.2}"),
        ];
        let row = common::doc::row(ROBOT_TABLE, robot);
        assert_eq!(row[1..], got, "docs/validation.md, robot table, {robot}");
    }
}

#[test]
fn problem_files_use_the_best_hole_pair() {
    // the rule of the problem files: among the candidate pairs, the largest forward step at
    // the problem's payload (20 x). A pair whose gait does not solve is no candidate (the
    // count of such pairs is part of the record: it changes when the solver does)
    let expected_failures = [("cube", 0), ("walker", 0), ("crawler", 0), ("dog", 0)];
    // the legged robots' pairs that step further at 70 x than at 0 x (docs/validation.md)
    let (mut legged, mut further) = (0, 0);
    for (robot, failures) in expected_failures {
        let p = problem(robot);
        assert_eq!(p.actuators.len(), 1, "{robot}: one mirrored SMA spec");
        let weave = p.robot.build().unwrap();
        let base = Robot::assemble(weave.clone(), &[], &p.load, &p.solver.form_finding).unwrap();
        let mut best: Option<(f64, HoleRef, HoleRef)> = None;
        let mut failed = Vec::new();
        let pairs = candidate_pairs(&weave, &base);
        for (ha, hb, _) in &pairs {
            let r = with_pair(&base, ha, hb);
            if robot != "cube" {
                let at = |q: f64| step_of(&p, &r.with_payload(q).unwrap());
                legged += 1;
                further += usize::from(at(70.0) > at(0.0));
            }
            match walk(&r, &p.gait, &p.solver.equilibrium) {
                Ok(w) => {
                    let s = w.motion().step;
                    if best.as_ref().is_none_or(|b| s > b.0) {
                        best = Some((s, ha.clone(), hb.clone()));
                    }
                }
                Err(e) => failed.push(format!("{ha} - {hb}: {e}")),
            }
        }
        assert_eq!(failed.len(), failures, "{robot}: pairs whose gait fails: {failed:#?}");
        let (step, from, to) = best.unwrap();
        assert!(step > 0.0, "{robot}: no pair walks forward");
        let spec = &p.actuators[0];
        assert!(
            (spec.from == from && spec.to == to) || (spec.from == to && spec.to == from),
            "{robot}: the best of {} pairs is {from} - {to} ({:.4} mm), the problem file has {} - {}",
            pairs.len(), step * 1e3, spec.from, spec.to
        );
    }
    let text = common::doc::validation_doc().replace("\n  ", " ");
    let claim = format!(
        "{further} of the {legged} candidate SMA pairs of the walker, crawler and dog step further"
    );
    assert!(text.contains(&claim), "docs/validation.md should say {claim:?}");
}

#[test]
fn one_actuation_increment_gives_the_steps_of_four() {
    // the SMA ramp of each half cycle in one Newton solve (the default) or in four
    // increments: the same equilibria, so the same steps (the plain ramp's tolerance); the
    // table of docs/validation.md ("SMA ramp increments"): steps and iteration counts as
    // printed, the relative difference below the doc's 1e-7 and at its printed order of
    // magnitude (its digits are round-off of the machine that printed them)
    let header = "| robot | payload (x self-weight) | step, 1 increment (mm) |";
    for robot in ["corner", "cube", "walker", "crawler", "dog"] {
        let mut p = problem(robot);
        assert_eq!(p.gait.actuation_increments, 1, "{robot}: the default");
        let r = assemble(&p);
        let rows: Vec<Vec<String>> =
            common::doc::table(header).into_iter().filter(|row| row[0] == robot).collect();
        assert_eq!(rows.len(), 2, "{robot}: rows at 0 and 70 x");
        for (payload, row) in [0.0, 70.0].into_iter().zip(&rows) {
            assert_eq!(row[1], format!("{payload}"));
            let loaded = r.with_payload(payload).unwrap();
            let mut out = Vec::new();
            for increments in [1, 4] {
                p.gait.actuation_increments = increments;
                let w = walk(&loaded, &p.gait, &p.solver.equilibrium).unwrap();
                out.push((w.motion().step, w.iterations()));
            }
            let ((one, i1), (four, i4)) = (out[0], out[1]);
            let rel = (one - four).abs() / four.abs();
            assert!(rel < 1e-7, "{robot} at {payload} x: step {one} (1 increment) vs {four} (4)");
            let what = format!("docs/validation.md, SMA ramp increments, {robot} at {payload} x");
            assert_eq!(row[2], format!("{:.6}", one * 1e3), "{what}");
            assert_eq!(row[3], format!("{:.6}", four * 1e3), "{what}");
            assert_eq!(row[5], format!("{i1} / {i4}"), "{what}");
            let printed: f64 = row[4].parse().unwrap();
            assert!(
                rel < 10.0 * printed && rel > 0.1 * printed,
                "{what}: relative difference {rel:.1e} vs {printed:e}"
            );
        }
    }
}

#[test]
fn the_cube_step_is_set_by_the_weave_shear_factor() {
    // docs/validation.md: the cube's step at 20 x for softer trellis shear, with the problem
    // file's holes (regression values of this model)
    let text = common::doc::validation_doc().replace("\n  ", " ");
    let steps: Vec<String> = [0.1, 0.05, 0.01]
        .iter()
        .map(|&f| {
            let mut p = problem("cube");
            if let RobotSpec::Cube(spec) = &mut p.robot {
                spec.weave.calibration.weave_shear_factor = f;
            }
            assert_eq!(p.load.payload, 20.0);
            format!("{:.4} mm at f = {f}", step_of(&p, &assemble(&p)) * 1e3)
        })
        .collect();
    let claim = format!("steps at 20 x: {}, backward;", steps.join(", "));
    assert!(text.contains(&claim), "docs/validation.md should say {claim:?}");
}
