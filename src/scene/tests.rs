//! Unit tests of the mapping from problem files to models: the embedded default is the
//! problem file, each file builds its generator with the counts of its element formula, the
//! SMAs land on the named holes and their mirror images, and the loads sum to the payload
//! plus the self-weight.

use super::*;
use crate::model::{node_position, STANDARD_GRAVITY};
use crate::robot::resolve_hole;
use std::path::Path;

fn read(name: &str) -> Problem {
    let path = format!("{}/problems/woven_{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Problem::read(Path::new(&path)).unwrap()
}

#[test]
fn the_embedded_default_is_the_corner_problem_file() {
    assert_eq!(Problem::default_corner(), read("corner"));
}

#[test]
fn problem_files_map_to_their_models() {
    // (robot, generator, nodes / bars / hinges: the counts of docs/validation.md, derived
    // by formula in tests/test_modular_robots.rs)
    for (name, counts) in [
        ("corner", (91, 240, 345)),
        ("cube", (98, 288, 480)),
        ("walker", (179, 492, 732)),
        ("crawler", (180, 494, 728)),
        ("dog", (229, 640, 964)),
    ] {
        let p = read(name);
        assert_eq!(p.robot.kind(), name);
        let r = p.assemble_robot().unwrap();
        let m = &r.model;
        assert_eq!((m.node_count(), m.bars.len(), m.hinges.len()), counts, "{name}");
        // the SMAs: the named holes, and their mirror images about the x-z plane
        assert_eq!((p.actuators.len(), m.actuators.len()), (1, 2), "{name}");
        let spec = &p.actuators[0];
        let from = resolve_hole(&r.weave, &spec.from, "from").unwrap();
        let to = resolve_hole(&r.weave, &spec.to, "to").unwrap();
        let x = &r.rest.positions;
        let at = [from, to].map(|n| node_position(x, n));
        for (k, p) in m.actuators[0].end_positions(x).into_iter().enumerate() {
            assert!((p - at[k]).norm() < 1e-15, "{name}: end {k} at its hole");
        }
        let mirrored = m.actuators[1].end_positions(x);
        for (p, q) in m.actuators[0].end_positions(x).into_iter().zip(mirrored) {
            assert!(
                (p.x - q.x).abs() < 1e-9 && (p.y + q.y).abs() < 1e-9 && (p.z - q.z).abs() < 1e-9
            );
        }
        for a in &m.actuators {
            let l = a.length(x);
            assert!(
                (a.installed_length - l).abs() < 1e-15,
                "{name}: installed at the hole distance"
            );
            assert_eq!(a.spring, spec.spring);
        }
        // loads: self-weight plus the payload on the tray, all vertical
        let weight = m.total_mass() * STANDARD_GRAVITY;
        let sum = |axis: usize| -> f64 { m.forces.iter().skip(axis).step_by(3).sum() };
        assert_eq!((sum(0), sum(1)), (0.0, 0.0), "{name}");
        let expected = -(1.0 + p.load.payload) * weight;
        assert!(
            (sum(2) - expected).abs() < 1e-12 * expected.abs(),
            "{name}: {} vs {expected}",
            sum(2)
        );
        let tray = r.weave.set("tray").unwrap();
        for n in 0..m.node_count() {
            let own = -m.masses[n] * STANDARD_GRAVITY;
            let share =
                if tray.contains(&n) { p.load.payload * weight / tray.len() as f64 } else { 0.0 };
            assert!((m.forces[3 * n + 2] - (own - share)).abs() < 1e-15, "{name}: node {n}");
        }
        // the gait names the robot's feet
        for foot in p.gait.heating.iter().chain(&p.gait.cooling) {
            assert!(r.feet.iter().any(|f| &f.name == foot), "{name}: foot {foot}");
        }
    }
}

#[test]
fn range_checks_name_the_key() {
    let text = DEFAULT_PROBLEM.replace("cycles = 2", "cycles = 0");
    let e = Problem::from_toml(&text, Path::new("p.toml")).unwrap_err();
    assert_eq!(e.to_string(), "gait.cycles = 0 is out of range: 1 <= cycles <= 10000");
    let text = DEFAULT_PROBLEM.replace("payload = 20.0 ", "payload = -1.0 ");
    let e = Problem::from_toml(&text, Path::new("p.toml")).unwrap_err();
    assert_eq!(e.to_string(), "load.payload = -1 is out of range: 0 <= payload <= 1000000");
    let text = DEFAULT_PROBLEM.replace("payloads = [0, 10,", "payloads = [0, -10,");
    let e = Problem::from_toml(&text, Path::new("p.toml")).unwrap_err();
    assert_eq!(e.to_string(), "sweep.payloads[1] = -10 is out of range: 0 <= payloads <= 1000000");
}

#[test]
fn tray_and_contact_keys_are_checked() {
    let err = |text: &str| Problem::from_toml(text, Path::new("p.toml")).unwrap_err().to_string();
    let text = DEFAULT_PROBLEM.replace("gravity = true", "gravity = true\ntray_mass = 0.01");
    assert_eq!(
        err(&text),
        "load.tray_mass: only a rigid tray has this key: set load.tray = \"rigid\" or remove it"
    );
    let text = DEFAULT_PROBLEM.replace("gravity = true", "gravity = true\ntray_tilts = false");
    assert_eq!(
        err(&text),
        "load.tray_tilts: only a rigid tray has this key: set load.tray = \"rigid\" or remove it"
    );
    let text = DEFAULT_PROBLEM
        .replace("gravity = true", "gravity = true\ntray = \"rigid\"\ntray_mass = -1");
    assert_eq!(err(&text), "load.tray_mass = -1 is out of range: 0 <= tray_mass <= 1000");
    let text = DEFAULT_PROBLEM.replace("gravity = true", "gravity = true\ntray_friction = 0.5");
    assert_eq!(
        err(&text),
        "load.tray_friction: only a rigid tray has this key: set load.tray = \"rigid\" or remove it"
    );
    for (bad, shown) in [("-0.5", "-0.5"), ("nan", "NaN"), ("inf", "inf")] {
        let text = DEFAULT_PROBLEM.replace(
            "gravity = true",
            &format!("gravity = true\ntray = \"rigid\"\ntray_friction = {bad}"),
        );
        assert_eq!(
            err(&text),
            format!("load.tray_friction = {shown} is out of range: 0 <= tray_friction (finite)")
        );
    }
    let ok = DEFAULT_PROBLEM
        .replace("gravity = true", "gravity = true\ntray = \"rigid\"\ntray_friction = 0.5");
    let p = Problem::from_toml(&ok, Path::new("p.toml")).expect("tray friction");
    assert_eq!(p.load.tray_friction, Some(0.5));
    let text = DEFAULT_PROBLEM.replace("gravity = true", "gravity = true\ntray = \"plate\"");
    assert!(
        err(&text).contains("unknown variant `plate`, expected `nodes` or `rigid`"),
        "{}",
        err(&text)
    );
    let ok = DEFAULT_PROBLEM
        .replace("gravity = true", "gravity = true\ntray = \"rigid\"\ntray_mass = 0.002");
    let p = Problem::from_toml(&ok, Path::new("p.toml")).expect("rigid tray");
    assert_eq!(p.load.tray_mass, Some(0.002));
    let contact = |body: &str| format!("{DEFAULT_PROBLEM}\n[solver.contact]\n{body}\n");
    let p =
        Problem::from_toml(&contact("max_iterations = 80\nincrements = 2"), Path::new("p.toml"))
            .expect("contact settings");
    assert_eq!((p.solver.contact.max_iterations, p.solver.contact.increments), (80, 2));
    assert_eq!(
        err(&contact("relative_tolerance = 0.0")),
        "solver.contact.relative_tolerance = 0 is out of range: 0 < relative_tolerance <= 0.001"
    );
    assert_eq!(
        err(&contact("max_iterations = 0")),
        "solver.contact.max_iterations = 0 is out of range: 1 <= max_iterations <= 1000"
    );
    assert!(err(&contact("tolerance = 1e-9")).contains("unknown field `tolerance`"));
    // the jump of a snap is a solve of snap_iterations iterations: the range of max_iterations
    assert_eq!(
        err(&contact("snap_iterations = 1500")),
        "solver.contact.snap_iterations = 1500 is out of range: 1 <= snap_iterations <= 1000"
    );
    assert_eq!(
        err(&contact("active_set_updates = 1001")),
        "solver.contact.active_set_updates = 1001 is out of range: 0 <= active_set_updates <= 1000"
    );
    assert!(err(&contact("active_set_updates = -1")).contains("invalid value"));
    let equilibrium = |body: &str| format!("{DEFAULT_PROBLEM}\n[solver.equilibrium]\n{body}\n");
    assert_eq!(
        err(&equilibrium("snap_iterations = 0")),
        "solver.equilibrium.snap_iterations = 0 is out of range: 1 <= snap_iterations <= 1000"
    );
}
