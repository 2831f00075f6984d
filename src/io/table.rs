//! CSV tables of numbers (RFC 4180): one header line, then one line per row.
//!
//! Numbers are written with the shortest text that parses back exactly (`1.5`, `2.5e-7`);
//! non-finite values are written as `NaN`, `inf` and `-inf`, which pandas, numpy and Python's
//! `float` read back. Header fields containing a comma, quote or line break are quoted.

use std::path::Path;

use super::error::IoError;
use super::number::fmt_f64;

/// Write a CSV file with the column names `header` and the numeric `rows`.
///
/// Validated before the file is created; see [`csv_string`].
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> Result<(), IoError> {
    let text = csv_string(header, rows)?;
    std::fs::write(path, text).map_err(|e| IoError::io(path, e))
}

/// The CSV text of `header` and `rows` (lines end in `\n`).
///
/// Errors: an empty header ([`IoError::InvalidInput`]) and a row whose length differs from
/// the header's ([`IoError::LengthMismatch`] naming the row, counted from 0).
pub fn csv_string(header: &[&str], rows: &[Vec<f64>]) -> Result<String, IoError> {
    if header.is_empty() {
        return Err(IoError::InvalidInput("CSV header must name at least one column".into()));
    }
    if let Some((i, row)) = rows.iter().enumerate().find(|(_, r)| r.len() != header.len()) {
        return Err(IoError::LengthMismatch {
            array: format!("CSV row {i}"),
            expected: header.len(),
            found: row.len(),
        });
    }
    let mut s = String::new();
    let fields: Vec<String> = header.iter().map(|h| quote(h)).collect();
    s.push_str(&fields.join(","));
    s.push('\n');
    for row in rows {
        let cells: Vec<String> = row.iter().map(|&v| fmt_f64(v)).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    Ok(s)
}

/// RFC 4180 quoting: only when needed, with inner quotes doubled.
pub fn quote(field: &str) -> String {
    let needs =
        field.contains([',', '"', '\n', '\r']) || field.starts_with(' ') || field.ends_with(' ');
    if needs {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_header_and_round_trip_numbers() {
        let rows = vec![vec![0.0, 0.1 + 0.2, -2.5e-7], vec![1.0, f64::NAN, 6.02e23]];
        let s = csv_string(&["step", "load_N", "dx_m"], &rows).unwrap();
        assert_eq!(s, "step,load_N,dx_m\n0,0.30000000000000004,-2.5e-7\n1,NaN,6.02e23\n");
        let back: Vec<f64> =
            s.lines().nth(1).unwrap().split(',').map(|t| t.parse().unwrap()).collect();
        assert_eq!(back, rows[0]);
    }

    #[test]
    fn quotes_header_fields_when_needed() {
        let s = csv_string(&["a,b", "say \"hi\"", "plain"], &[]).unwrap();
        assert_eq!(s, "\"a,b\",\"say \"\"hi\"\"\",plain\n");
    }

    #[test]
    fn bad_inputs_have_exact_messages() {
        let e = csv_string(&["a", "b"], &[vec![1.0, 2.0], vec![3.0]]).unwrap_err();
        assert_eq!(e.to_string(), "CSV row 1: expected 2 entries, found 1");
        let e = csv_string(&[], &[]).unwrap_err();
        assert_eq!(e.to_string(), "invalid input: CSV header must name at least one column");
    }

    #[test]
    fn writes_file_and_reports_bad_path() {
        let dir = std::env::temp_dir().join(format!("activeweave-io-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.csv");
        write_csv(&path, &["x"], &[vec![1.0], vec![2.0]]).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "x\n1\n2\n");
        let bad = dir.join("missing").join("t.csv");
        let e = write_csv(&bad, &["x"], &[]).unwrap_err();
        crate::io::error::assert_not_found(&e, &bad);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
