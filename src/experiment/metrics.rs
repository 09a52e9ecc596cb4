//! Summary metrics of one run, computed from its [`LogBuffer`] and written
//! as `metrics.json`.
//!
//! Per axis: RMS and maximum absolute tracking error over the whole run, and
//! the steady-state error (mean absolute error over the final window, 0.5 s
//! by default) — for the position error `x_des − x` (columns `x, y, z`,
//! `x_des, y_des, z_des`) and for the orientation error (columns
//! `eo_x, eo_y, eo_z`, already an error). Also the maximum |τ| per joint
//! (columns `tau1..tauN`) and overall, and whether the run diverged; and,
//! from the run itself ([`LimitMetrics`], the `limits` object), how the law
//! compares with the arm's torque, position and velocity limits, and the
//! simulated arm's imperfections (the `imperfections` object); and, when
//! the log has the columns `sigma_min`, `manipulability`, `euler_rcond`
//! (the runner's do), how near the run came to a singularity
//! ([`SingularityMetrics`]: each measure's minimum and when).
//!
//! Averages are over samples (the runner logs at a fixed step).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::log::{LogBuffer, CONTACT_COLUMNS};
use crate::control::{JointLimitStats, TorqueLimitStats, TorqueLimits};
use crate::error::Error;
use crate::sim::Imperfections;

/// A run has diverged when the end-effector is farther than this from the
/// world origin \[m\].
pub const DIVERGENCE_POSITION_BOUND: f64 = 10.0;
/// A run has diverged when any joint torque exceeds this in magnitude \[N·m\].
pub const DIVERGENCE_TORQUE_BOUND: f64 = 1e6;
/// Default length of the final window used for the steady-state error \[s\].
pub const DEFAULT_STEADY_STATE_WINDOW: f64 = 0.5;

/// Settings for [`compute`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MetricsConfig {
    /// Length of the final window for the steady-state error \[s\]; ≥ 0. A
    /// window of 0 uses the last sample only; a window longer than the run
    /// uses the whole run.
    pub steady_state_window: f64,
    /// See [`DIVERGENCE_POSITION_BOUND`].
    pub position_bound: f64,
    /// See [`DIVERGENCE_TORQUE_BOUND`].
    pub torque_bound: f64,
}

impl Default for MetricsConfig {
    fn default() -> Self {
        Self {
            steady_state_window: DEFAULT_STEADY_STATE_WINDOW,
            position_bound: DIVERGENCE_POSITION_BOUND,
            torque_bound: DIVERGENCE_TORQUE_BOUND,
        }
    }
}

/// Error statistics of one scalar error signal. Non-finite samples make the
/// statistics non-finite (written as `null` in JSON).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorStats {
    /// Root mean square of the error over the run.
    #[serde(deserialize_with = "nan_if_null")]
    pub rms: f64,
    /// Maximum absolute error over the run.
    #[serde(deserialize_with = "nan_if_null")]
    pub max_abs: f64,
    /// Mean absolute error over the final window.
    #[serde(deserialize_with = "nan_if_null")]
    pub steady_state: f64,
}

/// [`ErrorStats`] of the three components of a 3-vector error and of its
/// Euclidean norm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VectorErrorStats {
    /// Statistics of the x component.
    pub x: ErrorStats,
    /// Of the y component.
    pub y: ErrorStats,
    /// Of the z component.
    pub z: ErrorStats,
    /// Statistics of ‖e‖.
    pub norm: ErrorStats,
}

/// The metrics of one run (the content of `metrics.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Number of logged steps (rows).
    pub steps: usize,
    /// Last time minus first time \[s\].
    #[serde(deserialize_with = "nan_if_null")]
    pub duration: f64,
    /// Window actually used for the steady-state error \[s\].
    pub steady_state_window: f64,
    /// Position tracking error `x_des − x` \[m\].
    pub position_error: VectorErrorStats,
    /// Orientation error `eo` \[rad\].
    pub orientation_error: VectorErrorStats,
    /// max |τ_i| per joint \[N·m\], joint 1 first.
    #[serde(deserialize_with = "vec_nan_if_null")]
    pub max_abs_torque: Vec<f64>,
    /// max over joints of [`max_abs_torque`](Self::max_abs_torque) \[N·m\]
    /// (0 when the log has no torque columns).
    #[serde(deserialize_with = "nan_if_null")]
    pub max_abs_torque_overall: f64,
    /// True when the log holds a non-finite value, the end-effector left the
    /// position bound, or a torque exceeded the torque bound.
    pub diverged: bool,
    /// Why the run is considered diverged (first cause found), if it is.
    pub divergence_reason: Option<String>,
    /// The run against the arm's limits (the runner fills it; a log alone
    /// does not say it).
    #[serde(default)]
    pub limits: Option<LimitMetrics>,
    /// The simulated arm's imperfections, per joint (the runner fills it).
    #[serde(default)]
    pub imperfections: Option<Imperfections>,
    /// What the force/torque sensor at the controlled frame read (a log
    /// with the contact columns `fx_contact … tz_contact`: a run on the
    /// MuJoCo engine); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactMetrics>,
    /// How near the run came to a singularity (None: the log has no
    /// singularity columns).
    #[serde(default)]
    pub singularity: Option<SingularityMetrics>,
}

/// The force/torque sensor's reading over a run: the contact wrench at the
/// controlled frame's origin, world axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactMetrics {
    /// Steps with a contact force (|F| > 0).
    pub steps_in_contact: usize,
    /// The first time with a contact force \[s\] (null: never).
    #[serde(deserialize_with = "nan_if_null")]
    pub first_contact_time: f64,
    /// max |F| \[N\].
    #[serde(deserialize_with = "nan_if_null")]
    pub max_force: f64,
    /// The mean force (fx, fy, fz) over the steady-state window \[N\].
    #[serde(deserialize_with = "vec_nan_if_null")]
    pub steady_state_force: Vec<f64>,
    /// The mean moment (tx, ty, tz) over the steady-state window \[N·m\].
    #[serde(deserialize_with = "vec_nan_if_null")]
    pub steady_state_torque: Vec<f64>,
}

/// The contact metrics of `log` from row `ss_start` on as the steady
/// state; `None` without the contact columns.
fn contact_metrics(log: &LogBuffer, t: &[f64], ss_start: usize) -> Option<ContactMetrics> {
    let cols: Vec<&[f64]> = CONTACT_COLUMNS.iter().map(|c| log.column(c)).collect::<Option<_>>()?;
    let n = log.len();
    let norm = |i: usize| (cols[0][i] * cols[0][i] + cols[1][i] * cols[1][i] + cols[2][i] * cols[2][i]).sqrt();
    let touching: Vec<usize> = (0..n).filter(|&i| norm(i) > 0.0).collect();
    let mean = |c: &[f64]| c[ss_start..].iter().sum::<f64>() / (n - ss_start).max(1) as f64;
    Some(ContactMetrics {
        steps_in_contact: touching.len(),
        first_contact_time: touching.first().map_or(f64::NAN, |&i| t[i]),
        max_force: max_abs((0..n).map(norm)),
        steady_state_force: cols[..3].iter().map(|c| mean(c)).collect(),
        steady_state_torque: cols[3..].iter().map(|c| mean(c)).collect(),
    })
}

/// The lowest value of a measure over a run, and when.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MinimumAt {
    /// The lowest value (NaN: the column held one).
    #[serde(deserialize_with = "nan_if_null")]
    pub min: f64,
    /// The time of its first occurrence \[s\].
    #[serde(deserialize_with = "nan_if_null")]
    pub t: f64,
    /// The step (row) of its first occurrence.
    pub step: usize,
}

/// How near a run came to a singularity, from the log's columns
/// ([`crate::control::singularity`]): σ_min and the manipulability of the
/// task Jacobian, and the Euler-rate map's conditioning at the measured
/// orientation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SingularityMetrics {
    /// The smallest singular value of the task Jacobian (`sigma_min`).
    pub sigma_min: MinimumAt,
    /// √det(J Jᵀ) (`manipulability`).
    pub manipulability: MinimumAt,
    /// σ_min/σ_max of the Euler-rate map (`euler_rcond`; 0 at pitch ±π/2).
    pub euler_rcond: MinimumAt,
}

/// The minimum of `values` (NaN first if there is one) and its first row.
fn minimum_at(t: &[f64], values: &[f64]) -> MinimumAt {
    let mut best = 0;
    for (i, v) in values.iter().enumerate() {
        if v.is_nan() {
            best = i;
            break;
        }
        if *v < values[best] {
            best = i;
        }
    }
    MinimumAt { min: values.get(best).copied().unwrap_or(f64::NAN), t: t.get(best).copied().unwrap_or(f64::NAN), step: best }
}

/// [`SingularityMetrics`] of a log with the three columns (None without).
fn singularity_metrics(log: &LogBuffer, t: &[f64]) -> Option<SingularityMetrics> {
    Some(SingularityMetrics {
        sigma_min: minimum_at(t, log.column("sigma_min")?),
        manipulability: minimum_at(t, log.column("manipulability")?),
        euler_rcond: minimum_at(t, log.column("euler_rcond")?),
    })
}

/// A run against the arm's limits: the torque limits the controller's
/// output went through, what they did, and how far τ_raw, q and q̇ went
/// beyond the URDF's effort, position and velocity limits (counted whether
/// limits were applied or not). Per joint, joint 1 first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitMetrics {
    /// The saturation the controller's output went through.
    pub torque_limits: TorqueLimits,
    /// Its rate limit (N·m/s), if any.
    pub torque_rate_limit: Option<f64>,
    /// The URDF efforts τ_raw is compared with (null: none).
    #[serde(deserialize_with = "vec_inf_if_null")]
    pub effort_limit: Vec<f64>,
    /// Steps saturated, steps over the URDF effort, worst |τ_raw|/effort,
    /// rate-limited steps.
    pub torque: TorqueLimitStats,
    /// Steps beyond the URDF position and velocity limits and the worst
    /// excess.
    pub joints: JointLimitStats,
}

fn vec_inf_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?.into_iter().map(|v| v.unwrap_or(f64::INFINITY)).collect())
}

fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

fn vec_nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

/// Max of absolute values, propagating NaN (unlike `f64::max`).
fn max_abs(values: impl Iterator<Item = f64>) -> f64 {
    let mut m = 0.0_f64;
    for v in values {
        let a = v.abs();
        if a.is_nan() {
            return f64::NAN;
        }
        if a > m {
            m = a;
        }
    }
    m
}

/// Statistics of the error signal `err(i)` for i in 0..n; samples from
/// `ss_start` on form the steady-state window.
fn stats(n: usize, ss_start: usize, err: impl Fn(usize) -> f64) -> ErrorStats {
    let mut sum_sq = 0.0;
    let mut ss_sum = 0.0;
    for i in 0..n {
        let e = err(i);
        sum_sq += e * e;
        if i >= ss_start {
            ss_sum += e.abs();
        }
    }
    let ss_count = n.saturating_sub(ss_start).max(1);
    ErrorStats { rms: (sum_sq / n as f64).sqrt(), max_abs: max_abs((0..n).map(&err)), steady_state: ss_sum / ss_count as f64 }
}

fn vector_stats(n: usize, ss_start: usize, e: [&dyn Fn(usize) -> f64; 3]) -> VectorErrorStats {
    VectorErrorStats {
        x: stats(n, ss_start, e[0]),
        y: stats(n, ss_start, e[1]),
        z: stats(n, ss_start, e[2]),
        norm: stats(n, ss_start, |i| {
            let (a, b, c) = (e[0](i), e[1](i), e[2](i));
            (a * a + b * b + c * c).sqrt()
        }),
    }
}

/// The torque columns `tau1..tauN` of `log`, in joint order. Stops at the
/// first missing index.
fn torque_columns(log: &LogBuffer) -> Vec<&[f64]> {
    (1..).map_while(|i| log.column(&format!("tau{i}"))).collect()
}

/// Computes the metrics of the run in `log`, which must have the columns
/// `t, x, y, z, x_des, y_des, z_des, eo_x, eo_y, eo_z` and at least one row;
/// torque columns `tau1..tauN` are optional.
pub fn compute(log: &LogBuffer, config: &MetricsConfig) -> Result<Metrics, Error> {
    let w = config.steady_state_window;
    if !(w.is_finite() && w >= 0.0) {
        return Err(Error::Config(format!("steady-state window must be finite and >= 0, got {w}")));
    }
    for (name, b) in [("position bound", config.position_bound), ("torque bound", config.torque_bound)] {
        if b.is_nan() || b <= 0.0 {
            return Err(Error::Config(format!("{name} must be > 0, got {b}")));
        }
    }
    let n = log.len();
    if n == 0 {
        return Err(Error::InvalidInput("log has no rows".into()));
    }
    let t = log.require("t")?;
    let p = [log.require("x")?, log.require("y")?, log.require("z")?];
    let pd = [log.require("x_des")?, log.require("y_des")?, log.require("z_des")?];
    let eo = [log.require("eo_x")?, log.require("eo_y")?, log.require("eo_z")?];
    let taus = torque_columns(log);

    let t_first = t[0];
    let t_last = t[n - 1];
    // First sample of the steady-state window; the last sample is always in.
    let ss_start = if t_last.is_finite() {
        let t0 = t_last - w;
        t.iter().position(|&ti| ti >= t0).unwrap_or(n - 1).min(n - 1)
    } else {
        n - 1
    };
    let window_used = if t_last.is_finite() && t[ss_start].is_finite() { t_last - t[ss_start] } else { f64::NAN };

    let ep0 = |i: usize| pd[0][i] - p[0][i];
    let ep1 = |i: usize| pd[1][i] - p[1][i];
    let ep2 = |i: usize| pd[2][i] - p[2][i];
    let position_error = vector_stats(n, ss_start, [&ep0, &ep1, &ep2]);
    let eo0 = |i: usize| eo[0][i];
    let eo1 = |i: usize| eo[1][i];
    let eo2 = |i: usize| eo[2][i];
    let orientation_error = vector_stats(n, ss_start, [&eo0, &eo1, &eo2]);

    let max_abs_torque: Vec<f64> = taus.iter().map(|c| max_abs(c.iter().copied())).collect();
    let max_abs_torque_overall =
        if max_abs_torque.iter().any(|v| v.is_nan()) { f64::NAN } else { max_abs_torque.iter().copied().fold(0.0, f64::max) };

    let divergence_reason = divergence(log, t, p, &taus, config);

    Ok(Metrics {
        steps: n,
        duration: t_last - t_first,
        steady_state_window: window_used,
        position_error,
        orientation_error,
        max_abs_torque,
        max_abs_torque_overall,
        diverged: divergence_reason.is_some(),
        divergence_reason,
        limits: None,
        imperfections: None,
        contact: contact_metrics(log, t, ss_start),
        singularity: singularity_metrics(log, t),
    })
}

/// The first reason the run counts as diverged, if any.
fn divergence(log: &LogBuffer, t: &[f64], p: [&[f64]; 3], taus: &[&[f64]], config: &MetricsConfig) -> Option<String> {
    let at = |i: usize| t.get(i).map_or_else(String::new, |ti| format!(" at step {i} (t = {ti} s)"));
    // Earliest non-finite value over all columns.
    let mut first_bad: Option<(usize, &str)> = None;
    for (c, name) in log.header().iter().enumerate() {
        let Some(col) = log.column_at(c) else {
            continue;
        };
        if let Some(i) = col.iter().position(|v| !v.is_finite()) {
            if first_bad.is_none_or(|(j, _)| i < j) {
                first_bad = Some((i, name));
            }
        }
    }
    if let Some((i, name)) = first_bad {
        return Some(format!("non-finite value in column `{name}`{}", at(i)));
    }
    if let Some(i) = (0..t.len()).find(|&i| (p[0][i] * p[0][i] + p[1][i] * p[1][i] + p[2][i] * p[2][i]).sqrt() > config.position_bound) {
        return Some(format!("end-effector position beyond {} m{}", config.position_bound, at(i)));
    }
    let mut first_tau: Option<(usize, usize)> = None;
    for (j, col) in taus.iter().enumerate() {
        if let Some(i) = col.iter().position(|v| v.abs() > config.torque_bound) {
            if first_tau.is_none_or(|(k, _)| i < k) {
                first_tau = Some((i, j));
            }
        }
    }
    first_tau.map(|(i, j)| format!("|tau{}| beyond {} N·m{}", j + 1, config.torque_bound, at(i)))
}

/// [`compute`] with the default [`MetricsConfig`].
pub fn compute_default(log: &LogBuffer) -> Result<Metrics, Error> {
    compute(log, &MetricsConfig::default())
}

impl Metrics {
    /// Pretty-printed JSON (non-finite numbers become `null`).
    pub fn to_json_pretty(&self) -> Result<String, Error> {
        serde_json::to_string_pretty(self).map_err(|e| Error::InvalidInput(format!("metrics could not be serialized: {e}")))
    }

    /// Writes the metrics as pretty JSON to `path` (created or truncated).
    pub fn save_json(&self, path: &Path) -> Result<(), Error> {
        let mut text = self.to_json_pretty()?;
        text.push('\n');
        std::fs::write(path, text).map_err(|source| Error::Io { path: path.to_path_buf(), source })
    }

    /// Reads metrics written by [`save_json`](Self::save_json); `null`
    /// numbers come back as NaN.
    pub fn load_json(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        serde_json::from_str(&text).map_err(|e| Error::InvalidInput(format!("{}: {e}", path.display())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::log::lab_log_header;
    use std::f64::consts::PI;

    /// A lab log of `n` rows at step `dt`, with each row filled by `f(t, row)`
    /// (row preset to zeros).
    fn synthetic(n: usize, dt: f64, f: impl Fn(f64, &mut [f64])) -> LogBuffer {
        let header = lab_log_header(6);
        let mut log = LogBuffer::with_capacity(&header, n).expect("header");
        let mut row = vec![0.0; header.len()];
        for i in 0..n {
            let t = i as f64 * dt;
            row.iter_mut().for_each(|v| *v = 0.0);
            row[0] = t;
            f(t, &mut row);
            log.push_row(&row).expect("row");
        }
        log
    }

    fn idx(name: &str) -> usize {
        lab_log_header(6).iter().position(|n| n == name).expect("column")
    }

    #[test]
    fn sine_error_has_known_rms_and_max() {
        // 2 s at 1 kHz, error 0.1 sin(2π t) in x, 0.2 sin in eo_y: whole periods.
        let (ix, ixd, ieo) = (idx("x"), idx("x_des"), idx("eo_y"));
        let (iy, iyd) = (idx("y"), idx("y_des"));
        let (itau, itau3) = (idx("tau1"), idx("tau3"));
        let log = synthetic(2000, 1e-3, |t, r| {
            r[ixd] = 0.5 + 0.1 * (2.0 * PI * t).sin();
            r[ix] = 0.5;
            r[iy] = 0.2;
            r[iyd] = 0.2 + 0.03; // constant error
            r[ieo] = 0.2 * (2.0 * PI * t).sin();
            r[itau] = 10.0 * (2.0 * PI * t).cos();
            r[itau3] = -42.0;
        });
        let m = compute_default(&log).expect("metrics");
        assert_eq!(m.steps, 2000);
        assert!((m.duration - 1.999).abs() < 1e-12);
        let s = m.position_error.x;
        assert!((s.rms - 0.1 / 2f64.sqrt()).abs() < 1e-12, "{}", s.rms);
        assert!((s.max_abs - 0.1).abs() < 1e-9);
        // Mean |0.1 sin| over the last 0.5 s (half a period) = 0.2/π.
        assert!((s.steady_state - 0.2 / PI).abs() < 2e-4, "{}", s.steady_state);
        let y = m.position_error.y;
        assert!((y.rms - 0.03).abs() < 1e-12);
        assert!((y.max_abs - 0.03).abs() < 1e-12);
        assert!((y.steady_state - 0.03).abs() < 1e-12);
        assert_eq!(m.position_error.z.rms, 0.0);
        let o = m.orientation_error.y;
        assert!((o.rms - 0.2 / 2f64.sqrt()).abs() < 1e-12);
        assert!((m.orientation_error.norm.rms - o.rms).abs() < 1e-12);
        assert_eq!(m.orientation_error.x.max_abs, 0.0);
        assert_eq!(m.max_abs_torque.len(), 6);
        assert!((m.max_abs_torque[0] - 10.0).abs() < 1e-12);
        assert_eq!(m.max_abs_torque[2], 42.0);
        assert_eq!(m.max_abs_torque_overall, 42.0);
        assert!(!m.diverged);
        assert_eq!(m.divergence_reason, None);
        assert!((m.steady_state_window - 0.5).abs() < 1e-9);
    }

    #[test]
    fn steady_state_window_is_configurable() {
        let (ix, ixd) = (idx("x"), idx("x_des"));
        // Error 1 for t < 1.5, then 0.01.
        let log = synthetic(2001, 1e-3, |t, r| {
            r[ix] = 0.0;
            r[ixd] = if t < 1.5 - 1e-9 { 1.0 } else { 0.01 };
        });
        let m = compute_default(&log).expect("metrics");
        assert!((m.position_error.x.steady_state - 0.01).abs() < 1e-12);
        let cfg = MetricsConfig { steady_state_window: 1.0, ..MetricsConfig::default() };
        let m = compute(&log, &cfg).expect("metrics");
        // Window [1.0, 2.0]: 500 samples of 1 and 501 of 0.01.
        let expected = (500.0 * 1.0 + 501.0 * 0.01) / 1001.0;
        assert!((m.position_error.x.steady_state - expected).abs() < 1e-12);
        // Zero window: last sample only; huge window: everything.
        let cfg0 = MetricsConfig { steady_state_window: 0.0, ..MetricsConfig::default() };
        assert!((compute(&log, &cfg0).expect("m").position_error.x.steady_state - 0.01).abs() < 1e-15);
        let bad = MetricsConfig { steady_state_window: -1.0, ..MetricsConfig::default() };
        assert!(matches!(compute(&log, &bad), Err(Error::Config(_))));
    }

    #[test]
    fn nan_means_diverged_and_json_has_null() {
        let iq = idx("qd4");
        let log = synthetic(100, 1e-2, |t, r| {
            if t > 0.5 {
                r[iq] = f64::NAN;
            }
        });
        let m = compute_default(&log).expect("metrics");
        assert!(m.diverged);
        let reason = m.divergence_reason.clone().expect("reason");
        assert!(reason.contains("qd4"), "{reason}");
        assert!(reason.contains("step 51"), "{reason}");

        // NaN in an error column: stats become NaN, JSON writes null, reads back NaN.
        let ieo = idx("eo_z");
        let log = synthetic(10, 1e-2, |t, r| {
            if t > 0.05 {
                r[ieo] = f64::NAN;
            }
        });
        let m = compute_default(&log).expect("metrics");
        assert!(m.diverged);
        assert!(m.orientation_error.z.rms.is_nan());
        assert!(m.orientation_error.z.max_abs.is_nan());
        let json = m.to_json_pretty().expect("json");
        assert!(json.contains("null"));
        let dir = std::env::temp_dir().join(format!("tsc_metrics_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("metrics.json");
        m.save_json(&path).expect("save");
        let back = Metrics::load_json(&path).expect("load");
        assert!(back.orientation_error.z.rms.is_nan());
        assert_eq!(back.steps, 10);
        assert_eq!(back.position_error, m.position_error);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bounds_mean_diverged() {
        let (ix, itau) = (idx("x"), idx("tau5"));
        let far = synthetic(10, 0.1, |t, r| {
            r[ix] = if t > 0.45 { 11.0 } else { 0.3 };
        });
        let m = compute_default(&far).expect("metrics");
        assert!(m.diverged);
        assert!(m.divergence_reason.expect("reason").contains("position"));

        let strong = synthetic(10, 0.1, |t, r| {
            r[itau] = if t > 0.85 { -2e6 } else { 1.0 };
        });
        let m = compute_default(&strong).expect("metrics");
        assert!(m.diverged);
        assert!(m.divergence_reason.expect("reason").contains("tau5"));
        assert_eq!(m.max_abs_torque[4], 2e6);

        let fine = synthetic(10, 0.1, |_, r| r[ix] = 9.0);
        assert!(!compute_default(&fine).expect("metrics").diverged);
    }

    #[test]
    fn missing_columns_and_empty_logs_are_errors() {
        let log = LogBuffer::new(&["t", "x"]).expect("header");
        assert!(compute_default(&log).is_err());
        let mut log = LogBuffer::new(&lab_log_header(6)).expect("header");
        assert!(matches!(compute_default(&log), Err(Error::InvalidInput(_))));
        log.push_row(&vec![0.0; 41]).expect("row");
        let m = compute_default(&log).expect("one row is enough");
        assert_eq!(m.duration, 0.0);
        assert_eq!(m.position_error.x.steady_state, 0.0);
        // A position-only log without torques.
        let header = ["t", "x", "y", "z", "x_des", "y_des", "z_des", "eo_x", "eo_y", "eo_z"];
        let mut log = LogBuffer::new(&header).expect("header");
        log.push_row(&[0.0; 10]).expect("row");
        let m = compute_default(&log).expect("metrics");
        assert!(m.max_abs_torque.is_empty());
        assert_eq!(m.max_abs_torque_overall, 0.0);
        assert_eq!(m.singularity, None, "no singularity columns");
    }

    #[test]
    fn the_singularity_minima_are_found_with_their_time_and_read_back() {
        use crate::experiment::log::log_header;
        let header = log_header(6, false);
        let col = |name: &str| header.iter().position(|n| n == name).unwrap();
        let (s, w, e) = (col("sigma_min"), col("manipulability"), col("euler_rcond"));
        let mut log = LogBuffer::new(&header).unwrap();
        let mut row = vec![0.0; header.len()];
        for i in 0..100 {
            let t = i as f64 * 1e-2;
            row[0] = t;
            // σ_min lowest at t = 0.3 (twice: the first counts), w at 0.7,
            // the Euler map at the last row.
            row[s] = if i == 30 || i == 60 { 0.01 } else { 0.5 };
            row[w] = (t - 0.7).abs() + 0.002;
            row[e] = 1.0 - t;
            log.push_row(&row).unwrap();
        }
        let m = compute_default(&log).unwrap().singularity.expect("the columns are there");
        assert_eq!((m.sigma_min.min, m.sigma_min.step, m.sigma_min.t), (0.01, 30, 0.3));
        assert_eq!(m.manipulability.step, 70);
        assert!((m.manipulability.min - 0.002).abs() < 1e-12);
        assert_eq!(m.euler_rcond.step, 99);
        let json = compute_default(&log).unwrap().to_json_pretty().unwrap();
        let back = serde_json::from_str::<Metrics>(&json).unwrap().singularity.unwrap();
        for (a, b) in [(back.sigma_min, m.sigma_min), (back.manipulability, m.manipulability), (back.euler_rcond, m.euler_rcond)] {
            assert_eq!(a.step, b.step);
            assert!((a.min - b.min).abs() < 1e-15 && (a.t - b.t).abs() < 1e-15, "{a:?} {b:?}");
        }
    }
}
