//! Unit tests of paths: the pose composition against a direct reading of the relaxed states,
//! the way one SMA turns the corner, `none` cycles, and the schedule parser.

use super::super::schedule::{Schedule, ScheduleError, Which};
use super::super::walk::Stepper;
use super::{integrate, steering_pair, Pose};
use crate::gait::PlanarMotion;
use crate::scene::Problem;

fn corner() -> (Problem, crate::robot::Robot) {
    let problem = Problem::default_corner();
    let robot = problem.assemble_robot().expect("the corner assembles");
    (problem, robot)
}

/// Composition of a known sequence of rigid motions: a quarter turn in place then a step
/// forward moves the centre to the left.
#[test]
fn pose_composition_closed_form() {
    let turn =
        PlanarMotion { step: 0.0, l1: 0.0, theta1: 0.0, theta2: -std::f64::consts::FRAC_PI_2 };
    let forward = PlanarMotion { step: 0.002, l1: 0.002, theta1: 0.0, theta2: 0.0 };
    let p = Pose::default().then(&turn).then(&forward);
    assert!(p.x.abs() < 1e-18 && (p.y - 0.002).abs() < 1e-18, "{p:?}");
    assert!((p.heading - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    // a step at theta1 = 90 degrees from heading 90 degrees goes to -x
    let side =
        PlanarMotion { step: 0.0, l1: 0.001, theta1: std::f64::consts::FRAC_PI_2, theta2: 0.0 };
    let q = p.then(&side);
    assert!((q.x + 0.001).abs() < 1e-15 && (q.y - 0.002).abs() < 1e-15, "{q:?}");
    assert_eq!(q.place([0.0, 0.0]), [q.x, q.y]);
}

/// The composed pose equals the feet centre and centreline read directly from the chained
/// relaxed states (rotated into the path frame), to round-off, over a turning schedule.
#[test]
fn composed_pose_matches_the_relaxed_states() {
    let (problem, robot) = corner();
    let stepper = Stepper::new(&robot, &problem.gait, &problem.solver.equilibrium).unwrap();
    let (loaded, _) = stepper.loaded().unwrap();
    let [left, _] = steering_pair(&robot).unwrap();
    let angle = |x: &[f64]| {
        let h = robot.frame.heading(x);
        h.y.atan2(h.x)
    };
    let (c0, a0) = (robot.frame.centre(&loaded.positions), angle(&loaded.positions));
    let mut state = loaded.positions.clone();
    let mut pose = Pose::default();
    for k in 0..6 {
        let heated = if k < 2 { vec![0, 1] } else { vec![left] };
        let c = stepper.cycle(&state, &heated).unwrap();
        state = c.relaxed.positions;
        pose = pose.then(&c.motion);
        let d = nalgebra::Rotation2::new(-a0) * (robot.frame.centre(&state) - c0);
        let scale = pose.x.hypot(pose.y);
        assert!((d.x - pose.x).abs() < 1e-12 * scale, "cycle {k}: {d:?} vs {pose:?}");
        assert!((d.y - pose.y).abs() < 1e-12 * scale, "cycle {k}: {d:?} vs {pose:?}");
        assert!((angle(&state) - a0 - pose.heading).abs() < 1e-12, "cycle {k}: heading");
    }
}

/// Heating the left (+y) SMA alone turns the corner to the left (counterclockwise): theta2 < 0,
/// the heading grows and the path bends towards +y, with the centre moving at more than 45
/// degrees to the left of the centreline (module docs: why).
#[test]
fn left_turns_left_on_the_corner() {
    let (problem, robot) = corner();
    let [left, right] = steering_pair(&robot).unwrap();
    assert_ne!(left, right);
    let y = |i: usize| {
        let [p, q] = robot.actuators[i].nodes;
        robot.rest.positions[3 * p + 1] + robot.rest.positions[3 * q + 1]
    };
    assert!(y(left) > 0.0 && y(right) < 0.0, "left is the +y SMA");
    let stepper = Stepper::new(&robot, &problem.gait, &problem.solver.equilibrium).unwrap();
    let (loaded, _) = stepper.loaded().unwrap();
    let c = stepper.cycle(&loaded.positions, &[left]).unwrap();
    for (f, (h, k)) in
        robot.feet.iter().zip(c.heating_foot_motion.iter().zip(&c.cooling_foot_motion))
    {
        eprintln!("{} heating {:?} cooling {:?}", f.name, h.map(|v| v * 1e3), k.map(|v| v * 1e3));
    }
    let schedule: Schedule = "left*3".parse().unwrap();
    let path =
        integrate(&robot, &problem.gait, &schedule, &problem.solver.equilibrium, &mut |_| {})
            .unwrap();
    let last = path.records.last().unwrap();
    assert!(
        path.records.iter().all(|r| r.theta2 < 0.0 && r.step > 0.0 && r.theta1 > 0.8),
        "{:?}",
        path.records
    );
    assert!(last.heading > 0.0 && last.y > 0.0, "{last:?}");
}

/// `none` cycles keep the pose and the state: `both,none*3,both` equals `both*2` after them.
#[test]
fn none_cycles_leave_the_pose() {
    let (problem, robot) = corner();
    let run = |s: &str| {
        let schedule: Schedule = s.parse().unwrap();
        integrate(&robot, &problem.gait, &schedule, &problem.solver.equilibrium, &mut |_| {})
            .unwrap()
    };
    let with_rest = run("both, rest*3 ,both");
    let plain = run("both*2");
    let r = &with_rest.records;
    assert_eq!(r.len(), 5);
    for k in 1..4 {
        assert_eq!(r[k].which, Which::None);
        assert_eq!(r[k].pose(), r[0].pose());
        assert_eq!(r[k].l1, 0.0);
    }
    assert_eq!(r[4].pose(), plain.records[1].pose());
    assert_eq!(with_rest.left, None, "no steering, no pair needed");
}

#[test]
fn schedule_round_trip_and_errors() {
    let s: Schedule = " Both*10, left*5,RIGHT ,rest*2 ".parse().unwrap();
    assert_eq!(s.to_string(), "both*10,left*5,right*1,none*2");
    assert_eq!(s.cycles(), 18);
    assert_eq!(s.mirrored().to_string(), "both*10,right*5,left*1,none*2");
    assert_eq!(s.to_string().parse::<Schedule>().unwrap(), s);
    assert_eq!("both*3,,left".parse::<Schedule>(), Err(ScheduleError::EmptyItem { index: 2 }));
    assert_eq!("".parse::<Schedule>(), Err(ScheduleError::Empty));
    assert!(matches!("both*-1".parse::<Schedule>(), Err(ScheduleError::BadCount { .. })));
    assert!(matches!(
        "both*5000,left*5001".parse::<Schedule>(),
        Err(ScheduleError::TooManyCycles { total: 10001, .. })
    ));
}
