//! Writing results where the user asked: JSON to a file or standard output.

/// `println!` that ends the program quietly when standard output is closed (e.g. piped into
/// `head`), instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::output::print_line(&format!($($arg)*))
    };
}
pub(crate) use outln;

/// Writes one line to standard output; a closed pipe ends the process with success.
pub fn print_line(line: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{line}") {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write to standard output: {e}");
        std::process::exit(2);
    }
}

use anyhow::Context;
use serde::Serialize;
use std::path::Path;

/// Writes `value` as pretty JSON to `path` (`-` = standard output).
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    if path.as_os_str() == "-" {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        match writeln!(out, "{text}") {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => return Err(e.into()),
            _ => {}
        }
    } else {
        std::fs::write(path, text + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// Creates the output folder `dir` if needed.
pub fn ensure_dir(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create folder {}", dir.display()))
}

/// Refuses to start a command that would write one of its `outputs` over one of its
/// `inputs` (e.g. `--json=m.json` with the model `m.json`): compared as canonical paths, so
/// `./m.json` and `m.json` are the same file.
pub fn refuse_overwrite(inputs: &[&Path], outputs: &[&Path]) -> anyhow::Result<()> {
    for out in outputs.iter().filter(|o| o.as_os_str() != "-") {
        let Ok(out_real) = out.canonicalize() else { continue };
        for input in inputs {
            if input.canonicalize().is_ok_and(|i| i == out_real) {
                anyhow::bail!(
                    "refusing to write {} over the input file {}: choose another output path",
                    out.display(),
                    input.display()
                );
            }
        }
    }
    Ok(())
}

/// Where a problem came from, for messages: the file, or the embedded default.
pub fn source_name(file: Option<&Path>) -> String {
    file.map_or_else(|| "<embedded woven_corner.toml>".to_string(), |f| f.display().to_string())
}
