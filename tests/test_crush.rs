//! The crush and the extreme payloads (issue 13, items 3 and 4): the payload on a rigid tray
//! ramped to 1300 x self-weight with ground contact ends in an equilibrium or a typed stop,
//! never NaN; tiny (1e-6 x) and huge (1e4 x) payloads on the tray and as nodal loads.

use activeweave::contact::ContactError;
use activeweave::gait::relax_on_ground;
use activeweave::robot::crush::Control;
use activeweave::robot::{
    crush, walk, Crush, CrushSettings, CrushStop, LoadSpec, Robot, RobotError, TrayKind,
};
use activeweave::scene::Problem;

fn corner(m: usize) -> (Problem, Robot) {
    let mut p = Problem::default_corner();
    p.robot = p.robot.with_refinement(m);
    let r = p.assemble_robot().expect("corner");
    (p, r)
}

/// Every recorded number finite, no node below the ground beyond the contact solver's
/// penetration tolerance (1e-9 of the model size; 1e-9 m is far above it for a 0.1 m
/// corner), load-controlled levels increasing.
fn check_points(c: &Crush) {
    assert!(!c.points.is_empty(), "no equilibrium recorded: {:?}", c.stop);
    for p in &c.points {
        let v = [p.multiple, p.tray_height, p.apex_height, p.min_gap];
        assert!(v.iter().all(|x| x.is_finite()), "{p:?}");
        assert!(p.min_gap >= -1e-9, "a node below the ground: {p:?}");
        assert!(p.tray_contacts >= 1, "the tray touches nothing: {p:?}");
    }
    let loads: Vec<f64> =
        c.points.iter().filter(|p| p.control == Control::Load).map(|p| p.multiple).collect();
    assert!(loads.windows(2).all(|w| w[1] > w[0]), "levels not increasing: {loads:?}");
}

#[test]
fn crush_of_the_corner_at_m1_reaches_1300x_resting_on_the_ground() {
    let (_, r) = corner(1);
    let c = crush(&r, &CrushSettings::default()).expect("crush");
    check_points(&c);
    // at m = 1 the corner carries 1300 x by load control (docs/validation.md): the last
    // level is the final load, the structure has come down onto the ground
    assert_eq!(c.stop, CrushStop::Reached, "{}", c.stop.describe());
    let last = c.points.last().expect("points");
    assert_eq!(last.multiple, 1300.0);
    assert!(last.ground_contacts > 0, "nothing rests on the ground at 1300 x: {last:?}");
    // the level tray touches the apex: tray height = apex height to the solver's tolerance
    assert!((last.tray_height - last.apex_height).abs() <= 1e-9, "{last:?}");
    // loaded: the apex sinks with the load, and stays above the ground
    let first = &c.points[0];
    assert!(last.apex_height < first.apex_height && last.apex_height > 0.0, "{first:?} {last:?}");
}

/// The refined corner (m = 4, 1261 nodes) to the paper's 25 x "without significant
/// deformation": load control reaches it in equilibrium. The model's finding, flagged here if
/// it changes: the apex has dropped about 7.3 mm of its 60.8 mm (12 %; docs/robustness.md).
#[test]
fn crush_of_the_corner_at_m4_to_25x_ends_in_equilibrium_with_the_apex_well_down() {
    let (_, r) = corner(4);
    let c = crush(&r, &CrushSettings { to: 25.0, levels: 9, ..Default::default() }).expect("m4");
    check_points(&c);
    assert_eq!(c.stop, CrushStop::Reached, "{}", c.stop.describe());
    let last = c.points.last().expect("points");
    assert_eq!(last.multiple, 25.0);
    let drop = c.rest_apex - last.apex_height;
    assert!((6e-3..9e-3).contains(&drop), "apex drop {drop:.4e} m at 25 x: {last:?}");
}

#[test]
fn tilting_tray_on_the_corners_apex_stops_with_a_typed_reason() {
    // the tilting tray rests on the apex alone and tips (tests/test_rigid_tray.rs): the
    // crush names it instead of returning garbage
    let (_, r) = corner(1);
    let s = CrushSettings { tilts: true, levels: 4, ..CrushSettings::default() };
    let c = crush(&r, &s).expect("crush");
    assert!(
        matches!(c.stop, CrushStop::Tipped { .. } | CrushStop::NotConverged { .. }),
        "{}",
        c.stop.describe()
    );
    for p in &c.points {
        assert!(p.apex_height.is_finite() && p.tray_height.is_finite(), "{p:?}");
    }
}

#[test]
fn tiny_payload_on_the_tray_is_the_unloaded_corner_or_a_typed_stop() {
    // 1e-6 x on the tray against the self-weight alone (tray = "nodes", payload 0, solved by
    // the plain Newton): the response is linear in the payload near zero, so the apex heights
    // differ by about 1e-6 times the sink per unit multiple, ~5e-11 m; both solves converge
    // to 1e-9 of the force scale. Bound: 1e-6 x the apex sink from 0 to 1 x, plus 1e-12 m.
    // Today the contact Newton stalls on the nearly weightless tray (docs/robustness.md):
    // then the stop must be the typed no-convergence with finite points, never NaN.
    let (p, r) = corner(1);
    let tiny = crush(&r, &CrushSettings { to: 1e-6, ..CrushSettings::default() }).expect("tiny");
    for q in &tiny.points {
        // plate probe points stay within one level increment past the target
        assert!(q.apex_height.is_finite() && q.multiple <= 2e-6, "{q:?}");
    }
    match &tiny.stop {
        CrushStop::Reached => {
            let one =
                crush(&r, &CrushSettings { to: 1.0, ..CrushSettings::default() }).expect("1 x");
            let unloaded = r.with_payload(0.0).expect("unloaded");
            let (relaxed, _) =
                relax_on_ground(&unloaded.model, &r.rest.positions, &r.feet, &p.solver.equilibrium)
                    .expect("unloaded corner");
            let apex = r.weave.node("apex").expect("apex");
            let z0 = relaxed.positions[3 * apex + 2];
            let zt = tiny.points.last().expect("points").apex_height;
            let z1 = one.points[0].apex_height;
            let bound = 1e-6 * (z0 - z1).abs() + 1e-12;
            assert!(z0 > z1, "1 x does not sink the apex: {z0} vs {z1}");
            assert!((zt - z0).abs() <= bound, "tiny {zt} m, unloaded {z0} m (bound {bound:e} m)");
        }
        CrushStop::NotConverged { detail, .. } => assert!(detail.contains("did not converge")),
        other => panic!("unexpected stop of a 1e-6 x crush: {}", other.describe()),
    }
}

#[test]
fn tiny_nodal_payload_step_equals_the_unloaded_step() {
    // the step of the walk with 1e-6 x (nodal payload) against 0 x: the step is smooth in the
    // payload, so the difference is ~1e-6 |ds/dp|, with |ds/dp| of the order of
    // |s(1) - s(0)| (the step changes by a fraction of itself over tens of x,
    // docs/validation.md): bound 10 x 1e-6 |s(1) - s(0)| plus the walk's own noise, 1e-9 of
    // the step (the gait solves converge to 1e-9 of the force scale)
    let (p, r) = corner(1);
    let step = |payload: f64| {
        let r = r.with_payload(payload).expect("payload");
        let s = walk(&r, &p.gait, &p.solver.equilibrium).expect("walk").motion().step;
        assert!(s.is_finite());
        s
    };
    let (s0, s1, st) = (step(0.0), step(1.0), step(1e-6));
    let bound = 10.0 * 1e-6 * (s1 - s0).abs() + 1e-9 * s0.abs();
    assert!(s1 != s0, "1 x does not change the step");
    assert!((st - s0).abs() <= bound, "step {st} m vs unloaded {s0} m, bound {bound:e} m");
}

#[test]
fn tiny_payload_on_the_level_tray_walks_or_stops_typed() {
    // the walk with 1e-6 x on a level rigid tray: today the relaxed shape under load stalls
    // in the contact Newton (docs/robustness.md); it must be the typed error, or a step
    // equal to the unloaded one as above
    let (p, r) = corner(1);
    let level = LoadSpec { tray: TrayKind::Rigid, tray_tilts: Some(false), ..r.load.clone() };
    let tray = r.with_load(&level).and_then(|t| t.with_payload(1e-6)).expect("rigid tray");
    match walk(&tray, &p.gait, &p.solver.equilibrium) {
        Ok(w) => {
            let s0 = walk(&r.with_payload(0.0).expect("0 x"), &p.gait, &p.solver.equilibrium)
                .expect("walk")
                .motion()
                .step;
            let st = w.motion().step;
            assert!((st - s0).abs() <= 1e-6 * s0.abs(), "tray step {st} vs unloaded {s0}");
        }
        Err(RobotError::Contact { source: ContactError::NotConverged(d), .. }) => {
            assert!(d.residuals.iter().all(|r| r.is_finite()), "{d:?}");
        }
        Err(e) => panic!("unexpected error: {e}"),
    }
}

#[test]
fn huge_payload_ends_in_an_equilibrium_or_a_typed_error() {
    // 1e4 x self-weight: on the tray with ground contact (the crush), and as nodal loads
    // without contact (the walk's load ramp). Neither may panic or return NaN.
    let (p, r) = corner(1);
    let s = CrushSettings { to: 1e4, levels: 12, ..CrushSettings::default() };
    let c = crush(&r, &s).expect("crush");
    check_points(&c);
    if c.stop == CrushStop::Reached {
        assert_eq!(c.points.last().expect("points").multiple, 1e4);
    }
    assert!(c.carried() >= 1300.0, "carried only {} x: {}", c.carried(), c.stop.describe());
    let heavy = r.with_payload(1e4).expect("1e4 x");
    match walk(&heavy, &p.gait, &p.solver.equilibrium) {
        Ok(w) => assert!(w.motion().step.is_finite()),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

#[test]
fn bad_crush_settings_are_refused_by_name() {
    let (_, r) = corner(1);
    for (s, key) in [
        (CrushSettings { to: f64::NAN, ..CrushSettings::default() }, "crush.to"),
        (CrushSettings { to: -1.0, ..CrushSettings::default() }, "crush.to"),
        (CrushSettings { levels: 0, ..CrushSettings::default() }, "crush.levels"),
        (CrushSettings { plate_step: 0.0, ..CrushSettings::default() }, "crush.plate_step"),
    ] {
        let e = crush(&r, &s).expect_err("bad settings");
        assert!(e.to_string().contains(key), "{e}");
    }
}

#[test]
fn crush_command_writes_the_table_csv_and_charts() {
    let dir = std::env::temp_dir().join(format!("activeweave-crush-{}", std::process::id()));
    let exe = env!("CARGO_BIN_EXE_activeweave");
    let out = std::process::Command::new(exe)
        .args(["crush", "--to", "4", "--levels", "2", "--out"])
        .arg(&dir)
        .output()
        .expect("run");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text} {}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("end          equilibrium at the final load"), "{text}");
    let csv = std::fs::read_to_string(dir.join("crush.csv")).expect("csv");
    assert!(csv.starts_with("payload_multiple,tray_height_m,apex_height_m"), "{csv}");
    assert_eq!(csv.lines().count(), 3, "{csv}");
    for f in ["crush.png", "crush.svg"] {
        assert!(dir.join(f).metadata().expect(f).len() > 0);
    }
    let bad = std::process::Command::new(exe).args(["crush", "--to", "-1"]).output().expect("run");
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("crush.to"));
    std::fs::remove_dir_all(&dir).ok();
}

/// The contact Newton's steps on the last active set (`[solver.contact] reuse_active_set`,
/// on by default) are the step programs' minimizers: the crush to 1300 x on the level tray
/// passes through the same levels, heights and contacts without them.
#[test]
fn crush_with_and_without_the_steps_on_the_last_active_set_agree() {
    let (_, with) = corner(1);
    let mut without = with.clone();
    without.contact.reuse_active_set = false;
    let settings = CrushSettings { levels: 12, ..CrushSettings::default() };
    let (a, b) =
        (crush(&with, &settings).expect("crush"), crush(&without, &settings).expect("crush"));
    assert_eq!(a.stop, CrushStop::Reached, "{}", a.stop.describe());
    assert_eq!(a.points.len(), b.points.len());
    for (p, q) in a.points.iter().zip(&b.points) {
        assert_eq!(
            (p.multiple, p.ground_contacts, p.tray_contacts),
            (q.multiple, q.ground_contacts, q.tray_contacts)
        );
        assert!((p.apex_height - q.apex_height).abs() <= 1e-9, "{p:?} vs {q:?}");
        assert!((p.tray_height - q.tray_height).abs() <= 1e-9, "{p:?} vs {q:?}");
    }
}
