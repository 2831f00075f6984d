//! Running the `activeweave` binary from a test.

use std::process::Command;

/// Runs `activeweave args...`: exit code, standard output, standard error.
pub fn activeweave(args: &[&str]) -> (i32, String, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_activeweave")).args(args).output().expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A fresh scratch folder for one test.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("aw-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Writes the corner problem (`corner.toml`) and the study file `study` (`study.toml`) into
/// `dir`; returns the study file's path.
pub fn study_files(dir: &std::path::Path, study: &str) -> String {
    std::fs::write(dir.join("corner.toml"), activeweave::scene::DEFAULT_PROBLEM).unwrap();
    let file = dir.join("study.toml");
    std::fs::write(&file, study).unwrap();
    file.display().to_string()
}
