//! Recovery after compression: the robot walked, and steered along a control schedule, from
//! its rest shape and from the shape it recovered after a [`Compression`] (issue 13, item 2;
//! the paper compresses each robot to a quarter of its height ten times between locomotion
//! runs and finds "the RMS path deviation after compression comparable to without").
//!
//! Both walks use the same model, load case and gait; only the shape they start from
//! differs. Each path is read in its own path frame (the foot frame of its relaxed loaded
//! shape before the first cycle, [`super::path`]), as an experiment starts each run at the
//! origin heading along `x`.
//!
//! **Path deviation.** With the centres `p_k` and headings `psi_k` after cycle `k = 1..n` of
//! the paths before (`b`) and after (`a`), `e_k = |p_k^a - p_k^b|`:
//!
//! ```text
//! rms     = sqrt( (1/n) sum_k e_k^2 )
//! largest = max_k e_k,   end = e_n,   heading = max_k |psi_k^a - psi_k^b|
//! ```
//!
//! The model is deterministic, so "without compression" deviates by exactly 0: an elastic
//! weave that recovers its rest shape walks the same path, and one that the plate pushed onto
//! another equilibrium branch walks another.

use super::compression::Compression;
use super::path::{integrate, Path, PathError};
use super::schedule::Schedule;
use super::walk::{walk, GaitSpec, Walk};
use super::{Robot, RobotError};
use crate::solve::NewtonSettings;
use serde::Serialize;

/// The robot with the shape it recovered after `compression` as its rest shape (the same
/// model and load case).
fn recovered(robot: &Robot, compression: &Compression) -> Robot {
    let mut r = robot.clone();
    r.rest.positions = compression.recovered_rest.clone();
    r
}

/// The robot walking from its rest shape and from the shape it recovered after
/// `compression`.
pub fn steps_before_after(
    robot: &Robot,
    compression: &Compression,
    gait: &GaitSpec,
    newton: &NewtonSettings,
) -> Result<(Walk, Walk), RobotError> {
    let before = walk(robot, gait, newton)?;
    let after = walk(&recovered(robot, compression), gait, newton)?;
    Ok((before, after))
}

/// The paths of `schedule` from the rest shape and from the shape recovered after
/// `compression` ([`integrate`] with no progress callback).
pub fn paths_before_after(
    robot: &Robot,
    compression: &Compression,
    gait: &GaitSpec,
    schedule: &Schedule,
    newton: &NewtonSettings,
) -> Result<(Path, Path), PathError> {
    let before = integrate(robot, gait, schedule, newton, &mut |_| {})?;
    let after = integrate(&recovered(robot, compression), gait, schedule, newton, &mut |_| {})?;
    Ok((before, after))
}

/// How far the path after compression runs from the path before (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathDeviation {
    /// Cycles compared, `n`.
    pub cycles: usize,
    /// Root mean square of the centre distances after each cycle, m.
    pub rms: f64,
    /// Largest centre distance after a cycle, m.
    pub largest: f64,
    /// Centre distance after the last cycle, m.
    pub end: f64,
    /// Largest heading difference after a cycle, rad.
    pub heading: f64,
}

/// The deviation of `after` from `before`, cycle by cycle over the cycles both have (0 for
/// paths without cycles).
pub fn path_deviation(before: &Path, after: &Path) -> PathDeviation {
    let pairs: Vec<_> = before.records.iter().zip(&after.records).collect();
    let distance: Vec<f64> = pairs.iter().map(|(b, a)| (a.x - b.x).hypot(a.y - b.y)).collect();
    let n = distance.len();
    let squares: f64 = distance.iter().map(|e| e * e).sum();
    PathDeviation {
        cycles: n,
        rms: if n == 0 { 0.0 } else { (squares / n as f64).sqrt() },
        largest: distance.iter().copied().fold(0.0, f64::max),
        end: distance.last().copied().unwrap_or(0.0),
        heading: pairs.iter().map(|(b, a)| (a.heading - b.heading).abs()).fold(0.0, f64::max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::schedule::Which;
    use crate::robot::PathRecord;

    fn path(points: &[(f64, f64, f64)]) -> Path {
        let records = points
            .iter()
            .enumerate()
            .map(|(k, &(x, y, heading))| PathRecord {
                cycle: k + 1,
                which: Which::Both,
                x,
                y,
                heading,
                l1: 0.0,
                theta1: 0.0,
                theta2: 0.0,
                step: 0.0,
            })
            .collect();
        Path {
            schedule: String::new(),
            both: vec![0, 1],
            left: None,
            right: None,
            feet: Vec::new(),
            records,
        }
    }

    #[test]
    fn a_shifted_path_deviates_by_the_shift_and_one_off_cycle_by_its_share() {
        let before = path(&[(0.0, 0.0, 0.0), (1e-3, 0.0, 0.0), (2e-3, 0.0, 0.1), (3e-3, 0.0, 0.2)]);
        // every centre moved by (3, 4) mm: every distance is 5 mm
        let shifted =
            path(&[(3e-3, 4e-3, 0.0), (4e-3, 4e-3, 0.0), (5e-3, 4e-3, 0.1), (6e-3, 4e-3, 0.2)]);
        let d = path_deviation(&before, &shifted);
        assert_eq!(d.cycles, 4);
        for v in [d.rms, d.largest, d.end] {
            assert!((v - 5e-3).abs() < 1e-15, "{d:?}");
        }
        assert_eq!(d.heading, 0.0);
        // one of four cycles 2 mm off and turned by 0.3 rad: rms = sqrt(4/4) = 1 mm
        let one = path(&[(0.0, 0.0, 0.0), (1e-3, 2e-3, 0.3), (2e-3, 0.0, 0.1), (3e-3, 0.0, 0.2)]);
        let d = path_deviation(&before, &one);
        assert!((d.rms - 1e-3).abs() < 1e-15 && (d.largest - 2e-3).abs() < 1e-15, "{d:?}");
        assert_eq!(d.end, 0.0);
        assert!((d.heading - 0.3).abs() < 1e-15);
        let d = path_deviation(&path(&[]), &path(&[]));
        assert_eq!((d.cycles, d.rms, d.largest), (0, 0.0, 0.0));
    }
}
