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
        pad: 0.0,
    };
    r.actuators = install(&mut r.model, &r.weave, &r.rest.positions, &[spec]).unwrap();
    (r, problem)
}

/// The typed error of a snap whose jump lands below the ground: the heating half, the ramp
/// fraction in `fractions`, the apex (node 0) more than 40 mm deep, the state.
fn assert_snaps_through_the_ground(err: &RobotError, fractions: std::ops::Range<f64>, r: &Robot) {
    let RobotError::Gait(GaitError::SnapThroughGround { half, lambda, node, depth, positions }) =
        err
    else {
        panic!("expected a snap through the ground, got {err}");
    };
    assert_eq!(*half, "heating");
    assert!(fractions.contains(lambda), "{err}");
    // the corner turns inside out: its apex ends below the plane of its feet
    assert_eq!(*node, 0, "{err}");
    assert!(*depth > 0.04, "{err}");
    assert_eq!(positions.len(), r.model.dof_count());
    assert!(positions.iter().all(|p| p.is_finite()));
    assert!((positions[2] + depth).abs() < 1e-15, "{err}");
    assert!(
        err.to_string()
            .starts_with("heating half of the cycle: the snap-through at ramp fraction 0.8")
            && err.to_string().ends_with(
                "mm below the ground (this gait model has no ground contact: the weave snaps \
                 through the plane of its feet)"
            ),
        "{err}"
    );
}

#[test]
fn the_heating_snap_of_xy55_zx12_turns_the_corner_inside_out_through_the_ground() {
    // load-controlled Newton stops near 83 % of the SMA ramp; path following from 90 % of
    // that fraction finds the limit point there (the path turns back), and the jump past it
    // (the descent with negative-curvature steps) settles: in a state with the apex 53 mm
    // below the ground, which the rule's model (no ground contact) cannot exclude. Before
    // the negative-curvature steps the jump crept near a saddle and stopped after 400
    // iterations (a typed SnapThrough)
    let (r, problem) = corner_with(HoleRef::grid("xy", 5, 5), HoleRef::grid("zx", 1, 2));
    let fast = NewtonSettings { limit_points: false, ..problem.solver.equilibrium.clone() };
    let plain = walk(&r, &problem.gait, &fast).unwrap_err().to_string();
    assert!(
        plain.starts_with(
            "heating half of the cycle: Newton did not converge: reached lambda = 0.8"
        ),
        "{plain}"
    );
    let settings = NewtonSettings { limit_points: true, ..problem.solver.equilibrium.clone() };
    let err = walk(&r, &problem.gait, &settings).unwrap_err();
    assert_snaps_through_the_ground(&err, 0.8272..0.86, &r);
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

/// The walk of the corner with SMAs xy [5, 5] - zx [1, 2], limit points followed and the
/// `+phi` branch chosen at the bifurcation, its snaps' jumps of `snap_iterations`: the robot
/// and the walk's error.
fn walk_on_the_positive_branch(snap_iterations: usize) -> (Robot, RobotError) {
    let (r, problem) = corner_with(HoleRef::grid("xy", 5, 5), HoleRef::grid("zx", 1, 2));
    let settings = NewtonSettings {
        limit_points: true,
        bifurcation: BranchChoice::Positive,
        snap_iterations,
        ..problem.solver.equilibrium.clone()
    };
    let err = walk(&r, &problem.gait, &settings).unwrap_err();
    (r, err)
}

#[test]
fn a_chosen_branch_at_the_heating_bifurcation_of_xy55_zx12_is_subcritical_and_snaps_there() {
    // with a branch chosen, the path's bifurcation is located by bisection (ramp fraction
    // 0.8271, before the limit point at 0.8276 the symmetric path reaches) and the switch
    // converges onto the branch along +phi; that branch is unstable from there on (the load
    // falls along it), so the structure snaps at the bifurcation, before the limit point. The
    // jump from the switched state lands where the one from the limit point does: the corner
    // inside out, through the ground.
    let (r, err) = walk_on_the_positive_branch(400);
    assert_snaps_through_the_ground(&err, 0.826..0.8272, &r);
}

#[test]
fn a_subcritical_snap_whose_jump_does_not_settle_is_a_typed_stop_at_the_bifurcation() {
    // the case above with a jump of 3 descent iterations (`snap_iterations`), too few to
    // cross the well: the ramp stops with the subcritical snap's error, the bifurcation's
    // ramp fraction and the switched state where the jump started
    let (r, err) = walk_on_the_positive_branch(3);
    let RobotError::Gait(GaitError::Solve {
        half,
        source: SolveError::SubcriticalSnap { lambda, reason, positions },
    }) = &err
    else {
        panic!("expected a subcritical snap, got {err}");
    };
    assert_eq!(*half, "heating");
    assert!((0.826..0.8272).contains(lambda), "{err}");
    assert!(reason.contains("no convergence after 3 iterations"), "{err}");
    assert_eq!(positions.len(), r.model.dof_count());
    assert!(positions.iter().all(|p| p.is_finite()));
    // the switched state is the weave before the jump: its apex still above its feet (the
    // jump that settles turns it inside out, 50-80 mm below them)
    assert!(positions[2] > 0.0, "apex at {} m", positions[2]);
    assert!(err.to_string().contains("a subcritical bifurcation"), "{err}");
}
