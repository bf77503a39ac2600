//! The `dualeuler` command: [`dualeuler_cli::program::main`] on the process's arguments.

use std::process::ExitCode;

fn main() -> ExitCode {
    ExitCode::from(dualeuler_cli::program::main(std::env::args_os()))
}
