//! The `dualeuler` command: parses the arguments, runs the command ([`dualeuler_cli::cli::run`]) and
//! turns an error into a message and an exit code.

use std::error::Error as _;
use std::process::ExitCode;

use clap::Parser;
use dualeuler_cli::cli::{Cli, run};

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("dualeuler: {e}");
            let mut cause = e.source();
            while let Some(c) = cause {
                eprintln!("  caused by: {c}");
                cause = c.source();
            }
            ExitCode::from(e.exit_code())
        }
    }
}
