//! What a point computes: the main scalars, the Newton counters and the design.

use serde::{Deserialize, Serialize};

/// The design of a point: where the SMAs attach, how far they are stretched, where the load
/// sits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct PointDesign {
    /// Installed SMAs' ends on the faces (`face [u, v]`), mirror images included.
    pub ends: Vec<[String; 2]>,
    /// Installed length / free length of each SMA.
    pub prestretch: Vec<f64>,
    /// Load centre offset on the tray (x, y), m.
    pub load_centre: [f64; 2],
}

/// What a point computes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct PointOutput {
    /// Step per cycle, m: the mean over the periodic orbit's period.
    pub step_m: f64,
    /// Cycles in the orbit's period (0 in stores written before the orbit was sought).
    #[serde(default)]
    pub period: usize,
    /// Every cycle's step, the transient ones first, m.
    #[serde(default)]
    pub cycle_steps_m: Vec<f64>,
    /// Payload, multiple of the self-weight.
    pub payload_multiple: f64,
    /// Payload, N.
    pub payload_n: f64,
    /// Apex (or top) height of the loaded shape, m.
    pub loaded_height_m: Option<f64>,
    /// Stiff/flexible eigenvalue ratio at the rest shape (with `modes`).
    pub eigen_ratio: Option<f64>,
    /// Largest hot wire shear stress of the SMAs, Pa.
    pub max_wire_stress_pa: Option<f64>,
    /// Newton iterations of loading and gait (form-finding, shared between points, not
    /// counted).
    pub newton_iterations: usize,
    /// Newton load increments of loading and gait.
    pub newton_increments: usize,
    /// The design evaluated (for an optimization: the best design).
    pub design: PointDesign,
    /// For an optimization: objective, feasibility, evaluations and solves.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimization: Option<serde_json::Value>,
}

impl PointOutput {
    /// Names accepted by [`PointOutput::scalar`].
    pub const SCALARS: [&'static str; 7] = [
        "step_mm",
        "payload_multiple",
        "payload_n",
        "loaded_height_mm",
        "eigen_ratio",
        "max_wire_stress_mpa",
        "newton_iterations",
    ];

    /// A scalar output by name (`None` when not computed or unknown).
    pub fn scalar(&self, name: &str) -> Option<f64> {
        match name {
            "step_mm" => Some(self.step_m * 1e3),
            "payload_multiple" => Some(self.payload_multiple),
            "payload_n" => Some(self.payload_n),
            "loaded_height_mm" => self.loaded_height_m.map(|h| h * 1e3),
            "eigen_ratio" => self.eigen_ratio,
            "max_wire_stress_mpa" => self.max_wire_stress_pa.map(|s| s * 1e-6),
            "newton_iterations" => Some(self.newton_iterations as f64),
            _ => None,
        }
    }
}
