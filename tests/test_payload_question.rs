//! Goal: the payload-question table of docs/validation.md ("The payload question with a rigid
//! tray and frictional feet", m = 1), every cell recomputed at its printed precision: the
//! periodic step of the rule and of Coulomb feet, with the payload as nodal loads and on a
//! rigid tray, 0 to 70 x self-weight, for the five robots (`common/payload.rs`, the code
//! `cargo run --release --example payload_question` prints the table with). A failed walk's
//! cell starts with its short form (kind, half of the cycle, ramp reached).

mod common;

use activeweave::contact::ContactStatus;
use common::doc;
use common::payload::{cells, Setup, MU};

/// The m = 1 table (the first of the page with this header; the m = 4 ones add a time).
const TABLE: &str =
    "| robot | payload (x) | rule, nodal | rule, rigid tray | friction, nodal | friction, rigid tray |";

/// Every row of `robot` ("corner (level tray)" for the level tray) against the code.
fn rows_of(robot: &str) {
    let rows: Vec<Vec<String>> =
        doc::table(TABLE).into_iter().filter(|r| r[0].split(' ').next() == Some(robot)).collect();
    assert_eq!(rows.len(), 8, "docs/validation.md: 8 payloads of the {robot}: {rows:?}");
    for row in rows {
        let setup = Setup {
            robot: robot.into(),
            m: 1,
            level: row[0].contains("(level tray)"),
            mu: MU,
            body: None,
        };
        let payload: f64 = row[1].parse().expect("payload");
        let got = cells(&setup, payload);
        for (k, value) in got.iter().enumerate() {
            let what = format!("payload question, {} at {payload} x, column {}", row[0], k + 2);
            let doc = &row[k + 2];
            // a step is the whole cell; a failure's short form starts it, prose may follow
            let same = if value.parse::<f64>().is_ok() {
                doc == value
            } else {
                doc.starts_with(value.as_str())
            };
            assert!(same, "{what}: code {value:?}, doc {doc:?}");
        }
    }
}

#[test]
fn corner_on_a_level_tray() {
    rows_of("corner");
}

#[test]
fn walker() {
    rows_of("walker");
}

#[test]
fn crawler() {
    rows_of("crawler");
}

#[test]
fn dog() {
    rows_of("dog");
}

#[test]
fn cube() {
    rows_of("cube");
}

/// The unloaded corner's friction cell ("NotPeriodic" at the default 20 cycles): given room,
/// the walk settles. For 23 cycles both back feet stick while cooling (the rule's pattern)
/// and the steps fall from 0.9835 to 0.7187 mm; from cycle 24 the back feet slide while
/// cooling and the gait is periodic at once, 0.7007 mm a cycle (the rule: 0.7132 mm).
#[test]
fn unloaded_corner_with_ratchet_feet_settles_when_its_back_feet_start_to_slide() {
    use activeweave::robot::{walk, FrictionSpec, GaitModel, GaitSpec};
    let p = common::robot_problem("corner");
    let robot = p.assemble_robot().unwrap().with_payload(0.0).unwrap();
    let [f, b, l] = MU;
    let gait = GaitSpec {
        model: GaitModel::Friction,
        friction: Some(FrictionSpec::uniform(f, b, l)),
        max_cycles: 40,
        ..p.gait.clone()
    };
    let w = walk(&robot, &gait, &p.solver.equilibrium).expect("settles within 40 cycles");
    assert_eq!((w.orbit.period, w.orbit.transient, w.cycles.len()), (1, 23, 24));
    assert_eq!(format!("{:.4}", w.motion().step * 1e3), "0.7007");
    let stuck_cooling = |k: usize| {
        let halves = w.cycles[k].friction.as_ref().expect("friction halves");
        halves.cooling.iter().filter(|s| s.status == ContactStatus::Sticking).count()
    };
    assert!((0..23).all(|k| stuck_cooling(k) == 2), "both back feet stick in cycles 1-23");
    assert_eq!(stuck_cooling(23), 0, "cycle 24 cools with every foot sliding");
}
