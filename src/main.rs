//! The `raytracer` command line: parses arguments, then hands over to the library.
//! Exit codes: 0 success, 2 bad input or arguments, 130 interrupted (SIGINT, SIGTERM: what
//! the render had is written to resume from), 1 any other failure.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    match cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(cli::Failure::BadInput(e)) => {
            eprintln!("{e:#}");
            ExitCode::from(2)
        }
        Err(cli::Failure::Interrupted(message)) => {
            eprintln!("{message}");
            ExitCode::from(130)
        }
        Err(cli::Failure::Other(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
