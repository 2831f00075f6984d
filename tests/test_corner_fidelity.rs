//! Goal: the mesh-refinement table of docs/validation.md (`cargo run --release --example
//! corner_fidelity`): for each refinement m and diagonal pattern, the DOF count, the rest apex
//! height, the periodic and first-cycle steps at 20 x self-weight and the error against the
//! finest one-diagonal mesh, every cell but the time at its printed precision (regression
//! values of this model; the times are indicative, never asserted). Also the two rest shapes of
//! the multistable two-diagonal corner at m = 1 quoted below the table.

mod common;

use activeweave::robot::walk;
use activeweave::scene::{Problem, RobotSpec};
use activeweave::weave::Diagonals;
use common::doc;
use rayon::prelude::*;

fn corner(m: usize, d: Diagonals) -> Problem {
    let mut p = Problem::default_corner();
    if let RobotSpec::Corner(spec) = &mut p.robot {
        spec.refinement = m;
        spec.diagonals = d;
    }
    p
}

#[test]
fn mesh_refinement_table_of_the_docs() {
    faer::set_global_parallelism(faer::Par::Seq);
    let rows = doc::table("| m | diagonals | DOF | rest apex height (mm) |");
    assert_eq!(rows.len(), 10);
    let computed: Vec<(usize, Diagonals, usize, f64, f64, f64)> = rows
        .par_iter()
        .map(|row| {
            let m: usize = row[0].parse().unwrap();
            let d = match row[1].as_str() {
                "One" => Diagonals::One,
                "Two" => Diagonals::Two,
                other => panic!("pattern {other}"),
            };
            let p = corner(m, d);
            let robot = p.assemble_robot().unwrap();
            let w = walk(&robot, &p.gait, &p.solver.equilibrium).unwrap();
            (
                m,
                d,
                robot.model.dof_count(),
                robot.rest.height,
                w.motion().step,
                w.cycles[0].motion.step,
            )
        })
        .collect();
    let finest = computed.iter().rfind(|c| c.1 == Diagonals::One).unwrap().4;
    for (row, (m, d, dof, h, s, s1)) in rows.iter().zip(&computed) {
        let got = [
            m.to_string(),
            format!("{d:?}"),
            dof.to_string(),
            format!("{:.3}", h * 1e3),
            format!("{:.4}", s * 1e3),
            format!("{:+.1}%", 100.0 * (s - finest) / finest),
            format!("{:.4}", s1 * 1e3),
        ];
        assert_eq!(row[..7], got, "docs/validation.md, mesh refinement, m = {m} {d:?}");
    }
}

#[test]
fn the_two_rest_shapes_of_the_two_diagonal_corner() {
    // the problem file's continuation and the plain ramp in four increments
    let text = doc::validation_doc().replace('\n', " ");
    let mut p = corner(1, Diagonals::Two);
    let soft = p.assemble_robot().unwrap();
    let claim = format!(
        "it reaches the rest shape above (apex {:.2} mm, pre-stress energy {:.2e} J)",
        soft.rest.height * 1e3,
        soft.rest.energy.total()
    );
    assert!(text.contains(&claim), "docs/validation.md should say {claim:?}");
    p.solver.form_finding.bar_softening = 1.0;
    p.solver.form_finding.increments = 4;
    let plain = p.assemble_robot().unwrap();
    let w = walk(&plain, &p.gait, &p.solver.equilibrium).unwrap();
    let claim = format!(
        "reaches another symmetric one ({:.2} mm, {:.2e} J, periodic step {:.4} mm)",
        plain.rest.height * 1e3,
        plain.rest.energy.total(),
        w.motion().step * 1e3
    );
    assert!(text.contains(&claim), "docs/validation.md should say {claim:?}");
}
