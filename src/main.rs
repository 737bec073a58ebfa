//! The `tumbleweed` command-line program: a thin shell over the library's commands.
//!
//! Exit codes: 0 on success, 1 on a user error (bad file, bad value, failed run), 2 on bad
//! usage (clap's own). Results go to stdout; messages and progress to stderr.

use clap::Parser;
use std::process::ExitCode;
use tumbleweed::commands::{self, Cli};

fn main() -> ExitCode {
    let cli = Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::from(1)
        }
    }
}
