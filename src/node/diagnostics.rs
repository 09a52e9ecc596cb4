//! The nodes' `/diagnostics` as plain data: one [`Status`] per concern,
//! each with a [`Level`], a message a person reads and key-values, built
//! from what the node counts (the ROS side, `ros::diagnostics`, only
//! converts them to diagnostic_msgs and publishes them).
//!
//! Every `~diagnostics_period` s (1) a node reports on the window since its
//! last report:
//!
//! * [`LOOP`]: cycles missed and late (counts and % of the window's
//!   cycles), latency p50 / p99 / max ([`LoopWindow`], or the simulator's
//!   [`CycleStats`](super::cycle_stats::CycleStats) read per window), and
//!   the loop thread's scheduling (`~realtime_priority`: off, granted, or
//!   refused with the reason, which WARNs; [`Realtime`]);
//! * [`TORQUE_LIMITS`]: the joints whose torque saturated, the rate limit,
//!   τ beyond the URDF efforts while no limit applies;
//! * [`REFUSALS`]: inputs, steps and parameters refused, by class;
//! * [`WATCHDOG`]: the watchdog on the node's input stream ([`Watch`]);
//! * [`JOINT_LIMITS`] (controller): states beyond the URDF position and
//!   velocity limits;
//! * [`SINGULARITY`] (controller): σ_min and the manipulability of the task
//!   Jacobian, and for references in Euler angles the conditioning of the
//!   Euler-rate map ([`crate::control::singularity`]);
//! * [`MASTER`]: the ROS master answering or not, and what the node
//!   registered again after a restart ([`MasterStatus`]).
//!
//! The thresholds are the nodes' private parameters ([`THRESHOLDS`],
//! [`Thresholds::from_params`]): a value that is not a finite number ≥ 0
//! is refused by name and the default kept. A level changes only strictly
//! beyond its threshold: a share equal to `saturation_warn` is OK, one
//! above it WARN; σ_min equal to `singularity_warn` is OK, one below WARN.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::cycle_stats::CycleSummary;
use super::input::Refusals;
use super::master_watch::MasterStatus;
use super::realtime::Realtime;
use super::watchdog::StaleWatch;
use crate::control::singularity::Singularity;
use crate::control::{JointLimitStats, TorqueLimitStats};

/// The loop's timing.
pub const LOOP: &str = "loop";
/// The torque limits (the controller's limiter, the simulator's actuators).
pub const TORQUE_LIMITS: &str = "torque limits";
/// Inputs, steps and parameters refused.
pub const REFUSALS: &str = "refusals";
/// The watchdog on the node's input stream.
pub const WATCHDOG: &str = "watchdog";
/// The URDF position and velocity limits (monitored).
pub const JOINT_LIMITS: &str = "joint limits";
/// How near the task is to a singularity.
pub const SINGULARITY: &str = "singularity";
/// The ROS master, gone and back.
pub const MASTER: &str = "master";

/// The concerns `controller_node` reports, in its order.
pub const CONTROLLER_CONCERNS: &[&str] = &[LOOP, TORQUE_LIMITS, REFUSALS, WATCHDOG, JOINT_LIMITS, SINGULARITY, MASTER];
/// The concerns `sim_node` reports, in its order.
pub const SIM_CONCERNS: &[&str] = &[LOOP, TORQUE_LIMITS, REFUSALS, WATCHDOG, MASTER];

/// A status level, as diagnostic_msgs/DiagnosticStatus numbers them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// 0.
    Ok,
    /// 1.
    Warn,
    /// 2.
    Error,
}

impl Level {
    /// The byte of diagnostic_msgs/DiagnosticStatus (OK 0, WARN 1, ERROR 2).
    pub fn as_byte(self) -> u8 {
        self as u8
    }

    /// `OK`, `WARN` or `ERROR`.
    pub fn as_str(self) -> &'static str {
        match self {
            Level::Ok => "OK",
            Level::Warn => "WARN",
            Level::Error => "ERROR",
        }
    }
}

/// One concern's report.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    /// The concern ([`LOOP`], …).
    pub concern: &'static str,
    /// Its level.
    pub level: Level,
    /// What a person reads first.
    pub message: String,
    /// The figures, by key, in the order shown.
    pub values: Vec<(String, String)>,
}

impl Status {
    fn new(concern: &'static str) -> Self {
        Self { concern, level: Level::Ok, message: String::new(), values: Vec::new() }
    }

    fn kv(&mut self, key: impl Into<String>, value: impl std::fmt::Display) {
        self.values.push((key.into(), value.to_string()));
    }

    /// The value of `key`, if the status has it.
    pub fn value(&self, key: &str) -> Option<&str> {
        self.values.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
}

/// A threshold parameter: its name (the private parameter `~name`), its
/// default, its unit and what it decides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThresholdSpec {
    /// The parameter's name.
    pub name: &'static str,
    /// Its value when not given.
    pub default: f64,
    /// Its unit ("" for a pure number).
    pub unit: &'static str,
    /// The nodes that read it.
    pub nodes: &'static str,
    /// What it decides.
    pub what: &'static str,
}

/// The diagnostics' parameters, in the order of [`Thresholds`]' fields
/// (the docs' table is generated from it). Each takes a finite number ≥ 0
/// (`diagnostics_period` > 0).
pub const THRESHOLDS: &[ThresholdSpec] = &[
    ThresholdSpec {
        name: "diagnostics_period",
        default: 1.0,
        unit: "s",
        nodes: "both",
        what: "/diagnostics is published this often, each status about the period since the last (> 0)",
    },
    ThresholdSpec {
        name: "missed_cycles_warn",
        default: 1.0,
        unit: "%",
        nodes: "both",
        what: "loop: WARN when more than this share of the window's cycles was missed",
    },
    ThresholdSpec { name: "missed_cycles_error", default: 10.0, unit: "%", nodes: "both", what: "loop: ERROR above this share" },
    ThresholdSpec { name: "latency_warn", default: 500.0, unit: "µs", nodes: "both", what: "loop: WARN when the window's p99 latency is above" },
    ThresholdSpec {
        name: "saturation_warn",
        default: 0.0,
        unit: "%",
        nodes: "both",
        what: "torque limits: WARN when a joint saturated (or, with no limit, passed its URDF effort) in more than this share of the window's ticks",
    },
    ThresholdSpec { name: "saturation_error", default: 50.0, unit: "%", nodes: "both", what: "torque limits: ERROR when a joint saturated in more than this share" },
    ThresholdSpec {
        name: "refusal_hold",
        default: 10.0,
        unit: "s",
        nodes: "both",
        what: "refusals: WARN in the window of a refused input, step or parameter and for this long after it",
    },
    ThresholdSpec {
        name: "joint_limits_warn",
        default: 0.0,
        unit: "%",
        nodes: "controller",
        what: "joint limits: WARN when a joint was beyond its URDF position or velocity limit in more than this share of the window's states",
    },
    ThresholdSpec {
        name: "singularity_warn",
        default: 0.02,
        unit: "",
        nodes: "controller",
        what: "singularity: WARN when σ_min of the task Jacobian went below this in the window",
    },
    ThresholdSpec {
        name: "euler_singularity_warn",
        default: 0.05,
        unit: "",
        nodes: "controller",
        what: "singularity: WARN when the conditioning of the Euler-rate map went below this in the window (references in Euler angles)",
    },
];

/// The names of [`THRESHOLDS`]: private parameters of the nodes, not
/// settings of the configuration.
pub fn is_threshold(name: &str) -> bool {
    THRESHOLDS.iter().any(|s| s.name == name)
}

/// The thresholds in force (see [`THRESHOLDS`] for each).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// s, > 0.
    pub diagnostics_period: f64,
    /// %.
    pub missed_cycles_warn: f64,
    /// %.
    pub missed_cycles_error: f64,
    /// µs.
    pub latency_warn: f64,
    /// %.
    pub saturation_warn: f64,
    /// %.
    pub saturation_error: f64,
    /// s.
    pub refusal_hold: f64,
    /// %.
    pub joint_limits_warn: f64,
    /// σ_min of the task Jacobian.
    pub singularity_warn: f64,
    /// σ_min/σ_max of the Euler-rate map.
    pub euler_singularity_warn: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        let d = |name: &str| THRESHOLDS.iter().find(|s| s.name == name).map_or(0.0, |s| s.default);
        Self {
            diagnostics_period: d("diagnostics_period"),
            missed_cycles_warn: d("missed_cycles_warn"),
            missed_cycles_error: d("missed_cycles_error"),
            latency_warn: d("latency_warn"),
            saturation_warn: d("saturation_warn"),
            saturation_error: d("saturation_error"),
            refusal_hold: d("refusal_hold"),
            joint_limits_warn: d("joint_limits_warn"),
            singularity_warn: d("singularity_warn"),
            euler_singularity_warn: d("euler_singularity_warn"),
        }
    }
}

impl Thresholds {
    fn field(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "diagnostics_period" => &mut self.diagnostics_period,
            "missed_cycles_warn" => &mut self.missed_cycles_warn,
            "missed_cycles_error" => &mut self.missed_cycles_error,
            "latency_warn" => &mut self.latency_warn,
            "saturation_warn" => &mut self.saturation_warn,
            "saturation_error" => &mut self.saturation_error,
            "refusal_hold" => &mut self.refusal_hold,
            "joint_limits_warn" => &mut self.joint_limits_warn,
            "singularity_warn" => &mut self.singularity_warn,
            "euler_singularity_warn" => &mut self.euler_singularity_warn,
            _ => return None,
        })
    }

    /// The thresholds from a node's private parameters as text (each name
    /// of [`THRESHOLDS`] that is there; an empty text is the default). A
    /// value that is not a finite number ≥ 0 (> 0 for
    /// `diagnostics_period`), or a parameter that is not text or a number,
    /// is refused: the default kept and a message naming it returned.
    pub fn from_params(params: &BTreeMap<String, Result<String, String>>) -> (Self, Vec<String>) {
        let mut out = Self::default();
        let mut refused = Vec::new();
        for spec in THRESHOLDS {
            let text = match params.get(spec.name) {
                None => continue,
                Some(Ok(s)) if s.trim().is_empty() => continue,
                Some(Ok(s)) => s.trim().to_string(),
                Some(Err(e)) => e.clone(),
            };
            let positive = spec.name == "diagnostics_period";
            match text.parse::<f64>() {
                Ok(x) if x.is_finite() && (x > 0.0 || (!positive && x == 0.0)) => {
                    if let Some(f) = out.field(spec.name) {
                        *f = x;
                    }
                }
                _ => refused.push(format!(
                    "`{}` = `{text}` refused: must be a finite number {}; using {}",
                    spec.name,
                    if positive { "> 0" } else { ">= 0" },
                    spec.default
                )),
            }
        }
        (out, refused)
    }
}

/// `x` of `n` as a percentage (0 when n is 0).
fn share(x: u64, n: u64) -> f64 {
    if n == 0 {
        0.0
    } else {
        100.0 * x as f64 / n as f64
    }
}

/// A number for a person: 4 significant digits, plain or with an exponent.
fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        format!("{x}")
    } else if (1e-3..1e5).contains(&x.abs()) {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

fn list<T: std::fmt::Display>(xs: impl IntoIterator<Item = T>) -> String {
    let mut s = String::new();
    for (i, x) in xs.into_iter().enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        let _ = write!(s, "{x}");
    }
    s
}

fn delta(now: &[u64], before: &[u64]) -> Vec<u64> {
    now.iter().enumerate().map(|(i, x)| x.saturating_sub(before.get(i).copied().unwrap_or(0))).collect()
}

/// A window of a loop's timing: cycles, missed and late ones, latencies
/// (kept up to a capacity allocated once; recording never allocates).
#[derive(Debug, Clone)]
pub struct LoopWindow {
    latencies_ns: Vec<u32>,
    not_kept: u64,
    cycles: u64,
    missed: u64,
    late: u64,
    last_step: Option<u64>,
}

/// A window of a loop, summed up; latencies in µs (None when none was
/// timed).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopSummary {
    /// Cycles in the window.
    pub cycles: u64,
    /// Cycles missed (without their command, late, or skipped).
    pub missed: u64,
    /// Cycles that started (or were answered) more than a period late.
    pub late: u64,
    /// Latencies timed.
    pub timed: u64,
    /// Median latency (nearest rank).
    pub p50_us: Option<f64>,
    /// 99th percentile latency (nearest rank).
    pub p99_us: Option<f64>,
    /// Largest latency.
    pub max_us: Option<f64>,
}

impl LoopSummary {
    /// The window of the simulator's [`CycleSummary`]: its steps, missed
    /// cycles (a missed command or a late start), late cycles, latencies.
    pub fn from_cycles(c: &CycleSummary) -> Self {
        Self {
            cycles: c.steps,
            missed: c.missed_cycles,
            late: c.late_cycles,
            timed: c.answered,
            p50_us: c.latency_p50_us,
            p99_us: c.latency_p99_us,
            max_us: c.latency_max_us,
        }
    }
}

impl LoopWindow {
    /// A window keeping up to `capacity` latencies (more are counted, not
    /// kept).
    pub fn new(capacity: usize) -> Self {
        Self { latencies_ns: Vec::with_capacity(capacity), not_kept: 0, cycles: 0, missed: 0, late: 0, last_step: None }
    }

    /// The controller answered the state of simulation step `step`
    /// `latency_ns` after it arrived: one cycle, late when the answer took
    /// more than `period_ns`, and the steps skipped since the last state
    /// answered (never sent, or lost) each a missed cycle. A step at or
    /// before the last one (a simulator started again) skips nothing.
    pub fn answered(&mut self, step: u64, latency_ns: u64, period_ns: u64) {
        if let Some(last) = self.last_step {
            if step > last + 1 {
                self.skipped(step - last - 1);
            }
        }
        self.last_step = Some(step);
        self.cycle(false, latency_ns > period_ns);
        self.latency(latency_ns);
    }

    /// One cycle: missed, late (a late one counts as missed too).
    pub fn cycle(&mut self, missed: bool, late: bool) {
        self.cycles += 1;
        self.missed += (missed || late) as u64;
        self.late += late as u64;
    }

    /// `n` cycles that never came (states skipped): each missed.
    pub fn skipped(&mut self, n: u64) {
        self.cycles += n;
        self.missed += n;
    }

    /// One latency (ns).
    pub fn latency(&mut self, ns: u64) {
        if self.latencies_ns.len() < self.latencies_ns.capacity() {
            self.latencies_ns.push(ns.min(u32::MAX as u64) as u32);
        } else {
            self.not_kept += 1;
        }
    }

    /// The window so far, summed up; then a new window starts.
    pub fn take(&mut self) -> LoopSummary {
        let lat = &mut self.latencies_ns;
        lat.sort_unstable();
        let n = lat.len();
        let rank = |p: f64| (n > 0).then(|| lat[((p * n as f64).ceil() as usize).clamp(1, n) - 1] as f64 / 1e3);
        let out = LoopSummary {
            cycles: self.cycles,
            missed: self.missed,
            late: self.late,
            timed: n as u64 + self.not_kept,
            p50_us: rank(0.5),
            p99_us: rank(0.99),
            max_us: lat.last().map(|&x| x as f64 / 1e3),
        };
        lat.clear();
        self.not_kept = 0;
        self.cycles = 0;
        self.missed = 0;
        self.late = 0;
        out
    }
}

/// The state of a node's watchdog on its input stream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Watch {
    /// The node has no input stream to watch (the in-process simulation).
    NotUsed,
    /// The controller: no joint state accepted yet.
    NoStateYet {
        /// `~state_timeout` (s).
        timeout: f64,
    },
    /// The controller: the last state is `age` s old.
    States {
        /// Seconds since the last accepted state.
        age: f64,
        /// `~state_timeout` (s).
        timeout: f64,
        /// Stale (no state for more than the timeout): no command goes out.
        stale: bool,
        /// Stale periods so far.
        stale_periods: u64,
    },
    /// The simulator in realtime: the watchdog on `/command`.
    Commands {
        /// Seconds since the last command taken (None: none yet).
        age: Option<f64>,
        /// `~watchdog_timeout` (s).
        timeout: f64,
        /// The arm held (gravity compensation and damping).
        holding: bool,
    },
    /// The simulator in lockstep: how long it has waited for the command
    /// answering its state.
    Lockstep {
        /// Seconds waited for the current step's command (0: answered).
        waiting: f64,
        /// `~resend_timeout` (s): past it, the state is sent again.
        resend_timeout: f64,
        /// Waiting for its subscribers and a `/command` publisher to start.
        starting: bool,
    },
}

impl Watch {
    /// The controller's watch on its joint states at `now` (its clock).
    pub fn of_states(w: &StaleWatch, now: f64) -> Self {
        match w.age(now) {
            None => Watch::NoStateYet { timeout: w.timeout() },
            Some(age) => Watch::States { age, timeout: w.timeout(), stale: w.is_stale(), stale_periods: w.stale_periods },
        }
    }
}

/// A refusal source for [`Diagnostics::refusals_status`]: its label and counts.
pub type RefusalSource<'a> = (&'static str, &'a Refusals);

/// What a node's diagnostics remember between two reports: the
/// cumulative counts at the last one (the window is the difference), the
/// time of the last refusal, the singularity window's minima.
#[derive(Debug, Clone)]
pub struct Diagnostics {
    /// The thresholds in force.
    pub thresholds: Thresholds,
    torque: Option<TorqueLimitStats>,
    joints: Option<JointLimitStats>,
    refusals_total: u64,
    /// Each source's total at the last report, the parameters' last.
    refusal_totals: Vec<u64>,
    last_refusal: Option<f64>,
    singularity: SingularityWindow,
    /// What `~realtime_priority` gave the loop (the `loop` status says it).
    realtime: Realtime,
}

/// The minima of the singularity measures since the last report, and the
/// last measure.
#[derive(Debug, Clone, Copy, Default)]
struct SingularityWindow {
    last: Option<Singularity>,
    min_sigma: f64,
    min_manipulability: f64,
    min_euler: f64,
    ticks: u64,
}

impl Diagnostics {
    /// Diagnostics with `thresholds`, nothing counted yet.
    pub fn new(thresholds: Thresholds) -> Self {
        Self {
            thresholds,
            torque: None,
            joints: None,
            refusals_total: 0,
            refusal_totals: Vec::new(),
            last_refusal: None,
            singularity: SingularityWindow::default(),
            realtime: Realtime::Off,
        }
    }

    /// What `~realtime_priority` gave the loop, reported in every `loop`
    /// status from now on (a refusal WARNs).
    pub fn set_realtime(&mut self, realtime: Realtime) {
        self.realtime = realtime;
    }

    /// The loop's window (`latency` says what the latency measures).
    pub fn loop_status(&self, s: &LoopSummary, window: f64, latency: &str) -> Status {
        let th = &self.thresholds;
        let mut st = Status::new(LOOP);
        let missed = share(s.missed, s.cycles);
        let late = share(s.late, s.cycles);
        let p99 = s.p99_us.unwrap_or(0.0);
        st.level = if missed > th.missed_cycles_error {
            Level::Error
        } else if missed > th.missed_cycles_warn || p99 > th.latency_warn || self.realtime.refused() {
            Level::Warn
        } else {
            Level::Ok
        };
        st.message = if s.cycles == 0 {
            format!("no cycle in the last {} s", num(window))
        } else {
            let mut m = format!("{} of {} cycles missed ({} %), {} late", s.missed, s.cycles, num(missed), s.late);
            if let Some(p) = s.p99_us {
                let _ = write!(m, "; latency p99 {} µs", num(p));
            }
            if missed > th.missed_cycles_error {
                let _ = write!(m, " (above missed_cycles_error {} %)", num(th.missed_cycles_error));
            } else if missed > th.missed_cycles_warn {
                let _ = write!(m, " (above missed_cycles_warn {} %)", num(th.missed_cycles_warn));
            } else if p99 > th.latency_warn {
                let _ = write!(m, " (above latency_warn {} µs)", num(th.latency_warn));
            }
            m
        };
        if let Some(r) = self.realtime.refusal() {
            let _ = write!(st.message, "; {r}");
        }
        let opt = |x: Option<f64>| x.map_or_else(|| "n/a".to_string(), num);
        st.kv("window [s]", num(window));
        st.kv("cycles", s.cycles);
        st.kv("missed cycles", s.missed);
        st.kv("missed cycles [%]", num(missed));
        st.kv("late cycles", s.late);
        st.kv("late cycles [%]", num(late));
        st.kv("latency", latency);
        st.kv("latencies timed", s.timed);
        st.kv("latency p50 [us]", opt(s.p50_us));
        st.kv("latency p99 [us]", opt(s.p99_us));
        st.kv("latency max [us]", opt(s.max_us));
        st.kv(super::realtime::PARAM, self.realtime.scheduling_text());
        st.kv("memory_locked", self.realtime.memory_text());
        st
    }

    /// The torque limits over the window: the statistics now
    /// (`stats`, cumulative), the saturation in force per joint (`limits`,
    /// +∞: none) and its setting's text, the joints' names.
    pub fn torque_status(&mut self, stats: &TorqueLimitStats, limits: &[f64], setting: &str, joints: &[String]) -> Status {
        let th = self.thresholds;
        let before = self.torque.take();
        let (sat, over, ticks, rate) = match &before {
            Some(b) if b.ticks <= stats.ticks => (
                delta(&stats.saturated_steps, &b.saturated_steps),
                delta(&stats.steps_over_effort, &b.steps_over_effort),
                stats.ticks - b.ticks,
                stats.rate_limited_steps.saturating_sub(b.rate_limited_steps),
            ),
            _ => (stats.saturated_steps.clone(), stats.steps_over_effort.clone(), stats.ticks, stats.rate_limited_steps),
        };
        self.torque = Some(stats.clone());
        let on = limits.iter().any(|l| l.is_finite());
        let name = |i: usize| joints.get(i).map_or_else(|| format!("joint {}", i + 1), |n| n.clone());
        let worst = |xs: &[u64]| xs.iter().copied().max().unwrap_or(0);
        let saturating: Vec<String> =
            sat.iter().enumerate().filter(|(_, &n)| n > 0).map(|(i, &n)| format!("{} ({} %)", name(i), num(share(n, ticks)))).collect();
        // With a limit on a joint, its over-effort ticks are saturated ones;
        // without, τ goes out as computed, beyond what the arm gives.
        let unlimited_over: Vec<u64> =
            over.iter().enumerate().map(|(i, &n)| if limits.get(i).is_some_and(|l| l.is_finite()) { 0 } else { n }).collect();
        let beyond: Vec<String> = unlimited_over
            .iter()
            .enumerate()
            .filter(|(_, &n)| n > 0)
            .map(|(i, &n)| format!("{} ({} %)", name(i), num(share(n, ticks))))
            .collect();
        let sat_share = share(worst(&sat), ticks);
        let over_share = share(worst(&unlimited_over), ticks);
        let rate_share = share(rate, ticks);
        let mut st = Status::new(TORQUE_LIMITS);
        st.level = if sat_share > th.saturation_error {
            Level::Error
        } else if sat_share > th.saturation_warn || over_share > th.saturation_warn || rate_share > th.saturation_warn {
            Level::Warn
        } else {
            Level::Ok
        };
        let mut m = String::new();
        if !saturating.is_empty() {
            let _ = write!(m, "saturating: {}", saturating.join(", "));
        }
        if rate > 0 {
            let _ = write!(m, "{}rate limited in {} % of the ticks", if m.is_empty() { "" } else { "; " }, num(rate_share));
        }
        if !beyond.is_empty() {
            let _ = write!(m, "{}beyond the URDF effort, not limited: {}", if m.is_empty() { "" } else { "; " }, beyond.join(", "));
        }
        if m.is_empty() {
            m = if ticks == 0 {
                "no tick in the window".into()
            } else if on {
                format!("within the limits ({setting})")
            } else {
                "within the URDF efforts (no limit applied)".into()
            };
        }
        st.message = m;
        let limit_text = list(limits.iter().map(|l| if l.is_finite() { num(*l) } else { "none".into() }));
        st.kv("torque_limits", setting);
        st.kv("limits [N·m]", limit_text);
        st.kv("ticks", ticks);
        st.kv("saturated ticks per joint", list(&sat));
        st.kv("rate limited ticks", rate);
        st.kv("beyond URDF effort ticks per joint", list(&over));
        st.kv("saturated ticks since start", list(&stats.saturated_steps));
        st.kv("worst |tau_raw| / effort", list(stats.worst_effort_ratio.iter().map(|x| num(*x))));
        st
    }

    /// The refusals: each source's counts (cumulative), parameters refused
    /// (total and the last), at wall-clock time `now` (s, any monotonic
    /// origin).
    pub fn refusals_status(&mut self, now: f64, sources: &[RefusalSource], params: u64, last_param: Option<&str>) -> Status {
        let th = self.thresholds;
        let total = sources.iter().map(|(_, r)| r.total).sum::<u64>() + params;
        let in_window = total.saturating_sub(self.refusals_total);
        self.refusals_total = total;
        // What the window refused, by source, and a message of one of them.
        let totals: Vec<u64> = sources.iter().map(|(_, r)| r.total).chain([params]).collect();
        let mut what = Vec::new();
        let mut last = None;
        for (i, now_total) in totals.iter().enumerate() {
            let n = now_total.saturating_sub(self.refusal_totals.get(i).copied().unwrap_or(0));
            if n > 0 {
                let (label, message) = match sources.get(i) {
                    Some((label, r)) => (*label, r.last.as_deref()),
                    None => ("params refused", last_param),
                };
                what.push(format!("{label} {n}"));
                last = message.or(last);
            }
        }
        self.refusal_totals = totals;
        if in_window > 0 {
            self.last_refusal = Some(now);
        }
        let held = self.last_refusal.is_some_and(|t| now - t < th.refusal_hold);
        let mut st = Status::new(REFUSALS);
        st.level = if in_window > 0 || held { Level::Warn } else { Level::Ok };
        st.message = if in_window > 0 {
            format!("{in_window} refused in the window ({}); last: {}", what.join(", "), last.unwrap_or("?"))
        } else if held {
            format!("{total} refused, the last {} s ago", num(now - self.last_refusal.unwrap_or(now)))
        } else if total > 0 {
            format!("none in the last {} s ({total} since the start)", num(th.refusal_hold))
        } else {
            "nothing refused".into()
        };
        st.kv("in the window", in_window);
        for (label, r) in sources {
            st.kv(*label, r.total);
            for (class, n) in &r.by_class {
                st.kv(format!("{label}: {class}"), n);
            }
        }
        st.kv("params refused", params);
        if let Some(p) = last_param {
            st.kv("last param refused", p);
        }
        for (label, r) in sources {
            if let Some(l) = &r.last {
                st.kv(format!("last of {label}"), l);
            }
        }
        st
    }

    /// The watchdog on the node's input stream.
    pub fn watchdog_status(&self, w: &Watch) -> Status {
        let mut st = Status::new(WATCHDOG);
        let ms = |s: f64| num(s * 1e3);
        match *w {
            Watch::NotUsed => {
                st.message = "no input stream: the simulation runs in-process".into();
            }
            Watch::NoStateYet { timeout } => {
                st.level = Level::Warn;
                st.message = "no joint state yet: no command goes out".into();
                st.kv("state_timeout [s]", num(timeout));
            }
            Watch::States { age, timeout, stale, stale_periods } => {
                st.level = if stale { Level::Error } else { Level::Ok };
                st.message = if stale {
                    format!("stale: no joint state for {} ms (state_timeout {} ms), no command goes out", ms(age), ms(timeout))
                } else {
                    format!("joint states coming in, the last {} ms ago", ms(age))
                };
                st.kv("state_timeout [s]", num(timeout));
                st.kv("last state age [ms]", ms(age));
                st.kv("stale", stale);
                st.kv("stale periods", stale_periods);
            }
            Watch::Commands { age, timeout, holding } => {
                st.level = if holding { Level::Warn } else { Level::Ok };
                st.message = match (holding, age) {
                    (true, None) => "holding the arm (gravity compensation and damping): no /command yet".into(),
                    (true, Some(a)) => format!("holding the arm (gravity compensation and damping): no /command for {} ms", ms(a)),
                    (false, a) => format!("commands coming in, the last {} ms ago", a.map_or_else(|| "?".into(), ms)),
                };
                st.kv("watchdog_timeout [s]", num(timeout));
                st.kv("last command age [ms]", age.map_or_else(|| "n/a".into(), ms));
                st.kv("holding", holding);
            }
            Watch::Lockstep { waiting, resend_timeout, starting } => {
                st.level = if starting || waiting > resend_timeout { Level::Warn } else { Level::Ok };
                st.message = if starting {
                    "lockstep: waiting for a /joint_states subscriber and a /command publisher".into()
                } else if waiting > resend_timeout {
                    format!(
                        "lockstep: waiting {} ms for the /command answering the state (sent again every {} ms)",
                        ms(waiting),
                        ms(resend_timeout)
                    )
                } else {
                    "lockstep: each state answered".into()
                };
                st.kv("waiting [ms]", ms(waiting));
                st.kv("resend_timeout [s]", num(resend_timeout));
            }
        }
        st
    }

    /// The URDF position and velocity limits over the window (`stats`
    /// cumulative).
    pub fn joint_limits_status(&mut self, stats: &JointLimitStats, joints: &[String]) -> Status {
        let th = self.thresholds;
        let before = self.joints.take();
        let (pos, vel, ticks) = match &before {
            Some(b) if b.ticks <= stats.ticks => (
                delta(&stats.position_limit_steps, &b.position_limit_steps),
                delta(&stats.velocity_limit_steps, &b.velocity_limit_steps),
                stats.ticks - b.ticks,
            ),
            _ => (stats.position_limit_steps.clone(), stats.velocity_limit_steps.clone(), stats.ticks),
        };
        self.joints = Some(stats.clone());
        let name = |i: usize| joints.get(i).map_or_else(|| format!("joint {}", i + 1), |n| n.clone());
        let beyond = |xs: &[u64]| -> Vec<String> {
            xs.iter().enumerate().filter(|(_, &n)| n > 0).map(|(i, &n)| format!("{} ({} %)", name(i), num(share(n, ticks)))).collect()
        };
        let worst = share(pos.iter().chain(&vel).copied().max().unwrap_or(0), ticks);
        let mut st = Status::new(JOINT_LIMITS);
        st.level = if worst > th.joint_limits_warn { Level::Warn } else { Level::Ok };
        let (p, v) = (beyond(&pos), beyond(&vel));
        let mut m = String::new();
        if !p.is_empty() {
            let _ = write!(m, "beyond the URDF position limit: {}", p.join(", "));
        }
        if !v.is_empty() {
            let _ = write!(m, "{}beyond the URDF velocity limit: {}", if m.is_empty() { "" } else { "; " }, v.join(", "));
        }
        if m.is_empty() {
            m = if ticks == 0 { "no state in the window".into() } else { "within the URDF position and velocity limits".into() };
        } else {
            m.push_str(" (monitored, not enforced)");
        }
        st.message = m;
        st.kv("states", ticks);
        st.kv("beyond position limit per joint", list(&pos));
        st.kv("beyond velocity limit per joint", list(&vel));
        st.kv("beyond position limit since start", list(&stats.position_limit_steps));
        st.kv("beyond velocity limit since start", list(&stats.velocity_limit_steps));
        st.kv("worst position excess [rad]", list(stats.worst_position_excess.iter().map(|x| num(*x))));
        st.kv("worst velocity excess [rad/s]", list(stats.worst_velocity_excess.iter().map(|x| num(*x))));
        st
    }

    /// Takes the measures of one tick into the window (allocation-free).
    pub fn observe_singularity(&mut self, m: &Singularity) {
        let w = &mut self.singularity;
        if w.ticks == 0 {
            w.min_sigma = m.sigma_min;
            w.min_manipulability = m.manipulability;
            w.min_euler = m.euler_rcond;
        } else {
            w.min_sigma = w.min_sigma.min(m.sigma_min);
            w.min_manipulability = w.min_manipulability.min(m.manipulability);
            w.min_euler = w.min_euler.min(m.euler_rcond);
        }
        w.ticks += 1;
        w.last = Some(*m);
    }

    /// The singularity over the window (the minima of the ticks observed
    /// since the last report; the last measure when none was); `euler`:
    /// whether the orientation reference is given in Euler angles (then
    /// the Euler-rate map is judged too).
    pub fn singularity_status(&mut self, euler: bool) -> Status {
        let th = self.thresholds;
        let w = std::mem::take(&mut self.singularity);
        self.singularity.last = w.last;
        let mut st = Status::new(SINGULARITY);
        let Some(last) = w.last else {
            st.message = "no state yet".into();
            return st;
        };
        let (min_sigma, min_manip, min_euler) = if w.ticks > 0 {
            (w.min_sigma, w.min_manipulability, w.min_euler)
        } else {
            (last.sigma_min, last.manipulability, last.euler_rcond)
        };
        let near_arm = min_sigma < th.singularity_warn;
        let near_euler = euler && min_euler < th.euler_singularity_warn;
        st.level = if near_arm || near_euler { Level::Warn } else { Level::Ok };
        let mut m = String::new();
        if near_arm {
            let _ = write!(m, "near a singularity of the arm: σ_min {} < singularity_warn {}", num(min_sigma), num(th.singularity_warn));
        }
        if near_euler {
            let _ = write!(
                m,
                "{}near the Euler-angle singularity (pitch ±π/2): T_ω conditioning {} < euler_singularity_warn {}",
                if m.is_empty() { "" } else { "; " },
                num(min_euler),
                num(th.euler_singularity_warn)
            );
        }
        if m.is_empty() {
            m = format!("regular: σ_min {} (lowest in the window), manipulability {}", num(min_sigma), num(min_manip));
        }
        st.message = m;
        st.kv("task rows", last.task_rows);
        st.kv("sigma_min", num(last.sigma_min));
        st.kv("sigma_min lowest in window", num(min_sigma));
        st.kv("sigma_max", num(last.sigma_max));
        st.kv("manipulability", num(last.manipulability));
        st.kv("manipulability lowest in window", num(min_manip));
        st.kv("euler reference", euler);
        st.kv("euler rate conditioning", num(last.euler_rcond));
        st.kv("euler rate conditioning lowest in window", num(min_euler));
        st.kv("singularity_warn", num(th.singularity_warn));
        st.kv("euler_singularity_warn", num(th.euler_singularity_warn));
        st
    }
}

/// The node and its ROS master (`m`: the master link's last poll, None
/// before its first): OK while the master answers and every registration
/// made again went through; WARN while it does not answer (the node runs
/// on the connections in place) or a registration failed (tried again).
pub fn master_status(m: Option<&MasterStatus>) -> Status {
    let mut st = Status::new(MASTER);
    let Some(m) = m else {
        st.message = "the master link has not polled the master yet".into();
        return st;
    };
    st.level = if m.healthy() { Level::Ok } else { Level::Warn };
    st.message = m.message();
    st.values = m.key_values();
    st
}

#[cfg(test)]
mod tests;
