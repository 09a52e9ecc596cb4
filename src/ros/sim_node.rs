//! `sim_node` — the simulated arm (the UR5, the Panda, any serial arm of a
//! URDF), as locosim's Gazebo side with ros_impedance_controller.
//!
//! Simulates the arm with the library's `Simulator` (the offline runner's
//! step code) and talks the locosim interface:
//!
//! * publishes `/joint_states` (sensor_msgs/JointState) every step: the
//!   model's joint names in order, q, q̇, effort = the torque applied in the
//!   step that led to this state (zeros at the start); header.stamp = the
//!   simulated time (step k · dt in whole nanoseconds, see
//!   `node::clock::StepClock`), frame_id "";
//! * publishes `/clock` (rosgraph_msgs/Clock) with the same time, so nodes
//!   with `use_sim_time` follow the simulation;
//! * takes `/command` (sensor_msgs/JointState, matched by name: position =
//!   q_des, velocity = q̇_des, effort = τ_ffwd, empty fields are zeros) and
//!   applies τ = τ_ffwd + Kp(q_des − q) + Kd(q̇_des − q̇);
//! * takes `/wrench` (geometry_msgs/WrenchStamped, force part, frame "" or
//!   `world`): from its arrival that force acts on the end effector,
//!   replacing the force of the parameters;
//! * draws the external force on `/arrow` (visualization_msgs/MarkerArray,
//!   frame `world`) at `~display_rate`, and clears it when the force ends.
//! * on an engine with a force/torque sensor (MuJoCo): publishes
//!   `/ee_wrench` (geometry_msgs/WrenchStamped, frame `world`, the stamp of
//!   the state the step led to) every step: the contact wrench at the
//!   controlled frame's origin; draws its force on `/ee_wrench_arrow` at
//!   `~display_rate` and the preset's scene boxes on `/scene` (latched).
//! * serves the external force by dynamic_reconfigure (`dynparam set
//!   /sim_node ...`): `force_on`, `force_magnitude` (N, up to
//!   `~max_wrench`), `force_direction_x/y/z` (world); a set acts from that
//!   step on, as a `/wrench` does (`ros::reconfigure`); and the arm's
//!   imperfections below, by the same names: a change is checked (each
//!   value on its own, refused by name, the others applied) and applied
//!   between two steps; the simulator keeps what it had when it refuses.
//!
//! Modes (`~mode`):
//!
//! * `lockstep` (default): publish state k, wait for the `/command` whose
//!   header.stamp equals state k's, then step. A run is deterministic and
//!   equals the offline runner's step for step. Starts when `/joint_states`
//!   has `~min_subscribers` subscribers and `/command` a publisher; a state
//!   not answered within `~resend_timeout` s is sent again (the controller
//!   answers a repeat without ticking again). `~real_time_factor` > 0 keeps
//!   the simulation from running faster than that multiple of the wall
//!   clock (0: as fast as the loop goes).
//! * `realtime`: a fixed wall-clock loop at 1/dt (1 kHz), the last command
//!   held. Watchdog: when no command arrived for `~watchdog_timeout` s (0.1)
//!   — and before the first one — the arm is held with τ = g(q) − d·q̇
//!   (`~watchdog_damping` d, 10 N·m·s/rad): gravity compensation and joint
//!   damping, so it comes to rest where it is instead of falling or
//!   following a stale torque.
//!
//! Transport: `/joint_states` goes out through a `tcpros::DirectPublisher`
//! and `/command` comes in through a `tcpros::DirectSubscriber`, both
//! written and read by the loop itself; `~spin_us` (50 µs, 0 on one CPU) is
//! how long the lockstep loop polls for the answer before it blocks.
//! `~lanes` false (read at the start; default true) takes them, and
//! `/wrench`, through rosrust's own publisher and subscribers instead
//! (docs/transport.md).
//!
//! `~steps` N (or `~duration` s) stops after N steps (publishing state N)
//! and exits cleanly; without them the simulation runs until shutdown.
//!
//! `~realtime_priority` N (1…99; 0, the default, is off) runs the loop
//! thread, and only it, under SCHED_FIFO at priority N and locks the
//! process's memory (`mlockall`); the outcome (granted, or refused with the
//! errno) is logged and in the `loop` status of `/diagnostics`
//! (`ros::realtime`, `node::realtime`). Read once, at the start; a value
//! that is not a whole number from 0 to 99 is refused by name and off
//! kept.
//!
//! `~stats_file` PATH (for `scripts/bench_ros.sh`): at the end of the run,
//! write JSON with the steps, the wall-clock time and steps/s, and the
//! timing of `node::cycle_stats::CycleStats`: per state, the wall time from
//! publishing it to receiving the `/command` stamped like it (p50, p99,
//! max), and the missed cycles (see there). It records into buffers
//! allocated before the run, so it adds no allocation to the loop.
//!
//! Safety: it never exits on input. A `/command` that is empty, misses or
//! repeats a joint, has a field of the wrong length or a non-finite value
//! is refused (the last good one held); a `/wrench` above `~max_wrench` N
//! (500) or not finite is refused; a step that would give a non-finite
//! state, or one beyond `~max_joint_position` / `~max_joint_velocity`
//! (100 rad, 1000 rad/s), is refused with the state kept and the clock
//! going on. Each refusal is logged (throttled) and counted in `~status`
//! (std_msgs/String, latched JSON: `started`, then `health` at most every
//! `~status_period` s when a count changed, `done`) and in the
//! `~stats_file`. In realtime mode the actuators saturate at the URDF
//! efforts unless `~torque_limits` says otherwise (`none`, a list); in
//! lockstep they do not (the lab's), unless set.
//!
//! The arm (private parameters, defaults from `~exercise`'s preset if
//! given): `~q0` (default the lab's 0,-1,1,0.5,0,0.5), `~dt`,
//! `~ext_force` (3 numbers), `~ext_force_start`, `~torque_limits`, `~frame`,
//! `~kp`, `~kd` (impedance gains: one value or one per joint; zero by
//! default, i.e. pure torque), `~lock_joints` (movable joints of the URDF
//! held fixed at zero, comma separated: the Panda's fingers; default the
//! preset's), `~engine` (`lab`, the default, or `mujoco`: MuJoCo's
//! dynamics on the same URDF, in a build with the cargo feature `mujoco`;
//! a build without it refuses the parameter, naming the feature, and runs
//! the lab engine). The robot: `~urdf_file`, else `/robot_description`,
//! else the preset's `urdf:`, else the built-in UR5; `~frame` the link the
//! force acts on. `/joint_states` names the model's joints, in order: the locked
//! ones are not joints of the model and are not published. A bad parameter
//! is refused with an error naming it and its default used.
//!
//! A real arm's imperfections, the runner's names (`crate::sim::imperfections`):
//! `~payload`, `~payload_com`, `~joint_damping`, `~joint_friction`,
//! `~armature` act on the simulated arm; with `~noise_q`, `~noise_qd`,
//! `~seed` and `~delay_steps`, `/joint_states` carries the measurement
//! (the state `delay_steps` steps ago, with noise), as a real arm's driver
//! would, once per step as the offline runner measures it.

use std::collections::BTreeMap;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use super::diagnostics::{thresholds, SimDiagnostics, SimRefusals};
use super::reconfigure::SimSettings;
use super::tcpros::{Publisher, Subscriber, Transport};
use super::*;
use crate::node::clock::StepClock;
use crate::node::command::JointCommand;
use crate::node::cycle_stats::CycleStats;
use crate::node::diagnostics::{is_threshold, Watch};
use crate::node::input::{Refusals, StateBounds, StepGuard};
use crate::node::markers::{scene_markers, wrench_arrow, MARKER_FRAME};
use crate::node::options::{self, Node};
use crate::node::realtime::Realtime;
use crate::node::sim_setup::{SimSetup, SIM_SETTINGS};
use crate::node::tcpros::check_joint_state;
use crate::node::watchdog::Watchdog;
use crate::sim::{JointImpedance, RobotSource, SimState, Simulator, StepOutcome};
use crate::Model;
use nalgebra::Vector3;
use rosrust_msg::geometry_msgs::{Vector3 as Vector3Msg, Wrench, WrenchStamped};
use rosrust_msg::rosgraph_msgs::Clock;
use rosrust_msg::sensor_msgs::JointState;
use rosrust_msg::std_msgs::String as StringMsg;
use rosrust_msg::visualization_msgs::MarkerArray;

const NODE: &str = "sim_node";

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    Lockstep,
    Realtime,
}

struct Options {
    mode: Mode,
    steps: Option<u64>,
    display_rate: f64,
    min_subscribers: usize,
    resend_timeout: Duration,
    watchdog_timeout: f64,
    watchdog_damping: f64,
    real_time_factor: f64,
    stats_file: Option<String>,
    spin: Duration,
    /// `~lanes`: how `/joint_states`, `/command` and `/wrench` travel.
    transport: Transport,
    max_wrench: f64,
    status_period: f64,
    bounds: StateBounds,
}

fn read_options(params: &BTreeMap<String, Result<String, String>>, dt: f64, refused: &mut Vec<String>) -> Options {
    let mode = match option_str(params, "mode", "lockstep").as_str() {
        "lockstep" => Mode::Lockstep,
        "realtime" => Mode::Realtime,
        other => {
            rosrust::ros_err!("{}: ~mode `{}` is not lockstep or realtime; using lockstep", NODE, other);
            Mode::Lockstep
        }
    };
    let mut steps = option_count(params, "steps", NODE);
    if steps.is_none() {
        let d = option_f64(params, "duration", 0.0, NODE);
        if d > 0.0 {
            steps = Some((d / dt).round() as u64);
        }
    }
    let mut positive = |name: &str, default: f64| positive_option(params, name, default, NODE, refused);
    let display_rate = positive("display_rate", options::DISPLAY_RATE);
    let resend_timeout = secs(positive("resend_timeout", options::RESEND_TIMEOUT));
    let watchdog_timeout = positive("watchdog_timeout", options::WATCHDOG_TIMEOUT);
    let max_wrench = positive("max_wrench", DEFAULT_MAX_WRENCH);
    let status_period = positive("status_period", options::STATUS_PERIOD);
    let bounds = StateBounds::new(
        positive("max_joint_position", options::MAX_JOINT_POSITION),
        positive("max_joint_velocity", options::MAX_JOINT_VELOCITY),
    )
    .unwrap_or(StateBounds::DEFAULT);
    let rtf = option_f64(params, "real_time_factor", options::REAL_TIME_FACTOR, NODE);
    Options {
        mode,
        steps,
        display_rate,
        min_subscribers: option_f64(params, "min_subscribers", options::SIM_MIN_SUBSCRIBERS, NODE).max(0.0) as usize,
        resend_timeout,
        watchdog_timeout,
        max_wrench,
        status_period,
        bounds,
        watchdog_damping: option_f64(params, "watchdog_damping", options::WATCHDOG_DAMPING, NODE).max(0.0),
        real_time_factor: if rtf >= 0.0 { rtf } else { 0.0 },
        stats_file: Some(option_str(params, "stats_file", "")).filter(|p| !p.is_empty()),
        spin: option_spin(params, NODE),
        transport: option_transport(params, NODE),
    }
}

/// `~stats_file`: the bench's timing, written when the run ends.
struct Bench {
    path: String,
    origin: Instant,
    stats: CycleStats,
}

impl Bench {
    fn new(path: String, dt: f64, steps: Option<u64>) -> Self {
        // A latency per step; an open-ended run keeps 10 min at 1 kHz.
        let capacity = steps.map_or(600_000, |n| n.saturating_add(1).min(3_600_000)) as usize;
        Self { path, origin: Instant::now(), stats: CycleStats::new(dt, capacity) }
    }

    fn ns(&self, t: Instant) -> u64 {
        u64::try_from(t.saturating_duration_since(self.origin).as_nanos()).unwrap_or(u64::MAX)
    }
}

/// `/command`, read in the loop's own thread.
type Commands = Subscriber<JointState>;

/// Everything the loops share.
struct Sim {
    model: Model,
    names: Vec<String>,
    sim: Simulator,
    state: SimState,
    impedance: JointImpedance,
    clock: StepClock,
    command: JointCommand,
    tau: Vec<f64>,
    /// The measured state last published (`Simulator::measure`).
    measured_q: Vec<f64>,
    measured_v: Vec<f64>,
    step: u64,
    joint_states: Publisher<Exact<JointState>>,
    clock_pub: rosrust::Publisher<Clock>,
    arrow: ArrowDisplay,
    wrench: WrenchInput,
    /// The force and the imperfections as a dynamic_reconfigure server
    /// (`ros::reconfigure`).
    settings: SimSettings,
    bench: Option<Bench>,
    status: rosrust::Publisher<StringMsg>,
    periodic: Every,
    health: SimHealth,
    /// Refuses a step beyond the sanity bounds (the state put back).
    guard: StepGuard,
    reported: (u64, u64, u64, u64, bool, usize),
    /// The force/torque sensor's topics (an engine with one: MuJoCo).
    contact: Option<ContactDisplay>,
    diag: SimDiagnostics,
}

/// An engine with a force/torque sensor at the controlled frame (MuJoCo):
/// `/ee_wrench` every step, the scene's boxes on `/scene` (latched, once),
/// the contact force as an arrow on `/ee_wrench_arrow` at `~display_rate`.
struct ContactDisplay {
    wrench: rosrust::Publisher<WrenchStamped>,
    arrow: ArrowDisplay,
    /// Kept so that `/scene` stays advertised (latched).
    _scene: rosrust::Publisher<MarkerArray>,
}

impl ContactDisplay {
    fn new(scene: &crate::sim::Scene, rate: f64) -> Result<Self, String> {
        let wrench = rosrust::publish("/ee_wrench", 100).map_err(|e| format!("cannot advertise /ee_wrench: {e}"))?;
        let arrow = ArrowDisplay::on("/ee_wrench_arrow", rate, wrench_arrow)?;
        let mut boxes = rosrust::publish::<MarkerArray>("/scene", 1).map_err(|e| format!("cannot advertise /scene: {e}"))?;
        boxes.set_latching(true);
        let specs = scene_markers(scene);
        if !specs.is_empty() {
            if let Err(e) = boxes.send(marker_array(&specs, rosrust::Time::new())) {
                rosrust::ros_warn!("{}: cannot publish /scene: {}", NODE, e);
            }
        }
        Ok(Self { wrench, arrow, _scene: boxes })
    }

    /// The sensor's reading `w` (force, moment; world) in the step that led
    /// to the state stamped `stamp`, at the frame's origin `position()`.
    fn update(&mut self, stamp: rosrust::Time, w: &[f64; 6], position: impl FnOnce() -> Option<Vector3<f64>>) {
        if self.wrench.subscriber_count() > 0 {
            let msg = WrenchStamped {
                header: header(stamp, MARKER_FRAME),
                wrench: Wrench { force: Vector3Msg { x: w[0], y: w[1], z: w[2] }, torque: Vector3Msg { x: w[3], y: w[4], z: w[5] } },
            };
            if let Err(e) = self.wrench.send(msg) {
                rosrust::ros_warn_throttle!(5.0, "{}: cannot publish /ee_wrench: {}", NODE, e);
            }
        }
        self.arrow.update(stamp, &Vector3::new(w[0], w[1], w[2]), position);
    }
}

/// What `sim_node`'s `~status` counts.
#[derive(Default)]
struct SimHealth {
    commands: Refusals,
    inputs: Refusals,
    params_refused: Vec<String>,
    refused_steps: u64,
    last_refused_step: Option<String>,
    holding: bool,
    /// What `~realtime_priority` gave the loop.
    realtime: Realtime,
}

impl Sim {
    fn stamp(&self) -> rosrust::Time {
        time_from_nanos(self.clock.stamp_nanos(self.step))
    }

    /// Publishes the current state (and the clock and arrow).
    fn publish(&mut self) {
        let stamp = self.stamp();
        let (q, v) = self.sim.measure(&self.state);
        self.measured_q.copy_from_slice(q);
        self.measured_v.copy_from_slice(v);
        let msg = joint_state(&self.names, stamp, &self.measured_q, &self.measured_v, self.sim.applied_torque().as_slice());
        if let Some(b) = &mut self.bench {
            let at = b.ns(Instant::now());
            b.stats.sent(self.step, at);
        }
        self.diag.sent(self.step);
        if let Err(e) = self.joint_states.send(Exact(msg)) {
            rosrust::ros_warn_throttle!(5.0, "{}: cannot publish /joint_states: {}", NODE, e);
        }
        // Nobody listening: skip it (a send wakes the publisher's thread).
        if self.clock_pub.subscriber_count() > 0 {
            if let Err(e) = self.clock_pub.send(Clock { clock: stamp }) {
                rosrust::ros_warn_throttle!(5.0, "{}: cannot publish /clock: {}", NODE, e);
            }
        }
        let force = self.sim.external_force(self.state.t);
        let (sim, model, q) = (&mut self.sim, &self.model, self.state.q.as_slice());
        self.arrow.update(stamp, &force, || sim.frame_position(model, q).ok());
        if let (Some(c), Some(w)) = (&mut self.contact, self.sim.contact_wrench()) {
            let (sim, model, q) = (&mut self.sim, &self.model, self.state.q.as_slice());
            c.update(stamp, &w, || sim.frame_position(model, q).ok());
        }
    }

    /// A force from `/wrench`, if one arrived, or from dynamic_reconfigure.
    fn take_wrench(&mut self) {
        if let Some(f) = self.wrench.take(&mut self.health.inputs) {
            match self.sim.set_constant_force(f) {
                Ok(()) => {
                    rosrust::ros_info!("{}: external force {:?} N from /wrench at t = {:.3} s", NODE, f, self.state.t);
                    self.settings.follow(f, &self.sim.config);
                }
                Err(e) => {
                    rosrust::ros_warn!("{}: /wrench refused: {}", NODE, e);
                }
            }
        }
        let (sim, model, t) = (&mut self.sim, &self.model, self.state.t);
        let current = sim.config.clone();
        let changes = self.settings.poll(&current, |next| match sim.set_config(model, next) {
            Ok(()) => {
                rosrust::ros_info!(
                    "{}: imperfections from dynamic_reconfigure at t = {:.3} s: {:?}",
                    NODE,
                    t,
                    sim.config.imperfections(model.nv).ok()
                );
                (sim.config.clone(), None)
            }
            Err(e) => (sim.config.clone(), Some(format!("imperfections refused, the simulator keeps its own: {e}"))),
        });
        for r in changes.refused {
            rosrust::ros_err!("{}: {}; the value in force stays", NODE, r);
            self.health.params_refused.push(r);
        }
        if let Some(f) = changes.force {
            match self.sim.set_constant_force(f) {
                Ok(()) => {
                    rosrust::ros_info!("{}: external force {:?} N from dynamic_reconfigure at t = {:.3} s", NODE, f, self.state.t);
                }
                Err(e) => {
                    rosrust::ros_warn!("{}: force refused: {}", NODE, e);
                }
            }
        }
    }

    /// One step under `self.tau`. A step that would give a non-finite
    /// state is refused by the simulator (`Simulator::try_step`), and one
    /// that would give a state beyond the sanity bounds
    /// (`~max_joint_position`, `~max_joint_velocity`: finite, but no arm's,
    /// and a state it could not come back from) by the node: q and q̇ are
    /// kept, the clock goes on by dt, the refusal is logged (throttled) and
    /// counted, and the run goes on. Allocation-free.
    fn advance(&mut self) -> Result<(), String> {
        self.guard.before(&self.state);
        let outcome = self
            .sim
            .try_step(&self.model, &mut self.state, &self.tau)
            .map_err(|e| format!("step {} (t = {:.3} s): {e}", self.step, self.state.t))?;
        if let StepOutcome::Refused(_) = outcome {
            // The simulator kept the state; the clock goes on.
            self.state.t += self.sim.config.dt;
        }
        let refused = self.guard.after(&outcome, &mut self.state);
        if let Some(why) = refused {
            let msg = format!("step {} (t = {:.3} s) refused, the state kept: {why}", self.step, self.state.t);
            rosrust::ros_warn_throttle!(1.0, "{}: {}", NODE, msg);
            self.health.refused_steps += 1;
            self.health.last_refused_step = Some(msg);
        } else if self.sim.actuators().last_tick().saturated {
            rosrust::ros_warn_throttle!(
                5.0,
                "{}: t = {:.3} s: commanded torque saturated by the actuators (torque_limits {}: {:?} N·m); counted in ~status",
                NODE,
                self.state.t,
                self.sim.config.torque_limits,
                self.sim.actuators().limits()
            );
        }
        self.step += 1;
        Ok(())
    }

    /// Publishes `~status` (latched JSON): `event`, the step and time, the
    /// refusals and the actuators' saturation.
    fn status(&mut self, event: &str, opts: &Options) {
        self.reported = self.counts();
        let json = serde_json::json!({
            "event": event,
            "step": self.step,
            "t": self.state.t,
            "mode": match opts.mode { Mode::Lockstep => "lockstep", Mode::Realtime => "realtime" },
            "torque_limits": self.sim.config.torque_limits.to_string(),
            "holding": self.health.holding,
            "refused_steps": self.health.refused_steps,
            "last_refused_step": self.health.last_refused_step,
            "commands_refused": self.health.commands,
            "inputs_refused": self.health.inputs,
            "params_refused": self.health.params_refused,
            "actuators": self.sim.actuators().stats(),
            "realtime_priority": self.health.realtime.scheduling_text(),
            "memory_locked": self.health.realtime.memory_text(),
        });
        if let Err(e) = self.status.send(StringMsg { data: json.to_string() }) {
            rosrust::ros_warn_throttle!(5.0, "{}: cannot publish ~status: {}", NODE, e);
        }
    }

    fn counts(&self) -> (u64, u64, u64, u64, bool, usize) {
        let sat: u64 = self.sim.actuators().stats().saturated_steps.iter().sum();
        (
            self.health.commands.total,
            self.health.inputs.total,
            self.health.refused_steps,
            sat,
            self.health.holding,
            self.health.params_refused.len(),
        )
    }

    /// Event `health` at most every `~status_period` s when a count changed.
    fn status_if_changed(&mut self, opts: &Options) {
        if self.periodic.due() && self.counts() != self.reported {
            self.status("health", opts);
        }
    }

    /// Takes a `/command`; false (with a throttled warning) if refused.
    fn take_command(&mut self, msg: &JointState) -> bool {
        match self.command.update(&self.names, &msg.name, &msg.position, &msg.velocity, &msg.effort) {
            Ok(()) => true,
            Err(e) => {
                rosrust::ros_warn_throttle!(1.0, "{}: /command refused: {}", NODE, e);
                self.health.commands.record(e.kind.as_str(), &e.detail);
                false
            }
        }
    }

    /// The bench: a command stamped `stamp` (taken) arrived at `at`.
    fn answered(&mut self, stamp: &rosrust::Time, at: Instant) {
        let Some(k) = self.clock.step_of_stamp(nanos(stamp)) else { return };
        self.diag.answered(k, at);
        if let Some(b) = &mut self.bench {
            let at = b.ns(at);
            b.stats.answered(k, at);
        }
    }

    /// The bench: the step from the current state starts, `lateness` after
    /// its deadline.
    fn step_starts(&mut self, lateness: Duration) {
        self.diag.step_starts(self.step, lateness);
        if let Some(b) = &mut self.bench {
            b.stats.step_starts(self.step, u64::try_from(lateness.as_nanos()).unwrap_or(u64::MAX));
        }
    }

    /// `/diagnostics` when due, the watchdog in the state `watch`.
    fn diagnostics(&mut self, watch: Watch) {
        let h = &self.health;
        let refusals = SimRefusals {
            commands: &h.commands,
            inputs: &h.inputs,
            steps: (h.refused_steps, h.last_refused_step.as_deref()),
            params: &h.params_refused,
        };
        self.diag.publish_if_due(&self.sim, &self.names, refusals, watch);
    }

    fn commanded_torque(&mut self) {
        self.command.torque(&self.impedance, self.state.q.as_slice(), self.state.v.as_slice(), &mut self.tau);
    }
}

/// Lockstep: state k out, the command answering it in, one step.
/// Returns the wall-clock time of the run.
fn lockstep(s: &mut Sim, opts: &Options, commands: &mut Commands) -> Result<Duration, String> {
    let mut said = false;
    while rosrust::is_ok() && (s.joint_states.subscriber_count() < opts.min_subscribers || commands.publisher_count() < 1) {
        if !said {
            rosrust::ros_info!(
                "{}: lockstep: waiting for {} /joint_states subscriber(s) and a /command publisher",
                NODE,
                opts.min_subscribers
            );
            said = true;
        }
        s.diagnostics(Watch::Lockstep { waiting: 0.0, resend_timeout: opts.resend_timeout.as_secs_f64(), starting: true });
        std::thread::sleep(Duration::from_millis(10));
    }
    rosrust::ros_info!("{}: lockstep run started", NODE);
    let started = Instant::now();
    let mut last_report = Instant::now();
    while rosrust::is_ok() {
        s.take_wrench();
        s.publish();
        s.status_if_changed(opts);
        s.diagnostics(Watch::Lockstep { waiting: 0.0, resend_timeout: opts.resend_timeout.as_secs_f64(), starting: false });
        if opts.steps.is_some_and(|n| s.step >= n) {
            break;
        }
        let stamp = s.clock.stamp_nanos(s.step);
        let mut sent = Instant::now();
        let first_sent = sent;
        let answered = loop {
            if !rosrust::is_ok() {
                break false;
            }
            match commands.recv(opts.spin, Duration::from_millis(20)) {
                Some(msg) => {
                    let at = Instant::now();
                    // Answers to an earlier state (a resend) are stale.
                    if nanos(&msg.header.stamp) == stamp && s.take_command(&msg) {
                        s.answered(&msg.header.stamp, at);
                        break true;
                    }
                }
                None => {
                    let waiting = first_sent.elapsed().as_secs_f64();
                    s.diagnostics(Watch::Lockstep { waiting, resend_timeout: opts.resend_timeout.as_secs_f64(), starting: false });
                    if sent.elapsed() >= opts.resend_timeout {
                        rosrust::ros_warn_throttle!(
                            2.0,
                            "{}: no /command answering t = {:.3} s yet; sending the state again",
                            NODE,
                            s.state.t
                        );
                        let stamp = s.stamp();
                        let msg = joint_state(&s.names, stamp, &s.measured_q, &s.measured_v, s.sim.applied_torque().as_slice());
                        let _ = s.joint_states.send(Exact(msg));
                        sent = Instant::now();
                    }
                }
            }
        };
        if !answered {
            break;
        }
        s.step_starts(Duration::ZERO);
        s.commanded_torque();
        s.advance()?;
        if opts.real_time_factor > 0.0 {
            sleep_until(started + secs(s.state.t / opts.real_time_factor));
        }
        if last_report.elapsed() >= Duration::from_secs(5) {
            let rate = s.step as f64 / started.elapsed().as_secs_f64();
            rosrust::ros_info!("{}: t = {:.3} s, {:.0} steps/s", NODE, s.state.t, rate);
            last_report = Instant::now();
        }
    }
    let elapsed = started.elapsed();
    let wall = elapsed.as_secs_f64();
    rosrust::ros_info!(
        "{}: lockstep: {} steps in {:.3} s of wall clock ({:.0} steps/s)",
        NODE,
        s.step,
        wall,
        s.step as f64 / wall.max(1e-9)
    );
    Ok(elapsed)
}

/// Realtime: steps on the wall clock, the latest command held, the
/// watchdog holding the arm when commands stop. Returns the wall-clock
/// time of the run.
fn realtime(s: &mut Sim, opts: &Options, commands: &mut Commands) -> Result<Duration, String> {
    let period = secs(s.sim.config.dt);
    let origin = Instant::now();
    let mut start = origin;
    let mut deadline = origin;
    let mut base_step = 0u64;
    let mut watchdog = Watchdog::new(opts.watchdog_timeout);
    let mut holding = true;
    rosrust::ros_info!("{}: realtime run at {:.0} Hz", NODE, 1.0 / s.sim.config.dt);
    s.publish();
    while rosrust::is_ok() && opts.steps.is_none_or(|n| s.step < n) {
        let lateness = Instant::now().saturating_duration_since(deadline);
        take_commands(s, commands, &mut watchdog, origin, None);
        s.step_starts(lateness);
        s.take_wrench();
        if watchdog.is_fresh(origin.elapsed().as_secs_f64()) {
            if holding {
                rosrust::ros_info!("{}: commands coming in at t = {:.3} s", NODE, s.state.t);
                holding = false;
                s.health.holding = false;
            }
            s.commanded_torque();
        } else {
            if !holding {
                rosrust::ros_warn!(
                    "{}: no /command for {} s at t = {:.3} s: holding the arm (gravity compensation + damping)",
                    NODE,
                    opts.watchdog_timeout,
                    s.state.t
                );
                holding = true;
                s.health.holding = true;
            }
            let (sim, model, state, tau) = (&mut s.sim, &s.model, &s.state, &mut s.tau);
            sim.hold_torque(model, state, opts.watchdog_damping, tau).map_err(|e| format!("hold torque: {e}"))?;
        }
        s.advance()?;
        s.publish();
        s.status_if_changed(opts);
        let age = watchdog.age(origin.elapsed().as_secs_f64());
        s.diagnostics(Watch::Commands { age, timeout: opts.watchdog_timeout, holding });
        deadline = start + period.mul_f64((s.step - base_step) as f64);
        let now = Instant::now();
        if now > deadline + period * 50 {
            rosrust::ros_warn_throttle!(
                5.0,
                "{}: {:.0} ms behind the wall clock; catching up from now",
                NODE,
                (now - deadline).as_secs_f64() * 1e3
            );
            start = now;
            base_step = s.step;
        } else {
            take_commands(s, commands, &mut watchdog, origin, Some(deadline));
        }
    }
    Ok(origin.elapsed())
}

/// Takes the commands that arrive until `until` (None: those already
/// here), each timed as it arrives and feeding the watchdog.
fn take_commands(s: &mut Sim, commands: &mut Commands, watchdog: &mut Watchdog, origin: Instant, until: Option<Instant>) {
    loop {
        let wait = until.map_or(Duration::ZERO, |t| t.saturating_duration_since(Instant::now()));
        let Some(msg) = commands.recv(Duration::ZERO, wait) else { return };
        let at = Instant::now();
        if s.take_command(&msg) {
            watchdog.feed(origin.elapsed().as_secs_f64());
            s.answered(&msg.header.stamp, at);
        }
    }
}

fn run() -> Result<(), String> {
    let params = private_params()?;
    let mut params_refused = Vec::new();
    for (name, value) in &params {
        if !SIM_SETTINGS.contains(&name.as_str()) && !options::is_option(Node::Sim, name) && !is_threshold(name) {
            let msg = format!(
                "unknown parameter `{name}` ({value:?}) refused (known: {} {} {})",
                SIM_SETTINGS.join(" "),
                options::names(Node::Sim).join(" "),
                threshold_names()
            );
            rosrust::ros_err!("{}: {}", NODE, msg);
            params_refused.push(msg);
        }
    }
    let mut settings: Vec<(&str, &str)> = Vec::new();
    for (name, value) in &params {
        if !SIM_SETTINGS.contains(&name.as_str()) {
            continue;
        }
        match value {
            Ok(v) => settings.push((name.as_str(), v.as_str())),
            Err(e) => {
                let msg = format!("`{name}` refused: {e}");
                rosrust::ros_err!("{}: {}", NODE, msg);
                params_refused.push(msg);
            }
        }
    }
    let (mut setup, refused) = SimSetup::from_settings(settings.iter().copied());
    for e in refused {
        let msg = format!("parameter refused, default kept: {e}");
        rosrust::ros_err!("{}: {}", NODE, msg);
        params_refused.push(msg);
    }
    let urdf_file = params.get("urdf_file").and_then(|v| v.as_ref().ok()).cloned();
    let (model, urdf) = load_robot(urdf_file.as_deref(), setup.urdf.as_deref(), &setup.lock_joints, NODE)?;
    for e in setup.fit(&model) {
        rosrust::ros_err!("{}: {}", NODE, e);
    }
    let opts = read_options(&params, setup.sim.dt, &mut params_refused);
    let realtime_request = super::realtime::request(&params, NODE, &mut params_refused);
    let diag = SimDiagnostics::new(&model.name, thresholds(&params, NODE, &mut params_refused), setup.sim.dt)?;
    // The arm's actuators saturate by default in realtime mode (a real
    // arm's), not in lockstep (the lab's runs, equal to the offline runner).
    if opts.mode == Mode::Realtime && !params.contains_key("torque_limits") {
        if let Err(e) = setup.set_value("torque_limits", "urdf") {
            rosrust::ros_err!("{}: torque limits: {}", NODE, e);
        }
    }
    let frame = model.frame_id(&setup.frame).map_err(|e| e.to_string())?;
    // The engine (`~engine`): MuJoCo loads the URDF the model was built from
    // and refuses, naming the robot, one it cannot load.
    let source = RobotSource { urdf: &urdf, lock_joints: &setup.lock_joints, scene: &setup.scene };
    let sim = Simulator::with_robot(&model, frame, setup.sim.clone(), source).map_err(|e| e.to_string())?;
    let impedance = setup.impedance(model.nv).map_err(|e| e.to_string())?;
    let clock = StepClock::new(setup.sim.dt).map_err(|e| e.to_string())?;
    rosrust::ros_info!(
        "{}: {:?}, exercise {}, q0 {:?}, dt {} s, force {:?} N for t > {} s, kp {:?}, kd {:?}{}",
        NODE,
        opts.mode,
        setup.exercise.as_deref().unwrap_or("(none)"),
        setup.q0,
        setup.sim.dt,
        setup.sim.ext_force,
        setup.sim.ext_force_start,
        impedance.kp.as_slice(),
        impedance.kd.as_slice(),
        opts.steps.map(|n| format!(", {n} steps")).unwrap_or_default()
    );

    let joint_states = Publisher::<Exact<JointState>>::new("/joint_states", 1000, opts.transport)?;
    let clock_pub = rosrust::publish::<Clock>("/clock", 10).map_err(|e| format!("cannot advertise /clock: {e}"))?;
    let arrow = ArrowDisplay::new(opts.display_rate)?;
    let mut commands = Commands::new("/command", check_joint_state, opts.transport)?;
    let wrench = WrenchInput::new(NODE, opts.max_wrench, opts.transport)?;
    let mut status = rosrust::publish::<StringMsg>("~status", 10).map_err(|e| format!("cannot advertise ~status: {e}"))?;
    status.set_latching(true);

    let contact = match sim.contact_wrench() {
        Some(_) => Some(ContactDisplay::new(&setup.scene, opts.display_rate)?),
        None => None,
    };
    let n = model.nv;
    let names = model.joint_names().to_vec();
    let guard = StepGuard::new(opts.bounds, &names);
    let mut s = Sim {
        state: SimState::at_rest(&setup.q0),
        model,
        names,
        sim,
        impedance,
        clock,
        command: JointCommand::zeros(n),
        tau: vec![0.0; n],
        measured_q: vec![0.0; n],
        measured_v: vec![0.0; n],
        step: 0,
        joint_states,
        clock_pub,
        arrow,
        wrench,
        settings: SimSettings::new(NODE, setup.sim.ext_force, opts.max_wrench, &setup.sim, n)?,
        bench: opts.stats_file.clone().map(|path| Bench::new(path, setup.sim.dt, opts.steps)),
        status,
        periodic: Every::hz(1.0 / opts.status_period),
        health: SimHealth { params_refused, holding: opts.mode == Mode::Realtime, ..Default::default() },
        guard,
        reported: (0, 0, 0, 0, false, 0),
        contact,
        diag,
    };
    // Everything that starts a thread has started: the loop thread alone
    // gets the real-time policy.
    s.health.realtime = super::realtime::enter(realtime_request, NODE);
    s.diag.set_realtime(s.health.realtime.clone());
    s.status("started", &opts);
    let result = match opts.mode {
        Mode::Lockstep => lockstep(&mut s, &opts, &mut commands),
        Mode::Realtime => realtime(&mut s, &opts, &mut commands),
    };
    let non_finite = non_finite_states(&s);
    if let (Some(b), Ok(wall)) = (&mut s.bench, &result) {
        let wall = wall.as_secs_f64();
        let stats = serde_json::json!({
            "node": NODE,
            "mode": match opts.mode { Mode::Lockstep => "lockstep", Mode::Realtime => "realtime" },
            "dt": s.sim.config.dt,
            "steps": s.step,
            "sim_time_s": s.state.t,
            "wall_s": wall,
            "steps_per_s": s.step as f64 / wall.max(1e-9),
            "cycles": b.stats.summary(),
            "refused_steps": s.health.refused_steps,
            "commands_refused": s.health.commands,
            "inputs_refused": s.health.inputs,
            "torque_limits": s.sim.config.torque_limits.to_string(),
            "actuators": s.sim.actuators().stats(),
            "non_finite_states": non_finite,
            "realtime_priority": s.health.realtime.scheduling_text(),
            "memory_locked": s.health.realtime.memory_text(),
        });
        write_stats(&b.path, &stats, NODE);
    }
    s.status(if result.is_ok() { "done" } else { "failed" }, &opts);
    let result = result.map(|_| ());
    if opts.steps.is_some() && result.is_ok() {
        rosrust::ros_info!("{}: done after {} steps (t = {:.3} s)", NODE, s.step, s.state.t);
        // Let the last messages leave before the publishers go.
        std::thread::sleep(Duration::from_millis(300));
    }
    result
}

/// The diagnostics' threshold parameters, space separated.
fn threshold_names() -> String {
    crate::node::diagnostics::THRESHOLDS.iter().map(|t| t.name).collect::<Vec<_>>().join(" ")
}

/// Entries of the current state that are not finite (0 by construction:
/// a step that would give one is refused; the stats say so).
fn non_finite_states(s: &Sim) -> usize {
    s.state.q.iter().chain(s.state.v.iter()).filter(|x| !x.is_finite()).count()
}

/// Runs the node: initialises rosrust as `sim_node`, simulates until the
/// run ends or the node is shut down, and exits non-zero on a fatal error
/// (logged). The binary `sim_node` is this call.
pub fn main() -> ExitCode {
    node_main(NODE, run)
}
