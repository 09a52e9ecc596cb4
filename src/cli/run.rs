//! `task_space_control run`: runs exercises offline and writes their logs,
//! plots and metrics.

use std::path::PathBuf;

use super::progress::Progress;
use super::reason;
use crate::error::{Error, Result};
use crate::experiment::config::preset_names;
use crate::experiment::report::{summary_table, write_index, write_report, Report};
use crate::experiment::{check_gains, Experiment, ExperimentConfig, PRESETS};
use crate::model::load_model_locked;

/// The arguments of `run`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Exercises to run: preset names (`list` shows them), `all` for every
    /// preset, or YAML files of your own.
    #[arg(value_name = "EXERCISE", required = true, value_parser = exercise_arg, value_hint = clap::ValueHint::FilePath)]
    pub exercises: Vec<String>,
    /// Output folder: DIR/EXERCISE/ for each exercise, DIR/index.md.
    #[arg(long, value_name = "DIR", default_value = "out", value_hint = clap::ValueHint::DirPath)]
    pub out: PathBuf,
    /// Override a preset value in every exercise (repeatable): NAME is a
    /// setting such as q0, kx, dx, ko, do, kq, dq, rho, duration, dt,
    /// ext_force, controller, pseudo_inverse, null_space or frame (an
    /// unknown NAME is refused with the full list); vectors are comma
    /// separated, a 3-vector gain may be one number.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = set_arg)]
    pub sets: Vec<String>,
    /// The robot's URDF, any serial arm [default: the preset's `urdf:`, else
    /// the built-in UR5].
    ///
    /// Give its controlled link with --set frame=LINK and its posture with
    /// --set q0=... (one entry per joint).
    #[arg(long, value_name = "FILE", value_hint = clap::ValueHint::FilePath)]
    pub urdf: Option<String>,
    /// A gain beyond what the step holds is an error, not a warning.
    ///
    /// Before a run the gains are checked against the step dt at M(q0) and
    /// Λ(q0): a damping or stiffness the step cannot hold is a warning
    /// naming the gain, joint or axis and the largest stable value; with
    /// --strict it is an error and nothing runs.
    #[arg(long)]
    pub strict: bool,
    /// No progress on stderr (the gain warnings still show; the summary
    /// table goes to stdout).
    #[arg(long, short)]
    pub quiet: bool,
}

/// clap's parser of an exercise: `all`, a preset, or a YAML file that
/// parses (the library reads it; this only refuses early, naming the
/// argument).
pub(super) fn exercise_arg(name: &str) -> std::result::Result<String, String> {
    if name == "all" {
        return Ok(name.to_string());
    }
    ExperimentConfig::preset(name).map(|_| name.to_string()).map_err(|e| reason(&e))
}

/// clap's parser of a `--set NAME=VALUE`: the library applies it to a preset
/// to see that the name is known and the value parses (an assignment's
/// outcome does not depend on the preset). The string itself is what `run`
/// applies to each exercise.
fn set_arg(assignment: &str) -> std::result::Result<String, String> {
    let (name, text) = PRESETS[0];
    let mut probe = ExperimentConfig::from_yaml(text, name).map_err(|e| reason(&e))?;
    probe.set(assignment).map(|_| assignment.to_string()).map_err(|e| reason(&e))
}

impl RunArgs {
    /// The exercises in order, `all` expanded to every preset.
    pub fn exercise_names(&self) -> Vec<String> {
        expand_all(&self.exercises)
    }
}

/// `exercises` in order, `all` expanded to every preset.
pub(crate) fn expand_all(exercises: &[String]) -> Vec<String> {
    let mut names = Vec::new();
    for e in exercises {
        if e == "all" {
            names.extend(preset_names().iter().map(|s| s.to_string()));
        } else {
            names.push(e.clone());
        }
    }
    names
}

/// Runs every exercise; returns the reports. Every exercise and override is
/// checked before any runs. Prints progress to stderr (a bar on a terminal,
/// a plain line per exercise otherwise) and the summary table to stdout.
pub fn run(args: &RunArgs) -> Result<Vec<Report>> {
    // Every exercise and override, and its gains against the step, checked
    // before any runs. `--urdf` wins over a preset's `urdf:`.
    let mut configs = Vec::new();
    for name in args.exercise_names() {
        let ctx = |e: Error| Error::Config(format!("exercise {name}: {}", reason(&e)));
        let mut cfg = ExperimentConfig::preset(&name)?;
        for s in &args.sets {
            cfg.set(s).map_err(|e| Error::Config(format!("exercise {name}: --set {s}: {}", reason(&e))))?;
        }
        if let Some(urdf) = &args.urdf {
            // The robot of the run, for the controller's model and for an
            // engine that loads the URDF itself.
            cfg.urdf = Some(urdf.clone());
        }
        let model = load_model_locked(cfg.urdf.as_deref(), &cfg.lock_joints).map_err(ctx)?;
        let warnings: Vec<String> = check_gains(&model, &cfg).map_err(ctx)?.iter().map(|w| format!("exercise {name}: {w}")).collect();
        if args.strict && !warnings.is_empty() {
            return Err(Error::Config(format!("--strict: {}", warnings.join("; "))));
        }
        if !cfg.sim.engine.is_lab() {
            // An engine that loads the URDF itself (MuJoCo) refuses a robot
            // it cannot load here, before any exercise runs.
            Experiment::new(model.clone(), cfg.clone())?;
        }
        for w in &warnings {
            eprintln!("warning: {w}");
        }
        configs.push((model, cfg));
    }
    let progress = Progress::new(args.quiet);
    let mut reports = Vec::new();
    let total = configs.len();
    for (i, (model, cfg)) in configs.into_iter().enumerate() {
        let name = cfg.exercise.clone();
        let title = cfg.title.clone();
        let orientation = cfg.controller.kind.is_6d();
        let label = format!("[{}/{}] {name}", i + 1, total);
        progress.start(&label, cfg.steps());
        let started = std::time::Instant::now();
        let mut exp = Experiment::new(model, cfg)?;
        let mut log = exp.new_log()?;
        let outcome = exp.run(&mut log, |done, _| progress.step(done));
        let sim_time = started.elapsed();
        let dir = args.out.join(&name);
        let report = write_report(&log, &name, &title, orientation, &outcome, &dir)?;
        progress.line(&format!(
            "{label}: {} steps in {:.0} ms{} -> {}",
            outcome.steps,
            sim_time.as_secs_f64() * 1e3,
            outcome.diverged.as_ref().map(|d| format!(" (diverged: {d})")).unwrap_or_default(),
            dir.display()
        ));
        if let Some(w) = &report.warning {
            progress.line(&format!("warning: {w}"));
        }
        reports.push(report);
    }
    if reports.len() > 1 {
        let index = write_index(&reports, &args.out)?;
        progress.line(&format!("index: {}", index.display()));
    }
    progress.finish();
    print!("{}", summary_table(&reports));
    Ok(reports)
}
