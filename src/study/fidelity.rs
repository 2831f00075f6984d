//! The fidelity table: for each knob of a study's `[[study.fidelity]]` axes (varied one at
//! a time from the problem's settings), the step, the stiff/flexible eigenvalue ratio, the
//! wall time of the point (form-finding included) and the relative errors
//! `|q - q_finest| / |q_finest|` against the axis's last (finest) setting (none where the
//! finest value is zero or round-off of zero, e.g. a friction gait that does not move).

use super::store::PointRow;
use serde::Serialize;

/// One setting of one knob.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FidelityRow {
    /// The knob (the axis key).
    pub knob: String,
    /// The setting (its values).
    pub setting: String,
    /// Step per cycle, mm.
    pub step_mm: Option<f64>,
    /// Stiff/flexible eigenvalue ratio.
    pub eigen_ratio: Option<f64>,
    /// Newton iterations of loading and gait.
    pub newton_iterations: Option<usize>,
    /// Wall time of the point, s.
    pub seconds: f64,
    /// Relative step error against the finest setting.
    pub step_error: Option<f64>,
    /// Relative eigen-ratio error against the finest setting.
    pub ratio_error: Option<f64>,
    /// Why the point failed.
    pub failure: Option<String>,
}

/// A reference at most this fraction of the largest value on its axis cannot be told from
/// zero: steps are accurate to about 4e-6 of their size (the tolerance rows of
/// docs/fidelity.md), and a friction gait that does not move drifts by 1e-17 to 1e-9 m.
const ZERO_REFERENCE: f64 = 1e-5;

/// `|q - r| / |r|`; `None` when either is missing or `r` is zero: `|r| <=`
/// [`ZERO_REFERENCE`] `scale`, with `scale` the largest magnitude on the axis.
fn relative(q: Option<f64>, reference: Option<f64>, scale: f64) -> Option<f64> {
    let (q, r) = (q?, reference?);
    (r.abs() > ZERO_REFERENCE * scale && r != 0.0).then(|| ((q - r) / r).abs())
}

/// The largest magnitude of `values`.
fn scale(values: impl Iterator<Item = Option<f64>>) -> f64 {
    values.flatten().fold(0.0, |m, v| m.max(v.abs()))
}

/// A setting's text: the value of a one-key setting, else `key=value` pairs.
fn setting(overrides: &[(String, toml::Value)]) -> String {
    match overrides {
        [(_, v)] => v.to_string(),
        _ => overrides.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(", "),
    }
}

/// The rows of the fidelity points (groups `fidelity:<key>`), by knob in study order.
pub fn fidelity_table(rows: &[PointRow]) -> Vec<FidelityRow> {
    let mut knobs: Vec<&str> = Vec::new();
    for r in rows {
        if let Some(k) = r.point.group.strip_prefix("fidelity:") {
            if !knobs.contains(&k) {
                knobs.push(k);
            }
        }
    }
    let mut out = Vec::new();
    for knob in knobs {
        let group = format!("fidelity:{knob}");
        let axis: Vec<&PointRow> = rows.iter().filter(|r| r.point.group == group).collect();
        let finest = axis.last().and_then(|r| r.result.as_ref().ok());
        let (ref_step, ref_ratio) =
            (finest.map(|o| o.step_m * 1e3), finest.and_then(|o| o.eigen_ratio));
        let outcomes = || axis.iter().map(|r| r.result.as_ref().ok());
        let step_scale = scale(outcomes().map(|o| o.map(|o| o.step_m * 1e3)));
        let ratio_scale = scale(outcomes().map(|o| o.and_then(|o| o.eigen_ratio)));
        for r in axis {
            let o = r.result.as_ref().ok();
            let step = o.map(|o| o.step_m * 1e3);
            let ratio = o.and_then(|o| o.eigen_ratio);
            out.push(FidelityRow {
                knob: knob.to_string(),
                setting: setting(&r.point.overrides),
                step_mm: step,
                eigen_ratio: ratio,
                newton_iterations: o.map(|o| o.newton_iterations),
                seconds: r.seconds,
                step_error: relative(step, ref_step, step_scale),
                ratio_error: relative(ratio, ref_ratio, ratio_scale),
                failure: r.result.as_ref().err().cloned(),
            });
        }
    }
    out
}

/// The table as markdown (errors in percent, below 0.01 % as relative errors).
pub fn markdown(rows: &[FidelityRow]) -> String {
    let mut s = String::from(
        "| knob | setting | step (mm) | step error | eigen ratio | ratio error | Newton iterations | time (s) |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    let num =
        |v: Option<f64>, digits: usize| v.map_or_else(|| "-".into(), |v| format!("{v:.digits$}"));
    // Percent from 0.01 %, below as a plain relative error (e.g. 2.5e-6), 0 as 0.
    let pct = |v: Option<f64>| {
        v.map_or_else(
            || "-".into(),
            |v| match v {
                0.0 => "0".into(),
                v if v < 1e-4 => format!("{v:.1e}"),
                v => format!("{:.2}%", 100.0 * v),
            },
        )
    };
    for r in rows {
        let step = match &r.failure {
            Some(e) => format!("failed: {}", e.replace('|', "/")),
            None => num(r.step_mm, 4),
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.3} |\n",
            r.knob,
            r.setting.replace('|', "/"),
            step,
            pct(r.step_error),
            r.eigen_ratio.map_or_else(|| "-".into(), |v| format!("{v:.4e}")),
            pct(r.ratio_error),
            r.newton_iterations.map_or_else(|| "-".into(), |n| n.to_string()),
            r.seconds
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reference_that_is_round_off_of_zero_gives_no_relative_error() {
        // the walker at 20 x: the rule steps 0.49 mm, the stuck friction gait (finest) 1e-6 mm
        assert_eq!(relative(Some(0.49), Some(1e-6), 0.49), None);
        assert_eq!(relative(Some(1e-6), Some(1e-6), 0.49), None);
        assert_eq!(relative(Some(0.49), Some(2.6e-17), 0.49), None);
        assert_eq!(relative(Some(1.0), Some(0.0), 1.0), None);
        // a reference above 1e-5 of the axis's largest magnitude keeps its error
        let e = relative(Some(1.5e-6), Some(1e-6), 2e-6).unwrap();
        assert!((e - 0.5).abs() < 1e-12, "{e}");
        assert_eq!(relative(Some(1.0), Some(1e-6), 1.0), None);
        assert_eq!(relative(None, Some(1.0), 1.0), None);
    }
}
