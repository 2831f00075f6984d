//! Step size against payload: the same robot (rest shape, actuators) under a list of
//! payloads, solved in parallel (rayon; faer runs sequentially inside each solve).

use super::walk::{walk, GaitSpec};
use super::{Robot, RobotError};
use crate::solve::NewtonSettings;
use rayon::prelude::*;
use serde::Serialize;

/// One point of a payload sweep.
#[derive(Debug, Clone, Serialize)]
pub struct SweepPoint {
    /// Payload multiple of the self-weight.
    pub payload_multiple: f64,
    /// Payload, N.
    pub payload: f64,
    /// Step per cycle, m: the mean over the periodic orbit's period.
    pub step: f64,
    /// Cycles in the orbit's period.
    pub period: usize,
    /// Apex height of the loaded relaxed shape, m.
    pub loaded_height: f64,
    /// Newton iterations of the point.
    pub iterations: usize,
}

/// Step size for each payload multiple (the robot's load case otherwise); a point that fails
/// reports its error.
pub fn step_vs_payload(
    robot: &Robot,
    payloads: &[f64],
    gait: &GaitSpec,
    newton: &NewtonSettings,
) -> Vec<Result<SweepPoint, RobotError>> {
    faer::set_global_parallelism(faer::Par::Seq);
    let apex = robot.weave.node("apex").ok();
    payloads
        .par_iter()
        .map(|&p| {
            let loaded = robot.with_payload(p)?;
            let w = walk(&loaded, gait, newton)?;
            Ok(SweepPoint {
                payload_multiple: p,
                payload: loaded.loads.payload,
                step: w.motion().step,
                period: w.orbit.period,
                loaded_height: apex.map_or(f64::NAN, |a| w.loaded.positions[3 * a + 2]),
                iterations: w.iterations(),
            })
        })
        .collect()
}
