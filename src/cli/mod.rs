//! The command-line front end of the `task_space_control` binary: the
//! arguments (clap, derived), the `run` and `dynamics` commands and shell
//! completions, and `robustness`. Kept in the library so it is tested like the rest; the
//! binary parses [`Cli`] and calls [`Cli::execute`].
//!
//! Values the library understands are parsed by the library: an exercise
//! name by [`ExperimentConfig::preset`], a `--set NAME=VALUE` by
//! [`ExperimentConfig::set`], a vector by [`crate::parse::parse_vector`]. clap calls them
//! while it reads the arguments, so a bad value is refused with the
//! argument it came from.

mod dynamics;
mod progress;
mod robustness;
mod run;

pub use dynamics::{dynamics_report, DynamicsArgs};
pub use robustness::{robustness, RobustnessArgs};
pub use run::{run, RunArgs};

use clap::{CommandFactory, Parser, Subcommand};

use crate::error::{Error, Result};
use crate::experiment::{ExperimentConfig, PRESETS};

/// A library error's message without the kind in front (`invalid
/// configuration: `), for messages that already say where it came from.
fn reason(e: &Error) -> String {
    match e {
        Error::Config(m) | Error::InvalidInput(m) => m.clone(),
        other => other.to_string(),
    }
}

/// `task_space_control`: the arguments.
#[derive(Debug, Parser)]
#[command(
    name = "task_space_control",
    version,
    about = "Task-space motion control of a UR5 (the lab \"Task Space Motion Control\"), offline",
    long_about = "Task-space motion control of a UR5 (the lab \"Task Space Motion Control\"), offline: \
                  run the lab's exercises in-process and write their logs, plots and metrics, or print \
                  the dynamics at one state.",
    after_help = "Examples:\n  task_space_control list\n  task_space_control run all --out out\n  \
                  task_space_control run 2.3 --set kx=500\n  task_space_control robustness 2.1 1.6\n  task_space_control dynamics --q 0,-1,1,0.5,0,0.5",
    arg_required_else_help = true
)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the exercises (name and title).
    List,
    /// Run exercises offline; write log.csv, plots and metrics.json for each.
    ///
    /// Each exercise writes DIR/EXERCISE/log.csv (one row per step),
    /// position.png, velocity.png, tracking_error.png, torques.png,
    /// joints.png (and euler.png, orientation_error.png, singularity.png for
    /// orientation exercises) and metrics.json; with more than one exercise, DIR/index.md
    /// links them all. The summary table goes to stdout; progress to stderr,
    /// drawn as a bar on a terminal and as one line per exercise otherwise.
    Run(RunArgs),
    /// Run exercises under a real arm's imperfections; a table and a heat map of their RMS errors.
    ///
    /// Each exercise runs under the standard list of imperfections the
    /// controller's model does not know: none; a payload of 0.5, 1 and 2 kg;
    /// 2 N·m of Coulomb friction on every joint; a measurement delay of 1, 2
    /// and 5 ms; measurement noise (1e-4 rad, 1e-2 rad/s, seed 0). The runs
    /// go on all cores and are deterministic. Writes DIR/robustness.md (the
    /// table, also printed to stdout), DIR/robustness.png (the heat map of
    /// the RMS position error, diverged runs marked) and DIR/robustness.json
    /// (every run's metrics, as `run`'s metrics.json).
    Robustness(RobustnessArgs),
    /// Print the dynamics at one state as one JSON object.
    ///
    /// The object has the frame's `position` and `rotation` (row-major), the
    /// world-aligned `jacobian` (6×n, rows linear then angular), `jdot_qdot`,
    /// `mass_matrix`, `nle` (h), `gravity` (g), the Jacobian's
    /// `singular_values` and `rank`, and `rnea` (with --a) and `aba` (with
    /// --tau). Vectors are comma separated, one entry per joint; a first
    /// entry may be negative (`--q -1,0,0,0,0,0`).
    Dynamics(DynamicsArgs),
    /// Print a shell completion script (e.g. `completions bash > /etc/bash_completion.d/task_space_control`).
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

impl Cli {
    /// Runs the command, writing its output to stdout (progress to stderr).
    pub fn execute(&self) -> Result<()> {
        match &self.command {
            Command::List => {
                print!("{}", list());
                Ok(())
            }
            Command::Run(args) => run(args).map(|_| ()),
            Command::Robustness(args) => robustness(args).map(|_| ()),
            Command::Dynamics(args) => {
                let report = dynamics_report(args)?;
                let text = serde_json::to_string_pretty(&report)
                    .map_err(|e| Error::InvalidInput(format!("the report could not be written as JSON: {e}")))?;
                println!("{text}");
                Ok(())
            }
            Command::Completions { shell } => {
                print!("{}", completions(*shell));
                Ok(())
            }
        }
    }
}

/// The `list` output: one line per exercise, its name and title.
pub fn list() -> String {
    PRESETS
        .iter()
        .map(|(name, text)| {
            let title = ExperimentConfig::from_yaml(text, name).map(|c| c.title).unwrap_or_default();
            format!("{name:<11} {title}\n")
        })
        .collect()
}

/// The completion script of `task_space_control` for `shell`.
pub fn completions(shell: clap_complete::Shell) -> String {
    let mut out = Vec::new();
    clap_complete::generate(shell, &mut Cli::command(), "task_space_control", &mut out);
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_derived_command_is_consistent() {
        // clap's own check: no two arguments share a name or a short flag,
        // defaults parse, required arguments are reachable.
        Cli::command().debug_assert();
    }
}
