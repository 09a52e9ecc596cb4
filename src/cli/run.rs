//! `task_space_control run`: runs exercises offline and writes their logs,
//! plots and metrics.

use std::io::Write;
use std::path::PathBuf;

use super::load_model;
use crate::error::{Error, Result};
use crate::experiment::config::preset_names;
use crate::experiment::report::{summary_table, write_index, write_report, Report};
use crate::experiment::{Experiment, ExperimentConfig};

/// Parsed arguments of `run`.
#[derive(Debug, Clone, Default)]
pub struct RunArgs {
    /// Exercise names or YAML files (`all` expands to every preset).
    pub exercises: Vec<String>,
    /// Output folder (default `out`).
    pub out: PathBuf,
    /// `NAME=VALUE` overrides applied to every exercise.
    pub sets: Vec<String>,
    /// URDF (default: the built-in UR5).
    pub urdf: Option<String>,
    /// No progress output.
    pub quiet: bool,
}

impl RunArgs {
    /// Parses `EXERCISE... | all [--out DIR] [--set NAME=VALUE ...] [--urdf FILE] [--quiet]`.
    pub fn parse(args: &[String]) -> Result<RunArgs> {
        let mut out = RunArgs { out: PathBuf::from("out"), ..Default::default() };
        let mut k = 0;
        while k < args.len() {
            let a = &args[k];
            let value = |k: &mut usize| -> Result<String> {
                *k += 1;
                args.get(*k).cloned().ok_or_else(|| Error::InvalidInput(format!("{a} needs a value")))
            };
            match a.as_str() {
                "--out" => out.out = PathBuf::from(value(&mut k)?),
                "--set" => out.sets.push(value(&mut k)?),
                "--urdf" => out.urdf = Some(value(&mut k)?),
                "--quiet" | "-q" => out.quiet = true,
                s if s.starts_with("--out=") => out.out = PathBuf::from(&s[6..]),
                s if s.starts_with("--set=") => out.sets.push(s[6..].to_string()),
                s if s.starts_with("--") => return Err(Error::InvalidInput(format!("unknown option `{s}` for run"))),
                "all" => out.exercises.extend(preset_names().iter().map(|s| s.to_string())),
                s => out.exercises.push(s.to_string()),
            }
            k += 1;
        }
        if out.exercises.is_empty() {
            return Err(Error::InvalidInput(format!("run needs exercises (one of: all {})", preset_names().join(" "))));
        }
        Ok(out)
    }
}

/// Runs every exercise; returns the reports. Prints progress to stderr and
/// the summary table to stdout.
pub fn run(args: &RunArgs) -> Result<Vec<Report>> {
    let model = load_model(args.urdf.as_deref())?;
    // Check every exercise and override before running any.
    let mut configs = Vec::new();
    for name in &args.exercises {
        let mut cfg = ExperimentConfig::preset(name)?;
        for s in &args.sets {
            cfg.set(s).map_err(|e| Error::Config(format!("exercise {name}: {e}")))?;
        }
        cfg.validate(model.nv).map_err(|e| Error::Config(format!("exercise {name}: {e}")))?;
        configs.push(cfg);
    }
    let mut reports = Vec::new();
    let total = configs.len();
    for (i, cfg) in configs.into_iter().enumerate() {
        let name = cfg.exercise.clone();
        let title = cfg.title.clone();
        let orientation = cfg.controller.kind.is_6d();
        let started = std::time::Instant::now();
        let mut exp = Experiment::new(model.clone(), cfg)?;
        let mut log = exp.new_log()?;
        let quiet = args.quiet;
        let outcome = exp.run(&mut log, |done, all| {
            if !quiet {
                eprint!("\r[{}/{}] {name}: {:>3}%", i + 1, total, done * 100 / all.max(1));
                let _ = std::io::stderr().flush();
            }
        });
        let sim_time = started.elapsed();
        let dir = args.out.join(&name);
        let report = write_report(&log, &name, &title, orientation, &outcome, &dir)?;
        if !args.quiet {
            eprintln!(
                "\r[{}/{}] {name}: {} steps in {:.0} ms{} -> {}",
                i + 1,
                total,
                outcome.steps,
                sim_time.as_secs_f64() * 1e3,
                outcome.diverged.as_ref().map(|d| format!(" (diverged: {d})")).unwrap_or_default(),
                dir.display()
            );
            if let Some(w) = &report.warning {
                eprintln!("warning: {w}");
            }
        }
        reports.push(report);
    }
    if reports.len() > 1 {
        let index = write_index(&reports, &args.out)?;
        if !args.quiet {
            eprintln!("index: {}", index.display());
        }
    }
    print!("{}", summary_table(&reports));
    Ok(reports)
}
