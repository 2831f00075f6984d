//! Goal: the README's main command runs on the embedded default and prints the step size;
//! bad problem files fail with the key and the reason, exit code 2, no panic.

mod common;
use common::cli::activeweave;

#[test]
fn run_prints_the_step_size_of_the_default_corner() {
    let (code, out, err) = activeweave(&["run"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("step size") && out.contains("mm per cycle"), "{out}");
    assert!(out.contains("rate 146.4 N/m"), "{out}");
}

#[test]
fn run_json_is_machine_readable() {
    let (code, out, err) = activeweave(&["run", "problems/woven_corner.toml", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["step_m"].as_f64().unwrap() > 0.0);
    assert_eq!(v["robot"], "corner");
}

#[test]
fn unknown_key_in_a_problem_file_names_it() {
    let dir = std::env::temp_dir().join(format!("aw-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.toml");
    std::fs::write(&f, "[robot.corner]\nrefinment = 2\n").unwrap();
    let (code, _, err) = activeweave(&["run", f.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown field `refinment`"), "{err}");
    std::fs::write(&f, "[robot.corner]\nrefinement = 2\n[load]\npayload = -3.0\n").unwrap();
    let (code, _, err) = activeweave(&["run", f.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        format!(
            "error: {}: load.payload = -3 is out of range: 0 <= payload <= 1000000",
            f.display()
        )
    );
    std::fs::write(&f, "[robot.corner\n").unwrap();
    let (code, _, err) = activeweave(&["run", f.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("invalid problem file: TOML parse error at line 1"), "{err}");
}

#[test]
fn vtk_files_are_written() {
    let dir = std::env::temp_dir().join(format!("aw-vtk-{}", std::process::id()));
    let (code, _, err) =
        activeweave(&["solve", "problems/von_mises_truss.json", "--vtk", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(dir.join("deformed.vtk")).unwrap();
    assert!(text.contains("POINTS 3") && text.contains("LINES 2"), "{text}");
    let (code, _, err) = activeweave(&["run", "--vtk", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for shape in ["trivial", "rest", "loaded", "actuated"] {
        let text = std::fs::read_to_string(dir.join(format!("{shape}.vtk"))).unwrap();
        assert!(text.contains("POINTS 91") && text.contains("POLYGONS"), "{shape}");
    }
}

#[test]
fn sweep_writes_csv_and_plots() {
    let dir = std::env::temp_dir().join(format!("aw-sweep-{}", std::process::id()));
    let (code, out, err) = activeweave(&["sweep", "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("payload  70.0 x self-weight"), "{out}");
    let csv = std::fs::read_to_string(dir.join("step_vs_payload.csv")).unwrap();
    assert_eq!(csv.lines().count(), 9, "{csv}");
    assert!(csv.lines().nth(1).unwrap().starts_with("woven_corner,0,0,"), "{csv}");
    assert!(std::fs::metadata(dir.join("step_vs_payload.png")).unwrap().len() > 1000);
}

#[test]
fn solve_a_raw_model() {
    let (code, out, err) = activeweave(&["solve", "problems/von_mises_truss.json", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let z = v["positions"][2][2].as_f64().unwrap();
    assert!(z > 0.0 && z < 0.5, "{z}");
}

#[test]
fn modes_table_vtk_and_plots() {
    let dir = std::env::temp_dir().join(format!("aw-modes-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (code, out, err) = activeweave(&["modes", "--vtk", d, "--plots", d]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("flexible mode    7 (multiplicity 2)"), "{out}");
    assert!(out.contains("stiff/flexible"), "{out}");
    let vtk = std::fs::read_to_string(dir.join("modes.vtk")).unwrap();
    assert!(vtk.contains("mode_7") && vtk.contains("mode_30"));
    for f in ["energy_split.png", "spectrum.png", "energy_split.svg"] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 1000, "{f}");
    }
}
