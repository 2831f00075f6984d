//! Goal: study files declare the points they mean: payloads x grid (cartesian) x list in a
//! fixed order, Pareto and fidelity points, every problem key overridable by its path
//! (also defaulted and unset optional keys), and every bad entry refused before anything
//! runs with its exact message; a value out of range fails its point, not the study.

mod common;
use activeweave::scene::DEFAULT_PROBLEM;
use activeweave::study::{Evaluator, RobotEvaluator, Study};
use common::cli::scratch;
use std::path::Path;

fn study(section: &str) -> Result<Study, String> {
    let text = format!("{DEFAULT_PROBLEM}\n[study]\n{section}\n");
    Study::from_toml(&text, Path::new("inline.toml")).map_err(|e| e.to_string())
}

fn overrides(s: &Study, i: usize) -> String {
    s.points[i].overrides.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ")
}

#[test]
fn points_are_list_times_grid_times_payloads_in_order() {
    let s = study(
        "payloads = [0, 35]\n[study.grid]\n\"gait.cycles\" = [2, 3]\n\
         \"robot.refinement\" = [1, 2, 3]\n[[study.list]]\n\"load.gravity\" = true\n\
         [[study.list]]\n\"load.gravity\" = false",
    )
    .unwrap();
    assert_eq!(s.points.len(), 2 * 2 * 3 * 2);
    assert!(s.points.iter().enumerate().all(|(i, p)| p.index == i && p.group == "sweep"));
    assert_eq!(
        overrides(&s, 0),
        "load.gravity=true gait.cycles=2 robot.refinement=1 load.payload=0.0"
    );
    assert_eq!(
        overrides(&s, 1),
        "load.gravity=true gait.cycles=2 robot.refinement=1 load.payload=35.0"
    );
    assert_eq!(
        overrides(&s, 2),
        "load.gravity=true gait.cycles=2 robot.refinement=2 load.payload=0.0"
    );
    assert_eq!(
        overrides(&s, 23),
        "load.gravity=false gait.cycles=3 robot.refinement=3 load.payload=35.0"
    );
    let p = s.problem_at(&s.points[23]).unwrap();
    assert_eq!((p.gait.cycles, p.load.payload, p.load.gravity), (3, 35.0, false));
    assert_eq!(p.robot.with_refinement(3), p.robot, "robot.refinement is the generator's");
}

#[test]
fn defaulted_and_unset_optional_keys_can_be_overridden() {
    let s = study(
        "[[study.list]]\n\"solver.equilibrium.relative_tolerance\" = 1e-9\n\
         \"gait.heated\" = [0]\n\"actuators[0].installed_length\" = 0.036\n\
         \"actuators[0].spring.free_length\" = 0.02",
    )
    .unwrap();
    let p = s.problem_at(&s.points[0]).unwrap();
    assert_eq!(p.solver.equilibrium.relative_tolerance, 1e-9);
    assert_eq!(p.gait.heated, Some(vec![0]));
    assert_eq!(p.actuators[0].installed_length, Some(0.036));
    assert_eq!(p.actuators[0].spring.free_length, 0.02);
    assert_ne!(p, activeweave::scene::Problem::default_corner());
}

#[test]
fn bad_entries_are_refused_with_exact_messages() {
    let cases = [
        (
            "[study.grid]\n\"robot.corner.refinment\" = [1]",
            "override `robot.corner.refinment`: no key `refinment` in `robot.corner` (keys \
             there: calibration, diagonals, extra_mass, refinement, ribbon, ribbons_per_group, \
             side_hinges, tray_squares)",
        ),
        (
            "[[study.list]]\n\"load.payload\" = \"heavy\"",
            "override `load.payload`: a string cannot replace a float",
        ),
        (
            "[[study.list]]\n\"gait.cycles\" = 2.5",
            "override `gait.cycles`: a float cannot replace an integer",
        ),
        (
            "[[study.list]]\n\"actuators[2].mirror\" = false",
            "override `actuators[2].mirror`: index 2 out of range in `actuators` (length 1)",
        ),
        (
            "[study.grid]\n\"gait.cycles\" = []",
            "inline.toml: study.grid.gait.cycles: needs at least one value",
        ),
        (
            "[study.pareto]\nconstraint = \"payload\"\nepsilons = [10]",
            "inline.toml: study.pareto: needs an [optimize] section in the problem",
        ),
        (
            "[[study.fidelity]]\nkey = \"modes.solver\"\nvalues = [\"qr\"]",
            "inline.toml: study: modes.solver: `qr` is not dense, partial or auto",
        ),
    ];
    for (section, message) in cases {
        assert_eq!(study(section).unwrap_err(), message, "{section}");
    }
    let err = study("paylods = [1]").unwrap_err();
    assert!(
        err.starts_with("inline.toml: invalid study file: [study]: unknown field `paylods`"),
        "{err}"
    );
}

#[test]
fn a_study_file_names_its_problem_relative_to_itself() {
    let dir = scratch("study-files");
    std::fs::create_dir_all(dir.join("problems")).unwrap();
    std::fs::write(dir.join("problems/corner.toml"), DEFAULT_PROBLEM).unwrap();
    let file = dir.join("study.toml");
    std::fs::write(&file, "problem = \"problems/corner.toml\"\n[study]\npayloads = [5]\n").unwrap();
    let s = Study::read(&file).unwrap();
    assert_eq!(s.problem_at(&s.points[0]).unwrap().load.payload, 5.0);
    assert_eq!(s.name(), "study");
    let inline = study("payloads = [5]").unwrap();
    assert_eq!(s.hash, inline.hash, "same problem and section: same study");
    std::fs::write(&file, "problem = \"problems/corner.toml\"\ntitle = \"x\"\n[study]\n").unwrap();
    assert_eq!(
        Study::read(&file).unwrap_err().to_string(),
        format!(
            "{}: invalid study file: unknown key `title`: a study file that names a problem \
             holds only `problem` and `[study]`",
            file.display()
        )
    );
}

#[test]
fn a_value_out_of_range_fails_its_point_with_the_problem_message() {
    let s = study("payloads = [-5, 10]").unwrap();
    let e = RobotEvaluator::new(&s);
    assert_eq!(
        e.evaluate(&s.points[0]).unwrap_err(),
        "load.payload = -5 is out of range: 0 <= payload <= 1000000"
    );
    let ok = e.evaluate(&s.points[1]).unwrap();
    assert_eq!(ok.payload_multiple, 10.0);
    assert!(ok.step_m > 0.0);
}

#[test]
fn every_shipped_study_file_reads_and_every_point_is_a_valid_problem() {
    let mut files: Vec<_> = std::fs::read_dir("problems/studies")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 8, "{files:?}");
    for file in &files {
        let s = Study::read(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert!(!s.points.is_empty(), "{}", file.display());
        for p in &s.points {
            s.problem_at(p).unwrap_or_else(|e| panic!("{} point {}: {e}", file.display(), p.index));
        }
        let robots = ["corner", "cube", "walker", "crawler", "dog"];
        if robots.iter().any(|r| file.ends_with(format!("fidelity_{r}.toml"))) {
            let gait = s.points.iter().filter(|p| p.group == "fidelity:gait.model");
            assert_eq!(gait.count(), 2, "{}: the gait-model knob", file.display());
        }
    }
}
