//! `/diagnostics` (diagnostic_msgs/DiagnosticArray) of both nodes: the
//! statuses of [`crate::node::diagnostics`] converted and published every
//! `~diagnostics_period` s, named `<node>: <concern>`, the robot's name as
//! hardware_id; the master's status is the master link's
//! ([`super::master_link::status`]). The thresholds are the nodes' private parameters, read
//! once at the start ([`thresholds`]).

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use crate::experiment::ControlSession;
use crate::node::cycle_stats::CycleStats;
use crate::node::diagnostics::{master_status, Diagnostics, LoopSummary, LoopWindow, RefusalSource, Status, Thresholds, Watch};
use crate::node::input::Refusals;
use crate::node::realtime::Realtime;
use crate::sim::Simulator;
use crate::trajectory::OrientationReferenceConfig;
use rosrust_msg::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};

/// The latencies one window keeps (a 1 kHz loop fills a fifth of it in a
/// 1 s window; more are counted, not kept).
const WINDOW_LATENCIES: usize = 5000;

/// The thresholds from the node's private parameters; a bad value is
/// logged, added to `refused` (for `~status` and the refusals status) and
/// its default kept.
pub fn thresholds(params: &BTreeMap<String, Result<String, String>>, node: &str, refused: &mut Vec<String>) -> Thresholds {
    let (t, bad) = Thresholds::from_params(params);
    for r in bad {
        rosrust::ros_err!("{}: {}", node, r);
        refused.push(r);
    }
    t
}

/// The `/diagnostics` publisher of a node, with its period.
pub struct DiagnosticsOut {
    publisher: rosrust::Publisher<DiagnosticArray>,
    prefix: String,
    hardware_id: String,
    period: Duration,
    last: Instant,
}

impl DiagnosticsOut {
    /// Advertises `/diagnostics`; statuses named after the node, the
    /// robot `hardware_id`, one array every `period` s.
    pub fn new(hardware_id: &str, period: f64) -> Result<Self, String> {
        let publisher = rosrust::publish("/diagnostics", 10).map_err(|e| format!("cannot advertise /diagnostics: {e}"))?;
        let name = rosrust::name();
        Ok(Self {
            publisher,
            prefix: name.trim_start_matches('/').to_string(),
            hardware_id: hardware_id.to_string(),
            period: super::secs(period),
            last: Instant::now(),
        })
    }

    /// The window's length (s) when a report is due (the clock restarts),
    /// else None.
    pub fn due(&mut self) -> Option<f64> {
        let now = Instant::now();
        let elapsed = now.duration_since(self.last);
        if elapsed < self.period {
            return None;
        }
        self.last = now;
        Some(elapsed.as_secs_f64())
    }

    /// Publishes `statuses` as one DiagnosticArray (stamped now).
    pub fn publish(&mut self, statuses: &[Status]) {
        let status = statuses
            .iter()
            .map(|s| DiagnosticStatus {
                level: s.level.as_byte() as _,
                name: format!("{}: {}", self.prefix, s.concern),
                message: s.message.clone(),
                hardware_id: self.hardware_id.clone(),
                values: s.values.iter().map(|(k, v)| KeyValue { key: k.clone(), value: v.clone() }).collect(),
            })
            .collect();
        let msg = DiagnosticArray { header: super::header(rosrust::now(), ""), status };
        if let Err(e) = self.publisher.send(msg) {
            rosrust::ros_warn_throttle!(5.0, "cannot publish /diagnostics: {}", e);
        }
    }
}

/// Whether the session's task has an orientation reference given in
/// Euler angles (the Euler-rate map then matters).
pub fn euler_reference(session: &ControlSession) -> bool {
    session.config.controller.kind.is_6d()
        && matches!(session.config.orientation, OrientationReferenceConfig::EulerSetpoint(_) | OrientationReferenceConfig::RollSine(_))
}

/// `controller_node`'s diagnostics: the loop's window (an answer per
/// state, or the in-process steps), the session's limits and singularity.
pub struct ControllerDiagnostics {
    diag: Diagnostics,
    out: DiagnosticsOut,
    window: LoopWindow,
    in_process: bool,
    origin: Instant,
}

/// What the controller's refusals status reads: its refusal counts, the
/// parameters refused (total and the last).
pub struct ControllerRefusals<'a> {
    /// The refusal sources (states, inputs, steps).
    pub sources: &'a [RefusalSource<'a>],
    /// Parameters refused since the start.
    pub params: u64,
    /// The last one.
    pub last_param: Option<&'a str>,
}

impl ControllerDiagnostics {
    /// For a session on `session.model` with `thresholds`; `in_process`:
    /// the loop is the simulation's (else the answers to joint states).
    pub fn new(session: &ControlSession, thresholds: Thresholds, in_process: bool) -> Result<Self, String> {
        Ok(Self {
            diag: Diagnostics::new(thresholds),
            out: DiagnosticsOut::new(&session.model.name, thresholds.diagnostics_period)?,
            window: LoopWindow::new(WINDOW_LATENCIES),
            in_process,
            origin: Instant::now(),
        })
    }

    /// What `~realtime_priority` gave the loop (in the `loop` status).
    pub fn set_realtime(&mut self, realtime: Realtime) {
        self.diag.set_realtime(realtime);
    }

    /// Whether the loop is the in-process simulation's.
    pub fn in_process(&self) -> bool {
        self.in_process
    }

    /// The state stamped `stamp_nanos` (a new one) read at `read` and
    /// answered at `sent`.
    pub fn answered(&mut self, session: &ControlSession, stamp_nanos: i64, read: Instant, sent: Instant) {
        let dt = session.config.sim.dt;
        let step = (stamp_nanos.max(0) as f64 / (dt * 1e9)).round() as u64;
        let ns = |d: Duration| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX);
        self.window.answered(step, ns(sent.saturating_duration_since(read)), ns(super::secs(dt)));
    }

    /// An in-process step that took `took`, `late` when it started more
    /// than a period after its deadline.
    pub fn stepped(&mut self, took: Duration, late: bool) {
        self.window.cycle(false, late);
        self.window.latency(u64::try_from(took.as_nanos()).unwrap_or(u64::MAX));
    }

    /// After a tick: the singularity measures into the window.
    pub fn ticked(&mut self, session: &ControlSession) {
        self.diag.observe_singularity(session.singularity());
    }

    /// The window's length when a report is due (the clock restarts).
    pub fn due(&mut self) -> Option<f64> {
        self.out.due()
    }

    /// Publishes the statuses of a window of `window` s.
    pub fn publish(&mut self, window: f64, session: &ControlSession, refusals: ControllerRefusals, watch: Watch) {
        let now = self.origin.elapsed().as_secs_f64();
        let joints = session.model.joint_names();
        let limiter = session.torque_limiter();
        let summary = self.window.take();
        let latency = if self.in_process { "control tick and simulation step" } else { "joint state read to command sent" };
        let statuses = [
            self.diag.loop_status(&summary, window, latency),
            self.diag.torque_status(limiter.stats(), limiter.limits(), &limiter.config().torque_limits.to_string(), joints),
            self.diag.refusals_status(now, refusals.sources, refusals.params, refusals.last_param),
            self.diag.watchdog_status(&watch),
            self.diag.joint_limits_status(session.joint_limits().stats(), joints),
            self.diag.singularity_status(euler_reference(session)),
            master_status(super::master_link::status().as_ref()),
        ];
        self.out.publish(&statuses);
    }
}

/// What `sim_node`'s refusals status reads.
pub struct SimRefusals<'a> {
    /// `/command`s refused.
    pub commands: &'a Refusals,
    /// Other inputs refused (`/wrench`, dynamic_reconfigure).
    pub inputs: &'a Refusals,
    /// Steps refused (the state kept) and the last one's message.
    pub steps: (u64, Option<&'a str>),
    /// The parameters refused.
    pub params: &'a [String],
}

/// `sim_node`'s diagnostics: the loop's window from the simulator's cycle
/// statistics (read and cleared at each report), the actuators, refusals,
/// the watchdog.
pub struct SimDiagnostics {
    diag: Diagnostics,
    out: DiagnosticsOut,
    cycles: CycleStats,
    origin: Instant,
}

impl SimDiagnostics {
    /// For the robot `hardware_id` stepping every `dt` s, with
    /// `thresholds`.
    pub fn new(hardware_id: &str, thresholds: Thresholds, dt: f64) -> Result<Self, String> {
        Ok(Self {
            diag: Diagnostics::new(thresholds),
            out: DiagnosticsOut::new(hardware_id, thresholds.diagnostics_period)?,
            cycles: CycleStats::new(dt, WINDOW_LATENCIES),
            origin: Instant::now(),
        })
    }

    fn ns(&self, t: Instant) -> u64 {
        u64::try_from(t.saturating_duration_since(self.origin).as_nanos()).unwrap_or(u64::MAX)
    }

    /// What `~realtime_priority` gave the loop (in the `loop` status).
    pub fn set_realtime(&mut self, realtime: Realtime) {
        self.diag.set_realtime(realtime);
    }

    /// State `k` goes out now.
    pub fn sent(&mut self, k: u64) {
        let at = self.ns(Instant::now());
        self.cycles.sent(k, at);
    }

    /// The command answering state `k` arrived at `at`.
    pub fn answered(&mut self, k: u64, at: Instant) {
        let at = self.ns(at);
        self.cycles.answered(k, at);
    }

    /// Step `k` starts `lateness` after its deadline.
    pub fn step_starts(&mut self, k: u64, lateness: Duration) {
        self.cycles.step_starts(k, u64::try_from(lateness.as_nanos()).unwrap_or(u64::MAX));
    }

    /// Publishes the statuses when due.
    pub fn publish_if_due(&mut self, sim: &Simulator, joints: &[String], refusals: SimRefusals, watch: Watch) {
        let Some(window) = self.out.due() else { return };
        let now = self.origin.elapsed().as_secs_f64();
        let summary = LoopSummary::from_cycles(&self.cycles.summary());
        self.cycles.clear();
        let steps = Refusals { total: refusals.steps.0, by_class: BTreeMap::new(), last: refusals.steps.1.map(str::to_string) };
        let sources = [("commands refused", refusals.commands), ("inputs refused", refusals.inputs), ("steps refused", &steps)];
        let actuators = sim.actuators();
        let statuses = [
            self.diag.loop_status(&summary, window, "state sent to command received"),
            self.diag.torque_status(actuators.stats(), actuators.limits(), &sim.config.torque_limits.to_string(), joints),
            self.diag.refusals_status(now, &sources, refusals.params.len() as u64, refusals.params.last().map(String::as_str)),
            self.diag.watchdog_status(&watch),
            master_status(super::master_link::status().as_ref()),
        ];
        self.out.publish(&statuses);
    }
}
