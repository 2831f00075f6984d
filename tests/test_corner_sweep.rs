//! Goal: the step of the paper's woven corner against the payload (`activeweave sweep`, the
//! problem file's payloads 0 to 70 x self-weight) at m = 1 and m = 4, and the crushing loads
//! at m = 1, as docs/validation.md tabulates them ("Step size against payload", "Crushing"):
//! every cell at its printed precision. Regression values of this model; the paper's
//! observation (the step falls by about 2/3) is compared in the doc, not asserted.

mod common;

use activeweave::robot::step_vs_payload;
use activeweave::scene::{Problem, RobotSpec};
use common::doc;

const TABLE: &str = "| payload (x self-weight) |";

fn corner(m: usize) -> Problem {
    let mut p = Problem::default_corner();
    if let RobotSpec::Corner(spec) = &mut p.robot {
        spec.refinement = m;
    }
    p
}

#[test]
fn step_against_payload_of_the_docs() {
    let payloads = Problem::default_corner().sweep.payloads;
    let printed: Vec<String> = payloads.iter().map(|p| format!("{p}")).collect();
    let doc_text = doc::validation_doc();
    let head = doc_text.lines().find(|l| l.starts_with(TABLE)).expect("the sweep table");
    let cells: Vec<&str> = head.trim_matches('|').split('|').map(str::trim).collect();
    assert_eq!(cells[1..], printed, "the doc's payloads are the problem file's");
    for m in [1, 4] {
        let p = corner(m);
        let robot = p.assemble_robot().unwrap();
        let points: Vec<_> = step_vs_payload(&robot, &payloads, &p.gait, &p.solver.equilibrium)
            .into_iter()
            .map(|r| r.unwrap_or_else(|e| panic!("m = {m}: {e}")))
            .collect();
        let steps: Vec<String> = points.iter().map(|q| format!("{:.3}", q.step * 1e3)).collect();
        let heights: Vec<String> =
            points.iter().map(|q| format!("{:.1}", q.loaded_height * 1e3)).collect();
        let row = doc::row(TABLE, &format!("step (mm), m = {m}"));
        assert_eq!(row[1..], steps, "m = {m}: steps");
        let row = doc::row(TABLE, &format!("loaded apex height (mm), m = {m}"));
        assert_eq!(row[1..], heights, "m = {m}: loaded apex heights");
    }
}

#[test]
fn crushing_loads_at_m_1() {
    let p = corner(1);
    let robot = p.assemble_robot().unwrap();
    let points: Vec<_> =
        step_vs_payload(&robot, &[100.0, 300.0, 1300.0], &p.gait, &p.solver.equilibrium)
            .into_iter()
            .map(|r| r.unwrap())
            .collect();
    let text = doc::validation_doc().replace('\n', " ");
    let claim = format!(
        "carries 1300 x ({:.0} N) with the apex still at {:.1} mm (100 x: {:.1} mm, 300 x: {:.1} mm;",
        points[2].payload,
        points[2].loaded_height * 1e3,
        points[0].loaded_height * 1e3,
        points[1].loaded_height * 1e3
    );
    assert!(text.contains(&claim), "docs/validation.md should say {claim:?}");
}

#[test]
fn the_decline_depends_on_the_holes() {
    // docs/validation.md: at m = 1 the step falls by 94% from 0 to 70 x; with the other
    // forward pair next to the default (xy [0, 4] - zx [2, 2]) by 75%
    use activeweave::robot::HoleRef;
    let text = doc::validation_doc().replace('\n', " ");
    let mut p = corner(1);
    for alternative in [false, true] {
        if alternative {
            p.actuators[0].from = HoleRef::grid("xy", 0, 4);
            p.actuators[0].to = HoleRef::grid("zx", 2, 2);
        }
        let robot = p.assemble_robot().unwrap();
        let s: Vec<f64> = step_vs_payload(&robot, &[0.0, 70.0], &p.gait, &p.solver.equilibrium)
            .into_iter()
            .map(|r| r.unwrap().step)
            .collect();
        let claim = format!(
            "by {:.0}% ({:.2} to {:.2} mm)",
            100.0 * (1.0 - s[1] / s[0]),
            s[0] * 1e3,
            s[1] * 1e3
        );
        assert!(text.contains(&claim), "docs/validation.md should say {claim:?}");
    }
}
