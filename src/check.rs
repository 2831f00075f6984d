//! Range checks of input values and the text of values in messages.
//!
//! Every setting, parameter and count that a user can type has a documented accepted range;
//! a value outside it is rejected with a message that names its key, shows the value in a
//! short form (`1e300`, not 301 digits) and states the range, e.g.
//! `newton.relative_tolerance = 1e300 is out of range: 0 < relative_tolerance <= 0.001`.

/// Shortest text of `x` that parses back to the same `f64`: plain decimal for
/// `1e-4 <= |x| < 1e15` (and zero), otherwise scientific (`1.5e-7`), so that neither tiny
/// nor huge values expand into hundreds of digits. Non-finite values print as `NaN`, `inf`,
/// `-inf`.
pub fn short(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() || a == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Fixed-point text with `decimals` digits that never shows a negative zero (`-0.0000`):
/// a value that rounds to zero prints as `0.0000`.
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// Scientific text with `digits` decimals that never shows a negative zero (`-0.00e0`).
pub fn sci(x: f64, digits: usize) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    let s = format!("{x:.digits$e}");
    match s.strip_prefix('-') {
        Some(rest)
            if rest.split('e').next().is_some_and(|m| m.chars().all(|c| c == '0' || c == '.')) =>
        {
            rest.to_string()
        }
        _ => s,
    }
}

/// An accepted interval of a real value; each end open or closed, infinite for none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end (`f64::NEG_INFINITY`: none).
    pub lo: f64,
    /// Whether `lo` itself is accepted.
    pub lo_closed: bool,
    /// Upper end (`f64::INFINITY`: none).
    pub hi: f64,
    /// Whether `hi` itself is accepted.
    pub hi_closed: bool,
}

impl Range {
    /// `lo <= v <= hi`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self { lo, lo_closed: true, hi, hi_closed: true }
    }

    /// `0 < v <= hi`.
    pub const fn positive_up_to(hi: f64) -> Self {
        Self { lo: 0.0, lo_closed: false, hi, hi_closed: true }
    }

    /// `0 < v` (finite).
    pub const POSITIVE: Self =
        Self { lo: 0.0, lo_closed: false, hi: f64::INFINITY, hi_closed: false };

    /// `0 <= v` (finite).
    pub const NON_NEGATIVE: Self =
        Self { lo: 0.0, lo_closed: true, hi: f64::INFINITY, hi_closed: false };

    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.lo_closed { v >= self.lo } else { v > self.lo };
        let below = if self.hi_closed { v <= self.hi } else { v < self.hi };
        v.is_finite() && above && below
    }

    /// The range as text about `name`, e.g. `0 < relative_tolerance <= 0.001`.
    pub fn describe(&self, name: &str) -> String {
        let mut s = String::new();
        if self.lo.is_finite() {
            s += &format!("{} {} ", short(self.lo), if self.lo_closed { "<=" } else { "<" });
        }
        s += name;
        if self.hi.is_finite() {
            s += &format!(" {} {}", if self.hi_closed { "<=" } else { "<" }, short(self.hi));
        }
        if !self.lo.is_finite() && !self.hi.is_finite() {
            s += " must be a finite number";
        } else if !self.hi.is_finite() {
            s += " (finite)";
        }
        s
    }

    /// `Ok` when `value` is inside, else the message `key = value is out of range: <range>`
    /// (the range is described with the last component of the dotted `key`).
    pub fn check(&self, key: &str, value: f64) -> Result<(), String> {
        if self.contains(value) {
            return Ok(());
        }
        Err(format!("{key} = {} is out of range: {}", short(value), self.describe(field(key))))
    }
}

/// `Ok` when `lo <= value <= hi`, else `key = value is out of range: lo <= name <= hi`.
pub fn count_in(key: &str, value: usize, lo: usize, hi: usize) -> Result<(), String> {
    if (lo..=hi).contains(&value) {
        return Ok(());
    }
    Err(format!("{key} = {value} is out of range: {lo} <= {} <= {hi}", field(key)))
}

/// The field of a key path: its last component without an index (`sweep.payloads[1]` ->
/// `payloads`).
fn field(key: &str) -> &str {
    let last = key.rsplit('.').next().unwrap_or(key);
    last.split('[').next().unwrap_or(last)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_round_trips_exactly_and_stays_short() {
        for &x in &[0.0, -0.0, 1.0, 0.1 + 0.2, 1.0 / 3.0, -2.5e-7, 6.02e23, 1e-300, f64::MAX] {
            let s = short(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(short(1.5), "1.5");
        assert_eq!(short(2.5e-7), "2.5e-7");
        assert_eq!(short(1e300), "1e300");
        assert_eq!(short(f64::NAN), "NaN");
        assert_eq!(short(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn fixed_never_prints_negative_zero() {
        assert_eq!(fixed(-0.0, 4), "0.0000");
        assert_eq!(fixed(-1e-9, 4), "0.0000");
        assert_eq!(fixed(-0.00005, 4), "-0.0001");
        assert_eq!(fixed(-1.23456, 2), "-1.23");
        assert_eq!(fixed(0.32251, 4), "0.3225");
        assert_eq!(sci(-0.0, 2), "0.00e0");
        assert_eq!(sci(-7.87e-15, 2), "-7.87e-15");
    }

    #[test]
    fn range_messages_name_key_value_and_range() {
        let r = Range::positive_up_to(1e-3);
        assert!(r.contains(1e-3) && r.contains(1e-20) && !r.contains(0.0));
        assert!(!r.contains(f64::NAN) && !r.contains(f64::INFINITY));
        assert_eq!(
            r.check("newton.relative_tolerance", 1e300).unwrap_err(),
            "newton.relative_tolerance = 1e300 is out of range: 0 < relative_tolerance <= 0.001"
        );
        assert_eq!(
            Range::NON_NEGATIVE.check("mass", f64::NAN).unwrap_err(),
            "mass = NaN is out of range: 0 <= mass (finite)"
        );
        assert_eq!(
            count_in("gait.cycles", 0, 1, 10_000).unwrap_err(),
            "gait.cycles = 0 is out of range: 1 <= cycles <= 10000"
        );
        assert!(count_in("gait.cycles", 10_000, 1, 10_000).is_ok());
        assert_eq!(
            Range::closed(0.0, 1e6).check("sweep.payloads[1]", -10.0).unwrap_err(),
            "sweep.payloads[1] = -10 is out of range: 0 <= payloads <= 1000000"
        );
    }
}
