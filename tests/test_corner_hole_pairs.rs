//! Goal: the SMA holes of the paper's woven corner (docs/validation.md, "SMA holes"): every
//! mirror pair of holes whose rest-shape distance is within 1.5 mm of the paper's installed
//! length 35.6 mm, walked at 20 x self-weight with the stick-slip rule, m = 1; the same
//! enumeration as `examples/corner_hole_pairs.rs`. Checks the doc's excerpt row by row at its
//! printed precision (regression values of this model) and the rule behind the default:
//! 35.53 mm is the distance closest to 35.6 mm, three pairs have it, and only the default
//! walks forward.

mod common;

use activeweave::model::{node_position, CoilSpring};
use activeweave::robot::{install, walk, ActuatorSpec, HoleRef, Robot};
use activeweave::scene::Problem;
use common::doc;

struct Pair {
    name: String,
    from: HoleRef,
    to: HoleRef,
    distance: f64,
    step: Result<f64, String>,
}

fn pairs(problem: &Problem) -> Vec<Pair> {
    let base = Robot::assemble(
        problem.robot.build().unwrap(),
        &[],
        &problem.load,
        &problem.solver.form_finding,
    )
    .unwrap();
    let x = &base.rest.positions;
    let holes = base.weave.set("holes").unwrap();
    let mut refs: Vec<(usize, HoleRef)> = Vec::new();
    for f in &base.weave.faces {
        for i in 0..=5 {
            for j in 0..=5 {
                if let Some(node) = f.grid_node(i, j) {
                    if holes.contains(&node) && !refs.iter().any(|(m, _)| *m == node) {
                        refs.push((node, HoleRef::grid(&f.name, i, j)));
                    }
                }
            }
        }
    }
    let mut out = Vec::new();
    for (a, (na, ra)) in refs.iter().enumerate() {
        for (nb, rb) in &refs[a + 1..] {
            let (pa, pb) = (node_position(x, *na), node_position(x, *nb));
            let d = (pa - pb).norm();
            // one SMA of each mirror pair: the one on the +y side (or straddling the plane)
            if (d - 0.0356).abs() < 1.5e-3 && pa.y + pb.y > 1e-9 {
                let spec = ActuatorSpec {
                    from: ra.clone(),
                    to: rb.clone(),
                    mirror: true,
                    spring: CoilSpring::paper(),
                    installed_length: None,
                    pad: 0.0,
                };
                let mut r = base.clone();
                let step = install(&mut r.model, &r.weave, &r.rest.positions, &[spec])
                    .map_err(|e| e.to_string())
                    .and_then(|installed| {
                        r.actuators = installed;
                        walk(&r, &problem.gait, &problem.solver.equilibrium)
                            .map(|w| w.motion().step)
                            .map_err(|e| e.to_string())
                    });
                out.push(Pair {
                    name: format!("{ra} - {rb}"),
                    from: ra.clone(),
                    to: rb.clone(),
                    distance: d,
                    step,
                });
            }
        }
    }
    out
}

#[test]
fn hole_pairs_of_the_docs() {
    let problem = Problem::default_corner();
    let all = pairs(&problem);
    let failed: Vec<String> = all
        .iter()
        .filter_map(|p| p.step.as_ref().err().map(|e| format!("{}: {e}", p.name)))
        .collect();
    // every candidate pair walks (a failure is a solver regression, not a data point)
    assert!(failed.is_empty(), "pairs whose gait fails: {failed:#?}");
    let step = |p: &Pair| *p.step.as_ref().unwrap();
    let intro = doc::validation_doc();
    assert!(
        intro.contains(&format!("within 1.5 mm of 35.6 mm ({} pairs)", all.len())),
        "pair count {}",
        all.len()
    );
    // the rule behind the default: the closest distance, and the only forward pair there
    let closest = all.iter().map(|p| (p.distance - 0.0356).abs()).fold(f64::MAX, f64::min);
    let at_closest: Vec<&Pair> =
        all.iter().filter(|p| (p.distance - 0.0356).abs() < closest + 1e-9).collect();
    assert_eq!(at_closest.len(), 3, "{:?}", at_closest.iter().map(|p| &p.name).collect::<Vec<_>>());
    let forward: Vec<&&Pair> = at_closest.iter().filter(|p| step(p) > 0.0).collect();
    assert_eq!(forward.len(), 1);
    let spec = &problem.actuators[0];
    assert!(
        forward[0].from == spec.from && forward[0].to == spec.to,
        "default {}",
        forward[0].name
    );
    assert!(intro.contains(&format!(
        "{:.2} mm is the hole distance closest to the paper's 35.6 mm; three pairs have it",
        forward[0].distance * 1e3
    )));
    // the excerpt, row by row
    let largest = all.iter().max_by(|a, b| step(a).total_cmp(&step(b))).unwrap();
    let rows = doc::table("| holes | distance (mm) | step (mm) |");
    assert!(rows.len() >= 4);
    for row in &rows {
        let clean: Vec<String> = row.iter().map(|c| c.replace("**", "")).collect();
        let name = clean[0].split(" (").next().unwrap().trim();
        let reversed: String = {
            let (a, b) = name.split_once(" - ").unwrap();
            format!("{b} - {a}")
        };
        let p = all.iter().find(|p| p.name == name || p.name == reversed).unwrap_or_else(|| {
            panic!("no pair {name}: {:?}", all.iter().map(|p| &p.name).collect::<Vec<_>>())
        });
        assert_eq!(clean[1], format!("{:.2}", p.distance * 1e3), "{name}: distance");
        let s = clean[2].split(' ').next().unwrap();
        assert_eq!(s, format!("{:+.4}", step(p) * 1e3), "{name}: step");
        if clean[2].contains("(largest)") {
            assert_eq!(p.name, largest.name, "the largest step");
        }
        if clean[0].contains("(default)") {
            assert_eq!((&p.from, &p.to), (&spec.from, &spec.to), "the default pair");
        }
    }
}
