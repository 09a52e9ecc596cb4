//! `task_space_control robustness`: every exercise under the standard list
//! of a real arm's imperfections, on all cores; a table, a heat map and
//! the runs' metrics.

use std::path::PathBuf;

use rayon::prelude::*;

use super::progress::Progress;
use super::reason;
use super::run::exercise_arg;
use crate::error::{Error, Result};
use crate::experiment::config::preset_names;
use crate::experiment::robustness::{run_cell, Cell, RobustnessReport, STANDARD_CONDITIONS};
use crate::experiment::ExperimentConfig;
use crate::model::load_model_locked;

/// The arguments of `robustness`.
#[derive(Debug, Clone, clap::Args)]
pub struct RobustnessArgs {
    /// Exercises to run: preset names, `all` (the default: every preset) or
    /// YAML files of your own.
    #[arg(value_name = "EXERCISE", value_parser = exercise_arg, value_hint = clap::ValueHint::FilePath)]
    pub exercises: Vec<String>,
    /// Output folder: DIR/robustness.md, DIR/robustness.png,
    /// DIR/robustness.json.
    #[arg(long, value_name = "DIR", default_value = "out", value_hint = clap::ValueHint::DirPath)]
    pub out: PathBuf,
    /// No progress on stderr (the table still goes to stdout).
    #[arg(long, short)]
    pub quiet: bool,
}

impl RobustnessArgs {
    /// The exercises in order, `all` (or none given) expanded to every
    /// preset.
    pub fn exercise_names(&self) -> Vec<String> {
        let names = super::run::expand_all(&self.exercises);
        if names.is_empty() {
            return preset_names().iter().map(|s| s.to_string()).collect();
        }
        names
    }

    /// The command line that makes this report, for the table's heading.
    fn command(&self) -> String {
        let mut s = String::from("task_space_control robustness");
        for e in &self.exercises {
            s.push(' ');
            s.push_str(e);
        }
        s
    }
}

/// Runs every exercise under every condition of [`STANDARD_CONDITIONS`] on
/// all cores, writes the report into `--out` and prints its table. Every
/// exercise and condition is checked before any runs.
pub fn robustness(args: &RobustnessArgs) -> Result<RobustnessReport> {
    let names = args.exercise_names();
    let mut jobs = Vec::new();
    let mut orientation = Vec::new();
    for name in &names {
        let ctx = |e: Error| Error::Config(format!("exercise {name}: {}", reason(&e)));
        let base = ExperimentConfig::preset(name)?;
        let model = load_model_locked(base.urdf.as_deref(), &base.lock_joints).map_err(ctx)?;
        orientation.push(base.controller.kind.is_6d());
        for cond in STANDARD_CONDITIONS {
            let settings = cond.settings(&base)?;
            let cfg = cond.apply(&base).map_err(|e| Error::Config(format!("exercise {name} under `{}`: {}", cond.name, reason(&e))))?;
            cfg.check_model(&model).map_err(|e| Error::Config(format!("exercise {name} under `{}`: {}", cond.name, reason(&e))))?;
            jobs.push((cond.name, name.clone(), model.clone(), cfg, settings));
        }
    }
    // Row by row: condition-major order.
    jobs.sort_by_key(|(cond, name, ..)| (STANDARD_CONDITIONS.iter().position(|c| c.name == *cond), names.iter().position(|n| n == name)));
    let progress = Progress::new(args.quiet);
    progress.line(&format!(
        "robustness: {} runs ({} exercises × {} conditions) on {} threads",
        jobs.len(),
        names.len(),
        STANDARD_CONDITIONS.len(),
        rayon::current_num_threads()
    ));
    let started = std::time::Instant::now();
    let cells: Vec<Cell> =
        jobs.into_par_iter().map(|(cond, _, model, cfg, settings)| run_cell(model, cfg, cond, settings)).collect::<Result<_>>()?;
    let report = RobustnessReport {
        command: args.command(),
        exercises: names,
        conditions: STANDARD_CONDITIONS.iter().map(|c| c.name.to_string()).collect(),
        cells,
    };
    let (files, warning) = report.write(&args.out, &orientation)?;
    progress.line(&format!(
        "robustness: {} runs in {:.1} s -> {}",
        report.cells.len(),
        started.elapsed().as_secs_f64(),
        files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", ")
    ));
    if let Some(w) = warning {
        progress.line(&format!("warning: {w}"));
    }
    print!("{}", report.markdown(&orientation));
    Ok(report)
}
