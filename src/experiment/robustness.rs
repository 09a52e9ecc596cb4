//! Which law survives what: exercises run under a list of a real arm's
//! imperfections ([`Condition`], [`STANDARD_CONDITIONS`]), each run's RMS
//! tracking error gathered in a [`RobustnessReport`], written as a Markdown
//! table, a heat map (PNG) and JSON.
//!
//! One run here is one run of [`super::Experiment`] with the condition's
//! settings added to the preset, its metrics computed as `run` computes
//! them ([`super::report::run_metrics`]): the row `none` is `run`'s
//! `metrics.json`. The runs are independent and seeded, so the report does
//! not depend on the order they run in (the command line runs them on all
//! cores).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::config::ExperimentConfig;
use super::heatmap::{save_heatmap, significant, Heatmap, HeatmapCell};
use super::metrics::Metrics;
use super::report::run_metrics;
use super::runner::Experiment;
use crate::error::{Error, Result};
use crate::model::Model;

/// One imperfection of a real arm, as the settings it adds to a preset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Imperfection {
    /// The simulator's arm is the controller's model.
    None,
    /// A payload (kg) at the controlled frame's origin.
    Payload(f64),
    /// Coulomb friction (N·m) on every joint.
    Friction(f64),
    /// The controller measures the state this many seconds late (a whole
    /// number of the exercise's steps).
    Delay(f64),
    /// Measurement noise: standard deviations of q (rad) and q̇ (rad/s).
    Noise {
        /// σ of the positions (rad).
        q: f64,
        /// σ of the velocities (rad/s).
        qd: f64,
    },
}

/// A named imperfection: a row of the report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition {
    /// The row's name.
    pub name: &'static str,
    /// What it changes.
    pub imperfection: Imperfection,
}

/// The standard list: none; payloads of 0.5, 1 and 2 kg; 2 N·m of
/// friction on every joint; delays of 1, 2 and 5 ms; noise of 1e-4 rad and
/// 1e-2 rad/s (seed 0).
pub const STANDARD_CONDITIONS: &[Condition] = &[
    Condition { name: "none", imperfection: Imperfection::None },
    Condition { name: "payload 0.5 kg", imperfection: Imperfection::Payload(0.5) },
    Condition { name: "payload 1 kg", imperfection: Imperfection::Payload(1.0) },
    Condition { name: "payload 2 kg", imperfection: Imperfection::Payload(2.0) },
    Condition { name: "friction 2 N·m", imperfection: Imperfection::Friction(2.0) },
    Condition { name: "delay 1 ms", imperfection: Imperfection::Delay(1e-3) },
    Condition { name: "delay 2 ms", imperfection: Imperfection::Delay(2e-3) },
    Condition { name: "delay 5 ms", imperfection: Imperfection::Delay(5e-3) },
    Condition { name: "noise", imperfection: Imperfection::Noise { q: 1e-4, qd: 1e-2 } },
];

impl Condition {
    /// The `--set` assignments that give this condition to `config` (a
    /// delay as a number of its steps).
    pub fn settings(&self, config: &ExperimentConfig) -> Result<Vec<String>> {
        Ok(match self.imperfection {
            Imperfection::None => vec![],
            Imperfection::Payload(m) => vec![format!("payload={m}")],
            Imperfection::Friction(f) => vec![format!("joint_friction={f}")],
            Imperfection::Delay(d) => {
                let steps = d / config.sim.dt;
                if !((steps - steps.round()).abs() < 1e-9 && steps >= 0.0) {
                    return Err(Error::Config(format!(
                        "exercise {}: a delay of {d} s is not a whole number of its steps of {} s",
                        config.exercise, config.sim.dt
                    )));
                }
                vec![format!("delay_steps={}", steps.round() as u64)]
            }
            Imperfection::Noise { q, qd } => vec![format!("noise_q={q}"), format!("noise_qd={qd}")],
        })
    }

    /// `config` under this condition.
    pub fn apply(&self, config: &ExperimentConfig) -> Result<ExperimentConfig> {
        let mut c = config.clone();
        for s in self.settings(config)? {
            c.set(&s)?;
        }
        Ok(c)
    }
}

/// One run of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The exercise.
    pub exercise: String,
    /// The condition's name.
    pub condition: String,
    /// The settings it added.
    pub settings: Vec<String>,
    /// The run's metrics (`run`'s `metrics.json`).
    pub metrics: Metrics,
}

impl Cell {
    /// RMS of the position error's norm (m); None if the run diverged.
    pub fn rms_position(&self) -> Option<f64> {
        (!self.metrics.diverged).then_some(self.metrics.position_error.norm.rms)
    }
}

/// Runs `config` (an exercise under one condition, checked against
/// `model`) to the end; its metrics as `run` computes them.
pub fn run_cell(model: Model, config: ExperimentConfig, condition: &str, settings: Vec<String>) -> Result<Cell> {
    let exercise = config.exercise.clone();
    let mut exp = Experiment::new(model, config)?;
    let mut log = exp.new_log()?;
    let outcome = exp.run(&mut log, |_, _| {});
    if log.is_empty() {
        return Err(Error::InvalidInput(format!("exercise {exercise} under `{condition}` produced no step: {:?}", outcome.diverged)));
    }
    let metrics = run_metrics(&log, &outcome)?;
    Ok(Cell { exercise, condition: condition.to_string(), settings, metrics })
}

/// Every run of a report: exercises (columns) under conditions (rows).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustnessReport {
    /// The command that made it (for the Markdown's first line).
    pub command: String,
    /// The exercises, in column order.
    pub exercises: Vec<String>,
    /// The condition names, in row order.
    pub conditions: Vec<String>,
    /// The runs, row by row (condition-major), `exercises.len()` per row.
    pub cells: Vec<Cell>,
}

impl RobustnessReport {
    /// The run of `exercise` under `condition`.
    pub fn cell(&self, condition: &str, exercise: &str) -> Option<&Cell> {
        self.cells.iter().find(|c| c.condition == condition && c.exercise == exercise)
    }

    /// The Markdown table: a row per condition, a column per exercise, the
    /// RMS of the position error's norm in mm (`diverged` where the run
    /// diverged), then the same for the orientation error (mrad) of the
    /// exercises that control it.
    pub fn markdown(&self, orientation: &[bool]) -> String {
        let mut s = format!("Made by `{}`.\n\n", self.command);
        s.push_str("RMS of the position error |p_d − p| over the run, mm (**diverged**: the run stopped or left the bounds):\n\n");
        s.push_str(&self.table(|m| m.position_error.norm.rms * 1e3, &vec![true; self.exercises.len()]));
        if orientation.iter().any(|o| *o) {
            s.push_str("\nRMS of the orientation error |e_o| over the run, mrad, the exercises that control it:\n\n");
            s.push_str(&self.table(|m| m.orientation_error.norm.rms * 1e3, orientation));
        }
        s
    }

    fn table(&self, value: impl Fn(&Metrics) -> f64, columns: &[bool]) -> String {
        let shown: Vec<&String> = self.exercises.iter().zip(columns).filter(|(_, c)| **c).map(|(e, _)| e).collect();
        let mut s = String::from("| imperfection |");
        for e in &shown {
            s.push_str(&format!(" {e} |"));
        }
        s.push_str("\n|---|");
        s.push_str(&"---:|".repeat(shown.len()));
        s.push('\n');
        for c in &self.conditions {
            s.push_str(&format!("| {c} |"));
            for e in &shown {
                let text = match self.cell(c, e) {
                    Some(cell) if cell.metrics.diverged => "**diverged**".to_string(),
                    Some(cell) => significant(value(&cell.metrics)),
                    None => "–".to_string(),
                };
                s.push_str(&format!(" {text} |"));
            }
            s.push('\n');
        }
        s
    }

    /// The heat map of the position error (log colour scale, diverged runs
    /// marked) into `path`; a warning if it has no text (no font).
    pub fn save_heatmap(&self, path: &Path) -> Result<Option<String>> {
        let cells = self
            .conditions
            .iter()
            .map(|c| {
                self.exercises
                    .iter()
                    .map(|e| match self.cell(c, e) {
                        Some(cell) if cell.metrics.diverged => HeatmapCell::Diverged,
                        Some(cell) => HeatmapCell::Value(cell.metrics.position_error.norm.rms * 1e3),
                        None => HeatmapCell::Missing,
                    })
                    .collect()
            })
            .collect();
        let map = Heatmap {
            title: "RMS position error [mm] under a real arm's imperfections".into(),
            columns: self.exercises.clone(),
            rows: self.conditions.clone(),
            cells,
        };
        Ok(save_heatmap(&map, path)?.warning())
    }

    /// Writes `robustness.md`, `robustness.png` and `robustness.json` into
    /// `dir`; returns their paths and a plotting warning, if any.
    pub fn write(&self, dir: &Path, orientation: &[bool]) -> Result<(Vec<PathBuf>, Option<String>)> {
        std::fs::create_dir_all(dir).map_err(|source| Error::Io { path: dir.to_path_buf(), source })?;
        let md = dir.join("robustness.md");
        let text = format!("# Robustness\n\n{}\n![RMS position error](robustness.png)\n", self.markdown(orientation));
        std::fs::write(&md, text).map_err(|source| Error::Io { path: md.clone(), source })?;
        let png = dir.join("robustness.png");
        let warning = self.save_heatmap(&png)?;
        let json = dir.join("robustness.json");
        let mut text =
            serde_json::to_string_pretty(self).map_err(|e| Error::InvalidInput(format!("the report could not be written as JSON: {e}")))?;
        text.push('\n');
        std::fs::write(&json, text).map_err(|source| Error::Io { path: json.clone(), source })?;
        Ok((vec![md, png, json], warning))
    }

    /// Reads a `robustness.json`.
    pub fn load_json(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        serde_json::from_str(&text).map_err(|e| Error::InvalidInput(format!("{}: {e}", path.display())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_condition_is_settings_of_the_preset() {
        let c = ExperimentConfig::preset("2.1").unwrap();
        let delay = Condition { name: "delay 5 ms", imperfection: Imperfection::Delay(5e-3) };
        assert_eq!(delay.settings(&c).unwrap(), vec!["delay_steps=5"]);
        assert_eq!(delay.apply(&c).unwrap().sim.delay_steps, 5);
        let mut half = c.clone();
        half.sim.dt = 3e-3;
        let e = delay.settings(&half).unwrap_err().to_string();
        assert!(e.contains("not a whole number of its steps"), "{e}");
        for cond in STANDARD_CONDITIONS {
            let applied = cond.apply(&c).unwrap();
            assert_eq!(applied == c, cond.imperfection == Imperfection::None, "{}", cond.name);
        }
    }
}
