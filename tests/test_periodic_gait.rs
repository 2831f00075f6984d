//! Goal (issue 31, item 1): the step a design is judged by is the mean over the gait's
//! periodic orbit. A walk runs until the relaxed state repeats one of the `max_period`
//! before it (planar rigid motion removed); the period, the transient and every cycle are
//! reported; a walk that does not settle is the typed `NotPeriodic`; the adjoint
//! differentiates the periodic mean (unrolled through every cycle walked), checked against
//! central differences. Model: the default corner (period 1) and the optimum the optimizer
//! found while it read the last of two cycles (`problems/corner_period_two.toml`: period 2).

mod common;

use activeweave::robot::{walk, RobotError};
use activeweave::scene::Problem;
use activeweave::sensitivity::check::{central_difference_with, judge, Status};
use activeweave::sensitivity::{gait_gradient, Functional, Parameter, ParameterKind};
use std::path::Path;

fn period_two() -> Problem {
    Problem::read(Path::new("problems/corner_period_two.toml")).unwrap()
}

fn mm(v: &[f64]) -> Vec<String> {
    v.iter().map(|s| format!("{:.4}", s * 1e3)).collect()
}

#[test]
fn the_default_corner_settles_at_the_second_cycle_with_period_one() {
    let p = Problem::default_corner();
    let r = p.assemble_robot().unwrap();
    let w = walk(&r, &p.gait, &p.solver.equilibrium).unwrap();
    let steps: Vec<f64> = w.cycles.iter().map(|c| c.motion.step).collect();
    assert_eq!(mm(&steps), ["0.6992", "0.3225"]);
    assert_eq!((w.orbit.period, w.orbit.transient), (1, 1));
    assert!(w.orbit.mismatch < 1e-6, "{:?}", w.orbit);
    assert_eq!(w.motion().step, steps[1]);
    assert_eq!(w.orbit_summary(), "period 1 after 1 transient cycle (2 walked)");
}

/// The design of issue 31: 7.99 mm, then 3.68 and 2.74 mm in turn. Its step is their mean,
/// 3.21 mm, whether the walk stops at the first repeat or walks eight cycles.
#[test]
fn the_period_two_design_reports_its_period_transient_and_mean() {
    let p = period_two();
    let r = p.assemble_robot().unwrap();
    let w = walk(&r, &p.gait, &p.solver.equilibrium).unwrap();
    let steps: Vec<f64> = w.cycles.iter().map(|c| c.motion.step).collect();
    assert_eq!(mm(&steps), ["7.9907", "3.6771", "2.7360"]);
    assert_eq!((w.orbit.period, w.orbit.transient), (2, 1));
    assert!((w.motion().step - 0.5 * (steps[1] + steps[2])).abs() < 1e-15);
    assert_eq!(format!("{:.4}", w.motion().step * 1e3), "3.2065");
    assert_eq!(w.period_cycles().len(), 2);

    let eight = activeweave::robot::GaitSpec { cycles: 8, ..p.gait.clone() };
    let w8 = walk(&r, &eight, &p.solver.equilibrium).unwrap();
    let s8: Vec<f64> = w8.cycles.iter().map(|c| c.motion.step).collect();
    assert_eq!(
        mm(&s8),
        ["7.9907", "3.6771", "2.7360", "3.6771", "2.7360", "3.6771", "2.7360", "3.6771"]
    );
    assert_eq!((w8.orbit.period, w8.orbit.transient), (2, 1));
    let relative = (w8.motion().step - w.motion().step).abs() / w.motion().step;
    assert!(relative < 1e-8, "{relative:e}");
}

#[test]
fn a_gait_that_does_not_repeat_within_max_cycles_is_not_a_step() {
    let mut p = period_two();
    p.gait.max_period = 1;
    p.gait.max_cycles = 5;
    let r = p.assemble_robot().unwrap();
    let err = walk(&r, &p.gait, &p.solver.equilibrium).unwrap_err();
    let RobotError::NotPeriodic { cycles, max_period, last_steps } = &err else {
        panic!("expected NotPeriodic, got {err}");
    };
    assert_eq!((*cycles, *max_period), (5, 1));
    assert_eq!(mm(last_steps), ["7.9907", "3.6771", "2.7360", "3.6771", "2.7360"]);
    assert_eq!(
        err.to_string(),
        "the gait did not settle: no period of at most 1 cycles after 5 cycles (last steps \
         7.9907, 3.6771, 2.7360, 3.6771, 2.7360 mm); raise gait.max_cycles or \
         gait.period_tolerance, or look for a snap between branches"
    );
}

#[test]
fn bad_period_settings_are_exact_errors() {
    let cases = [
        (
            "max_cycles = 20",
            "max_cycles = 1",
            "gait.max_cycles = 1 is out of range: 2 <= max_cycles <= 10000",
        ),
        (
            "max_period = 4",
            "max_period = 0",
            "gait.max_period = 0 is out of range: 1 <= max_period <= 64",
        ),
        (
            "period_tolerance = 1e-3",
            "period_tolerance = 0.0",
            "gait.period_tolerance = 0 is out of range: 0 < period_tolerance < 1 (a fraction of \
             the period's step)",
        ),
    ];
    let text = std::fs::read_to_string("problems/corner_period_two.toml").unwrap();
    for (from, to, message) in cases {
        let line = text.lines().find(|l| l.starts_with(from)).unwrap();
        let changed = text.replace(line, to);
        let err = Problem::from_toml(&changed, Path::new("x.toml")).unwrap_err();
        assert_eq!(err.to_string(), message);
        // the library refuses the same settings before any solve
        let mut p = period_two();
        p.gait = toml::from_str(&format!("{to}\ncycles = 2")).unwrap();
        let r = p.assemble_robot().unwrap();
        assert_eq!(walk(&r, &p.gait, &p.solver.equilibrium).unwrap_err().to_string(), message);
    }
}

/// The adjoint of the periodic mean (step, L1 and the period's largest wire stress) of the
/// period-2 design against central differences of whole walks, for SMA, spring and load
/// parameters. The period-2 orbit lives in a narrow window of the design (the optimizer
/// that read the last cycle stopped at its edge): a free length 1e-5 off, or a wire
/// diameter 1e-6 off, walks with period 1. So the differences use steps that keep the orbit
/// (asserted: no difference changes the period or the cycles walked), and the wire diameter,
/// whose window is narrower than the differences can resolve, is left out. Every row must
/// be `Ok` but one, listed: the wire stress does not depend on the installed length at the
/// heated state (its derivative is 1e-12 of the stress's scale, below the differences'
/// noise).
#[test]
fn the_adjoint_of_the_periodic_mean_matches_central_differences() {
    let mut p = period_two();
    p.solver.equilibrium.relative_tolerance = 1e-13;
    p.solver.equilibrium.path_tolerance = 1e-9;
    let r = p.assemble_robot().unwrap();
    let (gait, newton) = (&p.gait, &p.solver.equilibrium);
    let narrow = [1e-6, 3e-7, 1e-7];
    let wide = [1e-5, 1e-6, 1e-7];
    let params: Vec<(Parameter, &[f64])> = Parameter::all(&r)
        .into_iter()
        .filter_map(|q| match q.kind {
            ParameterKind::FreeLength { coupled_coils: true, .. }
            | ParameterKind::Attachment { end: 1, axis: 1, .. } => Some((q, &narrow[..])),
            ParameterKind::InstalledLength { .. }
            | ParameterKind::Attachment { end: 0, axis: 0, .. }
            | ParameterKind::Payload => Some((q, &wide[..])),
            _ => None,
        })
        .collect();
    assert_eq!(params.len(), 5);
    let functionals = [Functional::Step, Functional::L1, Functional::SmaStress];
    let only: Vec<Parameter> = params.iter().map(|(q, _)| q.clone()).collect();
    let g = gait_gradient(&r, gait, newton, &only, &functionals).unwrap();
    assert_eq!((g.orbit.period, g.orbit.transient, g.states), (2, 1, 7));
    for (k, (q, steps)) in params.iter().enumerate() {
        let fd = central_difference_with(&r, gait, newton, q, &functionals, steps);
        for (f, func) in functionals.iter().enumerate() {
            let (a, d) = (g.gradient[f][k], &fd[f]);
            let listed = matches!(q.kind, ParameterKind::InstalledLength { .. })
                && *func == Functional::SmaStress;
            if listed {
                let size = q.scale(&r) / g.functional_values[f].abs();
                assert!(a.abs() * size < 1e-10, "{} {}: {a:e}", q.name, func.name());
                continue;
            }
            assert!(
                d.note.as_ref().is_none_or(|n| !n.contains("orbit")),
                "{} {}: the differences changed the orbit: {:?}",
                q.name,
                func.name(),
                d.note
            );
            assert_eq!(
                judge(a, d, 1e-6),
                Status::Ok,
                "{} {}: adjoint {a:e} vs differences {:e} ({:?})",
                q.name,
                func.name(),
                d.value,
                d.note
            );
        }
    }
}

#[test]
fn run_json_carries_the_orbit_and_every_cycle() {
    let (code, out, err) =
        common::cli::activeweave(&["run", "problems/corner_period_two.toml", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["orbit"]["period"], 2);
    assert_eq!(v["orbit"]["transient"], 1);
    assert_eq!(v["cycle_motions"].as_array().unwrap().len(), 3);
    let steps: Vec<f64> =
        v["cycle_steps_m"].as_array().unwrap().iter().map(|s| s.as_f64().unwrap()).collect();
    let mean = v["step_m"].as_f64().unwrap();
    assert!((mean - 0.5 * (steps[1] + steps[2])).abs() < 1e-15, "{mean} {steps:?}");
    assert_eq!(v["orbit"]["mean"]["step"].as_f64().unwrap(), mean);
    assert_eq!(v["orbit_summary"], "period 2 after 1 transient cycle (3 walked)");
}

/// `run --verify 3` on the default corner: the steps at m = 1, 2, 3 (0.3225, 0.7164 and
/// 0.4774 mm) are not monotone, so no order and no error are claimed, and the output says so.
#[test]
fn run_verify_reports_the_levels_and_claims_no_error_where_the_steps_are_not_monotone() {
    let (code, out, err) = common::cli::activeweave(&["run", "--verify", "3"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains(
            "  verification     m = 1: 0.3225 mm (period 1), m = 2: 0.7164 mm (period 1), m = 3: \
             0.4774 mm (period 1)"
        ),
        "{out}"
    );
    assert!(out.contains("  error estimate   none (the differences change sign"), "{out}");
    let (code, out, err) = common::cli::activeweave(&["run", "--verify", "3", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let r = &v["verification"]["richardson"];
    assert_eq!(r["levels"], serde_json::json!([1, 2, 3]));
    assert!(r["order"].is_null() && r["extrapolated"].is_null());
    let (code, _, err) = common::cli::activeweave(&["run", "--verify", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(
            "verify = 1 is out of range: the verification refinement must exceed the problem's \
             refinement 1"
        ),
        "{err}"
    );
}

/// The table "Periodic gaits" of docs/validation.md, every cell recomputed.
#[test]
fn the_periodic_gaits_table_matches_the_code() {
    let header = "| problem | payload | steps of the cycles walked (mm) |";
    for file in ["problems/woven_corner.toml", "problems/corner_period_two.toml"] {
        let p = Problem::read(Path::new(file)).unwrap();
        let r = p.assemble_robot().unwrap();
        let w = walk(&r, &p.gait, &p.solver.equilibrium).unwrap();
        let steps: Vec<f64> = w.cycles.iter().map(|c| c.motion.step).collect();
        let row = common::doc::row(header, file);
        let cells = [
            format!("{} x", p.load.payload),
            mm(&steps).join(", "),
            w.orbit.period.to_string(),
            w.orbit.transient.to_string(),
            format!("{:.4}", w.motion().step * 1e3),
        ];
        for (k, cell) in cells.iter().enumerate() {
            assert_eq!(&row[k + 1], cell, "{file}, column {}", k + 1);
        }
    }
}

/// The rows m = 1 to 3 of the paper's design in the table "Convergence under refinement" of
/// docs/validation.md, every column recomputed at its printed precision (the finer rows,
/// minutes of CPU, come from `cargo run --release --example step_convergence`).
#[test]
fn the_convergence_table_rows_of_the_paper_design_match_the_code() {
    let header = "| design | m | rest apex (mm) |";
    let rows = common::doc::table(header);
    for m in 1..=3 {
        let mut p = Problem::default_corner();
        p.robot = p.robot.with_refinement(m);
        let robot = p.assemble_robot().unwrap();
        let at = |payload: f64| {
            let r = robot.with_payload(payload).unwrap();
            let w = walk(&r, &p.gait, &p.solver.equilibrium).unwrap();
            let apex = r.weave.node("apex").unwrap();
            let margin = Functional::StabilityMargin.of(&r, &p.gait, &w);
            (w.motion().step * 1e3, w.loaded.positions[3 * apex + 2] * 1e3, margin)
        };
        let ((s0, _, _), (s20, a20, g20), (s70, a70, _)) = (at(0.0), at(20.0), at(70.0));
        let computed = [
            format!("{:.3}", robot.rest.height * 1e3),
            format!("{a20:.3}"),
            format!("{a70:.3}"),
            format!("{s0:.4}"),
            format!("{s20:.4}"),
            format!("{s70:.4}"),
            format!("{g20:.2}"),
        ];
        let row = rows
            .iter()
            .find(|r| r[0].starts_with("paper") && r[1] == m.to_string())
            .unwrap_or_else(|| panic!("no row m = {m}"));
        assert_eq!(row[2..], computed, "m = {m}");
    }
}
