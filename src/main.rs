//! The `tumbleweed` command-line program: a thin shell over the library's commands.
//!
//! Exit codes: 0 on success, 1 on a user error (bad file, bad value, failed run), 2 on bad
//! usage (clap's own). Results go to stdout; messages and progress to stderr. A reader of
//! stdout that goes away (`tumbleweed scenarios | head -1`) ends the program quietly.

use clap::Parser;
use std::process::ExitCode;
use tumbleweed::commands::{self, Cli};
use tumbleweed::output::is_broken_pipe;
use tumbleweed::terrain::TerrainError;

fn main() -> ExitCode {
    quiet_on_closed_output();
    let cli = Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of stdout has all it wanted.
        Err(error) if is_broken_pipe(&*error) => ExitCode::SUCCESS,
        Err(error) => {
            match error.downcast_ref::<TerrainError>() {
                // The compiler's diagnostics, each already `error: …` with its position.
                Some(TerrainError::Compile(rendered)) => eprint!("{rendered}"),
                _ => eprintln!("error: {error}"),
            }
            ExitCode::from(1)
        }
    }
}

/// The commands write through `io::Result`s, so a closed stdout comes back as an error that
/// `main` recognises. Anything that still uses `print!` (whose failure is a panic with
/// "failed printing to stdout: Broken pipe") ends quietly too, instead of with a panic
/// message: this hook turns exactly that panic into a quiet exit.
fn quiet_on_closed_output() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if payload.starts_with("failed printing to std") && payload.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}
