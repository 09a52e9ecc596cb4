//! Experiments: everything needed to run an exercise of the lab offline and
//! record what happened.
//!
//! * [`log`] — the per-step log, a column-major [`log::LogBuffer`] filled
//!   without allocation during a run and written to / read from CSV.
//! * [`metrics`] — tracking-error, torque and divergence metrics computed
//!   from a log, written as `metrics.json`.
//! * [`plot`] — PNG figures (one per quantity, stacked subplots, desired
//!   drawn dashed under the solid actual trace).

pub mod log;
pub mod metrics;
pub mod plot;
