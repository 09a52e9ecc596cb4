//! Experiments: everything needed to run an exercise of the lab offline and
//! record what happened.
//!
//! * [`config`] — exercise presets (YAML, built in) and `--set` overrides.
//! * [`settings`] — the `--set` names as data: what each takes and changes.
//! * [`session`] — controller + references ticked from joint states,
//!   switchable at run time (shared by the runner and the ROS node).
//! * [`runner`] — the closed loop controller + simulator, step by step.
//! * [`report`] — a run's outputs: `log.csv`, PNG plots, `metrics.json`,
//!   and the index of `run all`.
//! * [`step_check`] — the gains checked against the integration step
//!   (M(q₀), Λ(q₀), dt) before a run, as typed warnings.
//! * [`log`] — the per-step log, a column-major [`log::LogBuffer`] filled
//!   without allocation during a run and written to / read from CSV.
//! * [`metrics`] — tracking-error, torque and divergence metrics computed
//!   from a log, written as `metrics.json`.
//! * [`plot`] — PNG figures (one per quantity, stacked subplots, desired
//!   drawn dashed under the solid actual trace); [`heatmap`], a table of
//!   values as coloured cells.
//! * [`robustness`] — exercises under a real arm's imperfections, their
//!   RMS errors as a table and a heat map.

pub mod config;
pub mod heatmap;
pub mod log;
pub mod metrics;
pub mod plot;
pub mod report;
pub mod robustness;
pub mod runner;
pub mod session;
pub mod settings;
pub mod step_check;

pub use config::{ExperimentConfig, LAB_Q0, LOCOSIM_Q0, PRESETS};
pub use runner::{run_preset, Experiment, RunOutcome};
pub use session::ControlSession;
pub use step_check::{check_gains, GainSpace, GainWarning};
