//! Text form of numbers in result files: the shortest decimal that parses back to the same `f64`
//! ([`crate::check::short`]: plain decimal for `1e-4 <= |x| < 1e15`, scientific otherwise).

pub(crate) use crate::check::short as fmt_f64;
