//! The crush and the extreme payloads (issue 13, items 3 and 4): the payload on a rigid tray
//! ramped to 1300 x self-weight with ground contact ends in an equilibrium or a typed stop,
//! never NaN; tiny (1e-6 x) and huge (1e4 x) payloads on the tray and as nodal loads.

use activeweave::contact::ContactError;
use activeweave::robot::crush::Control;
use activeweave::robot::{
    crush, walk, Crush, CrushSettings, CrushStop, LoadSpec, Robot, RobotError, TrayKind,
};
use activeweave::scene::Problem;
use activeweave::solve::SolveError;

mod common;
use common::doc;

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
    assert_crush_table(&c);
}

/// The m = 1 crush table of docs/validation.md: each column's payload (at the precision the
/// header prints it) is a level of `c`, and its apex height, lowest non-foot node (mm, two
/// decimals) and count of non-foot nodes on the ground are that level's.
fn assert_crush_table(c: &Crush) {
    let header = "| payload (x) | 1.43 |";
    let doc = doc::validation_doc();
    let line = doc.lines().find(|l| l.starts_with(header)).expect("the crush table");
    let cells = |l: &str| -> Vec<String> {
        l.trim().trim_matches('|').split('|').map(|c| c.trim().to_string()).collect()
    };
    let payloads = cells(line);
    let rows = doc::table(header);
    let [apex, lowest, ground] =
        ["apex height (mm)", "lowest non-foot node", "nodes on the ground"]
            .map(|name| rows.iter().find(|r| r[0].starts_with(name)).expect(name).clone());
    for (k, cell) in payloads.iter().enumerate().skip(1) {
        let decimals = cell.split('.').nth(1).map_or(0, str::len);
        let p = c
            .points
            .iter()
            .find(|p| format!("{:.*}", decimals, p.multiple) == *cell)
            .unwrap_or_else(|| panic!("no crush level at {cell} x: {:?}", c.points));
        let got = [
            format!("{:.2}", p.apex_height * 1e3),
            format!("{:.2}", p.min_gap * 1e3),
            p.ground_contacts.to_string(),
        ];
        assert_eq!(
            got,
            [apex[k].clone(), lowest[k].clone(), ground[k].clone()],
            "the crush table at {cell} x: {p:?}"
        );
    }
}

/// The refined corner (m = 4, 1261 nodes) to the paper's 25 x "without significant
/// deformation": load control reaches it in equilibrium. The model's finding, pinned at the
/// precision docs/validation.md prints it: the apex has dropped 7.3 mm of its 60.8 mm (12 %).
#[test]
fn crush_of_the_corner_at_m4_to_25x_ends_in_equilibrium_with_the_apex_well_down() {
    let (_, r) = corner(4);
    let c = crush(&r, &CrushSettings { to: 25.0, levels: 9, ..Default::default() }).expect("m4");
    check_points(&c);
    assert_eq!(c.stop, CrushStop::Reached, "{}", c.stop.describe());
    let last = c.points.last().expect("points");
    assert_eq!(last.multiple, 25.0);
    let drop = format!("{:.1} mm by 25 x", (c.rest_apex - last.apex_height) * 1e3);
    assert_eq!(drop, "7.3 mm by 25 x", "{last:?}");
    let doc = doc::validation_doc().replace('\n', " ");
    assert!(doc.contains(&format!("**{drop}**")), "docs/validation.md should say {drop:?}");
}

#[test]
fn tilting_tray_on_the_corners_apex_tips_at_six_times_the_weight() {
    // the tilting tray rests on the apex alone and tips (tests/test_rigid_tray.rs): the
    // crush names it at the first level it cannot hold, 6.0046 x, after one equilibrium
    let (_, r) = corner(1);
    let s = CrushSettings { tilts: true, levels: 4, ..CrushSettings::default() };
    let c = crush(&r, &s).expect("crush");
    let CrushStop::Tipped { at, detail } = &c.stop else { panic!("{}", c.stop.describe()) };
    assert!((at - 6.004624).abs() < 1e-6, "tipped at {at} x");
    assert!(detail.contains("at lambda = 1.000000: slope 0.253 exceeds 0.25"), "{detail}");
    assert_eq!(c.points.len(), 1, "{:?}", c.points);
    let p = &c.points[0];
    assert_eq!((p.multiple, p.ground_contacts, p.tray_contacts), (*at, 0, 1), "{p:?}");
    assert_eq!(format!("{:.2} mm", p.apex_height * 1e3), "58.06 mm", "{p:?}");
}

#[test]
fn tiny_payload_on_the_tray_stalls_the_contact_newton_today() {
    // 1e-6 x on the tray: the contact Newton stalls on the nearly weightless tray, whose
    // contact force (2.8e-4 N cap) is below the solve's noise (docs/robustness.md). Pinned as
    // it happens: the typed no-convergence with its numbers, the one point before it finite.
    // When the contact solver handles it (issue 34), this becomes the comparison with the
    // unloaded corner (apex within 1e-6 x the sink from 0 to 1 x).
    let (_, r) = corner(1);
    let tiny = crush(&r, &CrushSettings { to: 1e-6, ..CrushSettings::default() }).expect("tiny");
    let CrushStop::NotConverged { at, chatter, detail } = &tiny.stop else {
        panic!("{}", tiny.stop.describe())
    };
    assert_eq!((*at, *chatter), (6.25e-8, true), "{detail}");
    for part in ["residual 2.848e-7 N", "0 node(s) in contact", "after 400 iterations"] {
        assert!(detail.contains(part), "{part:?} in {detail}");
    }
    assert_eq!(tiny.points.len(), 1, "{:?}", tiny.points);
    let q = &tiny.points[0];
    assert_eq!((q.multiple, q.tray_contacts), (6.25e-8, 0), "{q:?}");
    assert_eq!(format!("{:.3} mm", q.apex_height * 1e3), "58.499 mm", "{q:?}");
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
fn tiny_payload_on_the_level_tray_stops_typed_in_the_relaxed_shape() {
    // the walk with 1e-6 x on a level rigid tray: the relaxed shape under load stalls in the
    // contact Newton at 11/128 of its ramp, a separated tray pair still carrying 8.1e-9 N
    // (docs/robustness.md). Pinned as it happens, with its numbers.
    let (p, r) = corner(1);
    let level = LoadSpec { tray: TrayKind::Rigid, tray_tilts: Some(false), ..r.load.clone() };
    let tray = r.with_load(&level).and_then(|t| t.with_payload(1e-6)).expect("rigid tray");
    let e = walk(&tray, &p.gait, &p.solver.equilibrium).expect_err("stalls today");
    let RobotError::Contact { stage, source: ContactError::NotConverged(d) } = &e else {
        panic!("{e}")
    };
    assert_eq!(*stage, "relaxed shape under load");
    assert_eq!((d.lambda, d.iteration), (0.0859375, 60), "{d:?}");
    assert!(d.reason.contains("a separated pair carries 8.082e-9 N"), "{}", d.reason);
    assert!(d.residuals.iter().all(|r| r.is_finite()), "{d:?}");
}

#[test]
fn huge_payload_rests_on_the_ground_on_the_tray_and_snaps_through_as_nodal_loads() {
    // 1e4 x self-weight: on the tray with ground contact (the crush) the corner comes down
    // onto the ground and carries it in equilibrium; as nodal loads without contact (the
    // walk's load ramp) it passes a limit point at 8 % of the ramp, a hinge folding through
    // itself, and the walk stops typed with the hinge named
    let (p, r) = corner(1);
    let s = CrushSettings { to: 1e4, levels: 12, ..CrushSettings::default() };
    let c = crush(&r, &s).expect("crush");
    check_points(&c);
    assert_eq!(c.stop, CrushStop::Reached, "{}", c.stop.describe());
    assert_eq!(c.points.len(), 12);
    let last = c.points.last().expect("points");
    assert_eq!((last.multiple, last.ground_contacts), (1e4, 45), "{last:?}");
    assert_eq!(format!("{:.2} mm", last.apex_height * 1e3), "21.09 mm", "{last:?}");
    let heavy = r.with_payload(1e4).expect("1e4 x");
    let e = walk(&heavy, &p.gait, &p.solver.equilibrium).expect_err("snaps through");
    let RobotError::Solve { stage, source: SolveError::SnapThrough { lambda, reason, .. } } = &e
    else {
        panic!("{e}")
    };
    assert_eq!(*stage, "relaxed shape under load");
    assert_eq!(format!("{lambda:.6}"), "0.079701", "{e}");
    let hinge = "hinge 199 (nodes [53, 49, 54, 55]) folded through 0 = 2 pi";
    assert!(reason.contains(hinge), "{reason}");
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
