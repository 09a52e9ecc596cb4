//! `controller_node` — the lab's task-space controller on ROS, or a law of
//! the caller's own ([`run_with`]).
//!
//! Runs a `ControlSession` (the offline runner's controller code) and talks
//! the locosim interface:
//!
//! * takes `/joint_states` (sensor_msgs/JointState; joints matched by name,
//!   any order, extra joints ignored); the time is the state's stamp read
//!   on the simulator's step grid (`node::clock::StepClock`), so it is the
//!   simulator's own t;
//! * answers each state on `/command` (sensor_msgs/JointState, the model's
//!   joint names in order, header.stamp = the state's stamp so a lockstep
//!   simulator can match it): effort = τ, position and velocity = the
//!   measured q and q̇, so whatever the simulator's impedance gains, the PD
//!   part is zero and the command is a pure torque;
//! * publishes `/tracking_error` (geometry_msgs/Vector3Stamped, p_des − p,
//!   world frame) and for 6D tasks `/orientation_error` (the world-frame
//!   angle-axis error) every `~error_every` ticks (10), for rqt_plot;
//! * publishes `/ee_ref` (visualization_msgs/MarkerArray, frame `world`):
//!   the actual (red, id 0) and desired (blue, id 1) positions, and the
//!   desired frame's axes for 6D tasks, at `~display_rate` Hz (30);
//! * takes `~target` (geometry_msgs/PoseStamped, frame "" or `world`) and
//!   moves the reference there smoothly (minimum jerk over
//!   `~target_duration` s, 2); a zero quaternion keeps the desired
//!   orientation;
//! * serves the target handle, an interactive marker for RViz on
//!   `~target_handle/{update_full,update,feedback}`: dragging it (released,
//!   or a POSE_UPDATE feedback) moves the reference like `~target`
//!   (`ros::target_handle`);
//! * publishes `~status` (std_msgs/String, latched, JSON): the event
//!   (`started`, `reconfigured`, `refused`), the time, the running law and
//!   the configuration in force.
//!
//! Private parameters: `~exercise` (the preset, default 2.1) and the
//! runner's `--set` names (`controller`, `kx`, `dx`, `ko`, `do`, `kq`, `dq`,
//! `kp`, `kd`, `rho`, `q0`, ...; an empty value means the preset's). They
//! are read again every `~poll_period` s (0.1): a change builds the new
//! configuration and switches to it between two ticks (bumpless); an
//! unknown name or bad value is refused with an error naming it, and the
//! running controller stays.
//!
//! The private params show the values in force (the node writes them at
//! start and after each change; its own writes are not taken back as
//! settings), and a dynamic_reconfigure server (`~parameter_descriptions`,
//! `~parameter_updates`, `~set_parameters`; `dynparam`) sets the same
//! settings the same way: the law, the gains per axis (`kx_x`, …) and per
//! joint (`kq_<joint>`, …), `rho`, `pseudo_inverse`, `null_space`,
//! `torque_limits`, `torque_rate_limit` (`task_space_control::reconfigure`,
//! `ros::reconfigure`).
//!
//! `/joint_states` comes in through a `tcpros::DirectSubscriber` and
//! `/command` goes out through a `tcpros::DirectPublisher`, read and written
//! by the loop itself; `~spin_us` (50 µs, 0 on one CPU) is how long the loop
//! polls for the next state before it blocks. `~lanes` false (read at the
//! start; default true) takes every subscribed topic through rosrust's
//! subscribers and publishes `/command` through rosrust's publisher
//! instead (docs/transport.md).
//!
//! `~realtime_priority` N (1…99; 0, the default, is off) runs the loop
//! thread, and only it, under SCHED_FIFO at priority N and locks the
//! process's memory (`mlockall`); the outcome (granted, or refused with the
//! errno) is logged and in the `loop` status of `/diagnostics`
//! (`ros::realtime`, `node::realtime`). Read once, at the start; a value
//! that is not a whole number from 0 to 99 is refused by name and off
//! kept.
//!
//! Messages that cannot be used (empty, a missing, unknown or repeated
//! joint, fields of the wrong length, NaN or Inf, q or q̇ beyond
//! `~max_joint_position` / `~max_joint_velocity`, 100 rad and 1000 rad/s)
//! are refused with a throttled warning, counted by class in `~status`,
//! and no command is sent for them; so is a state the controller fails on.
//!
//! Limits: the torques go through the library's limiter,
//! `torque_limits` = the URDF efforts by default (`none` by default when
//! `~mode` is lockstep: the lab's runs), `torque_rate_limit` off; a
//! throttled warning when they act, the counts in `~status`, with the
//! URDF position/velocity limit monitor's. Watchdog: no state accepted for
//! `~state_timeout` s (0.05) makes `~status` say `stale`; the next good
//! state restarts the controller from itself (`resumed`). `~status` also
//! publishes `health` at most every `~status_period` s (1) when a count
//! changed. A parameter that is NaN, Inf, negative where it must not be,
//! of the wrong length or unknown is refused by name (log and `~status`)
//! and the configuration in force stays.
//!
//! With `~simulate` true (or `~sim` = `in_process`) the node runs the
//! simulator itself (the offline runner's step code) and publishes
//! `/joint_states`, `/clock` and `/arrow` instead of answering a
//! simulator; it takes `/wrench` like `sim_node`. `~mode` realtime paces it
//! at 1/dt on the wall clock; lockstep runs as fast as it goes (or at
//! `~real_time_factor` × the wall clock). `~steps` N stops it after N steps;
//! `~min_subscribers` N waits for N `/joint_states` subscribers first;
//! `~stats_file` PATH writes JSON with the steps, the wall-clock time and
//! steps/s at the end (for `scripts/bench_ros.sh`).
//!
//! Any arm: the robot is `~urdf_file`, else `/robot_description`, else the
//! exercise's `urdf:`, else the built-in UR5, with the movable joints of
//! `~lock_joints` (comma separated; default the exercise's, e.g. the
//! Panda's fingers) fixed at zero; `~frame` is the controlled link. The
//! joints are the model's: `/joint_states` must name them (the locked ones
//! are not the model's and are ignored like any extra joint), `/command`
//! names them in model order. The robot cannot change while the node runs:
//! a new `~lock_joints` is refused by name.
//!
//! Your own law: [`run_with`] runs this node around a [`Controller`] of the
//! caller's, built by a closure from the model and the configuration in
//! force (the preset and the `~` settings: gains, q0, frame), again at each
//! reconfiguration; everything else (topics, parameters, limits, watchdog,
//! in-process simulation) is the same:
//!
//! ```no_run
//! # use task_space_control::control::Controller;
//! # fn my_law(_: &task_space_control::Model, _: &task_space_control::experiment::ExperimentConfig) -> Box<dyn Controller> { unimplemented!() }
//! fn main() -> std::process::ExitCode {
//!     task_space_control::ros::controller_node::run_with(|model, config| Ok(my_law(model, config)))
//! }
//! ```
//!
//! `examples/ros_cartesian_impedance.rs` is a complete one.

#![allow(non_snake_case)]

use std::collections::BTreeMap;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use super::diagnostics::{thresholds, ControllerDiagnostics};
use super::reconfigure::{settings_part, ControllerSettings};
use super::target_handle::TargetHandleServer;
use super::tcpros::Subscriber;
use super::*;
use crate::control::Controller;
use crate::experiment::{ControlSession, Experiment, ExperimentConfig};
use crate::node::clock::StepClock;
use crate::node::diagnostics::{Thresholds, Watch};
use crate::node::endpoint::{ControlEndpoint, Tick};
use crate::node::input::{Refusals, StateBounds, StepGuard};
use crate::node::markers::{ee_markers, MARKER_FRAME};
use crate::node::options::{self, Node};
use crate::node::realtime::RealtimeRequest;
use crate::node::settings::keep_locked_joints;
use crate::node::tcpros::{check_joint_state, check_pose_stamped};
use crate::node::watchdog::StaleWatch;
use crate::orientation::orientation_error;
use crate::Model;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rosrust_msg::geometry_msgs::{PoseStamped, Vector3Stamped};
use rosrust_msg::rosgraph_msgs::Clock;
use rosrust_msg::sensor_msgs::JointState;
use rosrust_msg::std_msgs::String as StringMsg;
use rosrust_msg::visualization_msgs::MarkerArray;

mod outputs;

use outputs::{Health, Outputs};

const NODE: &str = "controller_node";
const DEFAULT_EXERCISE: &str = "2.1";

type Params = BTreeMap<String, Result<String, String>>;

/// `torque_limits` when the parameter is not given: the URDF efforts
/// (`urdf`), as a real arm needs, except for the lab's lockstep runs
/// (`~mode` lockstep, given or in-process by default), which keep the
/// lab's behaviour (`none`) and so equal the offline runner.
fn default_torque_limits(params: &Params) -> &'static str {
    let in_process = option_bool(params, "simulate", false, NODE) || option_str(params, "sim", "standalone") == "in_process";
    let lockstep = match params.get("mode") {
        Some(Ok(m)) if !m.trim().is_empty() => m.trim() == "lockstep",
        _ => in_process,
    };
    if lockstep {
        "none"
    } else {
        "urdf"
    }
}

/// Reads the parameters again and switches configuration if they changed;
/// serves dynamic_reconfigure (`ros::reconfigure`): a
/// `dynparam set` goes the same way as a `rosparam set`, and the private
/// params show the values in force.
struct Reconfigurer {
    live: ControllerSettings,
    /// The model's locked joints (fixed while the node runs).
    locked: Vec<String>,
    every: Every,
    params: Params,
}

impl Reconfigurer {
    /// The first configuration from the parameters. Falls back to the plain
    /// preset if the settings give one that does not build.
    fn start(model: &Model, locked: &[String], period: f64, out: &mut Outputs) -> Result<(Self, ExperimentConfig), String> {
        let params = private_params()?;
        let node_defaults = [("torque_limits".to_string(), default_torque_limits(&params).to_string())].into();
        let (mut live, mut config, mut refused) = ControllerSettings::start(
            NODE,
            model,
            DEFAULT_EXERCISE,
            node_defaults,
            &settings_part(&params, options::names(Node::Controller)),
        )?;
        refused.extend(keep_locked_joints(&mut config, locked));
        for r in &refused {
            rosrust::ros_err!("{}: {}", NODE, r);
            out.health.param_refused(r);
        }
        if let Err(e) = config.validate(model.nv).and_then(|_| model.frame_id(&config.frame).map(|_| ())) {
            let msg = format!("the settings give a configuration that does not build ({e}); using preset {} as it is", config.exercise);
            rosrust::ros_err!("{}: {}", NODE, msg);
            out.health.param_refused(&msg);
            config = ExperimentConfig::preset(&config.exercise).map_err(|e| e.to_string())?;
        }
        // What the model was built with (`robot_of`), whatever the preset says.
        config.lock_joints = locked.to_vec();
        live.settle(&config);
        Ok((Self { live, locked: locked.to_vec(), every: Every::hz(1.0 / period.max(1e-3)), params }, config))
    }

    /// A `~set_parameters` call at once, the parameters at most every poll
    /// period: the new configuration, if they give one (refusals logged and
    /// reported by name; the running configuration stays). Without a
    /// switch the values in force are shown (and calls answered) here;
    /// after one, by `self.live.settle`.
    fn poll(&mut self, out: &mut Outputs, t: f64, session: &ControlSession) -> Option<ExperimentConfig> {
        let (mut next, mut refused) = self.live.from_requests();
        if self.every.due() {
            match private_params() {
                Ok(p) => {
                    self.params = p;
                    let (n, r) = self.live.from_params(&settings_part(&self.params, options::names(Node::Controller)));
                    next = n.or(next);
                    refused.extend(r);
                }
                Err(e) => {
                    rosrust::ros_warn_throttle!(5.0, "{}: cannot read the parameters: {}", NODE, e);
                }
            }
        }
        if let Some(n) = next.as_mut() {
            refused.extend(keep_locked_joints(n, &self.locked));
        }
        for r in &refused {
            rosrust::ros_err!("{}: {}; {} keeps running", NODE, r, session.controller_name());
            out.param_refused(t, session, r);
        }
        let next = next?;
        if next != session.config {
            return Some(next);
        }
        self.live.settle(&session.config);
        None
    }

    fn target_duration(&self) -> f64 {
        let d = option_f64(&self.params, "target_duration", options::TARGET_DURATION, NODE);
        if d > 0.0 {
            d
        } else {
            2.0
        }
    }
}

/// Logs and reports the outcome of a switch.
fn report_switch(result: Result<(), crate::Error>, out: &mut Outputs, t: f64, session: &ControlSession) {
    match result {
        Ok(()) => {
            rosrust::ros_info!("{}: t = {:.3} s: now running {} ({})", NODE, t, session.controller_name(), session.config.exercise);
            out.status("reconfigured", t, session, "");
        }
        Err(e) => {
            let msg = format!("new configuration refused: {e}");
            rosrust::ros_err!("{}: {}; {} keeps running", NODE, msg, session.controller_name());
            out.param_refused(t, session, &msg);
        }
    }
}

/// The pose of a target message, or why it is refused. A zero quaternion
/// keeps `R_now`.
fn target_pose(msg: &PoseStamped, R_now: &Matrix3<f64>) -> Result<(Vector3<f64>, Matrix3<f64>), String> {
    let frame = msg.header.frame_id.trim_start_matches('/');
    if !(frame.is_empty() || frame == MARKER_FRAME) {
        return Err(format!("target in frame `{frame}`: give it in `world`"));
    }
    let p = Vector3::new(msg.pose.position.x, msg.pose.position.y, msg.pose.position.z);
    let o = &msg.pose.orientation;
    let q = Quaternion::new(o.w, o.x, o.y, o.z);
    if p.iter().any(|x| !x.is_finite()) || q.coords.iter().any(|x| !x.is_finite()) {
        return Err("target pose is not finite".into());
    }
    let R = if q.norm() < 1e-9 { *R_now } else { UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner() };
    Ok((p, R))
}

fn handle_target(msg: &PoseStamped, session: &mut ControlSession, t: f64, duration: f64, health: &mut Health) {
    let R_now = session.reference(t).orientation.R;
    match target_pose(msg, &R_now).and_then(|(p, R)| session.set_target(t, p, R, duration).map(|_| p).map_err(|e| e.to_string())) {
        Ok(p) => {
            rosrust::ros_info!("{}: t = {:.3} s: moving to {:?} over {} s", NODE, t, p.as_slice(), duration);
        }
        Err(e) => {
            rosrust::ros_warn!("{}: ~target refused: {}", NODE, e);
            health.inputs.record("target", &format!("~target refused: {e}"));
        }
    }
}

/// The input checks of the node's own options: the sanity bounds of
/// states and `~max_wrench`; and the diagnostics' thresholds (bad values
/// refused by name, defaults kept).
fn input_bounds(params: &Params, out: &mut Outputs) -> (StateBounds, f64, Thresholds) {
    let mut refused = Vec::new();
    let p = positive_option(params, "max_joint_position", options::MAX_JOINT_POSITION, NODE, &mut refused);
    let v = positive_option(params, "max_joint_velocity", options::MAX_JOINT_VELOCITY, NODE, &mut refused);
    let w = positive_option(params, "max_wrench", options::MAX_WRENCH, NODE, &mut refused);
    let t = thresholds(params, NODE, &mut refused);
    for r in &refused {
        out.health.param_refused(r);
    }
    (StateBounds::new(p, v).unwrap_or(StateBounds::DEFAULT), w, t)
}

/// `~realtime_priority` for the calling thread, the loop's (called once
/// everything that starts a thread has started), into `~status` and the
/// diagnostics.
fn enter_realtime(request: RealtimeRequest, out: &mut Outputs, diag: &mut ControllerDiagnostics) {
    let outcome = super::realtime::enter(request, NODE);
    diag.set_realtime(outcome.clone());
    out.health.realtime = outcome;
}

/// Answers `/joint_states` with `/command`.
fn standalone(model: Model, locked: &[String], law: &mut Law) -> Result<(), String> {
    let params = private_params()?;
    let mut out = Outputs::new(&params)?;
    let (mut reconf, config) = Reconfigurer::start(&model, locked, 0.1, &mut out)?;
    let period = option_f64(&reconf.params, "poll_period", options::POLL_PERIOD, NODE);
    reconf.every = Every::hz(1.0 / period.max(1e-3));
    let (bounds, _, thresholds) = input_bounds(&reconf.params, &mut out);
    let mut refused = Vec::new();
    let timeout = positive_option(&reconf.params, "state_timeout", options::STATE_TIMEOUT, NODE, &mut refused);
    let priority = super::realtime::request(&reconf.params, NODE, &mut refused);
    for r in &refused {
        out.health.param_refused(r);
    }
    let mut watch = StaleWatch::new(timeout).map_err(|e| e.to_string())?;
    let session = law.session(model, config).map_err(|e| e.to_string())?;
    let mut ep = ControlEndpoint::new(session).map_err(|e| e.to_string())?;
    ep.set_bounds(bounds);
    let mut diag = ControllerDiagnostics::new(&ep.session, thresholds, false)?;
    let names = ep.session.model.joint_names().to_vec();
    rosrust::ros_info!(
        "{}: running {} (exercise {}), state timeout {} s",
        NODE,
        ep.session.controller_name(),
        ep.session.config.exercise,
        timeout
    );
    out.status("started", 0.0, &ep.session, "");

    // Read in this thread, each message checked before it is decoded.
    let mut states = Subscriber::<JointState>::new("/joint_states", check_joint_state, out.transport)?;
    let mut targets = Subscriber::<PoseStamped>::new("~target", check_pose_stamped, out.transport)?;
    let mut handle = TargetHandleServer::new(NODE, &ep.session, ep.time(), out.transport)?;
    let spin = option_spin(&reconf.params, NODE);
    let origin = Instant::now();
    // Waits no longer than the watchdog's resolution needs.
    let block = Duration::from_secs_f64((timeout / 2.0).clamp(1e-3, 0.02));
    enter_realtime(priority, &mut out, &mut diag);

    while rosrust::is_ok() {
        if let Some(msg) = states.recv(spin, block) {
            let read = Instant::now();
            let stamp = msg.header.stamp;
            match ep.on_state(nanos(&stamp), &msg.name, &msg.position, &msg.velocity) {
                Ok(tick) => {
                    let cmd = joint_state(&names, stamp, ep.q(), ep.v(), ep.torque());
                    if let Err(e) = out.command.send(Exact(cmd)) {
                        rosrust::ros_warn_throttle!(5.0, "{}: cannot publish /command: {}", NODE, e);
                    }
                    let sent = Instant::now();
                    if watch.fed(origin.elapsed().as_secs_f64()) {
                        out.health.stale = false;
                        out.health.resumed += 1;
                        rosrust::ros_info!("{}: states back at t = {:.3} s; resumed from that state", NODE, ep.time());
                        out.status("resumed", ep.time(), &ep.session, "");
                    }
                    if tick == Tick::New {
                        diag.answered(&ep.session, nanos(&stamp), read, sent);
                        diag.ticked(&ep.session);
                        out.after_tick(&ep.session, stamp);
                    }
                }
                Err(e) => {
                    rosrust::ros_warn_throttle!(
                        1.0,
                        "{}: /joint_states at t = {:.6} s refused, no command sent: {}",
                        NODE,
                        stamp.seconds(),
                        e
                    );
                    out.health.states.record(e.kind.as_str(), &e.detail);
                }
            }
        }
        if watch.poll(origin.elapsed().as_secs_f64()) {
            out.health.stale = true;
            out.health.stale_periods = watch.stale_periods;
            ep.restart_on_next_state();
            rosrust::ros_warn!(
                "{}: no joint state for {} s (t = {:.3} s): stale; the controller restarts from the next state",
                NODE,
                timeout,
                ep.time()
            );
            out.status("stale", ep.time(), &ep.session, &format!("no joint state for {timeout} s"));
        }
        while let Some(msg) = targets.try_recv() {
            let (t, d) = (ep.time(), reconf.target_duration());
            handle_target(&msg, &mut ep.session, t, d, &mut out.health);
        }
        let t = ep.time();
        handle.spin(&mut ep.session, t, || reconf.target_duration(), &mut out.health.inputs);
        if let Some(config) = reconf.poll(&mut out, ep.time(), &ep.session) {
            let r = match law.build(&ep.session.model, &config) {
                Ok(None) => ep.reconfigure(config),
                Ok(Some(c)) => ep.reconfigure_with(config, c),
                Err(e) => Err(e),
            };
            report_switch(r, &mut out, ep.time(), &ep.session);
            reconf.live.settle(&ep.session.config);
        }
        out.health_if_changed(ep.time(), &ep.session);
        out.health.diagnostics(&mut diag, &ep.session, Watch::of_states(&watch, origin.elapsed().as_secs_f64()));
    }
    Ok(())
}

/// Simulates the arm in-process and controls it.
fn in_process(model: Model, locked: &[String], law: &mut Law) -> Result<(), String> {
    let params = private_params()?;
    let mut out = Outputs::new(&params)?;
    let (mut reconf, config) = Reconfigurer::start(&model, locked, 0.1, &mut out)?;
    let params = reconf.params.clone();
    let period = option_f64(&params, "poll_period", options::POLL_PERIOD, NODE);
    reconf.every = Every::hz(1.0 / period.max(1e-3));
    let realtime = match option_str(&params, "mode", "lockstep").as_str() {
        "realtime" => true,
        "lockstep" => false,
        other => {
            rosrust::ros_err!("{}: ~mode `{}` is not lockstep or realtime; using lockstep", NODE, other);
            false
        }
    };
    let rtf = if realtime { 1.0 } else { option_f64(&params, "real_time_factor", options::REAL_TIME_FACTOR, NODE).max(0.0) };
    let steps = option_count(&params, "steps", NODE);
    let (bounds, max_wrench, thresholds) = input_bounds(&params, &mut out);
    let mut refused = Vec::new();
    let priority = super::realtime::request(&params, NODE, &mut refused);
    for r in &refused {
        out.health.param_refused(r);
    }
    let mut exp = law.experiment(model, config).map_err(|e| e.to_string())?;
    let clock = StepClock::new(exp.sim.config.dt).map_err(|e| e.to_string())?;
    let names = exp.model().joint_names().to_vec();
    let mut guard = StepGuard::new(bounds, &names);
    let mut diag = ControllerDiagnostics::new(&exp.session, thresholds, true)?;
    rosrust::ros_info!(
        "{}: simulating in-process ({}), running {} (exercise {})",
        NODE,
        if realtime { "realtime" } else { "as fast as it goes" },
        exp.session.controller_name(),
        exp.session.config.exercise
    );
    out.status("started", 0.0, &exp.session, "");

    let joint_states =
        rosrust::publish::<Exact<JointState>>("/joint_states", 1000).map_err(|e| format!("cannot advertise /joint_states: {e}"))?;
    let clock_pub = rosrust::publish::<Clock>("/clock", 10).map_err(|e| format!("cannot advertise /clock: {e}"))?;
    let mut arrow = ArrowDisplay::new(option_f64(&params, "display_rate", options::DISPLAY_RATE, NODE))?;
    let mut wrench = WrenchInput::new(NODE, max_wrench, out.transport)?;
    let mut targets = Subscriber::<PoseStamped>::new("~target", check_pose_stamped, out.transport)?;
    let mut handle = TargetHandleServer::new(NODE, &exp.session, exp.state.t, out.transport)?;

    let min_subscribers = option_f64(&params, "min_subscribers", options::CONTROLLER_MIN_SUBSCRIBERS, NODE).max(0.0) as usize;
    if joint_states.subscriber_count() < min_subscribers {
        rosrust::ros_info!("{}: waiting for {} /joint_states subscriber(s)", NODE, min_subscribers);
        while rosrust::is_ok() && joint_states.subscriber_count() < min_subscribers {
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    enter_realtime(priority, &mut out, &mut diag);
    let started = Instant::now();
    let mut k: u64 = 0;
    while rosrust::is_ok() {
        let stamp = time_from_nanos(clock.stamp_nanos(k));
        let msg = joint_state(&names, stamp, exp.state.q.as_slice(), exp.state.v.as_slice(), exp.sim.applied_torque().as_slice());
        let _ = joint_states.send(Exact(msg));
        if clock_pub.subscriber_count() > 0 {
            let _ = clock_pub.send(Clock { clock: stamp });
        }
        let f = exp.sim.external_force(exp.state.t);
        {
            let (sim, model, q) = (&mut exp.sim, &exp.session.model, exp.state.q.as_slice());
            arrow.update(stamp, &f, || sim.frame_position(model, q).ok());
        }
        if steps.is_some_and(|n| k >= n) {
            break;
        }
        let t = exp.state.t;
        while let Some(m) = targets.try_recv() {
            let d = reconf.target_duration();
            handle_target(&m, &mut exp.session, t, d, &mut out.health);
        }
        handle.spin(&mut exp.session, t, || reconf.target_duration(), &mut out.health.inputs);
        if let Some(f) = wrench.take(&mut out.health.inputs) {
            match exp.sim.set_constant_force(f) {
                Ok(()) => {
                    rosrust::ros_info!("{}: external force {:?} N from /wrench at t = {:.3} s", NODE, f, t);
                }
                Err(e) => {
                    rosrust::ros_warn!("{}: /wrench refused: {}", NODE, e);
                }
            }
        }
        if let Some(config) = reconf.poll(&mut out, t, &exp.session) {
            let r = match law.build(&exp.session.model, &config) {
                Ok(None) => exp.reconfigure(config),
                Ok(Some(c)) => exp.reconfigure_with(config, c),
                Err(e) => Err(e),
            };
            report_switch(r, &mut out, t, &exp.session);
            reconf.live.settle(&exp.session.config);
        }
        out.health_if_changed(t, &exp.session);
        out.health.diagnostics(&mut diag, &exp.session, Watch::NotUsed);
        // A bad step never ends the simulation: one that would give a
        // non-finite state (the simulator) or a state beyond the sanity
        // bounds (here), or whose state the controller refuses, is refused,
        // q and q̇ kept, the clock moved on by dt, and reported.
        guard.before(&exp.state);
        let step_start = Instant::now();
        let late = rtf > 0.0 && step_start.saturating_duration_since(started + secs(t / rtf)) > secs(exp.sim.config.dt / rtf);
        let refused = match exp.try_advance() {
            Ok(outcome) => guard.after(&outcome, &mut exp.state),
            Err(e) => Some(format!("the controller refused the state: {e}")),
        };
        diag.stepped(step_start.elapsed(), late);
        if let Some(why) = refused {
            let msg = format!("step {k} (t = {t:.3} s) refused, the state kept: {why}");
            rosrust::ros_warn_throttle!(1.0, "{}: {}", NODE, msg);
            out.health.refused_steps += 1;
            out.health.last_refused_step = Some(msg);
        }
        out.after_tick(&exp.session, stamp);
        diag.ticked(&exp.session);
        k += 1;
        if rtf > 0.0 {
            sleep_until(started + secs(exp.state.t / rtf));
        }
    }
    let wall = started.elapsed().as_secs_f64();
    let stats_file = option_str(&params, "stats_file", "");
    if !stats_file.is_empty() {
        let stats = serde_json::json!({
            "node": NODE,
            "mode": if realtime { "in_process realtime" } else { "in_process lockstep" },
            "dt": exp.sim.config.dt,
            "steps": k,
            "sim_time_s": exp.state.t,
            "wall_s": wall,
            "steps_per_s": k as f64 / wall.max(1e-9),
        });
        write_stats(&stats_file, &stats, NODE);
    }
    if steps.is_some() {
        rosrust::ros_info!("{}: done after {} steps in {:.3} s", NODE, k, wall);
        std::thread::sleep(Duration::from_millis(300));
    }
    Ok(())
}

/// A law of the caller's own for [`run_with`]: built from the model and
/// the configuration in force (checked against the model first,
/// [`ExperimentConfig::check_model`]), at the start and at each
/// reconfiguration; an error refuses that configuration by name (at the
/// start: the node exits with it).
pub type LawFactory = Box<dyn FnMut(&Model, &ExperimentConfig) -> crate::Result<Box<dyn Controller>>>;

/// What the node runs: the lab's law `config.controller` names (None), or
/// the caller's.
struct Law(Option<LawFactory>);

impl Law {
    /// The caller's controller for `config` (None: the lab's law).
    fn build(&mut self, model: &Model, config: &ExperimentConfig) -> crate::Result<Option<Box<dyn Controller>>> {
        let Some(factory) = &mut self.0 else { return Ok(None) };
        config.check_model(model)?;
        factory(model, config).map(Some)
    }

    fn session(&mut self, model: Model, config: ExperimentConfig) -> crate::Result<ControlSession> {
        match self.build(&model, &config)? {
            None => ControlSession::new(model, config),
            Some(c) => ControlSession::with_controller(model, config, c),
        }
    }

    fn experiment(&mut self, model: Model, config: ExperimentConfig) -> crate::Result<Experiment> {
        match self.build(&model, &config)? {
            None => Experiment::new(model, config),
            Some(c) => Experiment::with_controller(model, config, c),
        }
    }
}

/// The robot the parameters name before the model exists: the exercise's
/// `urdf:` and the joints to lock (`~lock_joints` if given, else the
/// exercise's; an exercise that does not load counts as the default one,
/// as for the configuration).
fn robot_of(params: &Params) -> (Option<String>, Vec<String>) {
    let exercise = option_str(params, "exercise", DEFAULT_EXERCISE);
    let mut cfg = match ExperimentConfig::preset(&exercise).or_else(|_| ExperimentConfig::preset(DEFAULT_EXERCISE)) {
        Ok(c) => c,
        Err(_) => return (None, Vec::new()),
    };
    if let Some(Ok(text)) = params.get("lock_joints") {
        if !text.trim().is_empty() {
            if let Err(e) = cfg.set_value("lock_joints", text) {
                rosrust::ros_err!("{}: ~lock_joints: {}", NODE, e);
            }
        }
    }
    (cfg.urdf, cfg.lock_joints)
}

fn run(mut law: Law) -> Result<(), String> {
    let params = private_params()?;
    let urdf_file = params.get("urdf_file").and_then(|v| v.as_ref().ok()).cloned();
    let (preset_urdf, locked) = robot_of(&params);
    let model = load_model(urdf_file.as_deref(), preset_urdf.as_deref(), &locked, NODE)?;
    if law.0.is_some() && matches!(params.get("controller"), Some(Ok(c)) if !c.trim().is_empty()) {
        rosrust::ros_warn!("{}: ~controller is ignored: this node runs its own law", NODE);
    }
    let simulate = option_bool(&params, "simulate", false, NODE) || option_str(&params, "sim", "standalone") == "in_process";
    if simulate {
        in_process(model, &locked, &mut law)
    } else {
        standalone(model, &locked, &mut law)
    }
}

/// Runs the node with the lab's controllers: initialises rosrust as
/// `controller_node`, serves until shutdown (or `~steps`), and exits
/// non-zero on a fatal error (logged). The binary `controller_node` is
/// this call.
pub fn main() -> ExitCode {
    node_main(NODE, || run(Law(None)))
}

/// Runs the node (as `controller_node`, the same topics and parameters)
/// around a law of the caller's own: `law(model, config)` builds it from
/// the robot and the configuration in force, at the start and at each
/// reconfiguration (`rosparam set` of a gain, `~exercise`, ...); see
/// [`LawFactory`]. The torques still go through the limiter, and the node
/// reports the law's [`Controller::name`] in `~status`.
pub fn run_with<F>(law: F) -> ExitCode
where
    F: FnMut(&Model, &ExperimentConfig) -> crate::Result<Box<dyn Controller>> + 'static,
{
    node_main(NODE, move || run(Law(Some(Box::new(law)))))
}
