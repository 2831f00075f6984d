//! Tables of `docs/validation.md`, so that a test fails when a documented number drifts from
//! the code: a test recomputes a row and compares it with the printed cells, at their
//! printed precision.

/// The text of `docs/validation.md`.
pub fn validation_doc() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/validation.md");
    std::fs::read_to_string(path).expect("docs/validation.md")
}

/// The body rows (cells trimmed) of the first markdown table of `docs/validation.md` whose
/// header line starts with `header` (after the separator line, up to the first line that is
/// not a table row). Panics when there is no such table: the doc lost the table.
pub fn table(header: &str) -> Vec<Vec<String>> {
    let doc = validation_doc();
    let mut lines = doc.lines().skip_while(|l| !l.starts_with(header));
    assert!(lines.next().is_some(), "docs/validation.md has no table headed {header:?}");
    lines
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim().trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect()
}

/// The row of `table(header)` whose first cell is `first` (exactly); panics when absent.
pub fn row(header: &str, first: &str) -> Vec<String> {
    let rows = table(header);
    rows.iter().find(|r| r[0] == first).cloned().unwrap_or_else(|| {
        panic!("docs/validation.md: table {header:?} has no row {first:?}: {rows:?}")
    })
}

/// The row of `table(header)` whose first cell starts with `first`.
pub fn row_starting(header: &str, first: &str) -> Vec<String> {
    let rows = table(header);
    rows.iter().find(|r| r[0].starts_with(first)).cloned().unwrap_or_else(|| {
        panic!("docs/validation.md: table {header:?} has no row starting {first:?}: {rows:?}")
    })
}

/// Asserts that `cell` contains `value` (a number formatted at the doc's precision, with
/// its unit) as a whole token: no digit, letter or decimal point joins it on either side, so
/// the mode count "6" is not found in "16" nor "0.32" in "0.325". Names the table row.
pub fn assert_cell_has(cell: &str, value: &str, what: &str) {
    assert!(
        has_token(cell, value),
        "docs/validation.md, {what}: the code gives {value:?}, the doc says {cell:?}"
    );
}

/// Whether `value` occurs in `cell` with no alphanumeric character or `.` beside it (a `.`
/// that ends a sentence, followed by a space or the end, does not join).
pub fn has_token(cell: &str, value: &str) -> bool {
    cell.match_indices(value).any(|(i, _)| {
        let before = cell[..i].chars().next_back();
        let mut rest = cell[i + value.len()..].chars();
        let after = rest.next();
        let joins = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric());
        let decimal = |c: Option<char>, next: Option<char>| {
            c == Some('.') && next.is_some_and(|n| n.is_ascii_digit())
        };
        // only a value's alphanumeric ends can be joined ("2.43 N (" ends in a bracket)
        let starts = value.starts_with(char::is_alphanumeric);
        let ends = value.ends_with(char::is_alphanumeric);
        // a digit after a decimal point continues a number ("60.75" holds no "0.75")
        let digit_after_point =
            before == Some('.') && value.starts_with(|c: char| c.is_ascii_digit());
        let open_start = !starts || !(joins(before) || digit_after_point);
        let open_end = !ends || !(joins(after) || decimal(after, rest.next()));
        open_start && open_end
    })
}
