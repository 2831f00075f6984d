//! Goal: the heating half cycle of a corner whose load-controlled Newton stops part-way up
//! the SMA ramp (issue 13: SMA ends at xy [5, 5] and zx [1, 2], Newton stopped at 83 % of
//! the ramp) is followed through its limit point by path following and the snap, or ends in
//! the typed snap-through error with the ramp fraction and the state.

use activeweave::gait::GaitError;
use activeweave::model::CoilSpring;
use activeweave::robot::{install, walk, ActuatorSpec, HoleRef, Robot, RobotError};
use activeweave::scene::Problem;
use activeweave::solve::{BranchChoice, NewtonSettings, SolveError};

fn corner_with(from: HoleRef, to: HoleRef) -> (Robot, Problem) {
    let problem = Problem::default_corner();
    let mut r = Robot::assemble(
        problem.robot.build().unwrap(),
        &[],
        &problem.load,
        &problem.solver.form_finding,
    )
    .unwrap();
    let spec = ActuatorSpec {
        from,
        to,
        mirror: true,
        spring: CoilSpring::paper(),
        installed_length: None,
    };
    r.actuators = install(&mut r.model, &r.weave, &r.rest.positions, &[spec]).unwrap();
    (r, problem)
}

#[test]
fn the_heating_of_xy55_zx12_stops_at_its_limit_point_with_a_typed_snap_through() {
    // load-controlled Newton stops near 83 % of the SMA ramp; path following from 90 % of
    // that fraction finds the limit point there (the path turns back), and no stable state
    // past it is reached by the patient descent: the error names the fraction and the state
    let (r, problem) = corner_with(HoleRef::grid("xy", 5, 5), HoleRef::grid("zx", 1, 2));
    let plain = walk(&r, &problem.gait, &problem.solver.equilibrium).unwrap_err().to_string();
    assert!(
        plain.starts_with(
            "heating half of the cycle: Newton did not converge: reached lambda = 0.8"
        ),
        "{plain}"
    );
    let settings = NewtonSettings { limit_points: true, ..problem.solver.equilibrium.clone() };
    let err = walk(&r, &problem.gait, &settings).unwrap_err();
    let RobotError::Gait(GaitError::Solve { half, source }) = &err else {
        panic!("expected a gait solve error, got {err}");
    };
    assert_eq!(*half, "heating");
    match source {
        SolveError::SnapThrough { lambda, positions, .. } => {
            assert!((0.80..0.86).contains(lambda), "{err}");
            assert_eq!(positions.len(), r.model.dof_count());
            assert!(positions.iter().all(|p| p.is_finite()));
            assert!(
                err.to_string()
                    .starts_with("heating half of the cycle: snap-through at ramp fraction 0.8"),
                "{err}"
            );
            // the symmetric path lost stability just before its limit point
            assert!(
                err.to_string().contains(
                    "before the limit point the path is unstable from ramp fraction 0.82"
                ),
                "{err}"
            );
        }
        other => panic!("expected SnapThrough, got {other}"),
    }
}

#[test]
fn a_symmetric_corner_that_buckles_without_a_limit_point_is_a_typed_bifurcation() {
    // SMA ends xy [3, 0] and zx [3, 3] (mirrored): the cooling ramp's load-controlled Newton
    // stops at 94 %; its last converged state is already unstable and the path from there
    // reaches the end of the ramp with no limit point on an unstable branch. The error names
    // the fraction, the (negative) critical eigenvalue of the tangent and the state.
    let (r, problem) = corner_with(HoleRef::grid("xy", 3, 0), HoleRef::grid("zx", 3, 3));
    let settings = NewtonSettings { limit_points: true, ..problem.solver.equilibrium.clone() };
    let err = walk(&r, &problem.gait, &settings).unwrap_err();
    let RobotError::Gait(GaitError::Solve { half, source }) = &err else {
        panic!("expected a gait solve error, got {err}");
    };
    assert_eq!(*half, "cooling");
    match source {
        SolveError::Bifurcation { lambda, eigenvalue, positions, .. } => {
            assert!((0.9..=1.0).contains(lambda), "{err}");
            assert!(*eigenvalue < 0.0, "{err}");
            assert_eq!(positions.len(), r.model.dof_count());
            assert!(positions.iter().all(|p| p.is_finite()));
            let text = err.to_string();
            assert!(
                text.starts_with(
                    "cooling half of the cycle: bifurcation: the equilibrium path is unstable \
                     from ramp fraction 0.9"
                ),
                "{text}"
            );
        }
        other => panic!("expected Bifurcation, got {other}"),
    }
}

#[test]
fn a_chosen_branch_at_the_heating_bifurcation_of_xy55_zx12_is_subcritical_and_snaps() {
    // with a branch chosen, the path's bifurcation is located by bisection (ramp fraction
    // 0.8271, before the limit point at 0.8276 the symmetric path reaches) and the switch
    // converges onto the branch along +phi; that branch is unstable from there on (the load
    // falls along it), so the structure snaps at the bifurcation. The jump, now started off
    // the symmetric saddle, still does not settle: the typed error says all this.
    let (r, problem) = corner_with(HoleRef::grid("xy", 5, 5), HoleRef::grid("zx", 1, 2));
    let settings = NewtonSettings {
        limit_points: true,
        bifurcation: BranchChoice::Positive,
        ..problem.solver.equilibrium.clone()
    };
    let err = walk(&r, &problem.gait, &settings).unwrap_err();
    let RobotError::Gait(GaitError::Solve { half, source }) = &err else {
        panic!("expected a gait solve error, got {err}");
    };
    assert_eq!(*half, "heating");
    let SolveError::SubcriticalSnap { lambda, positions, .. } = source else {
        panic!("expected SubcriticalSnap, got {err}");
    };
    assert!((0.826..0.8276).contains(lambda), "{err}");
    assert_eq!(positions.len(), r.model.dof_count());
    assert!(
        err.to_string().starts_with(
            "heating half of the cycle: snap-through at the bifurcation at ramp fraction 0.827"
        ) && err.to_string().contains(
            "the chosen branch is unstable from there on (a subcritical bifurcation) and no \
             stable state past it was found (Newton did not converge"
        ),
        "{err}"
    );
}
