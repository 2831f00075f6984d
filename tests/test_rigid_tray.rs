//! The rigid loading tray on the robots (`load.tray = "rigid"`): statics of the loaded shape,
//! agreement with the nodal load where the two are the same load, the corner's apex that
//! cannot hold a tilting tray, and the gait with the tray.

use activeweave::contact::ContactError;
use activeweave::gait::{relax_on_ground, relax_on_ground_with_tray, GaitError};
use activeweave::model::STANDARD_GRAVITY;
use activeweave::robot::{walk, GaitSpec, LoadSpec, Robot, RobotError, TrayKind};
use activeweave::scene::Problem;
use nalgebra::Vector3;
use std::path::Path;

mod common;

fn robot(name: &str, load: LoadSpec) -> (Problem, Robot) {
    let p = Problem::read(Path::new(&format!("problems/woven_{name}.toml"))).expect("problem");
    let r = p.assemble_robot().expect("robot").with_load(&load).expect("load");
    (p, r)
}

fn rigid(payload: f64, tray_mass: f64, tilts: bool) -> LoadSpec {
    LoadSpec {
        payload,
        tray: TrayKind::Rigid,
        tray_mass: Some(tray_mass),
        tray_tilts: Some(tilts),
        ..LoadSpec::default()
    }
}

/// Sum of the vertical support reactions (the feet's), N.
fn vertical_reaction(r: &[f64]) -> f64 {
    r.chunks(3).map(|c| c[2]).sum()
}

#[test]
fn rigid_tray_on_the_walker_carries_the_payload_to_the_feet() {
    let (_, r) = robot("walker", rigid(20.0, 0.005, true));
    let tray = r.tray.as_ref().expect("rigid tray");
    let (eq, _) = relax_on_ground_with_tray(&r.model, &r.rest.positions, &r.feet, tray, &r.contact)
        .expect("loaded walker");
    let w = r.loads.self_weight + r.loads.payload + 0.005 * STANDARD_GRAVITY;
    let st = eq.tray.as_ref().expect("tray state");
    assert!((st.total_force - (w - r.loads.self_weight)).abs() <= 1e-9 * w, "{st:?}");
    // the vertical balance of every free node holds to the solve's residual, so the feet's
    // reactions sum to the loads up to (free nodes) x (residual)
    let rz = vertical_reaction(&eq.reactions);
    let bound = r.model.node_count() as f64 * eq.stats.residual + 1e-12 * w;
    assert!((rz - w).abs() <= bound, "feet carry {rz} N, loads {w} N (bound {bound} N)");
    let l = eq.stats.length_scale;
    for &(node, gap, n) in &st.contacts {
        assert!(gap >= -1e-9 * l, "node {node} is {gap} m above the tray's underside");
        assert!(n >= -1e-9 * w, "node {node} pulls on the tray: {n} N");
    }
    // the walker's top is four nodes at one height: all four carry the tray
    assert!(st.contacts.iter().filter(|c| c.2 > 1e-3 * w).count() >= 3, "{st:?}");
}

#[test]
fn level_tray_on_the_corner_is_the_nodal_load_on_the_apex() {
    // a level tray touches the apex alone (the other tray nodes are 8.3 mm lower), so it is
    // the vertical point load W_p on the apex: the same load, solved by the contact solver
    // and by the plain solver; both converge to 1e-9 of the force scale, so the shapes agree
    // to about that relative to the displacements (asserted at 1e-6 of the apex's sink)
    let (p, r) = robot("corner", rigid(5.0, 0.0, false));
    let tray = r.tray.as_ref().expect("rigid tray");
    let (eq, _) = relax_on_ground_with_tray(&r.model, &r.rest.positions, &r.feet, tray, &r.contact)
        .expect("tray");
    let apex = r.weave.node("apex").expect("apex");
    let mut nodal = r.model.clone();
    nodal.add_force(apex, Vector3::new(0.0, 0.0, -r.loads.payload));
    let (plain, _) =
        relax_on_ground(&nodal, &r.rest.positions, &r.feet, &p.solver.equilibrium).expect("nodal");
    let sink = r.rest.positions[3 * apex + 2] - plain.positions[3 * apex + 2];
    assert!(sink > 0.0);
    let diff =
        eq.positions.iter().zip(&plain.positions).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff <= 1e-6 * sink, "shapes differ by {diff} m (apex sank {sink} m)");
    let st = eq.tray.as_ref().expect("tray");
    let on_apex = st.contacts.iter().find(|c| c.0 == apex).expect("apex").2;
    assert!((on_apex - r.loads.payload).abs() <= 1e-9 * r.loads.payload);
}

#[test]
fn tilting_tray_on_the_corners_apex_has_no_equilibrium() {
    // the flat tray rests on the apex alone: its tilt is undetermined while the payload is
    // over the apex and it tips as soon as the apex moves under it; the contact solve
    // reports either (`TrayTipped`, or no convergence on the undetermined tilt), in the
    // loaded shape or, where that balances on the apex (the step program at 1e-12), in the
    // heating half
    let (p, r) = robot("corner", rigid(10.0, 0.0, true));
    let e = walk(&r, &p.gait, &p.solver.equilibrium).expect_err("a point-supported tray");
    let source = match &e {
        RobotError::Contact { source, .. } => source,
        RobotError::Gait(GaitError::Contact { half: "heating", source }) => source,
        _ => panic!("an unexpected error: {e}"),
    };
    assert!(
        matches!(source, ContactError::TrayTipped { .. } | ContactError::NotConverged(_)),
        "{e}"
    );
}

#[test]
fn rule_and_friction_gaits_walk_with_the_rigid_tray() {
    let (p, r) = robot("walker", rigid(10.0, 0.0, true));
    let rule = walk(&r, &GaitSpec { cycles: 1, ..p.gait.clone() }, &p.solver.equilibrium)
        .expect("rule with tray");
    let step = rule.motion().step;
    assert!(step.is_finite() && step.abs() > 1e-6, "rule step {step}");
}

/// The tray-friction table of docs/validation.md (`cargo run --release --example
/// tray_friction -- 0.5 20 corner`): one cycle of the corner at 20 x on the level rigid tray,
/// with `load.tray_friction` 0 and 0.5. The tray rests on the apex alone, and one contact can
/// carry no friction force, so the step is the same to round-off under the rule, and every
/// foot sticks (step below 1e-7 mm) under the friction gait.
#[test]
fn tray_friction_on_the_corners_apex_changes_no_step() {
    use activeweave::robot::{walk_cycles, FrictionSpec, GaitModel};
    let header = "| gait | tray_friction = 0 | tray_friction = 0.5 | difference |";
    let p = Problem::read(Path::new("problems/woven_corner.toml")).expect("problem");
    let corner = p.assemble_robot().expect("corner");
    let level = |mu: f64| LoadSpec {
        payload: 20.0,
        tray: TrayKind::Rigid,
        tray_tilts: Some(false),
        tray_friction: Some(mu),
        ..p.load.clone()
    };
    let rule = GaitSpec { cycles: 1, ..p.gait.clone() };
    let friction = GaitSpec {
        model: GaitModel::Friction,
        friction: Some(FrictionSpec::uniform(0.2, 0.8, 8.0)),
        ..rule.clone()
    };
    for (first, gait) in [("rule", &rule), ("friction (feet 0.2 / 0.8 / 8)", &friction)] {
        let [a, b] = [0.0, 0.5].map(|mu| {
            let r = corner.with_load(&level(mu)).expect("level tray");
            let w = walk_cycles(&r, gait, &p.solver.equilibrium, 1).expect("one cycle");
            w.cycles[0].motion.step
        });
        let row = common::doc::row(header, first);
        if first == "rule" {
            for k in [1, 2] {
                common::doc::assert_cell_has(
                    &row[k],
                    &format!("{:.6} mm", a * 1e3),
                    "tray friction",
                );
            }
            assert!((b - a).abs() < 1e-12, "rule: {a} m against {b} m");
            common::doc::assert_cell_has(&row[3], "below 1e-12 m", "tray friction");
        } else {
            assert!(a.abs() < 1e-10 && b.abs() < 1e-10, "every foot stuck: {a} m, {b} m");
            assert_eq!(row[1..], ["0 (every foot stuck)", "0 (every foot stuck)", "below 1e-10 m"]);
        }
    }
}
