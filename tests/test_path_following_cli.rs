//! Goal: `activeweave solve FILE --path ...` traces the von Mises truss through both limit
//! points, writes the curve (CSV, PNG, SVG), and names bad `--dof` values exactly.

mod common;
use common::cli::activeweave;

/// The closed-form load factor of problems/von_mises_snap.json (k = 1000 N/m, a = 1 m,
/// h0 = 0.5 m, F = 100 N) at apex displacement `u`: `lambda F = 2 k z (L0 / L - 1)`.
fn lambda_exact(u: f64) -> f64 {
    let z = 0.5 + u;
    let (l0, l) = (1.25_f64.sqrt(), (1.0 + z * z).sqrt());
    2000.0 * z * (l0 / l - 1.0) / 100.0
}

#[test]
fn solve_path_generalized_writes_the_snap_through_curve() {
    let dir = std::env::temp_dir().join(format!("aw-path-{}", std::process::id()));
    let (code, out, err) = activeweave(&[
        "solve",
        "problems/von_mises_snap.json",
        "--path",
        "generalized",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("recorded dof node 2 z") && out.contains("stop: LambdaEnd"), "{out}");
    assert_eq!(out.matches("limit point  lambda").count(), 2, "{out}");
    let csv = std::fs::read_to_string(dir.join("load_path.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("lambda,displacement_m,iterations,stable,gsp"));
    let rows: Vec<Vec<f64>> =
        lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert!(rows.len() > 20);
    for r in &rows {
        assert!((r[0] - lambda_exact(r[1])).abs() < 1e-8, "{r:?}");
    }
    assert_eq!(rows.last().unwrap()[0], 1.0);
    for f in ["load_path.png", "load_path.svg"] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 1000, "{f}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn solve_path_rejects_a_bad_dof() {
    let (code, _, err) = activeweave(&[
        "solve",
        "problems/von_mises_snap.json",
        "--path",
        "displacement",
        "--dof",
        "2:w",
    ]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        "error: --dof \"2:w\": expected NODE:AXIS with AXIS x, y or z, e.g. 2:z"
    );
    let (code, _, err) = activeweave(&[
        "solve",
        "problems/von_mises_snap.json",
        "--path",
        "displacement",
        "--dof",
        "0:z",
    ]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        "error: problems/von_mises_snap.json: path.monitor: DOF 2 (node 0, axis z) is not a free \
         DOF of the model"
    );
}
