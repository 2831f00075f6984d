//! Paths from control schedules: actuation cycles of either gait model chained like
//! [`super::walk`] (each cycle starts from the previous cycle's relaxed state), heating the
//! SMAs a [`Schedule`] names, and their planar motions composed into a pose in the ground
//! plane.
//!
//! **Frame.** The path frame is the foot frame of the relaxed shape under load before the
//! first cycle: origin at the centre of the feet `c_0` (their mean in the ground plane), `x`
//! along the centreline `h_0` (back feet to front feet), `y` to its left (counterclockwise).
//!
//! **Composition.** Cycle `k` moves the feet centre by `l1_k` at the angle `theta1_k`
//! counterclockwise from the centreline at the cycle's start, and turns the centreline by
//! `theta2_k` **clockwise** ([`PlanarMotion`]). With the pose `(p_k, psi_k)` (position of
//! the centre, heading counterclockwise from the path frame's `x`) before the cycle,
//!
//! ```text
//! d_k        = l1_k (cos theta1_k, sin theta1_k)      (displacement, in the cycle's start frame)
//! dpsi_k     = -theta2_k                              (rotation, counterclockwise)
//! p_{k+1}    = p_k + R(psi_k) d_k,   R(a) = [[cos a, -sin a], [sin a, cos a]]
//! psi_{k+1}  = psi_k + dpsi_k
//! ```
//!
//! This is exact (not an approximation of small steps): the cycle's motion is read between
//! two relaxed states in one global frame, and the pose is that frame's reading rotated into
//! the path frame (checked to round-off in the tests). A `none` cycle runs no solve and leaves
//! pose and state unchanged.
//!
//! **Left and right.** The SMA of actuator spec 0's mirror pair on the `+y` side of the placed
//! robot (the mean `y` of its two end nodes in the rest shape is positive) is `left`; its
//! mirror image is `right`. On the paper's corner (20 x self-weight), heating only the left
//! SMA turns the robot to the **left** (counterclockwise, `theta2 < 0`, 0.45 degrees per
//! cycle) while its centre moves mostly sideways, to the left (`theta1` 1.26 rad from the
//! centreline, `L1` 0.58 mm per periodic cycle). The stick-slip rule says why: while heating,
//! the front foot sticks and the contracting left SMA swings the back feet (the right back
//! foot slides 0.93 mm forward, the left one 0.79 mm out to the left), which turns the
//! centreline clockwise; while cooling, the back feet stick and the corner springs back by
//! sliding its front foot 1.10 mm to the left (0.17 mm forward), which turns it
//! counterclockwise by more (test `left_turns_left_on_the_corner`; the mirror schedule gives
//! the mirror path, `tests/test_path_schedule.rs`).

use super::schedule::{Schedule, Which};
use super::walk::{GaitSpec, Stepper};
use super::{Robot, RobotError};
use crate::gait::PlanarMotion;
use crate::solve::NewtonSettings;
use nalgebra::{Rotation2, Vector2};
use serde::Serialize;
use thiserror::Error;

/// Position (m) and heading (rad, counterclockwise) of the feet centre in the path frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Pose {
    /// Forward coordinate, m.
    pub x: f64,
    /// Leftward coordinate, m.
    pub y: f64,
    /// Heading of the centreline, counterclockwise from `x`, rad.
    pub heading: f64,
}

impl Pose {
    /// The pose after a cycle of motion `m` from this pose:
    /// `p + R(heading) l1 (cos theta1, sin theta1)`, `heading - theta2`.
    pub fn then(self, m: &PlanarMotion) -> Self {
        let (s, c) = (self.heading + m.theta1).sin_cos();
        Self { x: self.x + m.l1 * c, y: self.y + m.l1 * s, heading: self.heading - m.theta2 }
    }

    /// A point given in this pose's frame (forward, left), in the path frame.
    pub fn place(&self, local: [f64; 2]) -> [f64; 2] {
        let p = Rotation2::new(self.heading) * Vector2::new(local[0], local[1]);
        [self.x + p.x, self.y + p.y]
    }
}

/// One cycle of a path: what was heated, the pose after the cycle and the cycle's motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathRecord {
    /// Cycle number, from 1.
    pub cycle: usize,
    /// What the cycle heated.
    pub which: Which,
    /// Centre after the cycle, forward coordinate, m.
    pub x: f64,
    /// Centre after the cycle, leftward coordinate, m.
    pub y: f64,
    /// Heading after the cycle, counterclockwise, rad.
    pub heading: f64,
    /// Translation of the centre during the cycle, m.
    pub l1: f64,
    /// Its direction, counterclockwise from the centreline at the cycle's start, rad.
    pub theta1: f64,
    /// Clockwise rotation of the centreline during the cycle, rad.
    pub theta2: f64,
    /// Step along the centreline at the cycle's start, m.
    pub step: f64,
}

impl PathRecord {
    /// The pose after the cycle.
    pub fn pose(&self) -> Pose {
        Pose { x: self.x, y: self.y, heading: self.heading }
    }
}

/// A path: the schedule, what it heated and one record per cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Path {
    /// The schedule, in canonical form.
    pub schedule: String,
    /// Actuator indices heated by `both`.
    pub both: Vec<usize>,
    /// Actuator index heated by `left` (if the schedule uses left or right).
    pub left: Option<usize>,
    /// Actuator index heated by `right` (if the schedule uses left or right).
    pub right: Option<usize>,
    /// The feet (name, forward and left coordinates in m) in the path frame at the start:
    /// the foot triangle drawn at each pose.
    pub feet: Vec<(String, [f64; 2])>,
    /// One record per cycle.
    pub records: Vec<PathRecord>,
}

impl Path {
    /// The feet at pose `pose` (the start's foot pattern moved rigidly), in the path frame.
    pub fn outline(&self, pose: &Pose) -> Vec<[f64; 2]> {
        self.feet.iter().map(|(_, p)| pose.place(*p)).collect()
    }
}

/// Why a path could not be computed.
#[derive(Debug, Error)]
pub enum PathError {
    /// The robot or its gait cannot run (e.g. the relaxed shape under load failed).
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The schedule steers but the robot has no mirror pair to steer with.
    #[error("schedule uses '{which}': {reason}")]
    NoSteeringPair {
        /// `left` or `right`.
        which: Which,
        /// Why.
        reason: String,
    },
    /// A cycle failed.
    #[error("cycle {cycle} ({which}): {source}")]
    Cycle {
        /// Cycle number, from 1.
        cycle: usize,
        /// What it heated.
        which: Which,
        /// The failure.
        source: RobotError,
    },
}

/// The actuator indices `[left, right]` of actuator spec 0's mirror pair: `left` has the
/// larger mean `y` of its end nodes in the placed rest shape (`+y` is left of the heading).
pub fn steering_pair(robot: &Robot) -> Result<[usize; 2], String> {
    let pair: Vec<usize> =
        robot.actuators.iter().enumerate().filter(|(_, a)| a.spec == 0).map(|(i, _)| i).collect();
    let &[a, b] = pair.as_slice() else {
        return Err(format!(
            "left and right are the two SMAs of the first [[actuators]] entry and its mirror \
             image, but it installs {} actuator(s): set mirror = true on an SMA off the mirror \
             plane",
            pair.len()
        ));
    };
    let x = &robot.rest.positions;
    let mean_y = |i: usize| {
        let [p, q] = robot.actuators[i].nodes;
        0.5 * (x[3 * p + 1] + x[3 * q + 1])
    };
    let (ya, yb) = (mean_y(a), mean_y(b));
    if ya == yb {
        return Err("the first SMA pair lies on the mirror plane: it has no left side".into());
    }
    Ok(if ya > yb { [a, b] } else { [b, a] })
}

/// Relaxes `robot` under its load and runs the cycles of `schedule` with the gait model of
/// `gait` (the stick-slip rule or frictional feet; `gait.cycles` is not used; `gait.heated` is what `both` heats), composing their
/// motions into a pose (module docs). `progress` is called after every cycle.
pub fn integrate(
    robot: &Robot,
    gait: &GaitSpec,
    schedule: &Schedule,
    newton: &NewtonSettings,
    progress: &mut dyn FnMut(&PathRecord),
) -> Result<Path, PathError> {
    let stepper = Stepper::new(robot, gait, newton)?;
    let count = robot.model.actuators.len();
    let both = gait.heated_actuators(count).map_err(RobotError::OutOfRange)?;
    let steers = schedule.expand().find(|w| matches!(w, Which::Left | Which::Right));
    let pair = match steers {
        Some(which) => Some(
            steering_pair(robot).map_err(|reason| PathError::NoSteeringPair { which, reason })?,
        ),
        None => None,
    };
    let (loaded, _) = stepper.loaded()?;
    let (c0, h0) = (robot.frame.centre(&loaded.positions), robot.frame.heading(&loaded.positions));
    let to_path = Rotation2::new(-h0.y.atan2(h0.x));
    let feet = robot
        .feet
        .iter()
        .map(|f| {
            let p = to_path
                * (Vector2::new(loaded.positions[3 * f.node], loaded.positions[3 * f.node + 1])
                    - c0);
            (f.name.clone(), [p.x, p.y])
        })
        .collect();
    let mut state = loaded.positions;
    let mut pose = Pose::default();
    let mut previous = None;
    let mut records = Vec::with_capacity(schedule.cycles());
    for (k, which) in schedule.expand().enumerate() {
        let heated: Vec<usize> = match (which, pair) {
            (Which::Both, _) => both.clone(),
            (Which::Left, Some([l, _])) => vec![l],
            (Which::Right, Some([_, r])) => vec![r],
            _ => Vec::new(),
        };
        let motion = if heated.is_empty() {
            PlanarMotion { step: 0.0, l1: 0.0, theta1: 0.0, theta2: 0.0 }
        } else {
            let c = stepper
                .cycle_after(&state, &heated, previous.as_ref())
                .map_err(|source| PathError::Cycle { cycle: k + 1, which, source })?;
            state = c.relaxed.positions.clone();
            let motion = c.motion;
            previous = Some(c);
            motion
        };
        pose = pose.then(&motion);
        let record = PathRecord {
            cycle: k + 1,
            which,
            x: pose.x,
            y: pose.y,
            heading: pose.heading,
            l1: motion.l1,
            theta1: motion.theta1,
            theta2: motion.theta2,
            step: motion.step,
        };
        progress(&record);
        records.push(record);
    }
    let (left, right) = (pair.map(|p| p[0]), pair.map(|p| p[1]));
    Ok(Path { schedule: schedule.to_string(), both, left, right, feet, records })
}

#[cfg(test)]
mod tests;
