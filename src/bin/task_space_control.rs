//! The `task_space_control` command: the lab offline, and dynamics queries.
//! The arguments and commands are [`task_space_control::cli`]'s.

use std::process::ExitCode;

use clap::Parser;
use task_space_control::cli::Cli;

fn main() -> ExitCode {
    // A bad argument: clap's message naming it, the usage, exit status 2.
    let cli = Cli::parse();
    match cli.execute() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
