//! The plate probe of the crush: from the last equilibrium, the tray is replaced by a level
//! plate `z <= h` on the tray nodes, lowered step by step (displacement control, Crisfield
//! 1991, vol. 1, sec. 9.2); the plate force `F(h) = sum N_i` is the load carried at `h`. A
//! fall of `F` while `h` falls is a limit point passed; once `F` reaches the target load,
//! load control resumes from that state. Each plate step is taken in adaptive sub-steps, with
//! the snap's jump where the weave under the plate snaps ([`PlateSteps`]).

use super::{stop_of, Collapse, Control, CrushSettings, CrushStop, Run, Setup};
use crate::contact::{ContactEquilibrium, ContactError};
use crate::robot::plate_step::PlateSteps;

/// Relative fall of the plate force that counts as a limit point: the forces converge to
/// `1e-9` of the force scale, so a fall of `1e-6` is no round-off.
const FALL: f64 = 1e-6;

/// Smallest plate step, as a fraction of the first, when bisecting a step that overshoots the
/// target (`2^-30`: tiny payloads move the plate by nanometres); later steps keep its length.
const HALVING_FLOOR: f64 = 9.313225746154785e-10;

/// The limit point of a probe: the largest plate force before the first fall, multiples of
/// the self-weight, and the apex height there, m.
struct Limit {
    peak: f64,
    apex: f64,
    fell: bool,
}

impl Limit {
    /// Takes the plate force `f` at the apex height `apex`. The peak rises only until the
    /// force has fallen: on the crushed branch the force rises again to the target load,
    /// above the limit, and that is not the limit (before, the collapse was reported at the
    /// probe's last force).
    fn observe(&mut self, f: f64, apex: f64) {
        if self.fell {
            return;
        }
        if f > self.peak {
            (self.peak, self.apex) = (f, apex);
        } else if f < self.peak * (1.0 - FALL) {
            self.fell = true;
        }
    }
}

/// The plate force of `eq` (obstacle 1), N.
fn plate_force(eq: &ContactEquilibrium) -> f64 {
    eq.contacts.iter().filter(|c| c.obstacle == 1).map(|c| c.normal_force).sum()
}

/// One plate step from `x` with the plate lowered from `from` to `to`, m, in adaptive
/// sub-steps with the snap's jump where the weave under it snaps ([`PlateSteps`]).
fn plate(s: &mut Setup, x: &[f64], from: f64, to: f64) -> Result<ContactEquilibrium, ContactError> {
    s.solves += 1;
    let steps = PlateSteps {
        model: &s.robot.model,
        supports: &s.supports,
        ground: &s.ground[0],
        plate_nodes: Some(&s.tray.nodes),
        settings: &s.robot.contact,
    };
    steps.take((x, None), from, to).map(|t| t.eq).map_err(|f| f.source)
}

/// Lowers the plate from `run`'s state until it carries `target` multiples, then resumes
/// load control at `target`; `Err` with the reason when it cannot.
pub(super) fn lower(
    run: &mut Run,
    s: &mut Setup,
    settings: &CrushSettings,
    target: f64,
) -> Result<(), CrushStop> {
    let w = s.self_weight;
    let carried = run.carried.unwrap_or(0.0);
    let top = s.tray.nodes.iter().map(|&i| run.x[3 * i + 2]).fold(f64::NEG_INFINITY, f64::max);
    let rest_top =
        s.tray.nodes.iter().map(|&i| s.robot.rest.positions[3 * i + 2]).fold(0.0, f64::max);
    let dh0 = settings.plate_step * rest_top;
    let (mut x, mut h, mut dh) = (run.x.clone(), top, dh0);
    let mut limit = Limit { peak: carried, apex: run.apex(s), fell: false };
    let limit_stop = |peak: f64, h: f64, detail: String| CrushStop::LimitPoint {
        limit: peak,
        target,
        height: h,
        detail,
    };
    loop {
        if h - dh0 <= dh0 {
            let detail = "the plate reached the ground".to_string();
            return Err(if limit.fell {
                limit_stop(limit.peak, h, detail)
            } else {
                stop_of_plate(carried, detail)
            });
        }
        let eq = loop {
            match plate(s, &x, h, h - dh) {
                // a step past the target by more than the level's increment is halved
                // (bisection on the plate height: tiny payloads move the plate by nanometres)
                Ok(eq)
                    if !limit.fell
                        && plate_force(&eq) / w > 2.0 * target - carried
                        && dh > dh0 * HALVING_FLOOR =>
                {
                    dh *= 0.5;
                }
                Ok(eq) => break eq,
                Err(e) if limit.fell => return Err(limit_stop(limit.peak, h, e.to_string())),
                Err(e) => return Err(stop_of(e, carried)),
            }
        };
        h -= dh;
        let f = plate_force(&eq) / w;
        run.record(s.point(&eq, f, h, Control::Displacement));
        x = eq.positions;
        limit.observe(f, x[3 * s.apex + 2]);
        if f >= target {
            break;
        }
    }
    // the last probe point's plate force starts the resumed load ramp
    let from = run.points.last().map(|p| p.multiple);
    let eq = match s.level(&x, from, target) {
        Ok(eq) => eq,
        Err(e) if limit.fell => {
            let detail = format!("load control at the crushed state: {e}");
            return Err(limit_stop(limit.peak, h, detail));
        }
        Err(e) => return Err(stop_of(e, carried)),
    };
    run.x = x;
    run.accept(s, eq, target);
    run.sink_rate = None;
    if limit.fell {
        run.collapses.push(Collapse {
            limit: limit.peak,
            limit_apex: limit.apex,
            crushed_at: target,
            crushed_apex: run.apex(s),
        });
    }
    Ok(())
}

/// The stop of a probe that reached the ground without a limit point.
fn stop_of_plate(at: f64, detail: String) -> CrushStop {
    CrushStop::NotConverged { at, chatter: false, detail }
}

#[cfg(test)]
mod tests {
    use super::Limit;

    #[test]
    fn the_limit_is_the_peak_before_the_fall_not_the_rise_on_the_crushed_branch() {
        // the m = 4 crush's probe: 573.9 x carried, the force falls to 252.6 x and rises
        // to 639.6 x on the crushed branch (docs/validation.md)
        let mut limit = Limit { peak: 573.89, apex: 0.0395, fell: false };
        for (f, apex) in [(500.3, 0.0389), (252.6, 0.0347), (548.0, 0.0013), (639.6, 0.0011)] {
            limit.observe(f, apex);
        }
        assert!(limit.fell);
        assert_eq!((limit.peak, limit.apex), (573.89, 0.0395));
        // a rise before any fall moves the peak
        let mut rising = Limit { peak: 196.4, apex: 0.0434, fell: false };
        rising.observe(208.3, 0.0428);
        assert!(!rising.fell);
        assert_eq!((rising.peak, rising.apex), (208.3, 0.0428));
    }
}
