//! The `task_space_control` command: the lab offline, and dynamics queries.

use std::process::ExitCode;

use task_space_control::cli;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(cmd) = args.first() else {
        eprint!("{}", cli::USAGE);
        return ExitCode::from(2);
    };
    let rest = &args[1..];
    // `task_space_control run --help` and the like: the usage, not an error.
    if rest.iter().any(|a| a == "--help" || a == "-h") {
        print!("{}", cli::USAGE);
        return ExitCode::SUCCESS;
    }
    let result = match cmd.as_str() {
        "dynamics" => cli::DynamicsArgs::parse(rest).and_then(|a| cli::dynamics_report(&a)).map(|report| {
            println!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        }),
        "run" => cli::RunArgs::parse(rest).and_then(|a| cli::run(&a)).map(|_| ()),
        "list" => {
            for (name, text) in task_space_control::experiment::PRESETS {
                let title = task_space_control::experiment::ExperimentConfig::from_yaml(text, name).map(|c| c.title).unwrap_or_default();
                println!("{name:<11} {title}");
            }
            Ok(())
        }
        "-h" | "--help" | "help" => {
            print!("{}", cli::USAGE);
            Ok(())
        }
        other => Err(task_space_control::Error::InvalidInput(format!("unknown command `{other}` (try --help)"))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
