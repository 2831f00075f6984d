use super::*;

/// Differences of value `value` that agree between steps to `agreement`, with `spread`, the
/// size `negligible = 1e-3 |J| / s` and an optional note.
fn fd(value: f64, agreement: f64, spread: f64, negligible: f64, note: Option<&str>) -> Difference {
    Difference {
        step: 1e-5,
        value,
        agreement,
        spread,
        negligible,
        active_set_changed: note.is_some_and(|n| n.contains("active set")),
        note: note.map(str::to_string),
    }
}

/// Converged differences of `d = 2.5`.
fn converged() -> Difference {
    fd(2.5, 1e-10, 1e-9, 1e-9, None)
}

/// Differences that see only noise of size 1e-6 around a zero derivative of a functional
/// with `|J| / s = 100`.
fn noise(note: &str) -> Difference {
    fd(3e-7, 0.8, 1e-6, 0.1, Some(note))
}

#[test]
fn patterns_match_whole_names_with_wildcards() {
    assert!(matches("step/payload", "step/payload"));
    assert!(!matches("step/payload", "step/payload2"));
    assert!(!matches("step/pay", "step/payload"));
    assert!(matches("theta*/load_centre[y]", "theta1/load_centre[y]"));
    assert!(!matches("theta*/load_centre[y]", "theta1/load_centre[x]"));
    assert!(matches("*/free_length*", "l1/free_length_fixed_coils[0]"));
    assert!(matches("*", "anything"));
    assert!(!matches("a*a", "a"));
}

/// The mutation test: an exact adjoint passes, the same adjoint with a flipped sign or off
/// by 1e-5 relative (ten times the tolerance) fails, with the row named.
#[test]
fn a_wrong_gradient_fails() {
    let mut right = Judgement::new(1e-6);
    assert_eq!(right.add("step", "payload", 2.5 * (1.0 + 1e-8), &converged()), Status::Ok);
    assert!(right.problems().is_empty(), "{:?}", right.problems());
    for wrong in [-2.5, 2.5 * (1.0 + 1e-5)] {
        let mut j = Judgement::new(1e-6);
        assert_eq!(j.add("step", "payload", wrong, &converged()), Status::Fail);
        let p = j.problems();
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(p[0].starts_with("failed step/payload: adjoint"), "{p:?}");
    }
}

#[test]
fn an_unresolved_row_fails_unless_listed_with_a_reason() {
    let row = |j: &mut Judgement| j.add("theta1", "payload", 1e-7, &noise("steps disagree"));
    let mut bare = Judgement::new(1e-6);
    assert_eq!(row(&mut bare), Status::Unresolved);
    let p = bare.problems();
    assert_eq!(p.len(), 1);
    assert!(p[0].starts_with("unresolved, not listed, theta1/payload"), "{p:?}");
    let mut listed = Judgement::new(1e-6).allow(
        "theta*/payload",
        Reason::SymmetryZero,
        "the mirror maps the payload to itself and reverses theta1",
    );
    row(&mut listed);
    assert!(listed.problems().is_empty(), "{:?}", listed.problems());
    assert_eq!(
        listed.summary(),
        "1 rows: 0 ok, 1 unresolved (allowed: SymmetryZero 1, BelowDifferenceNoise 0, \
         ActiveSetChange 0), 0 failed"
    );
    // a listed row whose differences converge to a different value still fails
    listed.add("theta2", "payload", 1.0, &converged());
    assert_eq!(listed.count(Status::Fail), 1);
    assert_eq!(listed.problems().len(), 1);
}

#[test]
fn a_reason_the_differences_do_not_bear_out_fails() {
    // no evaluation changed the active set
    let mut j = Judgement::new(1e-6).allow("*", Reason::ActiveSetChange, "a foot sticks");
    j.add("step", "payload", 1e-7, &noise("steps disagree"));
    let p = j.problems();
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].starts_with("listed as ActiveSetChange but the differences do not"), "{p:?}");
    // an evaluation did change it: that, not noise, is why
    let mut j = Judgement::new(1e-6).allow("*", Reason::BelowDifferenceNoise, "round-off");
    j.add("step", "payload", 1e-7, &noise("the active set changes within the sweep"));
    assert!(j.problems()[0].starts_with("listed as BelowDifferenceNoise"));
    let mut j = Judgement::new(1e-6).allow("*", Reason::ActiveSetChange, "a foot sticks");
    j.add("step", "payload", 1e-7, &noise("the active set changes within the sweep"));
    assert!(j.problems().is_empty(), "{:?}", j.problems());
    // a symmetry zero of an adjoint within the differences' noise but not zero: a change by
    // the parameter's size changes J by 1e-7 / (1e-6 / 1e-3) = 0.1 of itself
    let mut j = Judgement::new(1e-6).allow("*", Reason::SymmetryZero, "the mirror");
    j.add("step", "payload", 1e-7, &fd(3e-7, 0.8, 1e-6, 1e-6, Some("steps disagree")));
    assert!(j.problems()[0].starts_with("listed as SymmetryZero"), "{:?}", j.problems());
}

#[test]
fn stale_and_unjustified_entries_fail() {
    let mut j = Judgement::new(1e-6)
        .allow("step/*", Reason::BelowDifferenceNoise, "round-off")
        .allow("l1/*", Reason::BelowDifferenceNoise, " ");
    j.add("step", "payload", 2.5, &converged());
    j.add("l1", "payload", 1e-7, &noise("steps disagree"));
    assert_eq!(
        j.problems(),
        [
            "stale allow-list entry step/*: no unresolved row matches",
            "allow-list entry l1/* (BelowDifferenceNoise) states no reason",
        ]
    );
}
