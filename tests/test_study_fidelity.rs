//! Goal: the fidelity table's error column is zero at the finest setting and falls as the
//! mesh is refined (the corner with two diagonals per square, m = 1, 2, 3: steps 0.386,
//! 0.416, 0.465 mm at 20 x, docs/validation.md; with one diagonal the m = 2 step overshoots,
//! so its error is not monotone there), and the tolerance knob's errors vanish with the
//! settings the Newton solver resolves.

mod common;
use activeweave::scene::DEFAULT_PROBLEM;
use activeweave::study::fidelity::{fidelity_table, markdown};
use activeweave::study::{run_study, RobotEvaluator, RunOptions, Store, StoreMeta, Study};
use common::cli::scratch;
use std::path::Path;

#[test]
fn errors_are_zero_at_the_finest_setting_and_fall_with_refinement() {
    let text = format!(
        "{DEFAULT_PROBLEM}\n[study]\n\
         [[study.fidelity]]\nkey = \"m (two diagonals)\"\nsettings = [\n\
         {{ \"robot.refinement\" = 1, \"robot.diagonals\" = \"two\" }},\n\
         {{ \"robot.refinement\" = 2, \"robot.diagonals\" = \"two\" }},\n\
         {{ \"robot.refinement\" = 3, \"robot.diagonals\" = \"two\" }},\n]\n\
         [[study.fidelity]]\nkey = \"solver.equilibrium.relative_tolerance\"\n\
         values = [1e-6, 1e-10]\n"
    );
    let study = Study::from_toml(&text, Path::new("fidelity.toml")).unwrap();
    let dir = scratch("study-fidelity");
    let store = Store::create(&dir.join("f.sqlite"), &StoreMeta::of(&study, "1/1")).unwrap();
    let evaluator = RobotEvaluator::unshared(&study);
    run_study(&study.points, &evaluator, &store, &RunOptions::default()).unwrap();
    assert_eq!(evaluator.form_findings(), 5, "every point form-found anew");
    let rows = fidelity_table(&store.rows().unwrap());
    assert_eq!(rows.len(), 5);
    let m: Vec<f64> = rows[..3].iter().map(|r| r.step_error.unwrap()).collect();
    assert_eq!(m[2], 0.0);
    assert!(m[0] > m[1] && m[1] > m[2], "errors {m:?}");
    let steps: Vec<f64> = rows[..3].iter().map(|r| r.step_mm.unwrap()).collect();
    for (s, paper) in steps.iter().zip([0.3863, 0.4159, 0.4646]) {
        assert!((s - paper).abs() < 5e-5, "steps {steps:?}");
    }
    assert_eq!(rows[0].setting, "robot.diagonals=\"two\", robot.refinement=1");
    assert_eq!(rows[3].setting, "0.000001");
    assert_eq!(rows[4].step_error, Some(0.0));
    // Relative tolerance 1e-6 leaves a step error of the same order (2.5e-6).
    assert!(rows[3].step_error.unwrap() < 1e-5, "{:?}", rows[3]);
    let table = markdown(&rows);
    assert!(
        table.lines().nth(4).unwrap().starts_with(
            "| m (two diagonals) | robot.diagonals=\"two\", robot.refinement=3 | 0.4646 | 0 |"
        ),
        "{table}"
    );
}
