//! Goal: the form-finding table of docs/validation.md ("Solver knobs that must not change a
//! result", `cargo run --release --example solver_knobs`): for the five robots, the plain
//! rest-angle ramp (bar_softening = 1, four increments) and the bar-stiffness continuation
//! (0.1 and 0.01, one increment): rest apex height, pre-stress energy, step at 20 x and the
//! form-finding iterations, every cell at its printed precision (regression values of this
//! model), and the multistability the doc reads from them.

mod common;

use activeweave::robot::walk;
use common::{doc, robot_problem};
use rayon::prelude::*;

const TABLE: &str = "| robot | bar_softening | rest apex height (mm) | pre-stress energy (J) |";

#[test]
fn form_finding_table_of_the_docs() {
    faer::set_global_parallelism(faer::Par::Seq);
    let rows = doc::table(TABLE);
    assert_eq!(rows.len(), 15, "five robots x three paths");
    let computed: Vec<([String; 4], f64, f64)> = rows
        .par_iter()
        .map(|row| {
            let s: f64 = row[1].parse().unwrap();
            let mut p = robot_problem(&row[0]);
            p.solver.form_finding.bar_softening = s;
            p.solver.form_finding.increments = if s == 1.0 { 4 } else { 1 };
            p.load.payload = 20.0;
            let r = p.assemble_robot().unwrap();
            assert_eq!(
                r.rest.stats.bar_softening, s,
                "{} s = {s}: the continuation fell back",
                row[0]
            );
            let step = walk(&r, &p.gait, &p.solver.equilibrium).unwrap().motion().step;
            let cells = [
                format!("{:.3}", r.rest.height * 1e3),
                format!("{:.4e}", r.rest.energy.total()),
                format!("{:.4}", step * 1e3),
                r.rest.stats.iterations.to_string(),
            ];
            (cells, r.rest.height, r.rest.energy.total())
        })
        .collect();
    for (row, (cells, _, _)) in rows.iter().zip(&computed) {
        assert_eq!(
            row[2..6],
            cells[..],
            "docs/validation.md, form-finding, {} s = {}",
            row[0],
            row[1]
        );
    }
    // what the doc reads from the table: the corner and the cube have one rest shape (every
    // path gives it); the legged robots' continuation at s = 0.01 lands on a rest shape of
    // lower pre-stress energy
    for (k, robot) in ["corner", "cube", "walker", "crawler", "dog"].iter().enumerate() {
        let (plain, soft) = (&computed[3 * k], &computed[3 * k + 2]);
        assert_eq!(rows[3 * k][0], *robot);
        let same = (plain.1 - soft.1).abs() < 1e-9;
        assert_eq!(same, k < 2, "{robot}: one rest shape?");
        if !same {
            assert!(soft.2 < plain.2, "{robot}: the continuation's shape has lower energy");
        }
    }
}
