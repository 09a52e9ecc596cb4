//! What the controller node shows: its publishers (`/command`, the error
//! topics, `/ee_ref`, `~status`) and the health it reports in `~status`.

use super::*;
use crate::node::realtime::Realtime;
use crate::ros::diagnostics::ControllerRefusals;
use crate::ros::tcpros::{Publisher, Transport};

/// What `~status` reports besides the event: refused inputs and params,
/// the watchdog, the limits.
#[derive(Default)]
pub(super) struct Health {
    pub(super) states: Refusals,
    pub(super) inputs: Refusals,
    pub(super) params_refused: Vec<String>,
    /// Parameters refused since the start (`params_refused` keeps 20).
    pub(super) params_refused_total: u64,
    pub(super) stale: bool,
    pub(super) stale_periods: u64,
    pub(super) resumed: u64,
    /// In-process simulation: steps refused (the state kept).
    pub(super) refused_steps: u64,
    pub(super) last_refused_step: Option<String>,
    /// What `~realtime_priority` gave the loop.
    pub(super) realtime: Realtime,
}

impl Health {
    /// Keeps the last 20 refused parameters.
    pub(super) fn param_refused(&mut self, msg: &str) {
        if self.params_refused.len() >= 20 {
            self.params_refused.remove(0);
        }
        self.params_refused.push(msg.to_string());
        self.params_refused_total += 1;
    }

    /// `/diagnostics` when due: the session's and these counts.
    pub(super) fn diagnostics(&self, diag: &mut ControllerDiagnostics, session: &ControlSession, watch: Watch) {
        let Some(window) = diag.due() else { return };
        let steps = Refusals { total: self.refused_steps, last: self.last_refused_step.clone(), ..Default::default() };
        let mut sources = vec![("states refused", &self.states), ("inputs refused", &self.inputs)];
        if diag.in_process() {
            sources.push(("steps refused", &steps));
        }
        let refusals = ControllerRefusals {
            sources: &sources,
            params: self.params_refused_total,
            last_param: self.params_refused.last().map(String::as_str),
        };
        diag.publish(window, session, refusals, watch);
    }

    pub(super) fn json(&self, session: &ControlSession) -> serde_json::Value {
        serde_json::json!({
            "torque_limits": session.config.limits.torque_limits.to_string(),
            "torque_limit_stats": session.torque_limiter().stats(),
            "joint_limits": session.joint_limits().stats(),
            "stale": self.stale,
            "stale_periods": self.stale_periods,
            "resumed": self.resumed,
            "states_refused": self.states,
            "inputs_refused": self.inputs,
            "params_refused": self.params_refused,
            "refused_steps": self.refused_steps,
            "last_refused_step": self.last_refused_step,
            "realtime_priority": self.realtime.scheduling_text(),
            "memory_locked": self.realtime.memory_text(),
        })
    }

    /// Counts whose change is worth a periodic status.
    pub(super) fn counts(&self, session: &ControlSession) -> Counts {
        let t = session.torque_limiter().stats();
        let j = session.joint_limits().stats();
        let sum = |v: &[u64]| v.iter().sum::<u64>();
        let limits = sum(&t.saturated_steps) + t.rate_limited_steps + sum(&j.position_limit_steps) + sum(&j.velocity_limit_steps);
        (self.states.total + self.refused_steps, self.inputs.total, self.params_refused.len(), self.stale, limits)
    }
}

/// Publishers of what the controller shows.
pub(super) struct Outputs {
    pub(super) command: Publisher<Exact<JointState>>,
    /// `~lanes`: how the node's hot topics travel.
    pub(super) transport: Transport,
    pub(super) tracking: rosrust::Publisher<Exact<Vector3Stamped>>,
    pub(super) orientation: rosrust::Publisher<Exact<Vector3Stamped>>,
    pub(super) ee_ref: rosrust::Publisher<MarkerArray>,
    pub(super) status: rosrust::Publisher<StringMsg>,
    pub(super) markers: Every,
    pub(super) error_every: u64,
    pub(super) ticks: u64,
    pub(super) health: Health,
    pub(super) periodic: Every,
    pub(super) reported: Counts,
}

pub(super) type Counts = (u64, u64, usize, bool, u64);

impl Outputs {
    pub(super) fn new(params: &Params) -> Result<Self, String> {
        let adv = |e: rosrust::error::Error, t: &str| format!("cannot advertise {t}: {e}");
        let mut status = rosrust::publish::<StringMsg>("~status", 10).map_err(|e| adv(e, "~status"))?;
        status.set_latching(true);
        let every = option_f64(params, "error_every", options::ERROR_EVERY, NODE);
        let transport = option_transport(params, NODE);
        Ok(Self {
            command: Publisher::new("/command", 100, transport)?,
            transport,
            tracking: rosrust::publish("/tracking_error", 1000).map_err(|e| adv(e, "/tracking_error"))?,
            orientation: rosrust::publish("/orientation_error", 1000).map_err(|e| adv(e, "/orientation_error"))?,
            ee_ref: rosrust::publish("/ee_ref", 10).map_err(|e| adv(e, "/ee_ref"))?,
            status,
            markers: Every::hz(option_f64(params, "display_rate", options::DISPLAY_RATE, NODE)),
            error_every: if every >= 1.0 { every as u64 } else { 1 },
            ticks: 0,
            health: Health::default(),
            periodic: Every::hz(1.0 / option_f64(params, "status_period", options::STATUS_PERIOD, NODE).max(1e-3)),
            reported: (0, 0, 0, false, 0),
        })
    }

    /// After a tick of `session` on the state stamped `stamp`: the error
    /// topics every `error_every` ticks, the markers at the display rate.
    pub(super) fn after_tick(&mut self, session: &ControlSession, stamp: rosrust::Time) {
        let limited = session.torque_limiter().last_tick();
        if limited.saturated || limited.rate_limited {
            let lim = session.torque_limiter();
            rosrust::ros_warn_throttle!(
                5.0,
                "{}: t = {:.3} s: torque {} ({}; limits {:?} N·m); counted in ~status",
                NODE,
                stamp.seconds(),
                if limited.saturated { "saturated" } else { "rate limited" },
                session.config.limits.torque_limits,
                lim.limits()
            );
        }
        let Some(r) = session.last_reference() else { return };
        let task = &session.task;
        let six_d = session.config.controller.kind.is_6d();
        // (A send with nobody listening still wakes the publisher's thread.)
        if self.ticks.is_multiple_of(self.error_every) && self.tracking.subscriber_count() + self.orientation.subscriber_count() > 0 {
            let e = r.position.p - task.p;
            if let Err(err) = self.tracking.send(Exact(vector3_stamped(stamp, &e))) {
                rosrust::ros_warn_throttle!(5.0, "{}: cannot publish /tracking_error: {}", NODE, err);
            }
            if six_d {
                let eo = orientation_error(&task.R, &r.orientation.R);
                let _ = self.orientation.send(Exact(vector3_stamped(stamp, &eo)));
            }
        }
        self.ticks += 1;
        if self.markers.due() {
            let specs = ee_markers(&task.p, &r.position.p, six_d.then_some(&r.orientation.R));
            if let Err(err) = self.ee_ref.send(marker_array(&specs, stamp)) {
                rosrust::ros_warn_throttle!(5.0, "{}: cannot publish /ee_ref: {}", NODE, err);
            }
        }
    }

    pub(super) fn status(&mut self, event: &str, t: f64, session: &ControlSession, message: &str) {
        self.reported = self.health.counts(session);
        let json = serde_json::json!({
            "event": event,
            "t": t,
            "controller": session.controller_name(),
            "exercise": session.config.exercise,
            "message": message,
            "config": session.config,
            "health": self.health.json(session),
        });
        if let Err(e) = self.status.send(StringMsg { data: json.to_string() }) {
            rosrust::ros_warn!("{}: cannot publish ~status: {}", NODE, e);
        }
    }

    /// Event `health`, at most every `~status_period` s (1) and only when
    /// a count changed since the last status.
    pub(super) fn health_if_changed(&mut self, t: f64, session: &ControlSession) {
        if self.health.counts(session) != self.reported && self.periodic.due() {
            self.status("health", t, session, "");
        }
    }

    /// Logs a refused parameter and reports it in `~status`.
    pub(super) fn param_refused(&mut self, t: f64, session: &ControlSession, msg: &str) {
        self.health.param_refused(msg);
        self.status("refused", t, session, msg);
    }
}
