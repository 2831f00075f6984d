//! Goal: every bad input is rejected with its exact, named error (the whole message is
//! compared, and the structured fields where a caller reads them); no panic.
//! Covers malformed JSON, unknown keys, NaN/negative stiffness, zero-length bars, duplicate
//! nodes, hinges repeating a node, out-of-range indices, mechanisms/too few supports, and a
//! load that cannot be carried.

use activeweave::model::{Bar, BarKind, Model};
use activeweave::scene::RawModel;
use activeweave::solve::{solve_static, NewtonSettings, SolveError, StaticProblem, Supports};
use nalgebra::Vector3;
use std::path::Path;

fn build_err(json: &str) -> String {
    match RawModel::from_json(json, Path::new("m.json")).and_then(|r| r.build()) {
        Ok(_) => panic!("accepted: {json}"),
        Err(e) => e.to_string(),
    }
}

const TRI: &str = r#""nodes": [[0,0,0],[1,0,0],[0,1,0]]"#;

#[test]
fn malformed_json() {
    assert_eq!(
        build_err(r#"{"nodes": [[0,0,0],}"#),
        "m.json: invalid JSON model: expected value at line 1 column 20"
    );
}

#[test]
fn unknown_key() {
    let e = build_err(&format!(r#"{{{TRI}, "barz": []}}"#));
    assert_eq!(
        e,
        "m.json: invalid JSON model: unknown field `barz`, expected one of `nodes`, `bars`, \
         `hinges`, `actuators`, `masses`, `gravity`, `supports`, `loads`, `solver` at line 1 \
         column 43"
    );
}

#[test]
fn negative_and_nan_stiffness() {
    let e = build_err(&format!(r#"{{{TRI}, "bars": [{{"nodes": [0, 1], "k": -5}}]}}"#));
    assert_eq!(e, "invalid model: bar 0: stiffness = -5 is invalid (must not be negative)");
    let mut m = Model::with_nodes(vec![Vector3::zeros(), Vector3::x()]);
    m.bars.push(Bar {
        nodes: [0, 1],
        stiffness: f64::NAN,
        rest_length: 1.0,
        kind: BarKind::Generic,
    });
    assert_eq!(
        m.validate().unwrap_err().to_string(),
        "bar 0: stiffness = NaN is invalid (not a finite number)"
    );
}

#[test]
fn zero_length_bar_and_duplicate_node() {
    let e = build_err(r#"{"nodes": [[0,0,0],[0,0,0]], "bars": [{"nodes": [0, 1], "k": 1}]}"#);
    assert_eq!(e, "invalid model: nodes 0 and 1 coincide (distance 0e0 m)");
    let mut m = Model::with_nodes(vec![Vector3::zeros(), Vector3::x()]);
    m.bars.push(Bar { nodes: [0, 1], stiffness: 1.0, rest_length: 1.0, kind: BarKind::Generic });
    m.nodes[1] = Vector3::zeros();
    m.nodes.push(Vector3::y());
    m.forces.resize(9, 0.0);
    m.masses.resize(3, 0.0);
    assert_eq!(m.validate().unwrap_err().to_string(), "nodes 0 and 1 coincide (distance 0e0 m)");
}

#[test]
fn hinge_repeating_a_node_and_index_out_of_range() {
    let e = build_err(&format!(
        r#"{{{TRI}, "hinges": [{{"nodes": [0, 1, 2, 1], "k": 1, "rest_angle": 3}}]}}"#
    ));
    assert_eq!(e, "invalid model: hinge 0: node 1 appears more than once in [0, 1, 2, 1]");
    let e = build_err(&format!(r#"{{{TRI}, "bars": [{{"nodes": [0, 7], "k": 1}}]}}"#));
    assert_eq!(e, "bars[0].nodes: node index 7 is out of range (the model has 3 nodes)");
    let e = build_err(&format!(r#"{{{TRI}, "supports": [{{"node": 0, "dofs": "xq"}}]}}"#));
    assert_eq!(
        e,
        "supports[0].dofs: support dofs 'xq' is invalid: use each of the letters x, y, z at most once, e.g. \"xz\""
    );
}

fn triangle_truss() -> Model {
    let mut m = Model::with_nodes(vec![
        Vector3::zeros(),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, 1.0, 0.0),
    ]);
    let x = m.reference_positions();
    for (p, q) in [(0, 1), (1, 2), (0, 2)] {
        let mut b =
            Bar { nodes: [p, q], stiffness: 100.0, rest_length: 0.0, kind: BarKind::Generic };
        b.rest_length = b.length(&x);
        m.bars.push(b);
    }
    m
}

#[test]
fn mechanism_or_too_few_supports_is_singular() {
    let m = triangle_truss();
    // the planar triangle is free to move out of plane and rotate: only 3-2 support
    let s = Supports::none().fix(0, [true; 3]).fix(1, [false, true, true]);
    let err = solve_static(&StaticProblem::loads_from_zero(&m, &s), &NewtonSettings::default())
        .unwrap_err();
    match &err {
        SolveError::SingularTangent { nodes, .. } => assert!(nodes.contains(&2), "{nodes:?}"),
        other => panic!("expected SingularTangent, got {other:?}"),
    }
    assert_eq!(
        err.to_string(),
        "the stiffness at the equilibrium (lambda = 1.000000) is singular or indefinite (an \
         eigenvalue below 1e-12 x max diagonal): a mechanism, too few supports, or an unstable \
         state; the floppy mode moves nodes [2, 1] most"
    );
    // the minimal 3-2-1 support removes exactly the rigid motions: no error
    let s = Supports::minimal_321(&m.reference_positions(), 0, 1, 2).unwrap();
    let mut m2 = m.clone();
    // make it a 3D body so the 3-2-1 support is sufficient
    m2.nodes.push(Vector3::new(0.3, 0.3, 0.8));
    m2.forces.resize(12, 0.0);
    m2.masses.resize(4, 0.0);
    let x = m2.reference_positions();
    for p in 0..3 {
        let mut b =
            Bar { nodes: [p, 3], stiffness: 100.0, rest_length: 0.0, kind: BarKind::Generic };
        b.rest_length = b.length(&x);
        m2.bars.push(b);
    }
    m2.add_force(3, Vector3::new(0.1, 0.2, -0.3));
    solve_static(&StaticProblem::loads_from_zero(&m2, &s), &NewtonSettings::default()).unwrap();
}

#[test]
fn load_that_cannot_be_carried_crushes() {
    // A bar of stiffness k and length L0 carries a compressive end load F only while
    // F < k L0; beyond, every equilibrium has the bar inverted through zero length.
    let mut m = Model::with_nodes(vec![Vector3::zeros(), Vector3::new(0.1, 0.0, 0.0)]);
    m.bars.push(Bar { nodes: [0, 1], stiffness: 100.0, rest_length: 0.1, kind: BarKind::Generic });
    m.add_force(1, Vector3::new(-20.0, 0.0, 0.0));
    let s = Supports::none().fix(0, [true; 3]).fix(1, [false, true, true]);
    let err = solve_static(&StaticProblem::loads_from_zero(&m, &s), &NewtonSettings::default())
        .unwrap_err();
    match &err {
        SolveError::Crushed { lambda, .. } => assert!(*lambda <= 0.5 && *lambda > 0.49, "{lambda}"),
        other => panic!("expected Crushed, got {other:?}"),
    }
    assert_eq!(
        err.to_string(),
        "the load crushes the structure at lambda = 0.499993: bar 0 (nodes [0, 1]) passed \
         through zero length"
    );
}

#[test]
fn iteration_budget_exhausted_does_not_converge() {
    // The von Mises truss needs several iterations at full load in one step; allow one.
    let mut m = Model::with_nodes(vec![
        Vector3::new(-1.0, 0.0, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, 0.0, 0.5),
    ]);
    let x = m.reference_positions();
    for p in 0..2 {
        let mut b = Bar { nodes: [p, 2], stiffness: 1e3, rest_length: 0.0, kind: BarKind::Generic };
        b.rest_length = b.length(&x);
        m.bars.push(b);
    }
    m.add_force(2, Vector3::new(0.0, 0.0, -40.0));
    let s = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]).fix(2, [true, true, false]);
    let settings = NewtonSettings { max_iterations: 1, min_step: 0.2, ..Default::default() };
    let err = solve_static(&StaticProblem::loads_from_zero(&m, &s), &settings).unwrap_err();
    match &err {
        SolveError::NotConverged(d) => {
            assert_eq!(d.iteration, 1);
            assert_eq!(d.worst_node, 2);
            assert_eq!(d.residuals.len(), 2);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
    assert_eq!(
        err.to_string(),
        "Newton did not converge: reached lambda = 0.000000 of the load path, step 1.25e-1; no \
         convergence after 1 iterations, last residual 1.210e-3 N at node 2, last increment \
         2.500e-2 m"
    );
}

#[test]
fn bar_softening_out_of_range_is_named() {
    let mut m = Model::with_nodes(vec![Vector3::zeros(), Vector3::x()]);
    m.bars.push(Bar { nodes: [0, 1], stiffness: 1e3, rest_length: 1.0, kind: BarKind::Generic });
    let s = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]);
    for bad in [0.0, -0.5, 1.5, f64::NAN] {
        let settings = NewtonSettings { bar_softening: bad, ..Default::default() };
        let err = solve_static(&StaticProblem::loads_from_zero(&m, &s), &settings).unwrap_err();
        assert_eq!(
            err.to_string(),
            format!("invalid solver settings: newton.bar_softening = {bad} is out of range: 0 < bar_softening <= 1")
        );
    }
}

#[test]
fn bar_softening_falls_back_to_the_plain_ramp_when_the_soft_model_is_crushed() {
    // a bar of k = 1000 N/m and length 1 m pushed by 100 N: the true model shortens by
    // 0.1 m, the model with bars 100 x softer would pass through zero length
    let mut m = Model::with_nodes(vec![Vector3::zeros(), Vector3::x()]);
    m.bars.push(Bar { nodes: [0, 1], stiffness: 1e3, rest_length: 1.0, kind: BarKind::Generic });
    m.add_force(1, Vector3::new(-100.0, 0.0, 0.0));
    let s = Supports::none().fix(0, [true; 3]).fix(1, [false, true, true]);
    let settings = NewtonSettings { bar_softening: 0.01, ..Default::default() };
    let eq = solve_static(&StaticProblem::loads_from_zero(&m, &s), &settings).unwrap();
    assert_eq!(eq.stats.bar_softening, 1.0, "the soft stage cannot have succeeded");
    assert!((eq.positions[3] - 0.9).abs() < 1e-12, "x = {}", eq.positions[3]);
    let plain =
        solve_static(&StaticProblem::loads_from_zero(&m, &s), &NewtonSettings::default()).unwrap();
    assert_eq!(plain.stats.increment_log, eq.stats.increment_log);
}
