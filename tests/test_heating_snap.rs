//! Goal: the heating half cycle of a corner whose load-controlled Newton stops part-way up
//! the SMA ramp (issue 13: SMA ends at xy [5, 5] and zx [1, 2], Newton stopped at 83 % of
//! the ramp) is followed through its limit point by path following and the snap, or ends in
//! the typed snap-through error with the ramp fraction and the state.

use activeweave::gait::GaitError;
use activeweave::model::CoilSpring;
use activeweave::robot::{install, walk, ActuatorSpec, HoleRef, Robot, RobotError};
use activeweave::scene::Problem;
use activeweave::solve::{NewtonSettings, SolveError};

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
        }
        other => panic!("expected SnapThrough, got {other}"),
    }
}
