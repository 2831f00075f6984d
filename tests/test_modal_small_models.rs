//! End-to-end modal analysis through the public API on small hand-built sheets: solver choice,
//! result structs as JSON (what the CLI prints), settings from a problem-file fragment.

use activeweave::modal::{
    modes, EigenSolver, ModalError, ModalSettings, StiffModeRule, AUTO_DENSE_MAX_DOFS,
};
use activeweave::model::{Bar, BarKind, Hinge, HingeKind, Model};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

/// `n x n` squares of 10 mm, one diagonal each, bars 1e3 N/m, hinges 1e-3 N m/rad on every
/// interior bar, random out-of-plane perturbation of 5 % of the spacing, stress-free.
fn sheet(n: usize, seed: u64) -> (Model, Vec<f64>) {
    let l = 0.01;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let id = |i: usize, j: usize| j * (n + 1) + i;
    let nodes = (0..(n + 1) * (n + 1))
        .map(|k| {
            let z = 0.05 * l * rng.gen_range(-1.0..1.0);
            Vector3::new((k % (n + 1)) as f64 * l, (k / (n + 1)) as f64 * l, z)
        })
        .collect();
    let mut edges: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            for t in [[a, b, c], [a, c, d]] {
                for s in 0..3 {
                    let (p, q) = (t[s], t[(s + 1) % 3]);
                    edges.entry((p.min(q), p.max(q))).or_default().push(t[(s + 2) % 3]);
                }
            }
        }
    }
    let mut model = Model::with_nodes(nodes);
    for (&(p, q), opposite) in &edges {
        let side = q - p == 1 || q - p == n + 1;
        let kind = if side { BarKind::Ribbon } else { BarKind::Shear };
        model.bars.push(Bar { nodes: [p, q], stiffness: 1e3, rest_length: 0.0, kind });
        if let [o1, o2] = opposite[..] {
            let kind = if side { HingeKind::Bending } else { HingeKind::Twisting };
            model.hinges.push(Hinge {
                nodes: [o1, p, q, o2],
                stiffness: 1e-3,
                rest_angle: 0.0,
                kind,
                law: activeweave::model::HingeLaw::Linear,
            });
        }
    }
    let x = model.reference_positions();
    model.set_rest_state_to(&x).unwrap();
    (model, x)
}

#[test]
fn auto_solver_switches_at_the_documented_size_and_both_classify_alike() {
    let (small, xs) = sheet(10, 1);
    let (large, xl) = sheet(17, 1);
    assert!(small.dof_count() <= AUTO_DENSE_MAX_DOFS && large.dof_count() > AUTO_DENSE_MAX_DOFS);
    let s = ModalSettings::default();
    let a = modes(&small, &xs, &s).unwrap();
    let b = modes(&large, &xl, &s).unwrap();
    assert_eq!(a.solver.solver, EigenSolver::Dense);
    assert_eq!(b.solver.solver, EigenSolver::Partial);
    assert!(b.solver.partial_failure.is_none());
    for r in [&a, &b] {
        assert_eq!(r.rigid_count, 6);
        assert_eq!(r.flexible.first_mode, 7);
        assert_eq!(r.eigenvalues.len(), 30);
        assert!(r.stiff.first_mode >= 16);
        // the ratio of the selected modes' eigenvalues (above 1 by ordering alone)
        let expected = r.eigenvalues[r.stiff.first_mode - 1] / r.eigenvalues[6];
        assert!((r.stiff_to_flexible_ratio - expected).abs() <= 1e-6 * expected, "{expected}");
        // the flexible mode of a thin sheet is bending/twisting, not stretching
        assert!(r.modes[6].fractions.unwrap().hinges > 0.5);
    }
    // the same model by both solvers: same eigenvalues
    let dense = modes(&large, &xl, &ModalSettings { solver: EigenSolver::Dense, ..s }).unwrap();
    for (p, d) in b.eigenvalues.iter().zip(&dense.eigenvalues).skip(6) {
        assert!((p - d).abs() <= 1e-8 * d);
    }
}

#[test]
fn results_serialize_as_plain_tables() {
    let (model, x) = sheet(6, 2);
    let a = modes(&model, &x, &ModalSettings::default()).unwrap();
    let v = serde_json::to_value(&a).unwrap();
    for key in [
        "eigenvalues",
        "modes",
        "clusters",
        "flexible",
        "stiff",
        "stiff_to_flexible_ratio",
        "solver",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!(v.get("vectors").is_none() && v["stiff"].get("direction").is_none());
    let row = &v["modes"][6];
    assert_eq!(row["mode"], 7);
    assert!(row["fractions"]["bars"].is_number() && row["energy"]["bending"].is_number());
    assert!(v["modes"][0]["fractions"].is_null());
    assert_eq!(v["stiff"]["rule"], "z_participation");
}

#[test]
fn settings_read_from_a_problem_file_fragment() {
    let s: ModalSettings = serde_json::from_str(
        r#"{"count": 20, "solver": "partial",
            "stiff_rule": {"paper_z_participation": {"first_mode": 16, "last_mode": 20}}}"#,
    )
    .unwrap();
    assert_eq!((s.count, s.solver), (20, EigenSolver::Partial));
    assert_eq!(
        s.stiff_rule,
        Some(StiffModeRule::PaperZParticipation { first_mode: 16, last_mode: Some(20) })
    );
    assert_eq!(s.rigid_tolerance, ModalSettings::default().rigid_tolerance);
    let e = serde_json::from_str::<ModalSettings>(r#"{"cout": 20}"#).unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown field `cout`, expected one of `count`, `solver`, `rigid_tolerance`, `shift`, \
         `cluster_tolerance`, `residual_tolerance`, `max_restarts`, `stiff_rule` at line 1 column 7"
    );
    let (model, x) = sheet(3, 3);
    let err = modes(&model, &x, &ModalSettings { rigid_tolerance: -1.0, ..s }).unwrap_err();
    assert!(matches!(err, ModalError::InvalidSetting { field: "rigid_tolerance", .. }));
    assert_eq!(
        err.to_string(),
        "invalid modal setting `rigid_tolerance` = -1: must be finite, >= 0 and < 1"
    );
}
