//! The size a generator would build, checked before anything is allocated.
//!
//! A robot has `S` grid squares (from its dimensions) and each is split `m x m`, so it has
//! about `S m^2` nodes. A problem file is user input: a typo such as `refinement = 50` or
//! `body = [1000, 6]` must end in a message with the estimate, not in an allocation of
//! hundreds of gigabytes or a silent run of many minutes. The estimate is computed in
//! floating point, so that no count overflows.

/// Largest model a problem file may build, nodes (3 DOF each). At this size one `run`
/// (form-finding and two gait cycles) takes about half a minute (see [`estimate`]).
pub const MAX_NODES: usize = 20_000;

/// Longest side of a face, a body or a leg, grid squares (40 squares of 13 mm: 52 cm). A
/// weave far longer than wide is not a robot, and form-finding a 1000 x 6 body took
/// minutes at 12 000 nodes.
pub const MAX_SIDE: usize = 40;

/// Measured reference for the estimates: the woven corner at `m = 6` (2 791 nodes) runs in
/// 1.5 s with 47 MB peak memory (`activeweave run`, docs/robustness.md); time grows about as
/// `nodes^1.4` (docs/performance.md), memory linearly.
const REFERENCE_NODES: f64 = 2791.0;
const REFERENCE_SECONDS: f64 = 1.5;
const REFERENCE_BYTES: f64 = 47e6;
const TIME_EXPONENT: f64 = 1.4;

/// Estimated size of a model: nodes, peak memory and the time of one `run`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeEstimate {
    /// Nodes, about `S m^2`.
    pub nodes: f64,
    /// Peak memory of a run, bytes.
    pub bytes: f64,
    /// Time of one run (form-finding and two cycles) on the reference machine, s.
    pub seconds: f64,
}

/// The estimate for `squares` grid squares at refinement `m`.
pub fn estimate(squares: f64, refinement: usize) -> SizeEstimate {
    let m = refinement as f64;
    let nodes = squares * m * m;
    let ratio = nodes / REFERENCE_NODES;
    SizeEstimate {
        nodes,
        bytes: REFERENCE_BYTES * ratio.max(0.2),
        seconds: REFERENCE_SECONDS * ratio.powf(TIME_EXPONENT),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::weave::error::check_size;

    #[test]
    fn estimates_track_the_corner_and_never_overflow() {
        // the corner: 75 squares; exact counts 75 m^2 + 15 m + 1
        for m in [1usize, 4, 6] {
            let exact = 75 * m * m + 15 * m + 1;
            let e = estimate(75.0, m);
            assert!((e.nodes / exact as f64 - 1.0).abs() < 0.2, "m = {m}: {}", e.nodes);
        }
        assert!(check_size(75.0, 16).is_ok() && check_size(75.0, 17).is_err());
        let big = check_size(75.0, usize::MAX).unwrap_err().to_string();
        assert!(big.starts_with("refinement 18446744073709551615 of 75 grid squares"), "{big}");
    }
}
