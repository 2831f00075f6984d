//! Planar rigid motion of a robot's foot pattern over one cycle (paper, Fig. 3c):
//! the centre `c` of the feet and the centreline `h` (from the mean of the back feet to the
//! mean of the front feet), both in the ground plane.
//! * `L1 = |c1 - c0|`, `theta1` = angle of `c1 - c0` counterclockwise from `h0`;
//! * `theta2` = rotation of the centreline, **clockwise** positive (paper's convention);
//! * step `Delta = (c1 - c0) . h0 / |h0|` (straight locomotion; forward positive).

use crate::model::node_position;
use nalgebra::Vector2;
use serde::Serialize;

/// Which foot nodes define the front and the back of the robot.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FootFrame {
    /// Front feet nodes.
    pub front: Vec<usize>,
    /// Back feet nodes.
    pub back: Vec<usize>,
}

fn mean_xy(x: &[f64], nodes: &[usize]) -> Vector2<f64> {
    let s: Vector2<f64> = nodes.iter().map(|&n| node_position(x, n).xy()).sum();
    s / nodes.len().max(1) as f64
}

impl FootFrame {
    /// Centre of all feet in the ground plane.
    pub fn centre(&self, x: &[f64]) -> Vector2<f64> {
        let all: Vec<usize> = self.front.iter().chain(&self.back).copied().collect();
        mean_xy(x, &all)
    }

    /// Centre of the front feet in the ground plane.
    pub fn front_centre(&self, x: &[f64]) -> Vector2<f64> {
        mean_xy(x, &self.front)
    }

    /// Centre of the back feet in the ground plane.
    pub fn back_centre(&self, x: &[f64]) -> Vector2<f64> {
        mean_xy(x, &self.back)
    }

    /// Unit centreline direction (back to front).
    pub fn heading(&self, x: &[f64]) -> Vector2<f64> {
        let h = mean_xy(x, &self.front) - mean_xy(x, &self.back);
        h / h.norm().max(f64::MIN_POSITIVE)
    }
}

/// Planar motion between two configurations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanarMotion {
    /// Step along the initial centreline, m (forward positive).
    pub step: f64,
    /// Translation magnitude of the feet centre, m.
    pub l1: f64,
    /// Direction of the translation, counterclockwise from the centreline, rad.
    pub theta1: f64,
    /// Clockwise rotation of the centreline, rad.
    pub theta2: f64,
}

impl PlanarMotion {
    /// Motion of the foot frame from `x0` to `x1`.
    pub fn between(frame: &FootFrame, x0: &[f64], x1: &[f64]) -> Self {
        let d = frame.centre(x1) - frame.centre(x0);
        let h0 = frame.heading(x0);
        let h1 = frame.heading(x1);
        let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
        let theta1 = if d.norm() > 0.0 { cross(h0, d).atan2(h0.dot(&d)) } else { 0.0 };
        let theta2 = -cross(h0, h1).atan2(h0.dot(&h1));
        Self { step: d.dot(&h0), l1: d.norm(), theta1, theta2 }
    }
}
