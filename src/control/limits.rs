//! Torque limits around any controller, and a monitor of the URDF's
//! position and velocity limits — the safety layer ros_control and
//! franka_ros put between a control law and the arm.
//!
//! Every tick, after the law has written τ_raw:
//!
//! 1. **saturation** per joint, τ_i = clamp(τ_raw,i, −τ_max,i, τ_max,i), with
//!    τ_max from [`TorqueLimits`] (by default in the nodes the URDF's
//!    `<limit effort>`: 150, 150, 150, 28, 28, 28 N·m on the UR5);
//! 2. **rate limit** (franka_ros's `saturateTorqueRate`), when
//!    `torque_rate_limit` is set: τ_i moves at most `rate · dt` from the
//!    torque sent at the previous tick (franka_ros: 1000 N·m/s, 1 N·m per
//!    1 ms tick), then saturated again (so a history seeded beyond the
//!    limits cannot carry a command past them).
//!
//! A [`TorqueLimiter`] does both on a caller's buffer without allocating,
//! and always monitors τ_raw against the URDF efforts, whether limits are
//! applied or not ([`TorqueLimitStats`]), so a run with limits off still
//! says how far the law is from a real arm. [`TorqueLimited`] wraps any
//! [`Controller`] with one. [`JointLimitMonitor`] counts the steps beyond
//! the URDF's position and velocity limits (monitored, never enforced).
//!
//! Settings (`--set`, YAML, ROS params), see [`LimitsConfig`]:
//! `torque_limits` = `urdf` | `none` | `v1,…,vn` (and, as before, `true` =
//! `urdf`, `false` = `none`); `torque_rate_limit` = N·m/s (`none`: off).

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{Controller, TaskReference, TaskState};
use crate::error::{Error, Result};
use crate::model::Model;

/// The setting names [`LimitsConfig::set_value`] knows.
pub const LIMIT_SETTINGS: &[&str] = &["torque_limits", "torque_rate_limit"];

/// Which torque saturation is in force.
///
/// Text (a `--set` value or a ROS param): `urdf`, `none`, `true` (= urdf),
/// `false` (= none), `1`, `0`, or `v1,…,vn`. YAML: the same names, a bool,
/// or a list `[v1, …, vn]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum TorqueLimits {
    /// No saturation (the lab's behaviour).
    #[default]
    None,
    /// The URDF's `<limit effort>` of each joint (a joint whose effort is
    /// not finite and > 0 is not limited).
    Urdf,
    /// One limit per joint (N·m or N), each finite and > 0.
    Values(Vec<f64>),
}

impl TorqueLimits {
    /// Parses a setting's text; `name` is named in the error.
    pub fn parse(name: &str, value: &str) -> Result<Self> {
        match value.trim() {
            "urdf" | "true" | "True" | "1" => Ok(Self::Urdf),
            "none" | "false" | "False" | "0" => Ok(Self::None),
            v => {
                let list = crate::parse::parse_vector(name, v)
                    .map_err(|_| Error::Config(format!("`{name}` takes urdf, none, true, false or a list of numbers, got `{v}`")))?;
                let limits = Self::Values(list);
                limits.check(name)?;
                Ok(limits)
            }
        }
    }

    /// Checks a list's values (each finite and > 0), whatever the model.
    pub fn validate(&self) -> Result<()> {
        self.check("torque_limits")
    }

    /// Checks a list's values (each finite and > 0); `name` in the error.
    fn check(&self, name: &str) -> Result<()> {
        if let Self::Values(v) = self {
            if v.is_empty() || v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(Error::Config(format!("`{name}` = {v:?}: each limit must be finite and > 0")));
            }
        }
        Ok(())
    }

    /// Whether a saturation is applied.
    pub fn is_on(&self) -> bool {
        !matches!(self, Self::None)
    }

    /// The limit of each joint of `model` into `out` (length nv), +∞ where
    /// none applies. A list must have nv entries.
    pub fn resolve(&self, model: &Model, out: &mut [f64]) -> Result<()> {
        if out.len() != model.nv {
            return Err(Error::SizeMismatch { what: "torque limit buffer", got: out.len(), expected: model.nv });
        }
        match self {
            Self::None => out.fill(f64::INFINITY),
            Self::Urdf => urdf_efforts(model, out),
            Self::Values(v) => {
                self.check("torque_limits")?;
                if v.len() != model.nv {
                    return Err(Error::Config(format!("`torque_limits` has {} values, the model has {} joints", v.len(), model.nv)));
                }
                out.copy_from_slice(v);
            }
        }
        Ok(())
    }
}

/// The URDF efforts of `model` into `out`, +∞ for a joint without a
/// usable one (not finite or ≤ 0).
fn urdf_efforts(model: &Model, out: &mut [f64]) {
    for (o, e) in out.iter_mut().zip(model.limits.effort.iter()) {
        *o = if e.is_finite() && *e > 0.0 { *e } else { f64::INFINITY };
    }
}

impl std::fmt::Display for TorqueLimits {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::None => f.write_str("none"),
            Self::Urdf => f.write_str("urdf"),
            Self::Values(v) => {
                let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                f.write_str(&parts.join(","))
            }
        }
    }
}

impl Serialize for TorqueLimits {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Self::None => s.serialize_str("none"),
            Self::Urdf => s.serialize_str("urdf"),
            Self::Values(v) => v.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for TorqueLimits {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Bool(bool),
            Name(String),
            List(Vec<f64>),
        }
        let limits = match Raw::deserialize(d)? {
            Raw::Bool(true) => Self::Urdf,
            Raw::Bool(false) => Self::None,
            Raw::Name(n) => Self::parse("torque_limits", &n).map_err(serde::de::Error::custom)?,
            Raw::List(v) => Self::Values(v),
        };
        limits.check("torque_limits").map_err(serde::de::Error::custom)?;
        Ok(limits)
    }
}

/// The limits a controller's output goes through (the preset's `limits:`
/// section, the runner's `--set`, the nodes' params). Default: both off.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitsConfig {
    /// Torque saturation per joint.
    pub torque_limits: TorqueLimits,
    /// Largest torque change per second (N·m/s), `None`: off.
    pub torque_rate_limit: Option<f64>,
}

impl LimitsConfig {
    /// Checks the values against a model with `nv` joints.
    pub fn validate(&self, nv: usize) -> Result<()> {
        self.torque_limits.check("torque_limits")?;
        if let TorqueLimits::Values(v) = &self.torque_limits {
            if v.len() != nv {
                return Err(Error::Config(format!("`torque_limits` has {} values, the model has {nv} joints", v.len())));
            }
        }
        if let Some(r) = self.torque_rate_limit {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::Config(format!("`torque_rate_limit` = {r} must be finite and > 0 (or none)")));
            }
        }
        Ok(())
    }

    /// Applies one of [`LIMIT_SETTINGS`] given as text (`torque_rate_limit`
    /// takes a number or `none`/`off`); nothing changes on error.
    pub fn set_value(&mut self, name: &str, value: &str) -> Result<()> {
        match name {
            "torque_limits" => self.torque_limits = TorqueLimits::parse(name, value)?,
            "torque_rate_limit" => self.torque_rate_limit = parse_rate_limit(value)?,
            _ => return Err(Error::Config(format!("unknown limit setting `{name}` (known: {})", LIMIT_SETTINGS.join(" ")))),
        }
        Ok(())
    }
}

/// `torque_rate_limit` text: a finite number > 0 (N·m/s), or `none`/`off`/
/// empty for no rate limit.
pub fn parse_rate_limit(value: &str) -> Result<Option<f64>> {
    let v = value.trim();
    if matches!(v, "" | "none" | "off") {
        return Ok(None);
    }
    match v.parse::<f64>() {
        Ok(r) if r.is_finite() && r > 0.0 => Ok(Some(r)),
        _ => Err(Error::Config(format!("`torque_rate_limit` takes a number > 0 (N·m/s) or none, got `{v}`"))),
    }
}

/// What the limits did over a run (per joint, joint 1 first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TorqueLimitStats {
    /// Ticks seen.
    pub ticks: u64,
    /// Ticks where the saturation in force changed the joint's torque.
    pub saturated_steps: Vec<u64>,
    /// Ticks where |τ_raw| exceeded the URDF effort (applied or not).
    pub steps_over_effort: Vec<u64>,
    /// Largest |τ_raw| / URDF effort seen (0 for a joint without effort).
    pub worst_effort_ratio: Vec<f64>,
    /// Ticks where the rate limit changed at least one joint's torque.
    pub rate_limited_steps: u64,
}

impl TorqueLimitStats {
    fn new(n: usize) -> Self {
        Self {
            ticks: 0,
            saturated_steps: vec![0; n],
            steps_over_effort: vec![0; n],
            worst_effort_ratio: vec![0.0; n],
            rate_limited_steps: 0,
        }
    }

    fn clear(&mut self) {
        self.ticks = 0;
        self.saturated_steps.fill(0);
        self.steps_over_effort.fill(0);
        self.worst_effort_ratio.fill(0.0);
        self.rate_limited_steps = 0;
    }
}

/// What the limits did at one tick (for a throttled warning).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LimitTick {
    /// The saturation changed at least one joint.
    pub saturated: bool,
    /// The rate limit changed at least one joint.
    pub rate_limited: bool,
    /// At least one |τ_raw| was above its URDF effort.
    pub over_effort: bool,
}

/// Torque saturation and rate limit on a caller's buffer, with statistics.
///
/// A node builds one with [`TorqueLimiter::new`] (model, setting, control
/// period), calls [`TorqueLimiter::apply`] on every command right after the
/// law, before sending it, and reads [`TorqueLimiter::stats`] for its
/// status. On start or switch, [`TorqueLimiter::reset`] seeds the rate
/// limiter with the torque last sent (the arm's measured effort when the
/// node itself sent nothing yet), so the new command starts from it.
#[derive(Debug, Clone)]
pub struct TorqueLimiter {
    config: LimitsConfig,
    dt: f64,
    limit: Vec<f64>,
    effort: Vec<f64>,
    max_step: f64,
    last: Vec<f64>,
    has_last: bool,
    tick: LimitTick,
    stats: TorqueLimitStats,
}

impl TorqueLimiter {
    /// A limiter for `model` with `config`, ticking every `dt` seconds (the
    /// rate limit allows `torque_rate_limit · dt` per tick). Refuses a bad
    /// config or dt, naming it.
    pub fn new(model: &Model, config: &LimitsConfig, dt: f64) -> Result<Self> {
        let n = model.nv;
        let mut effort = vec![0.0; n];
        urdf_efforts(model, &mut effort);
        let mut out = Self {
            config: LimitsConfig::default(),
            dt,
            limit: vec![f64::INFINITY; n],
            effort,
            max_step: f64::INFINITY,
            last: vec![0.0; n],
            has_last: false,
            tick: LimitTick::default(),
            stats: TorqueLimitStats::new(n),
        };
        out.reconfigure(model, config, dt)?;
        Ok(out)
    }

    /// Changes the limits between two ticks, keeping the torque last sent
    /// (bumpless) and the statistics. On error nothing changes.
    pub fn reconfigure(&mut self, model: &Model, config: &LimitsConfig, dt: f64) -> Result<()> {
        if model.nv != self.limit.len() {
            return Err(Error::SizeMismatch { what: "model joints for the torque limiter", got: model.nv, expected: self.limit.len() });
        }
        config.validate(model.nv)?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::Config(format!("the torque limiter's period dt = {dt} must be finite and > 0")));
        }
        let mut limit = vec![0.0; model.nv];
        config.torque_limits.resolve(model, &mut limit)?;
        self.limit = limit;
        self.max_step = config.torque_rate_limit.map_or(f64::INFINITY, |r| r * dt);
        self.dt = dt;
        self.config = config.clone();
        Ok(())
    }

    /// The settings in force.
    pub fn config(&self) -> &LimitsConfig {
        &self.config
    }

    /// The control period the rate limit assumes (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The saturation in force per joint (+∞: none).
    pub fn limits(&self) -> &[f64] {
        &self.limit
    }

    /// The URDF efforts the monitor compares with (+∞: none in the URDF).
    pub fn effort_limits(&self) -> &[f64] {
        &self.effort
    }

    /// Saturates (then rate-limits) `tau` in place and counts what acted.
    /// Allocation-free. A wrong length or a non-finite τ_raw is refused
    /// (`tau` and the state of the limiter unchanged).
    pub fn apply(&mut self, tau: &mut [f64]) -> Result<LimitTick> {
        let n = self.limit.len();
        if tau.len() != n {
            return Err(Error::SizeMismatch { what: "torque to limit", got: tau.len(), expected: n });
        }
        if let Some(i) = tau.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what: format!("torque of joint {} before the limits", i + 1) });
        }
        let mut tick = LimitTick::default();
        let rate = self.has_last && self.max_step.is_finite();
        for (i, t) in tau.iter_mut().enumerate() {
            let raw = *t;
            let effort = self.effort[i];
            if effort.is_finite() {
                let ratio = raw.abs() / effort;
                if ratio > self.stats.worst_effort_ratio[i] {
                    self.stats.worst_effort_ratio[i] = ratio;
                }
                if raw.abs() > effort {
                    self.stats.steps_over_effort[i] += 1;
                    tick.over_effort = true;
                }
            }
            let lim = self.limit[i];
            let mut out = raw;
            if lim.is_finite() {
                out = out.clamp(-lim, lim);
                if out != raw {
                    self.stats.saturated_steps[i] += 1;
                    tick.saturated = true;
                }
            }
            if rate {
                let prev = self.last[i];
                let d = out - prev;
                if d.abs() > self.max_step {
                    out = prev + self.max_step.copysign(d);
                    if lim.is_finite() {
                        out = out.clamp(-lim, lim);
                    }
                    tick.rate_limited = true;
                }
            }
            *t = out;
            self.last[i] = out;
        }
        self.has_last = true;
        self.stats.ticks += 1;
        if tick.rate_limited {
            self.stats.rate_limited_steps += 1;
        }
        self.tick = tick;
        Ok(tick)
    }

    /// Seeds the rate limiter with the torque last sent (`None`: no history,
    /// so the next tick is only saturated). Bumpless start or switch: the
    /// next command moves from `last_sent` at most the rate allows.
    pub fn reset(&mut self, last_sent: Option<&[f64]>) -> Result<()> {
        match last_sent {
            None => self.has_last = false,
            Some(t) => {
                if t.len() != self.last.len() {
                    return Err(Error::SizeMismatch { what: "last torque sent", got: t.len(), expected: self.last.len() });
                }
                if let Some(i) = t.iter().position(|x| !x.is_finite()) {
                    return Err(Error::NonFinite { what: format!("last torque sent, joint {}", i + 1) });
                }
                self.last.copy_from_slice(t);
                self.has_last = true;
            }
        }
        Ok(())
    }

    /// The torque of the last [`apply`](Self::apply) (or of the last
    /// [`reset`](Self::reset)), if any.
    pub fn last_sent(&self) -> Option<&[f64]> {
        self.has_last.then_some(self.last.as_slice())
    }

    /// What acted at the last tick.
    pub fn last_tick(&self) -> LimitTick {
        self.tick
    }

    /// What the limits did since the start (or [`clear_stats`](Self::clear_stats)).
    pub fn stats(&self) -> &TorqueLimitStats {
        &self.stats
    }

    /// Zeroes the statistics.
    pub fn clear_stats(&mut self) {
        self.stats.clear();
    }
}

/// Any controller with a [`TorqueLimiter`] on its output: the command it
/// computes is the law's torque, saturated and rate-limited.
///
/// A node wraps the law it built: `TorqueLimited::new(law, limiter)`, then
/// uses it as any [`Controller`]. To switch laws, start the new one from the
/// current state and hand it to [`TorqueLimited::switch`]: the rate limiter
/// carries on from the torque last sent, so the switch is bumpless.
pub struct TorqueLimited {
    inner: Box<dyn Controller>,
    limiter: TorqueLimiter,
}

impl TorqueLimited {
    /// `inner` with `limiter` on its output.
    pub fn new(inner: Box<dyn Controller>, limiter: TorqueLimiter) -> Self {
        Self { inner, limiter }
    }

    /// The law inside.
    pub fn inner(&self) -> &dyn Controller {
        self.inner.as_ref()
    }

    /// The limiter (its settings and statistics).
    pub fn limiter(&self) -> &TorqueLimiter {
        &self.limiter
    }

    /// The limiter, to reconfigure, seed or clear it.
    pub fn limiter_mut(&mut self) -> &mut TorqueLimiter {
        &mut self.limiter
    }

    /// Replaces the law by `inner` (already started from the current
    /// state); the limiter, its last torque and statistics stay. Returns
    /// the old law.
    pub fn switch(&mut self, inner: Box<dyn Controller>) -> Box<dyn Controller> {
        std::mem::replace(&mut self.inner, inner)
    }
}

impl Controller for TorqueLimited {
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    /// Starts the law from `state`; the rate limiter keeps the torque last
    /// sent (seed it with [`TorqueLimiter::reset`] if something else sent it).
    fn start(&mut self, model: &Model, state: &TaskState) -> Result<()> {
        self.inner.start(model, state)
    }

    fn compute(&mut self, model: &Model, state: &TaskState, reference: &TaskReference, tau: &mut [f64]) -> Result<()> {
        self.inner.compute(model, state, reference, tau)?;
        self.limiter.apply(tau)?;
        Ok(())
    }
}

/// Steps beyond the URDF's position and velocity limits (per joint, joint 1
/// first): monitored, not enforced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointLimitStats {
    /// States seen.
    pub ticks: u64,
    /// States with q outside [lower, upper].
    pub position_limit_steps: Vec<u64>,
    /// Largest distance beyond the position range seen (rad or m; 0: never).
    pub worst_position_excess: Vec<f64>,
    /// States with |q̇| above the velocity limit.
    pub velocity_limit_steps: Vec<u64>,
    /// Largest |q̇| − limit seen (rad/s or m/s; 0: never).
    pub worst_velocity_excess: Vec<f64>,
}

/// What the monitor saw in one state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct JointLimitTick {
    /// At least one joint beyond its position range.
    pub position: bool,
    /// At least one joint faster than its velocity limit.
    pub velocity: bool,
}

/// Counts the states beyond the URDF's position and velocity limits.
///
/// A node builds one from its model ([`JointLimitMonitor::new`]), calls
/// [`JointLimitMonitor::observe`] on every measured state and reports
/// [`JointLimitMonitor::stats`]. Joints without a limit (continuous, a
/// range with lower ≥ upper, a velocity limit that is not finite and > 0)
/// are never counted.
#[derive(Debug, Clone)]
pub struct JointLimitMonitor {
    lower: Vec<f64>,
    upper: Vec<f64>,
    velocity: Vec<f64>,
    tick: JointLimitTick,
    stats: JointLimitStats,
}

impl JointLimitMonitor {
    /// The limits of `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nv;
        let velocity = model.limits.velocity.iter().map(|v| if v.is_finite() && *v > 0.0 { *v } else { f64::INFINITY }).collect();
        // A range that is empty, a point (a URDF without `lower`/`upper`
        // gives 0, 0) or not numbers is no range.
        let (lower, upper) = model
            .limits
            .lower
            .iter()
            .zip(model.limits.upper.iter())
            .map(|(l, u)| if l < u { (*l, *u) } else { (f64::NEG_INFINITY, f64::INFINITY) })
            .unzip();
        Self {
            lower,
            upper,
            velocity,
            tick: JointLimitTick::default(),
            stats: JointLimitStats {
                ticks: 0,
                position_limit_steps: vec![0; n],
                worst_position_excess: vec![0.0; n],
                velocity_limit_steps: vec![0; n],
                worst_velocity_excess: vec![0.0; n],
            },
        }
    }

    /// Counts the state (q, q̇). Allocation-free; wrong lengths are refused.
    /// Non-finite values are not counted (the caller refuses them).
    pub fn observe(&mut self, q: &[f64], v: &[f64]) -> Result<JointLimitTick> {
        let n = self.lower.len();
        if q.len() != n || v.len() != n {
            return Err(Error::SizeMismatch { what: "state for the joint-limit monitor", got: q.len().min(v.len()), expected: n });
        }
        let mut tick = JointLimitTick::default();
        let s = &mut self.stats;
        for i in 0..n {
            let excess = if q[i] > self.upper[i] {
                q[i] - self.upper[i]
            } else if q[i] < self.lower[i] {
                self.lower[i] - q[i]
            } else {
                0.0
            };
            if excess > 0.0 && excess.is_finite() {
                s.position_limit_steps[i] += 1;
                tick.position = true;
                if excess > s.worst_position_excess[i] {
                    s.worst_position_excess[i] = excess;
                }
            }
            let over = v[i].abs() - self.velocity[i];
            if over > 0.0 && over.is_finite() {
                s.velocity_limit_steps[i] += 1;
                tick.velocity = true;
                if over > s.worst_velocity_excess[i] {
                    s.worst_velocity_excess[i] = over;
                }
            }
        }
        s.ticks += 1;
        self.tick = tick;
        Ok(tick)
    }

    /// What the last state showed.
    pub fn last_tick(&self) -> JointLimitTick {
        self.tick
    }

    /// The counts since the start (or [`clear_stats`](Self::clear_stats)).
    pub fn stats(&self) -> &JointLimitStats {
        &self.stats
    }

    /// Zeroes the counts.
    pub fn clear_stats(&mut self) {
        let s = &mut self.stats;
        s.ticks = 0;
        s.position_limit_steps.fill(0);
        s.worst_position_excess.fill(0.0);
        s.velocity_limit_steps.fill(0);
        s.worst_velocity_excess.fill(0.0);
    }
}

#[cfg(test)]
mod tests;
