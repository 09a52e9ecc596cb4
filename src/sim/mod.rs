//! The simulated arm: forward dynamics by one of two engines and the lab's
//! semi-implicit integrator, with an external force on the controlled frame
//! and optional torque limits.
//!
//! As in Drake, the simulator does not own the state: [`Simulator::step`]
//! advances a [`SimState`] the caller holds. One step with dt:
//!
//! * τ = τ_cmd saturated by the arm's actuators (`torque_limits`: the
//!   same [`TorqueLimiter`] and setting as the controllers' limits), and
//!   the external force F_ext at the controlled frame's origin (when
//!   t > t_force, strictly)
//! * q̈ from the engine ([`Engine`], `engine`):
//!   * `lab` (the default, `lab.rs`): q̈ = M⁻¹(τ + J_linᵀ F_ext − h(q, q̇))
//!     by ABA on the controller's model;
//!   * `mujoco` (cargo feature `mujoco`, `mujoco.rs`): MuJoCo's forward
//!     dynamics on the same URDF, τ as `qfrc_applied`, F_ext through
//!     `xfrc_applied`
//!
//!   with a real arm's damping, friction, armature and payload
//!   ([`imperfections`]) in either engine: the same terms, computed once
//! * q̇ ← q̇ + q̈ dt;  q ← q + q̇ dt + ½ dt² q̈ (with the updated q̇), for
//!   either engine (MuJoCo's own Euler step would leave out the ½ dt² q̈)
//! * t ← t + dt
//!
//! The simulator never dies on input: a step that would give a non-finite
//! state (a non-finite command, state or force, or one so large that q̈, q̇
//! or q overflow) is refused and the state kept. [`Simulator::try_step`]
//! says so as a [`StepOutcome`] (what a node uses: it reports and goes on);
//! [`Simulator::step`] makes it an error (what the offline runner uses: the
//! run has diverged).
//!
//! What the controller measures of the state comes from
//! [`Simulator::measure`]: the state itself, or with `delay_steps` and
//! `noise_q`, `noise_qd` set, a delayed and noisy one ([`imperfections`]).

mod engine;
mod impedance;
pub mod imperfections;
mod lab;
#[cfg(feature = "mujoco")]
mod mujoco;
mod scene;

pub use engine::{lab_refuses_scene, Engine, RobotSource, MUJOCO_NOT_BUILT};
pub use impedance::JointImpedance;
pub use imperfections::{Imperfections, PerJoint, Sensors};
pub use scene::{Scene, SceneBox, DEFAULT_TOOL_RADIUS};

use nalgebra::{DVector, Matrix6xX, Vector3};
use serde::{Deserialize, Serialize};

use crate::algorithms::{forward_kinematics, frame_placement, generalized_gravity};
use crate::control::{LimitsConfig, TorqueLimiter, TorqueLimits};
use crate::error::{Error, Result};
use crate::model::{Data, FrameId, Model};

/// Settings of the simulator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Integration step (s); the lab's 1 ms.
    pub dt: f64,
    /// External force on the controlled frame's origin, world axes (N).
    pub ext_force: [f64; 3],
    /// The force acts for t > this time (s).
    pub ext_force_start: f64,
    /// The actuators' saturation of the commanded torques: `none` (the
    /// lab's), `urdf` (the `<limit effort>`), a list, or as before `true`
    /// (= urdf) / `false` (= none).
    pub torque_limits: TorqueLimits,
    /// A payload at the controlled frame's origin (kg) that the
    /// controller's model does not have; default 0.
    pub payload: f64,
    /// The payload's centre of mass in the controlled frame (m).
    pub payload_com: [f64; 3],
    /// Viscous joint damping (N·m·s/rad), one value or one per joint.
    pub joint_damping: PerJoint,
    /// Coulomb joint friction (N·m), smoothed, one value or one per joint.
    pub joint_friction: PerJoint,
    /// Rotor inertia added to M's diagonal (kg·m²), one value or one per
    /// joint.
    pub armature: PerJoint,
    /// Standard deviation of the noise on the measured positions (rad).
    pub noise_q: f64,
    /// Standard deviation of the noise on the measured velocities (rad/s).
    pub noise_qd: f64,
    /// Seed of the measurement noise.
    pub seed: u64,
    /// The controller measures the state this many steps late.
    #[serde(deserialize_with = "imperfections::whole_steps")]
    pub delay_steps: u64,
    /// The engine that computes q̈: `lab` (the default; not written out) or
    /// `mujoco` (a build with the cargo feature `mujoco`).
    #[serde(skip_serializing_if = "Engine::is_lab")]
    pub engine: Engine,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            ext_force: [0.0; 3],
            ext_force_start: 1.0,
            torque_limits: TorqueLimits::None,
            payload: 0.0,
            payload_com: [0.0; 3],
            joint_damping: PerJoint::default(),
            joint_friction: PerJoint::default(),
            armature: PerJoint::default(),
            noise_q: 0.0,
            noise_qd: 0.0,
            seed: 0,
            delay_steps: 0,
            engine: Engine::Lab,
        }
    }
}

impl SimConfig {
    /// Checks the values.
    pub fn validate(&self) -> Result<()> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(Error::Config(format!("`dt` = {} must be finite and > 0", self.dt)));
        }
        if self.ext_force.iter().any(|f| !f.is_finite()) {
            return Err(Error::Config(format!("`ext_force` = {:?} must be finite", self.ext_force)));
        }
        if self.ext_force_start.is_nan() {
            return Err(Error::Config("`ext_force_start` must be a number".into()));
        }
        self.check_imperfections(None)?;
        self.engine.check_built()?;
        // A list's length is checked against the model when the simulator is built.
        self.torque_limits.validate()
    }

    /// Checks the imperfections' values, and with `nv` the per-joint lists'
    /// lengths; each error names the setting.
    pub fn check_imperfections(&self, nv: Option<usize>) -> Result<()> {
        if !(self.payload.is_finite() && self.payload >= 0.0) {
            return Err(Error::Config(format!("`payload` = {} must be finite and ≥ 0 (kg)", self.payload)));
        }
        if self.payload_com.iter().any(|c| !c.is_finite()) {
            return Err(Error::Config(format!("`payload_com` = {:?} must be finite (m)", self.payload_com)));
        }
        self.joint_damping.check("joint_damping", "N·m·s/rad", nv)?;
        self.joint_friction.check("joint_friction", "N·m", nv)?;
        self.armature.check("armature", "kg·m²", nv)?;
        for (name, x, unit) in [("noise_q", self.noise_q, "rad"), ("noise_qd", self.noise_qd, "rad/s")] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(Error::Config(format!("`{name}` = {x} must be finite and ≥ 0 ({unit})")));
            }
        }
        if self.delay_steps > imperfections::MAX_DELAY_STEPS {
            return Err(Error::Config(format!(
                "`delay_steps` = {} is more than {} steps",
                self.delay_steps,
                imperfections::MAX_DELAY_STEPS
            )));
        }
        Ok(())
    }

    /// The imperfections resolved for `nv` joints (`metrics.json`'s
    /// `imperfections`).
    pub fn imperfections(&self, nv: usize) -> Result<Imperfections> {
        Ok(Imperfections {
            payload: self.payload,
            payload_com: self.payload_com,
            joint_damping: self.joint_damping.resolve("joint_damping", "N·m·s/rad", nv)?,
            joint_friction: self.joint_friction.resolve("joint_friction", "N·m", nv)?,
            armature: self.armature.resolve("armature", "kg·m²", nv)?,
            noise_q: self.noise_q,
            noise_qd: self.noise_qd,
            seed: self.seed,
            delay_steps: self.delay_steps,
            delay: self.delay_steps as f64 * self.dt,
        })
    }

    /// The actuators' limits as a [`LimitsConfig`] (saturation, no rate limit).
    pub fn actuator_limits(&self) -> LimitsConfig {
        LimitsConfig { torque_limits: self.torque_limits.clone(), torque_rate_limit: None }
    }
}

/// What was not finite in a refused step (joints counted from 1 in the
/// text, as the log's columns).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NonFiniteStep {
    /// The commanded torque of joint `joint` (0-based).
    Command {
        /// The joint, 0-based.
        joint: usize,
    },
    /// The position of joint `joint` in the state handed in.
    Position {
        /// The joint, 0-based.
        joint: usize,
    },
    /// The velocity of joint `joint` in the state handed in.
    Velocity {
        /// The joint, 0-based.
        joint: usize,
    },
    /// The torque of joint `joint` with the external force added.
    Torque {
        /// The joint, 0-based.
        joint: usize,
    },
    /// The acceleration of joint `joint`.
    Acceleration {
        /// The joint, 0-based.
        joint: usize,
    },
    /// The next velocity of joint `joint`.
    NextVelocity {
        /// The joint, 0-based.
        joint: usize,
    },
    /// The next position of joint `joint`.
    NextPosition {
        /// The joint, 0-based.
        joint: usize,
    },
}

impl std::fmt::Display for NonFiniteStep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (what, j) = match *self {
            Self::Command { joint } => ("commanded torque", joint),
            Self::Position { joint } => ("position", joint),
            Self::Velocity { joint } => ("velocity", joint),
            Self::Torque { joint } => ("torque with the external force", joint),
            Self::Acceleration { joint } => ("acceleration", joint),
            Self::NextVelocity { joint } => ("next velocity", joint),
            Self::NextPosition { joint } => ("next position", joint),
        };
        write!(f, "joint {} {what}", j + 1)
    }
}

/// How a [`Simulator::try_step`] ended.
#[must_use]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    /// The state advanced by dt.
    Stepped,
    /// The step was refused and the state kept: this was not finite.
    Refused(NonFiniteStep),
}

/// The simulated state: time, joint positions and velocities.
#[derive(Debug, Clone, PartialEq)]
pub struct SimState {
    /// Time (s).
    pub t: f64,
    /// Joint positions.
    pub q: DVector<f64>,
    /// Joint velocities.
    pub v: DVector<f64>,
}

impl SimState {
    /// At rest at `q` at t = 0.
    pub fn at_rest(q: &[f64]) -> Self {
        Self { t: 0.0, q: DVector::from_column_slice(q), v: DVector::zeros(q.len()) }
    }
}

/// The engine's own workspace, if it has one.
#[derive(Debug, Clone)]
enum Backend {
    /// The lab engine works in the simulator's [`Data`].
    Lab,
    /// MuJoCo's model and data of the robot.
    #[cfg(feature = "mujoco")]
    Mujoco(Box<mujoco::MujocoEngine>),
}

impl Backend {
    fn engine(&self) -> Engine {
        match self {
            Backend::Lab => Engine::Lab,
            #[cfg(feature = "mujoco")]
            Backend::Mujoco(_) => Engine::Mujoco,
        }
    }
}

/// The simulator's workspace (no state of the arm).
#[derive(Debug, Clone)]
pub struct Simulator {
    /// Settings.
    pub config: SimConfig,
    /// The frame the external force acts on.
    pub frame: FrameId,
    data: Data,
    J: Matrix6xX<f64>,
    tau: DVector<f64>,
    applied: DVector<f64>,
    ddq: DVector<f64>,
    motor: DVector<f64>,
    actuators: TorqueLimiter,
    refused: u64,
    arm: imperfections::Arm,
    sensors: Sensors,
    backend: Backend,
    /// The contact wrench of the last good step (MuJoCo's sensor).
    #[cfg(feature = "mujoco")]
    wrench: [f64; 6],
}

impl Simulator {
    /// A simulator for `model` on the lab engine, applying external forces
    /// at `frame`. An engine that loads the robot itself (`mujoco`) needs
    /// its URDF: [`Simulator::with_robot`].
    pub fn new(model: &Model, frame: FrameId, config: SimConfig) -> Result<Self> {
        if config.engine != Engine::Lab {
            config.validate()?;
            return Err(Error::Config(format!("the `{}` engine loads the robot's URDF: build the simulator with it", config.engine)));
        }
        Self::build(model, frame, config, Backend::Lab)
    }

    /// A simulator for `model`, built from the URDF `source`, on the engine
    /// `config.engine`, applying external forces at `frame`. The lab engine
    /// needs only `model`; MuJoCo loads `source` and refuses, naming the
    /// robot, a URDF it cannot load or loads into another robot than
    /// `model`.
    pub fn with_robot(model: &Model, frame: FrameId, config: SimConfig, source: RobotSource<'_>) -> Result<Self> {
        config.validate()?;
        source.scene.validate()?;
        let backend = match config.engine {
            Engine::Lab if !source.scene.is_empty() => return Err(lab_refuses_scene(source.scene)),
            Engine::Lab => Backend::Lab,
            #[cfg(feature = "mujoco")]
            Engine::Mujoco => {
                let mut engine = mujoco::MujocoEngine::new(model, source, frame, config.dt)?;
                engine.set_payload(config.payload, config.payload_com);
                Backend::Mujoco(Box::new(engine))
            }
            #[cfg(not(feature = "mujoco"))]
            Engine::Mujoco => {
                let _ = source;
                return Err(Error::Config(MUJOCO_NOT_BUILT.into()));
            }
        };
        Self::build(model, frame, config, backend)
    }

    fn build(model: &Model, frame: FrameId, config: SimConfig, backend: Backend) -> Result<Self> {
        config.validate()?;
        if frame >= model.frames.len() {
            return Err(Error::UnknownFrame { name: format!("#{frame}") });
        }
        let n = model.nv;
        let actuators = TorqueLimiter::new(model, &config.actuator_limits(), config.dt)?;
        let arm = imperfections::Arm::new(model, frame, &config)?;
        let sensors = Sensors::new(n, &config);
        Ok(Self {
            arm,
            sensors,
            config,
            frame,
            data: Data::new(model),
            J: Matrix6xX::zeros(n),
            tau: DVector::zeros(n),
            applied: DVector::zeros(n),
            ddq: DVector::zeros(n),
            motor: DVector::zeros(n),
            actuators,
            refused: 0,
            backend,
            #[cfg(feature = "mujoco")]
            wrench: [0.0; 6],
        })
    }

    /// The engine that computes q̈.
    pub fn engine(&self) -> Engine {
        self.backend.engine()
    }

    /// Replaces the settings (checked first; on error nothing changes). The
    /// actuators' saturation statistics carry on. The engine cannot change:
    /// that is a new simulator. The arm's imperfections are rebuilt when
    /// they changed; the sensors start again (delay line and noise
    /// generator) when their settings did.
    pub fn set_config(&mut self, model: &Model, config: SimConfig) -> Result<()> {
        config.validate()?;
        if config.engine != self.engine() {
            return Err(self.engine_change(config.engine));
        }
        let arm = imperfections::Arm::new(model, self.frame, &config)?;
        self.actuators.reconfigure(model, &config.actuator_limits(), config.dt)?;
        #[cfg(feature = "mujoco")]
        if let Backend::Mujoco(m) = &mut self.backend {
            m.set_timestep(config.dt);
            m.set_payload(config.payload, config.payload_com);
        }
        let c = &self.config;
        if (c.noise_q, c.noise_qd, c.seed, c.delay_steps) != (config.noise_q, config.noise_qd, config.seed, config.delay_steps) {
            self.sensors = Sensors::new(model.nv, &config);
        }
        self.arm = arm;
        self.config = config;
        Ok(())
    }

    /// What the controller measures of `state`: the state itself, or the
    /// state `delay_steps` steps ago with the measurement noise (see
    /// [`imperfections`]). Call it once per step, before the step.
    /// Allocation-free.
    pub fn measure<'a>(&'a mut self, state: &'a SimState) -> (&'a [f64], &'a [f64]) {
        self.sensors.measure(state.q.as_slice(), state.v.as_slice())
    }

    /// Whether the controller measures the state itself (no delay, no
    /// noise).
    pub fn measures_exactly(&self) -> bool {
        self.sensors.exact()
    }

    /// The model the simulator steps: `model` (the controller's), or with a
    /// payload, the simulator's own.
    pub fn arm_model<'a>(&'a self, model: &'a Model) -> &'a Model {
        self.arm.model.as_ref().unwrap_or(model)
    }

    fn engine_change(&self, to: Engine) -> Error {
        Error::Config(format!("`engine` cannot change on a running simulator ({} to {to}): that takes a new simulator", self.engine()))
    }

    /// The actuators' saturation: its limits and statistics (how often the
    /// arm clipped a command).
    pub fn actuators(&self) -> &TorqueLimiter {
        &self.actuators
    }

    /// The number of steps refused so far (see [`Simulator::try_step`]).
    pub fn refused_steps(&self) -> u64 {
        self.refused
    }

    /// The external force active at time `t`.
    pub fn external_force(&self, t: f64) -> Vector3<f64> {
        if t > self.config.ext_force_start {
            Vector3::from(self.config.ext_force)
        } else {
            Vector3::zeros()
        }
    }

    /// From now on a constant external force `f` (N, world axes) on the
    /// frame, whatever the time: what a live wrench input does. Refused
    /// (and nothing changed) if `f` is not finite.
    pub fn set_constant_force(&mut self, f: [f64; 3]) -> Result<()> {
        if f.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what: format!("external force {f:?}") });
        }
        self.config.ext_force = f;
        self.config.ext_force_start = f64::NEG_INFINITY;
        Ok(())
    }

    /// The world position of the frame the force acts on, at `q`.
    pub fn frame_position(&mut self, model: &Model, q: &[f64]) -> Result<Vector3<f64>> {
        forward_kinematics(model, &mut self.data, q)?;
        Ok(frame_placement(model, &mut self.data, self.frame).translation)
    }

    /// A safe torque to hold the arm with when no command is coming: gravity
    /// compensation plus joint damping, τ = g(q) − `damping`·q̇, into `out`,
    /// with the simulated arm's own g (its payload included).
    /// The arm then comes to rest where it is instead of falling.
    pub fn hold_torque(&mut self, model: &Model, state: &SimState, damping: f64, out: &mut [f64]) -> Result<()> {
        if out.len() != model.nv || state.v.len() != model.nv {
            return Err(Error::SizeMismatch { what: "hold torque", got: out.len().min(state.v.len()), expected: model.nv });
        }
        generalized_gravity(self.arm.model.as_ref().unwrap_or(model), &mut self.data, state.q.as_slice())?;
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.data.g[i] - damping * state.v[i];
        }
        Ok(())
    }

    /// What the force/torque sensor at the controlled frame read in the
    /// last step: the contact wrench on the frame's body (and the bodies
    /// below it) at the frame's origin, force (N) then moment (N·m), world
    /// axes; zero without contact. `None` on the lab engine, which has no
    /// contact (and no sensor).
    pub fn contact_wrench(&self) -> Option<[f64; 6]> {
        match &self.backend {
            Backend::Lab => None,
            #[cfg(feature = "mujoco")]
            Backend::Mujoco(_) => Some(self.wrench),
        }
    }

    /// The motor torques applied in the last step (after limits).
    pub fn applied_torque(&self) -> &DVector<f64> {
        &self.applied
    }

    /// The joint accelerations of the last step.
    pub fn acceleration(&self) -> &DVector<f64> {
        &self.ddq
    }

    /// Advances `state` by one step under the commanded torques `tau_cmd`,
    /// refusing a step that would not be finite: then the state, the
    /// applied torque and the acceleration are those of the last good step
    /// and the outcome names what was not finite. For a node: report it and
    /// go on (the arm holds its state). Allocation-free. `Err` only for a
    /// `tau_cmd` or state of the wrong length.
    pub fn try_step(&mut self, model: &Model, state: &mut SimState, tau_cmd: &[f64]) -> Result<StepOutcome> {
        let n = model.nv;
        if tau_cmd.len() != n {
            return Err(Error::SizeMismatch { what: "commanded torque", got: tau_cmd.len(), expected: n });
        }
        if state.q.len() != n || state.v.len() != n {
            return Err(Error::SizeMismatch { what: "simulated state", got: state.q.len().min(state.v.len()), expected: n });
        }
        let refuse = |this: &mut Self, why| {
            this.refused += 1;
            Ok(StepOutcome::Refused(why))
        };
        if let Some(joint) = tau_cmd.iter().position(|x| !x.is_finite()) {
            return refuse(self, NonFiniteStep::Command { joint });
        }
        if let Some(joint) = state.q.iter().position(|x| !x.is_finite()) {
            return refuse(self, NonFiniteStep::Position { joint });
        }
        if let Some(joint) = state.v.iter().position(|x| !x.is_finite()) {
            return refuse(self, NonFiniteStep::Velocity { joint });
        }
        if self.actuators.config().torque_limits != self.config.torque_limits {
            // `config` was changed in place: follow it (allocates, once).
            self.actuators.reconfigure(model, &self.config.actuator_limits(), self.config.dt)?;
        }
        if self.config.engine != self.engine() {
            // `config` was changed in place to another engine.
            return Err(self.engine_change(self.config.engine));
        }
        self.motor.copy_from_slice(tau_cmd);
        self.actuators.apply(self.motor.as_mut_slice())?;
        let f = self.external_force(state.t);
        // q̈ into self.data.ddq, by the engine.
        match &mut self.backend {
            Backend::Lab => {
                self.tau.copy_from(&self.motor);
                let arm_model = self.arm.model.as_ref().unwrap_or(model);
                let lab = lab::Step { model, arm_model, frame: self.frame, dt: self.config.dt };
                if let Some(why) = lab.acceleration(&mut self.data, &mut self.J, &mut self.tau, &mut self.arm.joints, state, &f)? {
                    return refuse(self, why);
                }
            }
            #[cfg(feature = "mujoco")]
            Backend::Mujoco(m) => m.acceleration(
                state.q.as_slice(),
                state.v.as_slice(),
                self.motor.as_slice(),
                &f,
                &mut self.arm.joints,
                self.config.dt,
                self.data.ddq.as_mut_slice(),
            ),
        }
        if let Some(joint) = self.data.ddq.iter().position(|x| !x.is_finite()) {
            return refuse(self, NonFiniteStep::Acceleration { joint });
        }
        let dt = self.config.dt;
        for i in 0..n {
            let a = self.data.ddq[i];
            let v = state.v[i] + a * dt;
            if !v.is_finite() {
                return refuse(self, NonFiniteStep::NextVelocity { joint: i });
            }
            let q = state.q[i] + (v * dt + 0.5 * dt * dt * a);
            if !q.is_finite() {
                return refuse(self, NonFiniteStep::NextPosition { joint: i });
            }
        }
        let ddq = &self.data.ddq;
        for i in 0..n {
            let a = ddq[i];
            state.v[i] += a * dt;
            state.q[i] += state.v[i] * dt + 0.5 * dt * dt * a;
        }
        state.t += dt;
        self.applied.copy_from(&self.motor);
        self.ddq.copy_from(ddq);
        #[cfg(feature = "mujoco")]
        if let Backend::Mujoco(m) = &self.backend {
            self.wrench = m.contact_wrench();
        }
        Ok(StepOutcome::Stepped)
    }

    /// [`Simulator::try_step`] for the offline runner: a refused step is an
    /// error naming what was not finite (the run has diverged); the state
    /// is kept.
    pub fn step(&mut self, model: &Model, state: &mut SimState, tau_cmd: &[f64]) -> Result<()> {
        match self.try_step(model, state, tau_cmd)? {
            StepOutcome::Stepped => Ok(()),
            StepOutcome::Refused(why) => Err(Error::NonFinite { what: why.to_string() }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::LAB_Q0;

    fn ur5() -> (Model, Simulator) {
        let model = crate::model::load_model(None).unwrap();
        let frame = model.frame_id("ee_link").unwrap();
        let sim = Simulator::new(&model, frame, SimConfig::default()).unwrap();
        (model, sim)
    }

    #[test]
    fn the_hold_torque_keeps_the_arm_where_it_is() {
        let (model, mut sim) = ur5();
        let mut state = SimState::at_rest(&LAB_Q0);
        let mut tau = vec![0.0; model.nv];
        for _ in 0..1000 {
            sim.hold_torque(&model, &state, 5.0, &mut tau).unwrap();
            sim.step(&model, &mut state, &tau).unwrap();
        }
        let drift = (&state.q - DVector::from_column_slice(&LAB_Q0)).amax();
        assert!(drift < 1e-9, "drift {drift}");
        // At q0 the hold torque is g(q0) of the lab.
        let state = SimState::at_rest(&LAB_Q0);
        sim.hold_torque(&model, &state, 5.0, &mut tau).unwrap();
        assert!((tau[1] + 39.09629).abs() < 1e-4 && (tau[2] + 15.60018).abs() < 1e-4, "{tau:?}");
        assert!(sim.hold_torque(&model, &state, 5.0, &mut [0.0; 3]).is_err());
    }

    #[test]
    fn the_frame_position_is_the_lab_one_and_a_constant_force_acts_at_once() {
        let (model, mut sim) = ur5();
        let p = sim.frame_position(&model, &LAB_Q0).unwrap();
        assert!((p - Vector3::new(0.576501, 0.19145, 0.363721)).norm() < 1e-5, "{p}");
        assert_eq!(sim.external_force(0.0), Vector3::zeros());
        sim.set_constant_force([0.0, 0.0, 200.0]).unwrap();
        assert_eq!(sim.external_force(0.0), Vector3::new(0.0, 0.0, 200.0));
        assert!(sim.set_constant_force([f64::NAN, 0.0, 0.0]).is_err());
        assert_eq!(sim.external_force(0.0), Vector3::new(0.0, 0.0, 200.0));
    }

    #[test]
    fn a_step_that_would_not_be_finite_is_refused_and_the_state_kept() {
        let (model, mut sim) = ur5();
        let mut state = SimState::at_rest(&LAB_Q0);
        let mut tau = vec![0.0; model.nv];
        sim.hold_torque(&model, &state, 5.0, &mut tau).unwrap();
        assert_eq!(sim.try_step(&model, &mut state, &tau).unwrap(), StepOutcome::Stepped);
        let good = state.clone();
        // A non-finite command: refused, naming the joint.
        let mut bad = tau.clone();
        bad[1] = f64::NAN;
        assert_eq!(sim.try_step(&model, &mut state, &bad).unwrap(), StepOutcome::Refused(NonFiniteStep::Command { joint: 1 }));
        let e = sim.step(&model, &mut state, &bad).unwrap_err().to_string();
        assert_eq!(e, "joint 2 commanded torque is not finite");
        // A finite but absurd force (issue 8's 1e300 N /wrench): the first
        // step still gives a finite (absurd) state, the next one would not
        // and is refused, that state kept, as long as the force stays.
        let mut absurd = state.clone();
        sim.set_constant_force([0.0, 0.0, 1e300]).unwrap();
        assert_eq!(sim.try_step(&model, &mut absurd, &tau).unwrap(), StepOutcome::Stepped);
        assert!(absurd.v.amax() > 1e290 && absurd.v.iter().all(|v| v.is_finite()));
        let (kept, applied, ddq) = (absurd.clone(), sim.applied_torque().clone(), sim.acceleration().clone());
        for _ in 0..3 {
            let out = sim.try_step(&model, &mut absurd, &tau).unwrap();
            assert!(matches!(out, StepOutcome::Refused(NonFiniteStep::Acceleration { .. } | NonFiniteStep::Torque { .. })), "{out:?}");
        }
        assert_eq!(absurd, kept);
        assert_eq!((sim.applied_torque(), sim.acceleration()), (&applied, &ddq), "the last good step's torque and q̈ are kept");
        // A finite command so large that q̈ overflows.
        sim.set_constant_force([0.0; 3]).unwrap();
        let huge = vec![1e308; model.nv];
        let out = sim.try_step(&model, &mut state, &huge).unwrap();
        assert!(matches!(out, StepOutcome::Refused(NonFiniteStep::Acceleration { .. } | NonFiniteStep::NextVelocity { .. })), "{out:?}");
        // A state that is not finite.
        let mut nan_state = state.clone();
        nan_state.v[4] = f64::INFINITY;
        assert_eq!(sim.try_step(&model, &mut nan_state, &tau).unwrap(), StepOutcome::Refused(NonFiniteStep::Velocity { joint: 4 }));
        assert_eq!(sim.refused_steps(), 7);
        // Nothing moved, and the last good step's torque and q̈ are kept.
        assert_eq!(state, good);
        // Wrong lengths are errors, not refusals; good input steps again.
        assert!(sim.try_step(&model, &mut state, &tau[..5]).is_err());
        assert_eq!(sim.try_step(&model, &mut state, &tau).unwrap(), StepOutcome::Stepped);
        assert!((state.t - 2e-3).abs() < 1e-15);
    }

    #[test]
    fn the_actuators_saturate_with_the_limits_setting() {
        let model = crate::model::load_model(None).unwrap();
        let frame = model.frame_id("ee_link").unwrap();
        let cfg = SimConfig { torque_limits: TorqueLimits::Urdf, ..SimConfig::default() };
        let mut sim = Simulator::new(&model, frame, cfg).unwrap();
        let mut state = SimState::at_rest(&LAB_Q0);
        sim.step(&model, &mut state, &[500.0, -500.0, 10.0, 30.0, -1.0, 100.0]).unwrap();
        assert_eq!(sim.applied_torque().as_slice(), &[150.0, -150.0, 10.0, 28.0, -1.0, 28.0]);
        assert_eq!(sim.actuators().stats().saturated_steps, vec![1, 1, 0, 1, 0, 1]);
        // The same step as an unlimited simulator given the clamped torque.
        let mut free = Simulator::new(&model, frame, SimConfig::default()).unwrap();
        let mut other = SimState::at_rest(&LAB_Q0);
        free.step(&model, &mut other, &[150.0, -150.0, 10.0, 28.0, -1.0, 28.0]).unwrap();
        assert_eq!(state, other);
        // A list of the wrong length is refused when built; the setting
        // changed in place is followed.
        let bad = SimConfig { torque_limits: TorqueLimits::Values(vec![1.0; 2]), ..SimConfig::default() };
        assert!(Simulator::new(&model, frame, bad.clone()).is_err());
        assert!(free.set_config(&model, bad).is_err());
        free.config.torque_limits = TorqueLimits::Values(vec![1.0; 6]);
        free.step(&model, &mut other, &[5.0; 6]).unwrap();
        assert_eq!(free.applied_torque().as_slice(), &[1.0; 6]);
        free.set_config(&model, SimConfig::default()).unwrap();
        free.step(&model, &mut other, &[5.0; 6]).unwrap();
        assert_eq!(free.applied_torque().as_slice(), &[5.0; 6]);
    }
}
