//! One fuzz input through the `activeweave` binary (issue 32, item 6): the input is written
//! to a scratch folder, the command runs as a child process with its output in files, and a
//! child past the wall-clock bound is killed and reaped (nothing keeps running). The outcome
//! is classified: exit 0 with JSON whose numbers are all finite is a result; exit 2 with a
//! message on standard error and no panic text is a typed error; anything else (a signal, a
//! panic, a time-out, a non-finite number, an empty message) is a defect.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The subcommands the fuzz drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cmd {
    /// `run FILE --json`.
    Run,
    /// `solve FILE --json` (raw models).
    Solve,
    /// `modes FILE --json`.
    Modes,
    /// `path FILE --schedule S --json`.
    Path,
    /// `compress FILE --to 0.85 --json`.
    Compress,
    /// `crush FILE --to 100 --json`.
    Crush,
    /// `optimize FILE --starts 1 --json` with `[optimize.sqp] max_iterations = 1`.
    Optimize,
    /// `study FILE --out DIR` with `[study] payloads = [0, 20]`.
    Study,
}

/// The schedule `path` runs: both SMAs, then each side (mirror image: `MIRRORED`).
pub const SCHEDULE: &str = "both,left*2,right";
/// The mirror image of [`SCHEDULE`].
pub const MIRRORED: &str = "both,right*2,left";

impl Cmd {
    /// The commands a seed runs under: `solve` for raw models, the robot commands for
    /// problem files (and `optimize` where the file has an `[optimize]` section).
    pub fn for_seed(name: &str, text: &str) -> Vec<Cmd> {
        use Cmd::*;
        if name.ends_with(".json") {
            return vec![Solve];
        }
        let mut out = vec![Run, Modes, Path, Compress, Crush, Study];
        if text.contains("[optimize]") {
            out.push(Optimize);
        }
        out
    }

    /// Commands that take over 10 s on the seed itself (the legged robots under the plate
    /// or the tray): left out of the suite's short run.
    pub fn slow_on(self, name: &str) -> bool {
        let legged = ["walker", "crawler", "dog"].iter().any(|r| name.contains(r));
        legged && matches!(self, Cmd::Compress | Cmd::Crush)
    }

    /// Keys whose value may be `null` in this command's JSON (optional fields); a `null`
    /// anywhere else is a NaN or an infinity that serde_json wrote as `null`.
    fn nullable(self) -> &'static [&'static str] {
        match self {
            Cmd::Modes => &["fractions", "partial_failure", "shift"],
            Cmd::Optimize => &["refinement"],
            Cmd::Study => &["eigen_ratio", "epsilon"],
            _ => &[],
        }
    }
}

/// What an input ended in.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// A result: the command's JSON, every number finite.
    Result(serde_json::Value),
    /// A typed error with this message.
    Error(String),
}

/// The first `null` in `value` outside the keys in `nullable` (its key), if any.
pub fn stray_null(value: &serde_json::Value, key: &str, nullable: &[&str]) -> Option<String> {
    use serde_json::Value;
    match value {
        Value::Null if !nullable.contains(&key) => Some(key.to_string()),
        Value::Array(a) => a.iter().find_map(|v| stray_null(v, key, nullable)),
        Value::Object(o) => o.iter().find_map(|(k, v)| stray_null(v, k, nullable)),
        _ => None,
    }
}

/// `text` as `cmd` needs it: `optimize` with one SQP iteration, `study` with two payload
/// points. A text that is not TOML stays as it is (the binary refuses it).
fn prepared(cmd: Cmd, text: &str) -> String {
    let edit = |f: &dyn Fn(&mut toml::Table)| match text.parse::<toml::Table>() {
        Ok(mut t) => {
            f(&mut t);
            toml::to_string(&t).unwrap_or_else(|_| text.to_string())
        }
        Err(_) => text.to_string(),
    };
    let table = |t: &mut toml::Table, k: &str| -> Option<toml::Table> {
        match t.get(k) {
            Some(toml::Value::Table(s)) => Some(s.clone()),
            None => Some(toml::Table::new()),
            Some(_) => None,
        }
    };
    match cmd {
        Cmd::Optimize => edit(&|t| {
            let Some(mut opt) = table(t, "optimize") else { return };
            let Some(mut sqp) = table(&mut opt, "sqp") else { return };
            sqp.insert("max_iterations".into(), toml::Value::Integer(1));
            opt.insert("sqp".into(), toml::Value::Table(sqp));
            t.insert("optimize".into(), toml::Value::Table(opt));
        }),
        Cmd::Study => edit(&|t| {
            let mut study = toml::Table::new();
            let points = vec![toml::Value::Float(0.0), toml::Value::Float(20.0)];
            study.insert("payloads".into(), toml::Value::Array(points));
            t.insert("study".into(), toml::Value::Table(study));
        }),
        _ => text.to_string(),
    }
}

/// A scratch folder of the fuzz, emptied.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aw-fuzz-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Runs `activeweave args` in `dir` with output to files; `None` when it was killed at
/// `bound`. The child is always reaped.
fn child(dir: &Path, args: &[String], bound: Duration) -> Option<(Option<i32>, String, String)> {
    let (out, err) = (dir.join("stdout"), dir.join("stderr"));
    let file = |p: &Path| Stdio::from(std::fs::File::create(p).expect("output file"));
    let mut c = Command::new(env!("CARGO_BIN_EXE_activeweave"))
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(file(&out))
        .stderr(file(&err))
        .spawn()
        .expect("the binary starts");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = c.try_wait().expect("wait") {
            break Some(s);
        }
        if start.elapsed() > bound {
            let _ = c.kill();
            let _ = c.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let read = |p: &Path| String::from_utf8_lossy(&std::fs::read(p).unwrap_or_default()).into();
    status.map(|s| (s.code(), read(&out), read(&err)))
}

/// Runs `text` (a mutant of the file `name`) under `cmd`, `path` with `schedule`.
/// `Err` is a defect, with what was wrong.
pub fn invoke(
    cmd: Cmd,
    name: &str,
    text: &str,
    schedule: &str,
    bound: Duration,
) -> Result<Outcome, String> {
    let dir = scratch(&format!("{:?}", std::thread::current().id()).replace(['(', ')'], ""));
    let file = dir.join(name.rsplit('/').next().unwrap_or(name));
    std::fs::write(&file, prepared(cmd, text)).expect("input written");
    let f = file.display().to_string();
    let study = dir.join("study").display().to_string();
    let args: Vec<&str> = match cmd {
        Cmd::Run => vec!["run", &f, "--json"],
        Cmd::Solve => vec!["solve", &f, "--json"],
        Cmd::Modes => vec!["modes", &f, "--json"],
        Cmd::Path => vec!["path", &f, "--schedule", schedule, "--json"],
        Cmd::Compress => vec!["compress", &f, "--to", "0.85", "--json"],
        Cmd::Crush => vec!["crush", &f, "--to", "100", "--json"],
        Cmd::Optimize => vec!["optimize", &f, "--starts", "1", "--json"],
        Cmd::Study => vec!["study", &f, "--out", &study, "--threads", "1"],
    };
    let args: Vec<String> = args.into_iter().map(str::to_string).collect();
    let Some((code, stdout, stderr)) = child(&dir, &args, bound) else {
        return Err(format!("no answer within {bound:?} (killed)"));
    };
    if stderr.contains("panicked at") || stderr.contains("RUST_BACKTRACE") {
        return Err(format!("panic: {}", stderr.trim()));
    }
    let json = if cmd == Cmd::Study {
        std::fs::read_to_string(dir.join("study/results.json")).unwrap_or_default()
    } else {
        stdout
    };
    let _ = std::fs::remove_dir_all(&dir);
    match code {
        None => Err(format!("killed by a signal; stderr: {}", stderr.trim())),
        Some(0) => {
            let value: serde_json::Value =
                serde_json::from_str(&json).map_err(|e| format!("exit 0, output not JSON: {e}"))?;
            if let Some(key) = stray_null(&value, "", cmd.nullable()) {
                return Err(format!("a non-finite number (null) at `{key}`"));
            }
            check_points(cmd, &value)?;
            Ok(Outcome::Result(value))
        }
        Some(2) => {
            let msg = stderr.trim().trim_start_matches("error:").trim();
            if msg.is_empty() {
                Err("an error without a message".into())
            } else {
                Ok(Outcome::Error(msg.to_string()))
            }
        }
        Some(c) => Err(format!("exit code {c}; stderr: {}", stderr.trim())),
    }
}

/// A study's points: each `ok` with finite outputs or failed with a message.
fn check_points(cmd: Cmd, value: &serde_json::Value) -> Result<(), String> {
    if cmd != Cmd::Study {
        return Ok(());
    }
    let points = value.as_array().ok_or("study results are not a list")?;
    for p in points {
        let ok = p["status"] == "ok";
        if ok && stray_null(&p["outputs"], "outputs", &["eigen_ratio"]).is_some() {
            return Err(format!("study point {} has a non-finite output", p["index"]));
        }
        let message = p["error"].as_str().unwrap_or("").trim();
        if !ok && message.is_empty() {
            return Err(format!("study point {} failed without a message: {p}", p["index"]));
        }
    }
    Ok(())
}
