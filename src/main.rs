//! The `activeweave` command line: problem file -> scene -> model -> analysis -> report.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(true) => std::process::ExitCode::SUCCESS,
        Ok(false) => std::process::ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {}", message(&e));
            std::process::ExitCode::from(2)
        }
    }
}

/// The error and its causes joined by `: `, each cause only where the text so far does not
/// already hold it (errors that print their source would otherwise read `X: X`), and a
/// cause that repeats the text so far (a file name given as context) replacing it.
fn message(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if !text.is_empty() && part.starts_with(&text) {
            text = part;
        } else if !text.contains(&part) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&part);
        }
    }
    text
}
