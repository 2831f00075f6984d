//! Goal (issue 32, item 1): every table of docs/validation.md is read by a test, or is on the
//! doc's list "Tables no test reads" with its reason. A table is read when a string literal
//! of the tests (`tests/`, and `tests` modules of `src/`) is a prefix of its header line and
//! no earlier table's header starts with it: `common::doc::table` takes the first table whose
//! header starts with the string it is given, so that is the table the literal reads.

mod common;

use std::path::{Path, PathBuf};

/// The doc's list: its heading, then one bullet per table, "- `HEADER PREFIX` reason".
const LIST: &str = "### Tables no test reads";

/// The header lines of the markdown tables of `doc`, in order: a `|` line after a line that
/// is not one, followed by a separator line of `|`, `-`, `:` and spaces.
fn headers(doc: &str) -> Vec<String> {
    let lines: Vec<&str> = doc.lines().collect();
    let separator = |l: &str| l.starts_with('|') && l.chars().all(|c| "|-: ".contains(c));
    (0..lines.len().saturating_sub(1))
        .filter(|&i| lines[i].starts_with('|') && separator(lines[i + 1]))
        .filter(|&i| i == 0 || !lines[i - 1].starts_with('|'))
        .map(|i| lines[i].trim_end().to_string())
        .collect()
}

/// The table a prefix reads: the first header that starts with it.
fn resolve(prefix: &str, headers: &[String]) -> Option<usize> {
    headers.iter().position(|h| h.starts_with(prefix))
}

/// The string literals of `source` that start with `"| "`, unescaped (`\"`, `\\`, and a
/// line continuation `\` + newline + indentation), cut at their first newline.
fn table_literals(source: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = source;
    while let Some(start) = rest.find("\"| ") {
        let body = &rest[start + 1..];
        let mut text = String::new();
        let mut chars = body.char_indices();
        let mut end = body.len();
        while let Some((i, c)) = chars.next() {
            match c {
                '"' => {
                    end = i;
                    break;
                }
                '\\' => match chars.next() {
                    Some((_, '\n')) => {
                        // a continuation: skip the next line's indentation
                        let tail = &body[i + 2..];
                        let skip = tail.len() - tail.trim_start().len();
                        for _ in 0..skip {
                            chars.next();
                        }
                    }
                    Some((_, 'n')) => text.push('\n'),
                    Some((_, e)) => text.push(e),
                    None => {}
                },
                c => text.push(c),
            }
        }
        out.push(text.lines().next().unwrap_or("").to_string());
        rest = &body[end.min(body.len())..];
        rest = rest.get(1..).unwrap_or("");
    }
    out
}

/// The `.rs` files under `dir`, recursively.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("source dir") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Whether a file of `src/` is test code: a `tests` directory or module, or `*_tests.rs`.
fn is_test_source(path: &Path) -> bool {
    let s = path.to_string_lossy();
    s.contains("/tests/") || s.ends_with("/tests.rs") || s.ends_with("_tests.rs")
}

/// Every table literal of the test code, with its file.
fn test_literals() -> Vec<(String, PathBuf)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    sources(&root.join("tests"), &mut files);
    let mut src = Vec::new();
    sources(&root.join("src"), &mut src);
    files.extend(src.into_iter().filter(|p| is_test_source(p)));
    files.retain(|p| !p.ends_with("test_validation_tables.rs"));
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("source");
        out.extend(table_literals(&text).into_iter().map(|l| (l, f.clone())));
    }
    out
}

/// The doc's list: `(prefix, reason)` per bullet under [`LIST`], up to the next heading.
fn listed(doc: &str) -> Vec<(String, String)> {
    let Some(at) = doc.find(LIST) else { return Vec::new() };
    let mut out: Vec<(String, String)> = Vec::new();
    for line in doc[at + LIST.len()..].lines().skip(1) {
        if line.starts_with('#') {
            break;
        }
        if let Some(item) = line.strip_prefix("- `") {
            let (prefix, reason) = item.split_once('`').unwrap_or((item, ""));
            out.push((prefix.to_string(), reason.trim().to_string()));
        } else if let Some(last) = out.last_mut().filter(|_| line.starts_with("  ")) {
            last.1.push(' ');
            last.1.push_str(line.trim());
        }
    }
    out
}

/// What is wrong with `doc` against the literals: tables neither read nor listed, listed
/// prefixes that name no table or a table a test reads, reasons too short to be one, and
/// repeated headers (only the first of them can be read).
fn defects(doc: &str, literals: &[String]) -> Vec<String> {
    let headers = headers(doc);
    let mut read = vec![false; headers.len()];
    for l in literals {
        if let Some(k) = resolve(l, &headers) {
            read[k] = true;
        }
    }
    let mut out = Vec::new();
    let list = listed(doc);
    let mut on_list = vec![false; headers.len()];
    for (prefix, reason) in &list {
        match resolve(prefix, &headers) {
            None => out.push(format!("listed {prefix:?} heads no table")),
            Some(k) if read[k] => out.push(format!("listed {prefix:?} is read by a test")),
            Some(k) => on_list[k] = true,
        }
        if reason.len() < 20 {
            out.push(format!("listed {prefix:?} gives no reason: {reason:?}"));
        }
    }
    for (k, h) in headers.iter().enumerate() {
        if headers[..k].contains(h) {
            out.push(format!("table {h:?} repeats an earlier header: no test can read it"));
        } else if !read[k] && !on_list[k] {
            out.push(format!("table {h:?} is read by no test and not on the list {LIST:?}"));
        }
    }
    out
}

#[test]
fn every_table_of_the_validation_page_is_read_or_listed() {
    let literals: Vec<String> = test_literals().into_iter().map(|(l, _)| l).collect();
    let doc = common::doc::validation_doc();
    assert!(headers(&doc).len() >= 20, "the parser finds the page's tables");
    let d = defects(&doc, &literals);
    assert!(d.is_empty(), "docs/validation.md:\n{}", d.join("\n"));
}

#[test]
fn the_meta_test_sees_each_kind_of_defect() {
    let doc = "# t\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n| c | d |\n|---|---|\n\n\
               | a | b |\n|---|---|\n\n| e |\n|---|\n\n### Tables no test reads\n\n\
               - `| c |` because it takes an hour of CPU\n- `| zz |` is gone, it was removed\n\
               - `| e |` short\n\n## next\n";
    let d = defects(doc, &["| a |".to_string(), "| e".to_string()]);
    assert_eq!(
        d,
        [
            "listed \"| zz |\" heads no table",
            "listed \"| e |\" is read by a test",
            "listed \"| e |\" gives no reason: \"short\"",
            "table \"| a | b |\" repeats an earlier header: no test can read it",
        ]
    );
    // unread and unlisted, once the literal is gone
    let d = defects(doc, &["| e".to_string()]);
    assert!(d.contains(&"table \"| a | b |\" is read by no test and not on the list \"### Tables no test reads\"".to_string()), "{d:?}");
}

#[test]
fn literals_are_read_as_the_compiler_reads_them() {
    let src = "let a = \"| x | y |\";\nconst B: &str =\n    \"| m | n \\\n     | o |\";\nlet c = \"| q \\\"r\\\" |\\n| s |\";\nlet d = \"|no\";";
    assert_eq!(table_literals(src), ["| x | y |", "| m | n | o |", "| q \"r\" |"]);
}
