//! The locosim interface without ROS types: matching joint states by name,
//! and the markers the nodes draw (`/ee_ref`, `/arrow`), as plain data. The
//! ROS nodes only convert these to and from messages.
//!
//! Also what the nodes do with messages that is not ROS-specific:
//!
//! * [`StepClock`] — simulated time in message stamps: a stamp is step k
//!   times dt in whole nanoseconds, and the time read back from it is the
//!   simulator's own `t` (dt added k times from 0), bit for bit, so a
//!   controller across a topic computes what the offline runner computes.
//! * [`JointCommand`] — a `/command` joint state (q_des, q̇_des, τ_ffwd,
//!   matched by name, empty fields meaning zero) and the impedance torque.
//! * [`ControlEndpoint`] — the controller node's work for one joint-state
//!   message: match, check, time, tick the [`ControlSession`]; a repeat of
//!   the last state is answered with the same torques without ticking again.
//! * [`LiveConfig`] — the controller node's parameters as `NAME = VALUE`
//!   settings turned into an [`ExperimentConfig`], each bad one refused on
//!   its own with a message naming it.
//! * [`InputError`] / [`InputKind`] — what a refused message was (empty,
//!   missing, unknown or repeated joint, a short field, NaN/Inf, beyond the
//!   [`StateBounds`]), counted by class in a node's `~status`
//!   ([`Refusals`]); [`check_wrench`] for `/wrench` (`~max_wrench`).
//! * [`apply_setting`] — the one validation path of a setting changed
//!   while running (parse, then the whole configuration checked).
//! * [`StaleWatch`] — the controller's watchdog on its states
//!   (`~state_timeout`); [`ControlEndpoint::restart_on_next_state`] resumes
//!   bumplessly from the state that comes back.
//! * [`CycleStats`] — the simulator node's timing for the speed bench
//!   (`~stats_file`): state-to-command latency and missed cycles, without
//!   allocating while it records.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::experiment::{ControlSession, ExperimentConfig};
use crate::sim::{JointImpedance, SimState, StepOutcome};

/// The class of a refused input, for the nodes' counters in `~status`
/// (each refusal also carries a message naming the problem).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum InputKind {
    /// No names and no values at all.
    Empty,
    /// A model joint absent from the message.
    MissingJoint,
    /// A name given twice.
    DuplicateJoint,
    /// A name the model does not have, where a model joint is missing.
    UnknownJoint,
    /// A field whose length is not the name list's.
    ShortField,
    /// A NaN or infinite value.
    NonFinite,
    /// A joint position or velocity beyond the sanity bounds.
    BeyondBound,
    /// The controller failed on an otherwise good state.
    ControllerFailed,
}

impl InputKind {
    /// The name used in `~status` counters and logs.
    pub fn as_str(self) -> &'static str {
        match self {
            InputKind::Empty => "empty_message",
            InputKind::MissingJoint => "missing_joint",
            InputKind::DuplicateJoint => "duplicate_joint",
            InputKind::UnknownJoint => "unknown_joint",
            InputKind::ShortField => "short_field",
            InputKind::NonFinite => "non_finite",
            InputKind::BeyondBound => "beyond_sanity_bound",
            InputKind::ControllerFailed => "controller_failed",
        }
    }
}

/// A refused message: its class and what was wrong, by name.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The class (a `~status` counter).
    pub kind: InputKind,
    /// What was wrong, naming the joint, field or value.
    pub detail: String,
}

impl InputError {
    fn new(kind: InputKind, detail: String) -> Self {
        Self { kind, detail }
    }
}

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.detail, self.kind.as_str())
    }
}

impl std::error::Error for InputError {}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Error::InvalidInput(e.to_string())
    }
}

/// Where each model joint sits in a message's name list.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointMap {
    names: Vec<String>,
    index: Vec<usize>,
}

impl JointMap {
    /// Matches `model_names` (coordinate order) in `msg_names`. Refused:
    /// an empty name list, a name given twice, an absent model joint (the
    /// error names it, and the names the model does not know, if any).
    /// Extra names beside all the model's joints are ignored (a gripper).
    pub fn new(model_names: &[String], msg_names: &[String]) -> Result<Self, InputError> {
        if msg_names.is_empty() {
            return Err(InputError::new(InputKind::Empty, "joint state has no joint names".into()));
        }
        for (i, n) in msg_names.iter().enumerate() {
            if msg_names[..i].contains(n) {
                return Err(InputError::new(InputKind::DuplicateJoint, format!("joint state names `{n}` twice")));
            }
        }
        let mut index = Vec::with_capacity(model_names.len());
        for n in model_names {
            match msg_names.iter().position(|m| m == n) {
                Some(i) => index.push(i),
                None => {
                    let unknown: Vec<&String> = msg_names.iter().filter(|m| !model_names.contains(m)).collect();
                    return Err(if unknown.is_empty() {
                        InputError::new(InputKind::MissingJoint, format!("joint state has no joint `{n}` (names: {msg_names:?})"))
                    } else {
                        InputError::new(InputKind::UnknownJoint, format!("joint state has no joint `{n}` and unknown joint(s) {unknown:?}"))
                    });
                }
            }
        }
        Ok(Self { names: msg_names.to_vec(), index })
    }

    /// Whether a message with `msg_names` can reuse this map.
    pub fn matches(&self, msg_names: &[String]) -> bool {
        self.names == msg_names
    }

    /// `dst[i] = src[index[i]]`: the message's values in model order. A
    /// message field shorter than the name list is an error naming it.
    pub fn gather(&self, what: &str, src: &[f64], dst: &mut [f64]) -> Result<(), InputError> {
        if src.len() != self.names.len() {
            return Err(InputError::new(
                InputKind::ShortField,
                format!("joint state `{what}` has {} entries for {} names", src.len(), self.names.len()),
            ));
        }
        for (d, &i) in dst.iter_mut().zip(&self.index) {
            let v = src[i];
            if !v.is_finite() {
                return Err(InputError::new(InputKind::NonFinite, format!("joint state `{what}` of `{}` is {v}", self.names[i])));
            }
            *d = v;
        }
        Ok(())
    }
}

/// Sanity bounds on a joint state, far beyond any arm: a state beyond them
/// is a broken publisher, not a pose, and is refused (not clamped).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateBounds {
    /// |q| limit (rad or m).
    pub max_joint_position: f64,
    /// |q̇| limit (rad/s or m/s).
    pub max_joint_velocity: f64,
}

impl StateBounds {
    /// 100 rad (16 turns; the UR5 turns ±2π, the lab's 3.6 winds a joint
    /// 19 rad) and 1000 rad/s (the UR5 does 3.2; the lab's 3.2-random
    /// reaches 108).
    pub const DEFAULT: StateBounds = StateBounds { max_joint_position: 100.0, max_joint_velocity: 1000.0 };

    /// Bounds, each finite and > 0 (the error names the bad one).
    pub fn new(max_joint_position: f64, max_joint_velocity: f64) -> Result<Self> {
        for (name, x) in [("max_joint_position", max_joint_position), ("max_joint_velocity", max_joint_velocity)] {
            if !(x.is_finite() && x > 0.0) {
                return Err(Error::Config(format!("`{name}` = {x} must be finite and > 0")));
            }
        }
        Ok(Self { max_joint_position, max_joint_velocity })
    }

    /// Checks q and q̇ (model order, names for the message).
    pub fn check(&self, names: &[String], q: &[f64], v: &[f64]) -> Result<(), InputError> {
        for (what, xs, max) in [("position", q, self.max_joint_position), ("velocity", v, self.max_joint_velocity)] {
            for (i, &x) in xs.iter().enumerate() {
                if x.abs() > max {
                    let name = names.get(i).map_or("?", |s| s.as_str());
                    return Err(InputError::new(
                        InputKind::BeyondBound,
                        format!("joint state `{what}` of `{name}` = {x:e} is beyond the sanity bound ±{max} (~max_joint_{what})"),
                    ));
                }
            }
        }
        Ok(())
    }
}

impl Default for StateBounds {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A node's simulator step, guarded: the simulator refuses a step that
/// would not be finite ([`StepOutcome::Refused`]), and this refuses one that
/// would leave the sanity bounds, putting q and q̇ back to where the step
/// started. Either way the node reports the refusal and goes on. The
/// buffers are allocated once, in [`StepGuard::new`].
#[derive(Debug, Clone)]
pub struct StepGuard {
    bounds: StateBounds,
    names: Vec<String>,
    q: Vec<f64>,
    v: Vec<f64>,
}

impl StepGuard {
    /// A guard for an arm with joints `names` (model order).
    pub fn new(bounds: StateBounds, names: &[String]) -> Self {
        Self { bounds, names: names.to_vec(), q: vec![0.0; names.len()], v: vec![0.0; names.len()] }
    }

    /// Before the step: remembers q and q̇.
    pub fn before(&mut self, state: &SimState) {
        self.q.copy_from_slice(state.q.as_slice());
        self.v.copy_from_slice(state.v.as_slice());
    }

    /// After the step: None if it stands; else why it was refused (what
    /// would not be finite, or which joint would leave the bounds, by
    /// name), with a state beyond the bounds put back to the one
    /// [`StepGuard::before`] remembered (the clock is left as the step set
    /// it).
    pub fn after(&self, outcome: &StepOutcome, state: &mut SimState) -> Option<String> {
        match outcome {
            StepOutcome::Refused(why) => Some(format!("its {why} would not be finite")),
            StepOutcome::Stepped => match self.bounds.check(&self.names, state.q.as_slice(), state.v.as_slice()) {
                Ok(()) => None,
                Err(e) => {
                    state.q.as_mut_slice().copy_from_slice(&self.q);
                    state.v.as_mut_slice().copy_from_slice(&self.v);
                    Some(format!("it would give {}", e.detail.trim_start_matches("joint state ")))
                }
            },
        }
    }
}

/// Checks an external force from `/wrench` (N): finite, and |F| at most
/// `max_wrench`. The error names the value and the bound.
pub fn check_wrench(force: &[f64; 3], max_wrench: f64) -> Result<(), String> {
    if force.iter().any(|x| !x.is_finite()) {
        return Err(format!("/wrench force {force:?} is not finite"));
    }
    // Scaled, so that 1e300 N reads 1e300, not inf.
    let big = force.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let norm = if big > 0.0 { big * force.iter().map(|x| (x / big) * (x / big)).sum::<f64>().sqrt() } else { 0.0 };
    if !(norm <= max_wrench) {
        return Err(format!("/wrench force {force:?} (|F| = {norm:e} N) is above ~max_wrench = {max_wrench} N"));
    }
    Ok(())
}

/// An RGBA colour.
pub type Rgba = [f32; 4];

/// What a marker looks like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarkerShape {
    /// A sphere of diameter `scale[0]` at `points[0]`.
    Sphere,
    /// An arrow from `points[0]` to `points[1]`; scale = (shaft diameter,
    /// head diameter, head length).
    Arrow,
}

/// One marker, in `frame`.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSpec {
    /// Marker id within its namespace.
    pub id: i32,
    /// Namespace.
    pub ns: &'static str,
    /// Shape.
    pub shape: MarkerShape,
    /// Sphere centre, or arrow start and end (m).
    pub points: [Vector3<f64>; 2],
    /// Scale as in visualization_msgs/Marker.
    pub scale: [f64; 3],
    /// Colour.
    pub color: Rgba,
}

/// The frame markers are expressed in (locosim's `/vis` uses `world`).
pub const MARKER_FRAME: &str = "world";

/// `/ee_ref`: the actual end-effector position (red, id 0), the desired
/// one (blue, id 1), as locosim draws them (scale 0.1, alpha 0.5), and for
/// orientation tasks the desired frame's axes (x red, y green, z blue
/// arrows of 0.1 m from the desired position).
pub fn ee_markers(p: &Vector3<f64>, p_des: &Vector3<f64>, R_des: Option<&Matrix3<f64>>) -> Vec<MarkerSpec> {
    let mut out = vec![
        MarkerSpec { id: 0, ns: "ee", shape: MarkerShape::Sphere, points: [*p, *p], scale: [0.1; 3], color: [1.0, 0.0, 0.0, 0.5] },
        MarkerSpec { id: 1, ns: "ee", shape: MarkerShape::Sphere, points: [*p_des, *p_des], scale: [0.1; 3], color: [0.0, 0.0, 1.0, 0.5] },
    ];
    if let Some(R) = R_des {
        let colors: [Rgba; 3] = [[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]];
        for k in 0..3 {
            let tip = p_des + R.column(k) * 0.1;
            out.push(MarkerSpec {
                id: 2 + k as i32,
                ns: "ee_des_axes",
                shape: MarkerShape::Arrow,
                points: [*p_des, tip],
                scale: [0.01, 0.02, 0.02],
                color: colors[k],
            });
        }
    }
    out
}

/// `/arrow`: the external force as locosim draws it, a green arrow from the
/// end effector to p + F/100 (scale 0.02, 0.04, 0.02). None when F = 0.
pub fn force_arrow(p: &Vector3<f64>, force: &Vector3<f64>) -> Option<MarkerSpec> {
    if force.norm() == 0.0 {
        return None;
    }
    Some(MarkerSpec {
        id: 0,
        ns: "force",
        shape: MarkerShape::Arrow,
        points: [*p, p + force / 100.0],
        scale: [0.02, 0.04, 0.02],
        color: [0.0, 1.0, 0.0, 1.0],
    })
}

/// Longest run of additions [`StepClock`] does to reach a step; beyond it
/// a stamp is taken as plain seconds (a wall-clock stamp that happens to
/// fall on the grid would otherwise mean 10¹² additions).
pub const MAX_CLOCK_ADVANCE: u64 = 10_000_000;

/// Simulated time on a grid of steps of dt, as carried by message stamps.
///
/// The simulator's time after k steps is `t = 0 + dt + dt + …` (k
/// additions), which is not exactly `k·dt` and not a whole number of
/// nanoseconds. A stamp is therefore `k · dt_ns` (dt rounded to whole
/// nanoseconds), which identifies k exactly, and [`StepClock::time_of_stamp`]
/// returns the simulator's accumulated t for it. Stamps off the grid (from
/// another publisher) are read as plain seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct StepClock {
    dt: f64,
    dt_ns: i64,
    k: u64,
    t: f64,
}

impl StepClock {
    /// A clock with step `dt` (s, finite, ≥ 1 ns).
    pub fn new(dt: f64) -> Result<Self> {
        let dt_ns = (dt * 1e9).round();
        if !(dt.is_finite() && dt_ns >= 1.0 && dt_ns < i64::MAX as f64) {
            return Err(Error::Config(format!("`dt` = {dt} must be finite and at least 1 ns")));
        }
        Ok(Self { dt, dt_ns: dt_ns as i64, k: 0, t: 0.0 })
    }

    /// The step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The stamp of step k, in nanoseconds.
    pub fn stamp_nanos(&self, k: u64) -> i64 {
        (k as i64).saturating_mul(self.dt_ns)
    }

    /// The simulator's time after k steps: dt added k times to 0.
    pub fn time_of_step(&mut self, k: u64) -> f64 {
        if k < self.k {
            self.k = 0;
            self.t = 0.0;
        }
        while self.k < k {
            self.t += self.dt;
            self.k += 1;
        }
        self.t
    }

    /// The step a stamp is on, if it is on the grid (and near enough to be
    /// reached, see [`MAX_CLOCK_ADVANCE`]).
    pub fn step_of_stamp(&self, nanos: i64) -> Option<u64> {
        if nanos < 0 || nanos % self.dt_ns != 0 {
            return None;
        }
        let k = (nanos / self.dt_ns) as u64;
        let from = if k >= self.k { self.k } else { 0 };
        (k - from <= MAX_CLOCK_ADVANCE).then_some(k)
    }

    /// The time a stamp stands for: the simulator's t for a stamp on the
    /// grid, else the stamp in seconds.
    pub fn time_of_stamp(&mut self, nanos: i64) -> f64 {
        match self.step_of_stamp(nanos) {
            Some(k) => self.time_of_step(k),
            None => nanos as f64 / 1e9,
        }
    }
}

/// A joint-space command as locosim's ros_impedance_controller takes it on
/// `/command`: desired positions and velocities and feed-forward torques,
/// in model order.
#[derive(Debug, Clone, PartialEq)]
pub struct JointCommand {
    /// Desired joint positions q_des.
    pub q_des: Vec<f64>,
    /// Desired joint velocities q̇_des.
    pub v_des: Vec<f64>,
    /// Feed-forward torques τ_ffwd.
    pub tau_ffwd: Vec<f64>,
    map: Option<JointMap>,
    scratch: [Vec<f64>; 3],
}

impl JointCommand {
    /// All zeros, for `n` joints.
    pub fn zeros(n: usize) -> Self {
        Self {
            q_des: vec![0.0; n],
            v_des: vec![0.0; n],
            tau_ffwd: vec![0.0; n],
            map: None,
            scratch: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        }
    }

    /// Takes a command message: its fields matched to `model_names` by
    /// `names` (in any order; no names at all means model order), an empty
    /// `position`, `velocity` or `effort` meaning zeros. On error (a missing
    /// joint, a field of the wrong length, a non-finite value, a name given
    /// twice, a message with no names and no values) the previous command
    /// is kept and the error names the problem.
    pub fn update(
        &mut self,
        model_names: &[String],
        names: &[String],
        position: &[f64],
        velocity: &[f64],
        effort: &[f64],
    ) -> Result<(), InputError> {
        let n = model_names.len();
        if names.is_empty() && position.is_empty() && velocity.is_empty() && effort.is_empty() {
            return Err(InputError::new(InputKind::Empty, "command has no names and no values".into()));
        }
        let identity;
        let map = if names.is_empty() {
            identity = JointMap::new(model_names, model_names)?;
            &identity
        } else {
            if !self.map.as_ref().is_some_and(|m| m.matches(names)) {
                self.map = Some(JointMap::new(model_names, names)?);
            }
            self.map.as_ref().ok_or_else(|| InputError::new(InputKind::MissingJoint, "no joint map".into()))?
        };
        let fields = [("position", position), ("velocity", velocity), ("effort", effort)];
        for ((what, src), dst) in fields.iter().zip(self.scratch.iter_mut()) {
            dst.resize(n, 0.0);
            if src.is_empty() {
                dst.fill(0.0);
            } else {
                map.gather(what, src, dst)?;
            }
        }
        let [q, v, tau] = &mut self.scratch;
        std::mem::swap(&mut self.q_des, q);
        std::mem::swap(&mut self.v_des, v);
        std::mem::swap(&mut self.tau_ffwd, tau);
        Ok(())
    }

    /// τ = τ_ffwd + Kp(q_des − q) + Kd(q̇_des − q̇) into `out`.
    pub fn torque(&self, impedance: &JointImpedance, q: &[f64], v: &[f64], out: &mut [f64]) {
        impedance.torque(q, v, &self.q_des, &self.v_des, &self.tau_ffwd, out);
    }
}

/// Whether a tick was computed or the last one repeated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tick {
    /// A new state: the session ticked.
    New,
    /// The same stamp, q and q̇ as the last tick (a resent state): the
    /// torques are the last ones.
    Repeat,
}

/// The controller side of the `/joint_states` → `/command` loop: joint
/// states matched by name, checked, their stamps turned into the
/// simulator's time, and the [`ControlSession`] ticked.
pub struct ControlEndpoint {
    /// The controller, references and task state.
    pub session: ControlSession,
    clock: StepClock,
    map: Option<JointMap>,
    q: Vec<f64>,
    v: Vec<f64>,
    last_stamp: Option<i64>,
    last_q: Vec<f64>,
    last_v: Vec<f64>,
    t: f64,
    bounds: StateBounds,
    restart: bool,
}

impl ControlEndpoint {
    /// Serves `session`; stamps are read on the grid of its `dt`. States
    /// are checked against [`StateBounds::DEFAULT`].
    pub fn new(session: ControlSession) -> Result<Self> {
        let clock = StepClock::new(session.config.sim.dt)?;
        let n = session.model.nv;
        Ok(Self {
            session,
            clock,
            map: None,
            q: vec![0.0; n],
            v: vec![0.0; n],
            last_stamp: None,
            last_q: vec![0.0; n],
            last_v: vec![0.0; n],
            t: 0.0,
            bounds: StateBounds::DEFAULT,
            restart: false,
        })
    }

    /// The sanity bounds states are checked against.
    pub fn set_bounds(&mut self, bounds: StateBounds) {
        self.bounds = bounds;
    }

    /// The next accepted state restarts the controller from itself, as a
    /// switch does ([`ControlSession::reconfigure`] with the configuration
    /// in force): IK joint references and other internal states start from
    /// that state, so a controller whose states stopped (a simulator
    /// restarted, a link down) resumes without a jump.
    pub fn restart_on_next_state(&mut self) {
        self.restart = true;
    }

    /// One joint state (stamp in ns since 0, names, positions, velocities):
    /// the torques are then [`ControlEndpoint::torque`]. A message with a
    /// missing, unknown or repeated joint, a field of the wrong length, a
    /// non-finite value or a value beyond the sanity bounds is refused
    /// (nothing ticks); so is a failed tick.
    pub fn on_state(&mut self, stamp_nanos: i64, names: &[String], position: &[f64], velocity: &[f64]) -> Result<Tick, InputError> {
        if names.is_empty() && position.is_empty() && velocity.is_empty() {
            return Err(InputError::new(InputKind::Empty, "joint state has no names and no values".into()));
        }
        if !self.map.as_ref().is_some_and(|m| m.matches(names)) {
            self.map = None;
            self.map = Some(JointMap::new(self.session.model.joint_names(), names)?);
        }
        let map = self.map.as_ref().ok_or_else(|| InputError::new(InputKind::MissingJoint, "no joint map".into()))?;
        map.gather("position", position, &mut self.q)?;
        map.gather("velocity", velocity, &mut self.v)?;
        self.bounds.check(self.session.model.joint_names(), &self.q, &self.v)?;
        if self.last_stamp == Some(stamp_nanos) && self.last_q == self.q && self.last_v == self.v && !self.restart {
            return Ok(Tick::Repeat);
        }
        let failed = |e: Error| InputError::new(InputKind::ControllerFailed, format!("the controller failed on this state: {e}"));
        if self.restart {
            let config = self.session.config.clone();
            self.session.task.update(&self.session.model, &self.q, &self.v).map_err(failed)?;
            self.session.reconfigure(config).map_err(failed)?;
            self.restart = false;
        }
        let t = self.clock.time_of_stamp(stamp_nanos);
        self.last_stamp = None;
        self.session.tick(t, &self.q, &self.v).map_err(failed)?;
        self.t = t;
        self.last_stamp = Some(stamp_nanos);
        self.last_q.copy_from_slice(&self.q);
        self.last_v.copy_from_slice(&self.v);
        Ok(Tick::New)
    }

    /// The torques of the last tick, in model order.
    pub fn torque(&self) -> &[f64] {
        self.session.torque().as_slice()
    }

    /// The time of the last tick (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Joint positions of the last accepted state, model order.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Joint velocities of the last accepted state, model order.
    pub fn v(&self) -> &[f64] {
        &self.v
    }

    /// [`ControlSession::reconfigure`], and the stamp grid follows a new dt.
    pub fn reconfigure(&mut self, config: ExperimentConfig) -> Result<()> {
        self.switch_to(config, None)
    }

    /// [`ControlSession::reconfigure_with`] (a law of the caller's own), and
    /// the stamp grid follows a new dt.
    pub fn reconfigure_with(&mut self, config: ExperimentConfig, controller: Box<dyn crate::control::Controller>) -> Result<()> {
        self.switch_to(config, Some(controller))
    }

    fn switch_to(&mut self, config: ExperimentConfig, controller: Option<Box<dyn crate::control::Controller>>) -> Result<()> {
        let clock = if config.sim.dt != self.clock.dt() { Some(StepClock::new(config.sim.dt)?) } else { None };
        match controller {
            Some(c) => self.session.reconfigure_with(config, c)?,
            None => self.session.reconfigure(config)?,
        }
        if let Some(c) = clock {
            self.clock = c;
        }
        self.last_stamp = None;
        Ok(())
    }

    /// Moves the reference smoothly to (p, R) over `duration` s from the
    /// time of the last tick.
    pub fn set_target(&mut self, p: Vector3<f64>, R: Matrix3<f64>, duration: f64) -> Result<()> {
        self.session.set_target(self.t, p, R, duration)
    }
}

/// The controller's parameters, read again and again while it runs, as
/// `NAME = VALUE` settings: `exercise` (the preset to start from) and the
/// runner's `--set` names. [`LiveConfig::update`] builds the configuration
/// they describe whenever they change.
#[derive(Debug, Clone)]
pub struct LiveConfig {
    nv: usize,
    exercise: String,
    base: ExperimentConfig,
    accepted: BTreeMap<String, String>,
    seen: Option<BTreeMap<String, String>>,
    refused: BTreeSet<String>,
}

/// What changed settings give.
#[derive(Debug, Clone)]
pub struct ConfigUpdate {
    /// The configuration the settings describe (refused ones left out).
    pub config: ExperimentConfig,
    /// Refusals not reported by the last update, each naming the setting.
    pub refused: Vec<String>,
}

impl LiveConfig {
    /// Settings without an `exercise` use `default_exercise`, which must be
    /// a preset (or YAML file) that loads; the robot has `nv` joints.
    pub fn new(default_exercise: &str, nv: usize) -> Result<Self> {
        let base = ExperimentConfig::preset(default_exercise)?;
        Ok(Self { nv, exercise: default_exercise.to_string(), base, accepted: BTreeMap::new(), seen: None, refused: BTreeSet::new() })
    }

    /// The exercise the last configuration was built from.
    pub fn exercise(&self) -> &str {
        &self.exercise
    }

    /// None if `settings` are those of the last call; else the
    /// configuration: the exercise's preset (an unknown exercise is refused
    /// and the last good one used), then every other setting with a
    /// non-empty value, in name order. Each one that fails is refused on its
    /// own and keeps the value it last had (the preset's if it never had
    /// one), so a bad value changes nothing; a removed setting goes back to
    /// the preset's value.
    pub fn update(&mut self, settings: &BTreeMap<String, String>) -> Option<ConfigUpdate> {
        if self.seen.as_ref() == Some(settings) {
            return None;
        }
        self.seen = Some(settings.clone());
        let mut refused = BTreeSet::new();
        let mut config = None;
        if let Some(name) = settings.get("exercise").map(|s| s.trim()).filter(|s| !s.is_empty()) {
            match ExperimentConfig::preset(name) {
                Ok(c) => {
                    self.exercise = name.to_string();
                    config = Some(c);
                }
                Err(e) => {
                    refused.insert(format!("`exercise` = `{name}` refused: {e}"));
                }
            }
        }
        let mut config = match config {
            Some(c) => {
                self.base = c.clone();
                c
            }
            None => self.base.clone(),
        };
        let mut accepted = BTreeMap::new();
        for (name, value) in settings_in_order(settings) {
            let value = value.trim();
            if name == "exercise" || value.is_empty() {
                continue;
            }
            match apply_setting(&mut config, self.nv, name, value) {
                Ok(()) => {
                    accepted.insert(name.clone(), value.to_string());
                }
                Err(e) => {
                    refused.insert(format!("`{name}` = `{value}` refused: {e}"));
                    // The setting keeps the value it had.
                    if let Some(prev) = self.accepted.get(name) {
                        if apply_setting(&mut config, self.nv, name, prev).is_ok() {
                            accepted.insert(name.clone(), prev.clone());
                        }
                    }
                }
            }
        }
        self.accepted = accepted;
        let new = refused.difference(&self.refused).cloned().collect();
        self.refused = refused;
        Some(ConfigUpdate { config, refused: new })
    }
}

/// Settings in the order to apply them one by one with [`apply_setting`]:
/// `q0` first, then the others by name. Each is checked with the whole
/// configuration for the model's joints, so on an arm other than the
/// preset's (another joint count) a setting applied before `q0` would be
/// refused for the preset's q0.
pub fn settings_in_order(settings: &BTreeMap<String, String>) -> impl Iterator<Item = (&String, &String)> {
    let q0 = settings.iter().filter(|(n, _)| n.as_str() == "q0");
    q0.chain(settings.iter().filter(|(n, _)| n.as_str() != "q0"))
}

/// A node's robot cannot change while it runs: when `config` asks for
/// other `lock_joints` than the running model was built with (`locked`),
/// they are put back and the refusal, naming the setting, is returned.
pub fn keep_locked_joints(config: &mut ExperimentConfig, locked: &[String]) -> Option<String> {
    if config.lock_joints == locked {
        return None;
    }
    let msg = format!(
        "`lock_joints` = {:?} refused: the robot's joints cannot change while the node runs (it runs with {:?}); restart it to change them",
        config.lock_joints, locked
    );
    config.lock_joints = locked.to_vec();
    Some(msg)
}

/// Refused inputs, counted by class for a node's `~status`, with the last
/// message (each refusal is logged by the node too).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Refusals {
    /// All refusals.
    pub total: u64,
    /// By class (`non_finite`, `missing_joint`, `wrench_too_large`, …).
    pub by_class: BTreeMap<&'static str, u64>,
    /// The last refusal, naming what was wrong.
    pub last: Option<String>,
}

impl Refusals {
    /// Counts one refusal of `class`.
    pub fn record(&mut self, class: &'static str, message: &str) {
        self.total += 1;
        *self.by_class.entry(class).or_insert(0) += 1;
        if self.last.as_deref() != Some(message) {
            self.last = Some(message.to_string());
        }
    }
}

/// The controller's watchdog on its input (`~state_timeout`): stale when no
/// state was accepted for `timeout` s of wall clock since the last one
/// (never before the first). Times are seconds on one monotonic clock.
#[derive(Debug, Clone, PartialEq)]
pub struct StaleWatch {
    timeout: f64,
    last: Option<f64>,
    stale: bool,
    /// Stale periods so far.
    pub stale_periods: u64,
}

impl StaleWatch {
    /// A watch with `timeout` s (finite, > 0).
    pub fn new(timeout: f64) -> Result<Self> {
        if !(timeout.is_finite() && timeout > 0.0) {
            return Err(Error::Config(format!("`state_timeout` = {timeout} must be finite and > 0")));
        }
        Ok(Self { timeout, last: None, stale: false, stale_periods: 0 })
    }

    /// A state was accepted at `now`; true if that ends a stale period.
    pub fn fed(&mut self, now: f64) -> bool {
        self.last = Some(now);
        std::mem::replace(&mut self.stale, false)
    }

    /// True if at `now` the states have just gone stale.
    pub fn poll(&mut self, now: f64) -> bool {
        let gone = !self.stale && self.last.is_some_and(|t| now - t > self.timeout);
        if gone {
            self.stale = true;
            self.stale_periods += 1;
        }
        gone
    }

    /// Whether the states are stale.
    pub fn is_stale(&self) -> bool {
        self.stale
    }

    /// Seconds since the last accepted state at `now` (None before one).
    pub fn age(&self, now: f64) -> Option<f64> {
        self.last.map(|t| now - t)
    }
}

/// The one validation path of a controller setting (`NAME = VALUE`, the
/// runner's `--set` names), for the node's parameters and anything else
/// that changes settings while it runs: the value is parsed
/// ([`ExperimentConfig::set_value`]: NaN, Inf, a wrong count and an unknown
/// name are refused there) and the whole configuration checked with it for
/// `nv` joints ([`ExperimentConfig::validate`]: negative gains, joint gains
/// of the wrong length, `dt` ≤ 0 …). Only if both pass is `config`
/// changed; the error names the setting.
pub fn apply_setting(config: &mut ExperimentConfig, nv: usize, name: &str, value: &str) -> Result<()> {
    let mut trial = config.clone();
    trial.set_value(name, value)?;
    trial.validate(nv)?;
    *config = trial;
    Ok(())
}

/// How many recent sends [`CycleStats`] remembers: an answer to a state
/// older than this is counted as unmatched, not timed.
pub const CYCLE_STATS_WINDOW: usize = 64;

#[derive(Debug, Clone, Copy, Default)]
struct SentState {
    step: u64,
    at_ns: u64,
    sent: bool,
    answered: bool,
}

/// Timing of a loop that sends state k and is answered by a command for k
/// (the simulator node and the controller across a topic), for the speed
/// bench. Times are nanoseconds on one monotonic clock, from any origin.
///
/// Definitions (counting starts with the first state answered; steps
/// before it are warm-up, while the other side connects):
///
/// * **latency** of state k: the arrival of the first command answering k
///   minus the (first) send of state k;
/// * **missed command**: when step k starts (the step that should apply
///   the command answering state k), that command has not arrived, so the
///   step runs on an older one; an answer arriving later is still timed;
/// * **late cycle**: step k started more than one period after its
///   deadline;
/// * **missed cycle**: a step with a missed command, a late start, or both.
///
/// [`CycleStats::new`] allocates everything; recording never allocates.
/// Latencies beyond the capacity are counted (`not_kept`) but not kept.
#[derive(Debug, Clone)]
pub struct CycleStats {
    period_ns: u64,
    latencies_ns: Vec<u32>,
    not_kept: u64,
    recent: [SentState; CYCLE_STATS_WINDOW],
    started: bool,
    warmup_steps: u64,
    steps: u64,
    missed_commands: u64,
    late_cycles: u64,
    missed_cycles: u64,
    max_lateness_ns: u64,
    unmatched: u64,
}

/// What [`CycleStats`] measured; latencies in µs (None when none was
/// timed).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CycleSummary {
    /// Steps counted (after the warm-up).
    pub steps: u64,
    /// Steps before the first answered state.
    pub warmup_steps: u64,
    /// Latencies timed.
    pub answered: u64,
    /// Median latency (nearest rank).
    pub latency_p50_us: Option<f64>,
    /// 99th percentile latency (nearest rank).
    pub latency_p99_us: Option<f64>,
    /// Largest latency.
    pub latency_max_us: Option<f64>,
    /// Mean latency.
    pub latency_mean_us: Option<f64>,
    /// Steps that started without the command answering their state.
    pub missed_commands: u64,
    /// Steps that started more than one period after their deadline.
    pub late_cycles: u64,
    /// Steps with a missed command or a late start.
    pub missed_cycles: u64,
    /// The latest start of a step after its deadline (µs).
    pub max_lateness_us: f64,
    /// Commands for states not sent, or sent too long ago to be matched.
    pub unmatched: u64,
    /// Latencies timed beyond the capacity, left out of the percentiles.
    pub not_kept: u64,
}

impl CycleStats {
    /// Stats for a loop of period `period_s` keeping up to `capacity`
    /// latencies.
    pub fn new(period_s: f64, capacity: usize) -> Self {
        let period_ns = if period_s.is_finite() && period_s > 0.0 { (period_s * 1e9).min(u64::MAX as f64) as u64 } else { 0 };
        Self {
            period_ns,
            latencies_ns: Vec::with_capacity(capacity),
            not_kept: 0,
            recent: [SentState::default(); CYCLE_STATS_WINDOW],
            started: false,
            warmup_steps: 0,
            steps: 0,
            missed_commands: 0,
            late_cycles: 0,
            missed_cycles: 0,
            max_lateness_ns: 0,
            unmatched: 0,
        }
    }

    fn slot(&mut self, k: u64) -> &mut SentState {
        &mut self.recent[(k % CYCLE_STATS_WINDOW as u64) as usize]
    }

    /// State k went out at `at_ns` (a resend of k keeps the first time).
    pub fn sent(&mut self, k: u64, at_ns: u64) {
        let slot = self.slot(k);
        if !(slot.sent && slot.step == k) {
            *slot = SentState { step: k, at_ns, sent: true, answered: false };
        }
    }

    /// A command answering state k arrived at `at_ns`. Repeats are
    /// ignored.
    pub fn answered(&mut self, k: u64, at_ns: u64) {
        let slot = self.slot(k);
        if !(slot.sent && slot.step == k) {
            self.unmatched += 1;
            return;
        }
        if slot.answered {
            return;
        }
        slot.answered = true;
        let latency = at_ns.saturating_sub(slot.at_ns);
        self.started = true;
        if self.latencies_ns.len() < self.latencies_ns.capacity() {
            self.latencies_ns.push(latency.min(u32::MAX as u64) as u32);
        } else {
            self.not_kept += 1;
        }
    }

    /// Step k (from state k to k + 1) starts, `lateness_ns` after its
    /// deadline (0 when on time or not paced).
    pub fn step_starts(&mut self, k: u64, lateness_ns: u64) {
        if !self.started {
            self.warmup_steps += 1;
            return;
        }
        let slot = *self.slot(k);
        let missed = !(slot.sent && slot.step == k && slot.answered);
        let late = lateness_ns > self.period_ns;
        self.steps += 1;
        self.missed_commands += missed as u64;
        self.late_cycles += late as u64;
        self.missed_cycles += (missed || late) as u64;
        self.max_lateness_ns = self.max_lateness_ns.max(lateness_ns);
    }

    /// The figures (sorts the kept latencies in place; no allocation).
    pub fn summary(&mut self) -> CycleSummary {
        let lat = &mut self.latencies_ns;
        lat.sort_unstable();
        let us = |ns: u32| ns as f64 / 1e3;
        // Nearest rank: the smallest value with at least p of them at or below it.
        let rank = |p: f64| -> Option<f64> {
            let n = lat.len();
            (n > 0).then(|| us(lat[((p * n as f64).ceil() as usize).clamp(1, n) - 1]))
        };
        let mean = (!lat.is_empty()).then(|| lat.iter().map(|&x| x as f64).sum::<f64>() / lat.len() as f64 / 1e3);
        CycleSummary {
            steps: self.steps,
            warmup_steps: self.warmup_steps,
            answered: lat.len() as u64 + self.not_kept,
            latency_p50_us: rank(0.50),
            latency_p99_us: rank(0.99),
            latency_max_us: lat.last().map(|&x| us(x)),
            latency_mean_us: mean,
            missed_commands: self.missed_commands,
            late_cycles: self.late_cycles,
            missed_cycles: self.missed_cycles,
            max_lateness_us: self.max_lateness_ns as f64 / 1e3,
            unmatched: self.unmatched,
            not_kept: self.not_kept,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn joint_states_in_another_order_are_matched_by_name() {
        let model = names(&["a", "b", "c"]);
        let msg = names(&["c", "extra", "a", "b"]);
        let map = JointMap::new(&model, &msg).unwrap();
        let mut q = [0.0; 3];
        map.gather("position", &[3.0, 9.0, 1.0, 2.0], &mut q).unwrap();
        assert_eq!(q, [1.0, 2.0, 3.0]);
        assert!(map.matches(&msg));
        assert!(map.gather("position", &[1.0, 2.0], &mut q).is_err());
        assert!(map.gather("velocity", &[f64::NAN, 0.0, 0.0, 0.0], &mut q).is_err());
        let e = JointMap::new(&model, &names(&["a", "b"])).unwrap_err();
        assert!(e.to_string().contains("`c`"), "{e}");
    }

    #[test]
    fn empty_duplicate_unknown_and_missing_names_are_refused_by_class() {
        let model = names(&["a", "b", "c"]);
        let kind = |msg: &[&str]| JointMap::new(&model, &names(msg)).unwrap_err().kind;
        assert_eq!(kind(&[]), InputKind::Empty);
        assert_eq!(kind(&["a", "b", "c", "a"]), InputKind::DuplicateJoint);
        assert_eq!(kind(&["a", "b"]), InputKind::MissingJoint);
        let e = JointMap::new(&model, &names(&["a", "b", "bogus"])).unwrap_err();
        assert_eq!(e.kind, InputKind::UnknownJoint);
        assert!(e.detail.contains("`c`") && e.detail.contains("bogus"), "{e}");
        let map = JointMap::new(&model, &names(&["a", "b", "c"])).unwrap();
        let mut q = [0.0; 3];
        assert_eq!(map.gather("velocity", &[0.0, 1.0], &mut q).unwrap_err().kind, InputKind::ShortField);
        let e = map.gather("velocity", &[0.0, f64::INFINITY, 0.0], &mut q).unwrap_err();
        assert_eq!(e.kind, InputKind::NonFinite);
        assert!(e.detail.contains("`b`") && e.detail.contains("inf"), "{e}");
        // An empty command is refused and the previous one kept.
        let mut cmd = JointCommand::zeros(3);
        cmd.update(&model, &[], &[], &[], &[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(cmd.update(&model, &[], &[], &[], &[]).unwrap_err().kind, InputKind::Empty);
        assert_eq!(cmd.update(&model, &names(&["a", "a", "c"]), &[], &[], &[0.0; 3]).unwrap_err().kind, InputKind::DuplicateJoint);
        assert_eq!(cmd.tau_ffwd, vec![1.0, 2.0, 3.0]);
    }

    #[test]
    fn wrenches_above_the_bound_or_not_finite_are_refused_naming_the_value() {
        assert!(check_wrench(&[0.0, 0.0, 200.0], 500.0).is_ok());
        assert!(check_wrench(&[300.0, 0.0, 400.0], 500.0).is_ok(), "|F| = 500 exactly");
        let e = check_wrench(&[300.0, 0.0, 400.1], 500.0).unwrap_err();
        assert!(e.contains("max_wrench"), "{e}");
        // 1e300 N: its norm read without overflow.
        let e = check_wrench(&[1e300, 1e300, 0.0], 500.0).unwrap_err();
        assert!(e.contains("1.414") && e.contains("e300"), "{e}");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(check_wrench(&[0.0, bad, 0.0], 500.0).unwrap_err().contains("not finite"));
        }
        assert!(check_wrench(&[0.0; 3], f64::NAN).is_err(), "a NaN bound lets nothing through");
    }

    #[test]
    fn states_beyond_the_sanity_bounds_are_refused_and_the_last_torques_stay() {
        let cfg = ExperimentConfig::preset("2.1").unwrap();
        let mut ep = ControlEndpoint::new(ControlSession::new(ur5(), cfg.clone()).unwrap()).unwrap();
        let joints = ur5().joint_names().to_vec();
        let q0 = cfg.q0.clone();
        ep.on_state(0, &joints, &q0, &[0.0; 6]).unwrap();
        let tau = ep.torque().to_vec();
        let mut q = q0.clone();
        q[1] = 1e15;
        let e = ep.on_state(1_000_000, &joints, &q, &[0.0; 6]).unwrap_err();
        assert_eq!(e.kind, InputKind::BeyondBound);
        assert!(e.detail.contains("shoulder_lift_joint") && e.detail.contains("max_joint_position"), "{e}");
        let mut v = [0.0; 6];
        v[5] = -1001.0;
        let e = ep.on_state(1_000_000, &joints, &q0, &v).unwrap_err();
        assert!(e.detail.contains("wrist_3_joint") && e.detail.contains("max_joint_velocity"), "{e}");
        assert_eq!(ep.torque(), tau.as_slice());
        // Within the bounds (19 rad, as 3.6 winds a joint; 108 rad/s, as
        // 3.2-random spins one): accepted.
        q[1] = 19.0;
        v[5] = 108.0;
        assert_eq!(ep.on_state(1_000_000, &joints, &q, &v).unwrap(), Tick::New);
        // Tighter bounds refuse it; bad bounds are refused by name.
        ep.set_bounds(StateBounds::new(10.0, 1000.0).unwrap());
        assert_eq!(ep.on_state(2_000_000, &joints, &q, &v).unwrap_err().kind, InputKind::BeyondBound);
        let e = StateBounds::new(f64::NAN, 1.0).unwrap_err().to_string();
        assert!(e.contains("max_joint_position"), "{e}");
        assert!(StateBounds::new(1.0, -1.0).unwrap_err().to_string().contains("max_joint_velocity"));
        // Empty message.
        assert_eq!(ep.on_state(3_000_000, &[], &[], &[]).unwrap_err().kind, InputKind::Empty);
    }

    #[test]
    fn a_restart_on_the_next_state_resumes_as_a_fresh_start_from_that_state() {
        // 1.3 integrates IK joint references: after 2 s they have moved on,
        // so a simulator started again at q0 (t = 0) is a jump unless the
        // controller restarts from the state it gets.
        let cfg = ExperimentConfig::preset("1.3").unwrap();
        let mut exp = Experiment::new(ur5(), cfg.clone()).unwrap();
        let mut log = exp.new_log().unwrap();
        let mut ep = ControlEndpoint::new(ControlSession::new(ur5(), cfg.clone()).unwrap()).unwrap();
        let joints = exp.model().joint_names().to_vec();
        let clock = StepClock::new(1e-3).unwrap();
        for k in 0..2000u64 {
            let (q, v) = (exp.state.q.as_slice().to_vec(), exp.state.v.as_slice().to_vec());
            exp.step(&mut log).unwrap();
            ep.on_state(clock.stamp_nanos(k), &joints, &q, &v).unwrap();
        }
        let zeros = [0.0; 6];
        let mut fresh = ControlEndpoint::new(ControlSession::new(ur5(), cfg.clone()).unwrap()).unwrap();
        fresh.on_state(0, &joints, &cfg.q0, &zeros).unwrap();
        let mut stale = ControlEndpoint::new(ControlSession::new(ur5(), cfg.clone()).unwrap()).unwrap();
        for k in 0..2000u64 {
            stale.on_state(clock.stamp_nanos(k), &joints, ep.q(), ep.v()).unwrap();
        }
        stale.on_state(0, &joints, &cfg.q0, &zeros).unwrap();
        assert_ne!(stale.torque(), fresh.torque(), "without a restart the old IK state shows");
        ep.restart_on_next_state();
        assert_eq!(ep.on_state(0, &joints, &cfg.q0, &zeros).unwrap(), Tick::New);
        assert_eq!(ep.torque(), fresh.torque(), "restarted: the torques of a fresh start, bit for bit");
        // The next ones go on as the fresh endpoint's.
        let q1 = [0.001, -1.0, 1.0, 0.5, 0.0, 0.5];
        ep.on_state(1_000_000, &joints, &q1, &zeros).unwrap();
        fresh.on_state(1_000_000, &joints, &q1, &zeros).unwrap();
        assert_eq!(ep.torque(), fresh.torque());
    }

    #[test]
    fn settings_are_validated_on_one_path_and_refused_by_name() {
        let cfg = ExperimentConfig::preset("2.1").unwrap();
        for (name, value, says) in [
            ("kx", "nan", "`kx`"),
            ("kx", "inf", "`kx`"),
            ("dx", "-1", "`dx`"),
            ("kq", "1,2,3", "`kq`"),
            ("kx", "1,2", "`kx`"),
            ("rho", "-0.1", "`rho`"),
            ("dt", "0", "`dt`"),
            ("q0", "0,0,0", "`q0`"),
            ("bogus", "1", "`bogus`"),
        ] {
            let mut c = cfg.clone();
            let e = apply_setting(&mut c, 6, name, value).unwrap_err().to_string();
            assert!(e.contains(says.trim_matches('`')), "{name} = {value}: {e}");
            assert_eq!(c, cfg, "{name} = {value} changed the configuration");
        }
        let mut c = cfg.clone();
        apply_setting(&mut c, 6, "kq", "1,2,3,4,5,6").unwrap();
        assert_eq!(c.controller.gains.kq, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        // Through LiveConfig: a negative gain is refused on its own, the
        // other change applies.
        let mut live = LiveConfig::new("2.1", 6).unwrap();
        let s: BTreeMap<String, String> = [("kx", "-5"), ("dx", "123")].iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
        let u = live.update(&s).unwrap();
        assert_eq!(u.refused.len(), 1, "{:?}", u.refused);
        assert!(u.refused[0].contains("`kx` = `-5`"), "{:?}", u.refused);
        assert_eq!((u.config.controller.gains.kx, u.config.controller.gains.dx), (cfg.controller.gains.kx, [123.0; 3]));
        // On a 7-joint arm with a 6-joint preset: q0 goes first, so the
        // settings named before it are not refused for the preset's q0.
        let mut live = LiveConfig::new("2.1", 7).unwrap();
        let s: BTreeMap<String, String> = [("dx", "200"), ("frame", "tool"), ("kq", "1,2,3,4,5,6,7"), ("q0", "0,0,0,0,0,0,0.5")]
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        let u = live.update(&s).unwrap();
        assert!(u.refused.is_empty(), "{:?}", u.refused);
        assert_eq!(
            (u.config.q0.len(), u.config.frame.as_str(), u.config.controller.gains.kq.len(), u.config.controller.gains.dx),
            (7, "tool", 7, [200.0; 3])
        );
        let s: BTreeMap<String, String> =
            [("dx", "200"), ("q0", "0,0,0,0,0,0")].iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
        let u = live.update(&s).unwrap();
        assert!(u.refused.iter().any(|r| r.contains("`q0`")), "{:?}", u.refused);
        let order: Vec<&str> = settings_in_order(&s).map(|(n, _)| n.as_str()).collect();
        assert_eq!(order, ["q0", "dx"]);
        // The locked joints stay those of the model.
        let locked = vec!["f1".to_string(), "f2".to_string()];
        let mut c = u.config.clone();
        c.lock_joints = locked.clone();
        assert_eq!(keep_locked_joints(&mut c, &locked), None);
        c.lock_joints = vec!["f1".into()];
        let msg = keep_locked_joints(&mut c, &locked).unwrap();
        assert!(msg.contains("`lock_joints`") && msg.contains("cannot change"), "{msg}");
        assert_eq!(c.lock_joints, locked);
    }

    #[test]
    fn the_state_watch_goes_stale_after_the_timeout_and_says_when_states_return() {
        let mut w = StaleWatch::new(0.05).unwrap();
        assert!(!w.poll(10.0), "never stale before the first state");
        assert!(!w.fed(10.0));
        assert!(!w.poll(10.049));
        assert!(w.poll(10.0501));
        assert!(w.is_stale() && !w.poll(11.0), "once per period");
        assert!(w.fed(11.0) && !w.is_stale());
        assert!(!w.fed(11.001));
        assert_eq!((w.stale_periods, w.age(11.011).map(|a| (a * 1e3).round())), (1, Some(10.0)));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(StaleWatch::new(bad).unwrap_err().to_string().contains("state_timeout"));
        }
        let mut r = Refusals::default();
        r.record("non_finite", "a");
        r.record("non_finite", "b");
        r.record("empty_message", "c");
        assert_eq!((r.total, r.by_class["non_finite"], r.by_class["empty_message"], r.last.as_deref()), (3, 2, 1, Some("c")));
    }

    #[test]
    fn markers_follow_locosim() {
        let p = Vector3::new(0.1, 0.2, 0.3);
        let m = ee_markers(&p, &Vector3::zeros(), None);
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].id, m[0].color), (0, [1.0, 0.0, 0.0, 0.5]));
        assert_eq!((m[1].id, m[1].color), (1, [0.0, 0.0, 1.0, 0.5]));
        assert_eq!(ee_markers(&p, &p, Some(&Matrix3::identity())).len(), 5);
        let a = force_arrow(&p, &Vector3::new(0.0, 0.0, 200.0)).unwrap();
        assert!((a.points[1] - Vector3::new(0.1, 0.2, 2.3)).norm() < 1e-12);
        assert!(force_arrow(&p, &Vector3::zeros()).is_none());
    }

    fn ur5() -> crate::Model {
        crate::cli::load_model(None).unwrap()
    }

    use crate::experiment::Experiment;

    #[test]
    fn the_step_guard_takes_back_a_step_beyond_the_bounds_and_names_the_joint() {
        use crate::sim::{SimConfig, SimState, Simulator};
        let model = ur5();
        let frame = model.frame_id("ee_link").unwrap();
        let mut sim = Simulator::new(&model, frame, SimConfig::default()).unwrap();
        let mut state = SimState::at_rest(&crate::experiment::LAB_Q0);
        // A tight velocity bound: a hold step stands, a 150 N·m kick on the
        // last joint goes beyond it (the wrist joints couple: which one
        // passes the bound first is the dynamics', the message names it).
        let mut guard = StepGuard::new(StateBounds::new(100.0, 0.5).unwrap(), model.joint_names());
        let mut tau = vec![0.0; 6];
        sim.hold_torque(&model, &state, 5.0, &mut tau).unwrap();
        guard.before(&state);
        let out = sim.try_step(&model, &mut state, &tau).unwrap();
        assert_eq!(guard.after(&out, &mut state), None);
        let (q, v, t) = (state.q.clone(), state.v.clone(), state.t);
        tau[5] += 150.0;
        guard.before(&state);
        let out = sim.try_step(&model, &mut state, &tau).unwrap();
        assert_eq!(out, StepOutcome::Stepped, "the simulator itself takes it");
        let why = guard.after(&out, &mut state).expect("beyond the velocity bound");
        assert!(why.contains("velocity") && model.joint_names().iter().any(|n| why.contains(&format!("`{n}`"))), "{why}");
        assert_eq!((&state.q, &state.v), (&q, &v), "the state put back");
        assert!(state.t > t, "the clock went on");
        // A non-finite command: refused by the simulator, said so.
        tau[2] = f64::NAN;
        guard.before(&state);
        let out = sim.try_step(&model, &mut state, &tau).unwrap();
        let why = guard.after(&out, &mut state).expect("not finite");
        assert!(why.contains("would not be finite"), "{why}");
        assert_eq!((&state.q, &state.v), (&q, &v));
    }

    #[test]
    fn a_stamp_on_the_grid_gives_back_the_simulators_time_bit_for_bit() {
        use crate::sim::{SimConfig, SimState, Simulator};
        let model = ur5();
        let frame = model.frame_id("ee_link").unwrap();
        let mut sim = Simulator::new(&model, frame, SimConfig::default()).unwrap();
        let mut state = SimState::at_rest(&crate::experiment::LAB_Q0);
        let mut clock = StepClock::new(1e-3).unwrap();
        let mut tau = vec![0.0; 6];
        for k in 0..3000u64 {
            let stamp = clock.stamp_nanos(k);
            assert_eq!(stamp, k as i64 * 1_000_000);
            assert_eq!(clock.time_of_stamp(stamp).to_bits(), state.t.to_bits(), "step {k}");
            sim.hold_torque(&model, &state, 5.0, &mut tau).unwrap();
            sim.step(&model, &mut state, &tau).unwrap();
        }
        // k·dt is not the accumulated time: the difference is why stamps
        // carry the step.
        assert_ne!(clock.time_of_step(2000), 2.0);
        // Backwards (a new run) starts again from 0; off the grid and far
        // away are plain seconds.
        assert_eq!(clock.time_of_stamp(0), 0.0);
        assert_eq!(clock.time_of_stamp(1_500_000_123), 1.500000123);
        assert_eq!(clock.time_of_stamp(-1_000_000), -1e-3);
        assert_eq!(clock.step_of_stamp(1_700_000_000_000_000_000), None);
        assert!(StepClock::new(0.0).is_err() && StepClock::new(f64::NAN).is_err());
    }

    #[test]
    fn a_command_is_matched_by_name_and_empty_fields_are_zeros() {
        let model = names(&["a", "b", "c"]);
        let mut cmd = JointCommand::zeros(3);
        cmd.update(&model, &names(&["c", "a", "b"]), &[3.0, 1.0, 2.0], &[], &[30.0, 10.0, 20.0]).unwrap();
        assert_eq!(
            (cmd.q_des.clone(), cmd.v_des.clone(), cmd.tau_ffwd.clone()),
            (vec![1.0, 2.0, 3.0], vec![0.0; 3], vec![10.0, 20.0, 30.0])
        );
        let before = cmd.clone();
        assert!(cmd.update(&model, &names(&["c", "a", "b"]), &[1.0], &[], &[]).is_err());
        assert!(cmd.update(&model, &names(&["c", "a", "b"]), &[], &[], &[f64::NAN, 0.0, 0.0]).is_err());
        assert!(cmd.update(&model, &names(&["c", "a"]), &[], &[], &[0.0, 0.0]).is_err());
        assert_eq!(cmd, before);
        // No names: model order.
        cmd.update(&model, &[], &[], &[], &[4.0, 5.0, 6.0]).unwrap();
        assert_eq!(cmd.tau_ffwd, vec![4.0, 5.0, 6.0]);
        let imp = JointImpedance::new(&[10.0; 3], &[1.0; 3]).unwrap();
        let mut out = [0.0; 3];
        cmd.torque(&imp, &[0.1, 0.0, 0.0], &[0.0, 2.0, 0.0], &mut out);
        assert_eq!(out, [4.0 - 1.0, 5.0 - 2.0, 6.0]);
    }

    #[test]
    fn the_endpoint_computes_the_offline_runners_torques_from_stamped_states() {
        use crate::experiment::{Experiment, ExperimentConfig};
        let cfg = ExperimentConfig::preset("2.1").unwrap();
        let mut exp = Experiment::new(ur5(), cfg.clone()).unwrap();
        let mut log = exp.new_log().unwrap();
        let mut ep = ControlEndpoint::new(ControlSession::new(ur5(), cfg).unwrap()).unwrap();
        let joints = exp.model().joint_names().to_vec();
        // Another order and an extra joint.
        let order = [4usize, 0, 5, 2, 1, 3];
        let mut shuffled: Vec<String> = order.iter().map(|&i| joints[i].clone()).collect();
        shuffled.push("gripper_joint".into());
        let clock = StepClock::new(1e-3).unwrap();
        for k in 0..300u64 {
            let (q, v) = (exp.state.q.clone(), exp.state.v.clone());
            let (ql, vl) = if k % 2 == 0 {
                (q.as_slice().to_vec(), v.as_slice().to_vec())
            } else {
                let mut a: Vec<f64> = order.iter().map(|&i| q[i]).collect();
                let mut b: Vec<f64> = order.iter().map(|&i| v[i]).collect();
                a.push(9.0);
                b.push(9.0);
                (a, b)
            };
            let names = if k % 2 == 0 { &joints } else { &shuffled };
            exp.step(&mut log).unwrap();
            assert_eq!(ep.on_state(clock.stamp_nanos(k), names, &ql, &vl).unwrap(), Tick::New);
            assert_eq!(ep.torque(), exp.session.torque().as_slice(), "step {k}");
            // The same state again is answered without ticking.
            assert_eq!(ep.on_state(clock.stamp_nanos(k), names, &ql, &vl).unwrap(), Tick::Repeat);
            assert_eq!(ep.torque(), exp.session.torque().as_slice());
        }
        assert_eq!(ep.time(), exp.session.last_reference().unwrap().t);
        // Refused: a missing joint, a short field, NaN; the last torques stay.
        let tau = ep.torque().to_vec();
        let q = ep.q().to_vec();
        assert!(ep.on_state(clock.stamp_nanos(300), &joints[..5].to_vec(), &q[..5], &q[..5]).is_err());
        assert!(ep.on_state(clock.stamp_nanos(300), &joints, &q, &q[..5]).is_err());
        let mut bad = q.clone();
        bad[2] = f64::NAN;
        assert!(ep.on_state(clock.stamp_nanos(300), &joints, &bad, &q).is_err());
        assert_eq!(ep.torque(), tau.as_slice());
    }

    #[test]
    fn live_settings_build_a_config_and_refuse_bad_ones_by_name() {
        let mut live = LiveConfig::new("1.4", 6).unwrap();
        let mut s: BTreeMap<String, String> =
            [("exercise", "1.4"), ("controller", "")].iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
        let u = live.update(&s).unwrap();
        assert_eq!(u.config.controller.kind.name(), "cartesian_pd");
        assert!(u.refused.is_empty());
        assert!(live.update(&s).is_none(), "unchanged settings give no update");
        s.insert("controller".into(), "cartesian_id".into());
        s.insert("kx".into(), "4000".into());
        let u = live.update(&s).unwrap();
        assert_eq!((u.config.controller.kind.name(), u.config.controller.gains.kx), ("cartesian_id", [4000.0; 3]));
        s.insert("controller".into(), "bogus".into());
        s.insert("dx".into(), "1,2".into());
        s.insert("nonsense".into(), "1".into());
        let u = live.update(&s).unwrap();
        assert_eq!(u.refused.len(), 3, "{:?}", u.refused);
        for key in ["`controller` = `bogus`", "`dx`", "`nonsense`"] {
            assert!(u.refused.iter().any(|r| r.contains(key)), "{key}: {:?}", u.refused);
        }
        // The refused ones keep their values, the rest still applies; a
        // refusal is reported once.
        assert_eq!((u.config.controller.kind.name(), u.config.controller.gains.kx), ("cartesian_id", [4000.0; 3]));
        assert_eq!(u.config.controller.gains.dx, [300.0; 3]);
        s.insert("kx".into(), "2000".into());
        let u = live.update(&s).unwrap();
        assert!(u.refused.is_empty(), "{:?}", u.refused);
        assert_eq!(u.config.controller.gains.kx, [2000.0; 3]);
        assert_eq!(u.config.controller.kind.name(), "cartesian_id", "still refused, still the last good one");
        // An unknown exercise is refused and the last good one used; a
        // removed setting goes back to the preset's value.
        s.insert("exercise".into(), "9.9".into());
        s.remove("kx");
        let u = live.update(&s).unwrap();
        assert!(u.refused.iter().any(|r| r.contains("`exercise` = `9.9`")), "{:?}", u.refused);
        assert_eq!((u.config.exercise.as_str(), u.config.controller.gains.kx), ("1.4", [1000.0; 3]));
        assert_eq!(live.exercise(), "1.4");
        assert!(LiveConfig::new("9.9", 6).is_err());
    }

    #[test]
    fn cycle_stats_time_answers_and_count_missed_and_late_cycles() {
        const MS: u64 = 1_000_000;
        let mut st = CycleStats::new(1e-3, 8);
        // Warm-up: nothing answered yet.
        st.sent(0, 0);
        st.step_starts(0, 0);
        // State 1 answered after 0.1 ms, state 2 after 0.3 ms (state 2 sent
        // twice: the first send counts), state 3 never, state 4 late (after
        // step 4 started), then answered twice.
        for (k, answer) in [(1, Some(100_000)), (2, Some(300_000)), (3, None), (4, Some(1_500_000))] {
            st.sent(k, k * MS);
            if k == 2 {
                st.sent(2, 2 * MS + 50_000);
            }
            if let Some(dt) = answer.filter(|&dt| dt < MS) {
                st.answered(k, k * MS + dt);
            }
            st.step_starts(k, if k == 3 { 2 * MS } else { 10_000 });
            if let Some(dt) = answer.filter(|&dt| dt >= MS) {
                st.answered(k, k * MS + dt);
                st.answered(k, k * MS + dt + 1);
            }
        }
        // An answer to a state never sent, and one to a state long gone.
        st.answered(1000, 0);
        st.sent(1 + CYCLE_STATS_WINDOW as u64, 0);
        st.answered(1, 0);
        let s = st.summary();
        assert_eq!((s.warmup_steps, s.steps, s.answered), (1, 4, 3));
        assert_eq!((s.missed_commands, s.late_cycles, s.missed_cycles), (2, 1, 2));
        assert_eq!((s.latency_p50_us, s.latency_p99_us, s.latency_max_us), (Some(300.0), Some(1500.0), Some(1500.0)));
        assert_eq!(s.latency_mean_us, Some((100.0 + 300.0 + 1500.0) / 3.0));
        assert_eq!((s.max_lateness_us, s.unmatched, s.not_kept), (2000.0, 2, 0));
    }

    #[test]
    fn cycle_stats_percentiles_are_nearest_rank_and_capacity_is_kept() {
        let mut st = CycleStats::new(1e-3, 100);
        assert_eq!(st.summary().latency_p50_us, None);
        for k in 0..150u64 {
            st.sent(k, 0);
            // 1..=100 µs, then 50 more that are not kept.
            st.answered(k, (k % 100 + 1) * 1000);
            st.step_starts(k, 0);
        }
        let s = st.summary();
        assert_eq!((s.answered, s.not_kept, s.missed_cycles), (150, 50, 0));
        assert_eq!((s.latency_p50_us, s.latency_p99_us, s.latency_max_us), (Some(50.0), Some(99.0), Some(100.0)));
        // A bad period counts every step as late, never panics.
        let mut st = CycleStats::new(f64::NAN, 0);
        st.sent(0, 5);
        st.answered(0, 1);
        st.step_starts(0, 1);
        let s = st.summary();
        assert_eq!((s.late_cycles, s.not_kept, s.latency_max_us), (1, 1, None));
    }
}
