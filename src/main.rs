//! The `dualeuler` command.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None | Some("demo") => {
            print!("{}", dualeuler::demo::sample_motion_table());
            ExitCode::SUCCESS
        }
        Some("-h" | "--help") => {
            println!("{}", dualeuler::USAGE);
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("dualeuler: unknown command {other:?}\n\n{}", dualeuler::USAGE);
            ExitCode::from(2)
        }
    }
}
