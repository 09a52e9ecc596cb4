//! A control session: one exercise's controller and references, ticked from
//! measured joint states. The offline runner and the ROS controller node
//! both drive the arm through this type, so they compute the same torques.
//!
//! [`ControlSession::reconfigure`] switches controller, gains or references
//! between two ticks: the new controller is built and started from the
//! current state first, and only if that succeeds does it replace the
//! running one (bumpless, and a bad setting leaves the old one running).
//!
//! The law's output always goes through a [`TorqueLimiter`] (the config's
//! `limits`: off by default, so it only measures τ against the URDF
//! efforts) and every measured state through a [`JointLimitMonitor`]; a
//! node reads both for its status ([`ControlSession::torque_limiter`],
//! [`ControlSession::joint_limits`]). Every tick also measures how near the
//! task is to a singularity ([`ControlSession::singularity`]).

use nalgebra::{DVector, Matrix3, Vector3};

use super::config::ExperimentConfig;
use crate::control::{Controller, JointLimitMonitor, Singularity, TaskReference, TaskState, TorqueLimited, TorqueLimiter};
use crate::error::Result;
use crate::model::Model;
use crate::trajectory::{OrientationReference, PositionReference, SmoothTarget};

/// Controller + references + the controlled frame's state.
pub struct ControlSession {
    /// The robot.
    pub model: Model,
    /// The configuration in force.
    pub config: ExperimentConfig,
    /// The controlled frame's state at the last tick.
    pub task: TaskState,
    controller: TorqueLimited,
    monitor: JointLimitMonitor,
    position: Box<dyn PositionReference>,
    orientation: Box<dyn OrientationReference>,
    target: Option<SmoothTarget>,
    /// Initial pose of the frame (at q0), around which references are built.
    pub p0: Vector3<f64>,
    /// Initial orientation of the frame.
    pub R0: Matrix3<f64>,
    tau: DVector<f64>,
    last: Option<TaskReference>,
    ticked: bool,
    singularity: Singularity,
}

impl ControlSession {
    /// Builds the session; the state starts at q0 at rest.
    pub fn new(model: Model, config: ExperimentConfig) -> Result<Self> {
        config.validate(model.nv)?;
        let controller = config.controller.build(&model, &config.q0)?;
        Self::with_controller(model, config, controller)
    }

    /// Builds the session around a controller of the caller's own (any
    /// [`Controller`]); `config` gives everything else (references, q0,
    /// frame, simulator). [`ControlSession::reconfigure`] replaces it by the
    /// law `config.controller` names.
    pub fn with_controller(model: Model, config: ExperimentConfig, controller: Box<dyn Controller>) -> Result<Self> {
        config.validate(model.nv)?;
        let frame = model.frame_id(&config.frame)?;
        let mut task = TaskState::new(&model, frame);
        task.update(&model, &config.q0, &vec![0.0; model.nv])?;
        let (p0, R0) = (task.p, task.R);
        let position = config.position.build(p0)?;
        let orientation = config.orientation.build(R0)?;
        let limiter = TorqueLimiter::new(&model, &config.limits, config.sim.dt)?;
        let mut controller = TorqueLimited::new(controller, limiter);
        controller.start(&model, &task)?;
        let monitor = JointLimitMonitor::new(&model);
        let n = model.nv;
        Ok(Self {
            model,
            config,
            task,
            controller,
            monitor,
            position,
            orientation,
            target: None,
            p0,
            R0,
            tau: DVector::zeros(n),
            last: None,
            ticked: false,
            singularity: Singularity::default(),
        })
    }

    /// The reference at time t (the smooth target, once one was set).
    pub fn reference(&self, t: f64) -> TaskReference {
        match &self.target {
            Some(m) => TaskReference { t, position: PositionReference::sample(m, t), orientation: OrientationReference::sample(m, t) },
            None => TaskReference { t, position: self.position.sample(t), orientation: self.orientation.sample(t) },
        }
    }

    /// The smooth target the reference follows, once one was set
    /// ([`ControlSession::set_target`]).
    pub fn target(&self) -> Option<&SmoothTarget> {
        self.target.as_ref()
    }

    /// The reference used at the last tick.
    pub fn last_reference(&self) -> Option<&TaskReference> {
        self.last.as_ref()
    }

    /// The name of the running law.
    pub fn controller_name(&self) -> &'static str {
        self.controller.name()
    }

    /// The limits on the law's output: settings, the torque last sent and
    /// what acted ([`TorqueLimiter::stats`], [`TorqueLimiter::last_tick`]).
    pub fn torque_limiter(&self) -> &TorqueLimiter {
        self.controller.limiter()
    }

    /// The limiter, e.g. to seed it with the arm's measured effort before
    /// the first tick ([`TorqueLimiter::reset`]) or clear its statistics.
    pub fn torque_limiter_mut(&mut self) -> &mut TorqueLimiter {
        self.controller.limiter_mut()
    }

    /// The URDF position and velocity limits monitor (counts of the ticked
    /// states beyond them).
    pub fn joint_limits(&self) -> &JointLimitMonitor {
        &self.monitor
    }

    /// How near the task was to a singularity at the last tick: σ_min and
    /// the manipulability of the task Jacobian (its 3 position rows, or all
    /// 6 for a law that controls the orientation too) and the Euler-rate
    /// map's conditioning at the measured orientation
    /// ([`crate::control::singularity`]). Before the first tick, a regular
    /// state's ([`Singularity::default`]).
    pub fn singularity(&self) -> &Singularity {
        &self.singularity
    }

    /// One tick: state update, reference, torques (returned, after the
    /// limits). Allocation-free.
    pub fn tick(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<&DVector<f64>> {
        self.task.update(&self.model, q, v)?;
        self.monitor.observe(q, v)?;
        self.ticked = true;
        let rows = if self.config.controller.kind.is_6d() { 6 } else { 3 };
        self.singularity = Singularity::of(&self.task.J, rows, &self.task.R);
        let r = self.reference(t);
        self.controller.compute(&self.model, &self.task, &r, self.tau.as_mut_slice())?;
        self.last = Some(r);
        Ok(&self.tau)
    }

    /// The torques of the last tick.
    pub fn torque(&self) -> &DVector<f64> {
        &self.tau
    }

    /// Switches to `config` between two ticks. Everything is built and the
    /// new controller started from the current state before anything is
    /// replaced; on error the running controller stays and the error names
    /// the bad value. References are rebuilt only if they changed (around
    /// the same initial pose, so the task continues). The torque limiter
    /// takes the new `limits` and carries on from the torque last sent.
    pub fn reconfigure(&mut self, config: ExperimentConfig) -> Result<()> {
        self.switch_to(config, None)
    }

    /// [`ControlSession::reconfigure`] with a controller of the caller's
    /// own instead of the law `config.controller` names (a node running a
    /// user's law rebuilds it from the new configuration and switches to
    /// it here, bumpless, as to one of the lab's).
    pub fn reconfigure_with(&mut self, config: ExperimentConfig, controller: Box<dyn Controller>) -> Result<()> {
        self.switch_to(config, Some(controller))
    }

    fn switch_to(&mut self, config: ExperimentConfig, controller: Option<Box<dyn Controller>>) -> Result<()> {
        config.validate(self.model.nv)?;
        if config.frame != self.config.frame {
            return Err(crate::Error::Config(format!("the controlled frame cannot change while running (`{}`)", config.frame)));
        }
        let position = if config.position != self.config.position { Some(config.position.build(self.p0)?) } else { None };
        let orientation = if config.orientation != self.config.orientation { Some(config.orientation.build(self.R0)?) } else { None };
        let limiter = if config.limits != self.config.limits || config.sim.dt != self.config.sim.dt {
            let mut l = self.controller.limiter().clone();
            l.reconfigure(&self.model, &config.limits, config.sim.dt)?;
            Some(l)
        } else {
            None
        };
        let mut controller = match controller {
            Some(c) => c,
            None => config.controller.build(&self.model, &config.q0)?,
        };
        controller.start(&self.model, &self.task)?;
        self.controller.switch(controller);
        if let Some(l) = limiter {
            *self.controller.limiter_mut() = l;
        }
        if let Some(p) = position {
            self.position = p;
            self.target = None;
        }
        if let Some(o) = orientation {
            self.orientation = o;
            self.target = None;
        }
        self.config = config;
        Ok(())
    }

    /// Moves the reference smoothly (minimum jerk over `duration` s) from
    /// where it is at `t` to the pose (p, R).
    pub fn set_target(&mut self, t: f64, p: Vector3<f64>, R: Matrix3<f64>, duration: f64) -> Result<()> {
        if p.iter().chain(R.iter()).any(|x| !x.is_finite()) || !(duration.is_finite() && duration > 0.0) {
            return Err(crate::Error::InvalidInput("target pose and duration must be finite, duration > 0".into()));
        }
        let now = self.reference(t);
        self.target = Some(SmoothTarget::new(t, duration, now.position.p, now.orientation.R, p, R));
        Ok(())
    }
}
