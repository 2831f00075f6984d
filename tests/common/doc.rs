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
/// its unit), naming the table row.
pub fn assert_cell_has(cell: &str, value: &str, what: &str) {
    assert!(
        cell.contains(value),
        "docs/validation.md, {what}: the code gives {value:?}, the doc says {cell:?}"
    );
}
