//! Goal (issue 31, item 5): every converged state of a walk is checked for states a
//! prototype could not take (faces through each other, hinges folded onto themselves, SMAs
//! below their solid length); `run` reports the least clearance and the violations by
//! state; the optimizer refuses a design whose walk self-penetrates or comes nearer to
//! itself than `min_clearance`, with the named reason.

mod common;
use common::cli::activeweave;

#[test]
fn run_reports_the_walks_clearance() {
    let (code, out, err) = activeweave(&["run"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("  clearance        min 9.18 mm (cycle 2 actuated) over 5 states, clear"),
        "{out}"
    );
    let (code, out, err) = activeweave(&["run", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let c = &v["clearance"];
    assert_eq!(c["states"], 5);
    assert_eq!(c["violation_count"], 0);
    assert_eq!(c["violations"], serde_json::json!([]));
    assert_eq!(format!("{:.2}", c["min_clearance"].as_f64().unwrap() * 1e3), "9.18");
}

/// A clearance the default corner never keeps (20 mm against its 9.18 mm) refuses the
/// starting design with the named reason, before any search.
#[test]
fn the_optimizer_refuses_a_walk_nearer_to_itself_than_min_clearance() {
    let dir = common::cli::scratch("min-clearance");
    let text = std::fs::read_to_string("problems/optimize_corner.toml").unwrap();
    let line = text.lines().find(|l| l.starts_with("min_end_distance")).unwrap();
    let file = dir.join("p.toml");
    std::fs::write(&file, text.replace(line, &format!("{line}\nmin_clearance = 0.02"))).unwrap();
    let (code, _, err) = activeweave(&["optimize", file.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(
            "the walk comes within 0.009183514765018967 m of itself (cycle 1 actuated), below \
             min_clearance = 0.02 m"
        ),
        "{err}"
    );
}
