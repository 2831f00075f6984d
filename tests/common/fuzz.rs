//! Mutation fuzz of the input files (issue 9, issue 32): take a problem file or a raw model
//! from `problems/`, mutate it as a typo would (delete, duplicate or swap lines, replace a
//! number by 0, -1, 1e300, nan, inf, 2^63 - 1 or -0, flip a character), and draw the command
//! it runs under. The cases come from a fixed-seed ChaCha generator, so a run is
//! reproducible; `fuzz_run.rs` runs them through the binary, `fuzz_oracles.rs` checks them.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The number replacements of the issue.
pub const NUMBERS: [&str; 7] = ["0", "-1", "1e300", "nan", "inf", "9223372036854775807", "-0"];

/// One edit of a text; positions are taken modulo the count of lines, number tokens,
/// replacements or characters.
#[derive(Debug, Clone)]
pub enum Mutation {
    /// Delete a line.
    Delete(usize),
    /// Duplicate a line.
    Duplicate(usize),
    /// Swap two lines.
    Swap(usize, usize),
    /// Replace the k-th number token by one of [`NUMBERS`].
    Number(usize, usize),
    /// Replace a character by a printable ASCII one.
    Flip(usize, char),
}

/// 1 to 3 mutations (numbers three times as likely as each other kind).
pub fn mutations(rng: &mut ChaCha8Rng) -> Vec<Mutation> {
    let count = rng.gen_range(1..=3);
    (0..count)
        .map(|_| {
            let (a, b): (usize, usize) = (rng.gen(), rng.gen());
            match rng.gen_range(0..7) {
                0 => Mutation::Delete(a),
                1 => Mutation::Duplicate(a),
                2 => Mutation::Swap(a, b),
                3..=5 => Mutation::Number(a, b),
                _ => Mutation::Flip(a, rng.gen_range(' '..='~')),
            }
        })
        .collect()
}

/// Byte ranges of the number tokens of `text` (digits with sign, point and exponent).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if !starts {
            i += 1;
            continue;
        }
        let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
        let mut j = i;
        while j < b.len() && (b[j].is_ascii_digit() || b".eE".contains(&b[j])) {
            if b"eE".contains(&b[j]) && j + 1 < b.len() && b[j + 1] == b'-' {
                j += 1;
            }
            j += 1;
        }
        spans.push((start, j));
        i = j;
    }
    spans
}

/// `text` with the mutations applied in order.
pub fn apply(text: &str, edits: &[Mutation]) -> String {
    let mut text = text.to_string();
    for m in edits {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let n = lines.len();
        match *m {
            Mutation::Delete(i) if n > 0 => {
                lines.remove(i % n);
            }
            Mutation::Duplicate(i) if n > 0 => {
                lines.insert(i % n, lines[i % n].clone());
            }
            Mutation::Swap(a, b) if n > 0 => lines.swap(a % n, b % n),
            Mutation::Number(k, v) => {
                let spans = number_spans(&text);
                if !spans.is_empty() {
                    let (s, e) = spans[k % spans.len()];
                    text.replace_range(s..e, NUMBERS[v % NUMBERS.len()]);
                }
                continue;
            }
            Mutation::Flip(k, c) if !text.is_empty() => {
                let chars: Vec<(usize, char)> = text.char_indices().collect();
                let (at, old) = chars[k % chars.len()];
                text.replace_range(at..at + old.len_utf8(), &c.to_string());
                continue;
            }
            _ => {}
        }
        text = lines.join("\n") + "\n";
    }
    text
}

/// A seed file: its name (`problems/...`) and text.
#[derive(Debug, Clone)]
pub struct Seed {
    /// Path relative to the crate root.
    pub name: String,
    /// Contents.
    pub text: String,
}

/// The seed files: every problem file and raw model in `problems/`, sorted by name.
pub fn seeds() -> Vec<Seed> {
    let mut out: Vec<Seed> = std::fs::read_dir("problems")
        .expect("problems/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "json"))
        .map(|p| Seed {
            name: p.display().to_string(),
            text: std::fs::read_to_string(&p).expect("readable"),
        })
        .collect();
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out
}

/// A generator of cases from a fixed seed.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}
