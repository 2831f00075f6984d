//! Goal: the SMA at pre-stretch exactly 1 (installed at its free length, Delta = 0: cold and
//! hot stress-free lengths are equal) does nothing, so the step is exactly zero; just below
//! the spring's limit (installed shorter than the free length) is a typed error naming the key.

use activeweave::robot::walk;
use activeweave::scene::Problem;

#[test]
fn prestretch_one_gives_exactly_zero_step() {
    let mut problem = Problem::default_corner();
    let free = problem.actuators[0].spring.free_length;
    problem.actuators.iter_mut().for_each(|a| a.installed_length = Some(free));
    let robot = problem.assemble_robot().unwrap();
    let w = walk(&robot, &problem.gait, &problem.solver.equilibrium).unwrap();
    let m = w.motion();
    assert_eq!(m.step, 0.0, "{m:?}");
    for c in &w.cycles {
        assert_eq!(c.actuated.positions, c.relaxed.positions);
    }
}

#[test]
fn prestretch_below_one_is_a_typed_error() {
    let mut problem = Problem::default_corner();
    let free = problem.actuators[0].spring.free_length;
    problem.actuators.iter_mut().for_each(|a| a.installed_length = Some(free * (1.0 - 1e-12)));
    let err = problem.assemble_robot().unwrap_err().to_string();
    assert_eq!(
        err,
        "actuators[0].installed_length: 0.018999999999981 must be at least the free length \
         0.019 m (an extension spring cannot be compressed below its free length)"
    );
}
