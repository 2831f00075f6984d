//! The verdict of a gradient check over many rows, for tests: [`judge`] classifies one row
//! `Ok`, `Unresolved` or `Fail`; a [`Judgement`] passes only if no row fails and every
//! unresolved row is on its explicit allow-list, each entry with a [`Reason`] that the row's
//! differences bear out and a stated justification. An entry that matches no unresolved row
//! is stale and fails too, so the list shrinks when the differences improve.
//!
//! Rows are named `functional/parameter` (`step/free_length[0]`); an entry's pattern
//! matches names with `*` standing for any run of characters (`theta*/load_centre[y]`).

use super::check::{judge, relative_error, Difference, Status, NEGLIGIBLE};

/// A symmetry zero changes `J` by less than this fraction of `|J|` when the parameter changes
/// by its own size: `|adjoint| <= SYMMETRY_ZERO |J| / s`.
pub const SYMMETRY_ZERO: f64 = 1e-8;

/// Why an unresolved row is accepted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    /// A symmetry makes the derivative zero; the differences see their own noise. Borne
    /// out when the adjoint is zero to [`SYMMETRY_ZERO`].
    SymmetryZero,
    /// The derivative is below the noise of the differences (the solver's round-off through
    /// `1 / h`). Borne out when no evaluation changed the active set (else that is why).
    BelowDifferenceNoise,
    /// An evaluation of the sweep changed the walk's active set (a foot sticks instead of
    /// sliding): the differences straddle a kink the adjoint does not see. Borne out when
    /// the differences record such a change ([`Difference::active_set_changed`]).
    ActiveSetChange,
}

impl Reason {
    /// Whether `adjoint` and `fd` bear this reason out (the reason's doc).
    fn holds(self, adjoint: f64, fd: &Difference) -> bool {
        match self {
            Reason::SymmetryZero => adjoint.abs() <= SYMMETRY_ZERO / NEGLIGIBLE * fd.negligible,
            Reason::BelowDifferenceNoise => !fd.active_set_changed,
            Reason::ActiveSetChange => fd.active_set_changed,
        }
    }
}

/// One allow-list entry.
#[derive(Debug, Clone)]
struct Allowance {
    pattern: String,
    reason: Reason,
    why: String,
}

/// One judged row.
#[derive(Debug, Clone)]
pub struct Verdict {
    /// `functional/parameter`.
    pub name: String,
    /// The adjoint value.
    pub adjoint: f64,
    /// The differences' value.
    pub difference: f64,
    /// [`relative_error`].
    pub relative_error: f64,
    /// [`judge`]'s verdict.
    pub status: Status,
    /// The allow-list entry an unresolved row matches first, and whether its reason holds.
    allowed: Option<(usize, bool)>,
    note: Option<String>,
}

/// The rows of a gradient check against an allow-list of unresolved rows.
#[derive(Debug, Clone)]
pub struct Judgement {
    tolerance: f64,
    allowances: Vec<Allowance>,
    rows: Vec<Verdict>,
}

/// Whether `name` matches `pattern`, `*` standing for any run of characters.
pub fn matches(pattern: &str, name: &str) -> bool {
    let mut parts = pattern.split('*');
    let first = parts.next().unwrap_or("");
    let Some(mut rest) = name.strip_prefix(first) else { return false };
    let parts: Vec<&str> = parts.collect();
    let Some((last, middle)) = parts.split_last() else { return rest.is_empty() };
    for part in middle {
        match rest.find(part) {
            Some(i) => rest = &rest[i + part.len()..],
            None => return false,
        }
    }
    rest.ends_with(last)
}

impl Judgement {
    /// An empty judgement at relative `tolerance` ([`judge`]).
    pub fn new(tolerance: f64) -> Self {
        Self { tolerance, allowances: Vec::new(), rows: Vec::new() }
    }

    /// Accepts the unresolved rows matching `pattern` for `reason`, justified by `why`.
    pub fn allow(mut self, pattern: &str, reason: Reason, why: &str) -> Self {
        let (pattern, why) = (pattern.to_string(), why.trim().to_string());
        self.allowances.push(Allowance { pattern, reason, why });
        self
    }

    /// Judges the row `functional/parameter`.
    pub fn add(
        &mut self,
        functional: &str,
        parameter: &str,
        adjoint: f64,
        fd: &Difference,
    ) -> Status {
        let name = format!("{functional}/{parameter}");
        let status = judge(adjoint, fd, self.tolerance);
        let allowed = (status == Status::Unresolved)
            .then(|| self.allowances.iter().position(|a| matches(&a.pattern, &name)))
            .flatten()
            .map(|i| (i, self.allowances[i].reason.holds(adjoint, fd)));
        self.rows.push(Verdict {
            name,
            adjoint,
            difference: fd.value,
            relative_error: relative_error(adjoint, fd),
            status,
            allowed,
            note: fd.note.clone(),
        });
        status
    }

    /// The rows judged so far.
    pub fn rows(&self) -> &[Verdict] {
        &self.rows
    }

    /// How many rows have `status`.
    pub fn count(&self, status: Status) -> usize {
        self.rows.iter().filter(|r| r.status == status).count()
    }

    /// Why the check does not pass: failed rows, unresolved rows not on the allow-list or
    /// whose reason the differences do not bear out, entries without a justification, and
    /// stale entries (matching no unresolved row). Empty when it passes.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        for r in &self.rows {
            let what = format!(
                "{}: adjoint {:e} vs differences {:e}, relative error {:.1e} ({:?})",
                r.name, r.adjoint, r.difference, r.relative_error, r.note
            );
            match (r.status, r.allowed) {
                (Status::Fail, _) => out.push(format!("failed {what}")),
                (Status::Unresolved, None) => out.push(format!("unresolved, not listed, {what}")),
                (Status::Unresolved, Some((i, false))) => out.push(format!(
                    "listed as {:?} but the differences do not bear it out: {what}",
                    self.allowances[i].reason
                )),
                _ => {}
            }
        }
        for (i, a) in self.allowances.iter().enumerate() {
            if a.why.is_empty() {
                out.push(format!(
                    "allow-list entry {} ({:?}) states no reason",
                    a.pattern, a.reason
                ));
            }
            if !self.rows.iter().any(|r| r.allowed.is_some_and(|(k, _)| k == i)) {
                out.push(format!(
                    "stale allow-list entry {}: no unresolved row matches",
                    a.pattern
                ));
            }
        }
        out
    }

    /// `rows: ok, unresolved (allowed per reason), failed`.
    pub fn summary(&self) -> String {
        let per_reason: Vec<String> =
            [Reason::SymmetryZero, Reason::BelowDifferenceNoise, Reason::ActiveSetChange]
                .into_iter()
                .map(|reason| {
                    let n = self.rows.iter().filter(|r| {
                        r.allowed.is_some_and(|(i, _)| self.allowances[i].reason == reason)
                    });
                    format!("{reason:?} {}", n.count())
                })
                .collect();
        format!(
            "{} rows: {} ok, {} unresolved (allowed: {}), {} failed",
            self.rows.len(),
            self.count(Status::Ok),
            self.count(Status::Unresolved),
            per_reason.join(", "),
            self.count(Status::Fail)
        )
    }

    /// Panics with [`Self::problems`] unless the check passes; prints the summary.
    pub fn assert_passes(&self, label: &str) {
        let problems = self.problems();
        eprintln!("{label}: {}", self.summary());
        assert!(problems.is_empty(), "{label}: {}\n{}", self.summary(), problems.join("\n"));
    }
}

#[cfg(test)]
#[path = "judgement_tests.rs"]
mod tests;
