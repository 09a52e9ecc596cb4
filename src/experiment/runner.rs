//! Runs an exercise in-process: the controller closes the loop on the
//! simulator at dt, every step is logged (values at the start of the step),
//! and the run stops early if the arm diverges.

use nalgebra::Vector3;

use super::config::ExperimentConfig;
use super::log::{lab_log_header, LogBuffer};
use super::metrics::LimitMetrics;
use super::session::ControlSession;
use crate::control::{TaskReference, TaskState};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::orientation::{orientation_error, rot2eul, Unwrapper};
use crate::sim::{Engine, RobotSource, SimState, Simulator, StepOutcome};

/// Joint speed beyond which a run counts as diverged (rad/s).
pub const DIVERGED_JOINT_SPEED: f64 = 1e3;

/// A built exercise: a [`ControlSession`] closing the loop on the
/// simulator, and the simulated state.
pub struct Experiment {
    /// The controller, references and task state.
    pub session: ControlSession,
    /// The simulator workspace.
    pub sim: Simulator,
    /// The simulated state.
    pub state: SimState,
    unwrapper: Unwrapper,
    row: Vec<f64>,
    /// Why the run stopped early, if it did.
    pub diverged: Option<String>,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// Steps simulated.
    pub steps: usize,
    /// Why it stopped early, if it diverged.
    pub diverged: Option<String>,
    /// The run against the arm's limits (for `metrics.json`).
    pub limits: LimitMetrics,
}

impl Experiment {
    /// Builds the exercise for `model`; checks the whole configuration.
    pub fn new(model: Model, config: ExperimentConfig) -> Result<Self> {
        Self::from_session(ControlSession::new(model, config)?)
    }

    /// Builds the exercise around a controller of the caller's own
    /// ([`ControlSession::with_controller`]).
    pub fn with_controller(model: Model, config: ExperimentConfig, controller: Box<dyn crate::control::Controller>) -> Result<Self> {
        Self::from_session(ControlSession::with_controller(model, config, controller)?)
    }

    fn from_session(session: ControlSession) -> Result<Self> {
        let sim = match session.config.sim.engine {
            Engine::Lab => Simulator::new(&session.model, session.task.frame, session.config.sim.clone())?,
            // An engine that loads the robot: the URDF the model was built from.
            _ => {
                let urdf = crate::model::urdf_text(session.config.urdf.as_deref())?;
                let source = RobotSource { urdf: &urdf, lock_joints: &session.config.lock_joints };
                Simulator::with_robot(&session.model, session.task.frame, session.config.sim.clone(), source)?
            }
        };
        let state = SimState::at_rest(&session.config.q0);
        let width = lab_log_header(session.model.nv).len();
        Ok(Self { session, sim, state, unwrapper: Unwrapper::default(), row: vec![0.0; width], diverged: None })
    }

    /// The configuration.
    pub fn config(&self) -> &ExperimentConfig {
        &self.session.config
    }

    /// The robot.
    pub fn model(&self) -> &Model {
        &self.session.model
    }

    /// The controlled frame's state at the last step.
    pub fn task(&self) -> &TaskState {
        &self.session.task
    }

    /// An empty log with room for the whole run.
    pub fn new_log(&self) -> Result<LogBuffer> {
        LogBuffer::with_capacity(&lab_log_header(self.session.model.nv), self.session.config.steps() + 1)
    }

    /// The reference at time t.
    pub fn reference(&self, t: f64) -> TaskReference {
        self.session.reference(t)
    }

    /// One control tick and one simulation step; appends the row of the
    /// step's start to `log`. Allocation-free.
    pub fn step(&mut self, log: &mut LogBuffer) -> Result<()> {
        let t = self.state.t;
        self.session.tick(t, self.state.q.as_slice(), self.state.v.as_slice())?;
        self.fill_row();
        log.push_row(&self.row)?;
        self.sim.step(&self.session.model, &mut self.state, self.session.torque().as_slice())?;
        Ok(())
    }

    /// One control tick and one simulation step without logging (the
    /// controller node's in-process simulation): the same arithmetic as
    /// [`Experiment::step`]. Allocation-free.
    pub fn advance(&mut self) -> Result<()> {
        let t = self.state.t;
        self.session.tick(t, self.state.q.as_slice(), self.state.v.as_slice())?;
        self.sim.step(&self.session.model, &mut self.state, self.session.torque().as_slice())?;
        Ok(())
    }

    /// One step for a node that must not stop on a bad step: the
    /// controller's tick, then [`Simulator::try_step`]. A step that would
    /// give a non-finite state is refused: q and q̇ are kept, the time moves
    /// on by dt, and `Ok(StepOutcome::Refused)` says what was not finite.
    /// `Err` when the controller refused the state (its torque would not be
    /// finite): then too q and q̇ are kept and the time moves on by dt. The
    /// offline runner uses [`Experiment::advance`], which stops there.
    pub fn try_advance(&mut self) -> Result<StepOutcome> {
        let t = self.state.t;
        if let Err(e) = self.session.tick(t, self.state.q.as_slice(), self.state.v.as_slice()) {
            self.state.t += self.sim.config.dt;
            return Err(e);
        }
        let outcome = self.sim.try_step(&self.session.model, &mut self.state, self.session.torque().as_slice())?;
        if let StepOutcome::Refused(_) = outcome {
            self.state.t += self.sim.config.dt;
        }
        Ok(outcome)
    }

    /// Switches the configuration between two steps
    /// ([`ControlSession::reconfigure`]: bumpless, refused as a whole on
    /// error). The simulator takes the new simulator settings only if they
    /// changed, so a force set live survives a gain change.
    pub fn reconfigure(&mut self, config: ExperimentConfig) -> Result<()> {
        self.switch_to(config, None)
    }

    /// [`Experiment::reconfigure`] with a controller of the caller's own
    /// ([`ControlSession::reconfigure_with`]).
    pub fn reconfigure_with(&mut self, config: ExperimentConfig, controller: Box<dyn crate::control::Controller>) -> Result<()> {
        self.switch_to(config, Some(controller))
    }

    fn switch_to(&mut self, config: ExperimentConfig, controller: Option<Box<dyn crate::control::Controller>>) -> Result<()> {
        let old = self.session.config.sim.clone();
        match controller {
            Some(c) => self.session.reconfigure_with(config, c)?,
            None => self.session.reconfigure(config)?,
        }
        if self.session.config.sim != old {
            self.sim.set_config(&self.session.model, self.session.config.sim.clone())?;
        }
        Ok(())
    }

    /// The run so far against the arm's limits: the controller's torque
    /// limiter and the URDF position and velocity monitor.
    pub fn limit_metrics(&self) -> LimitMetrics {
        let l = self.session.torque_limiter();
        LimitMetrics {
            torque_limits: l.config().torque_limits.clone(),
            torque_rate_limit: l.config().torque_rate_limit,
            effort_limit: l.effort_limits().to_vec(),
            torque: l.stats().clone(),
            joints: self.session.joint_limits().stats().clone(),
        }
    }

    fn fill_row(&mut self) {
        let s = &self.session.task;
        let Some(r) = self.session.last_reference() else { return };
        let tau = self.session.torque();
        let n = self.session.model.nv;
        let rpy = rot2eul(&s.R);
        let six_d = self.session.config.controller.kind.is_6d();
        let (rpy_des, eo) = if six_d { (r.orientation.rpy, orientation_error(&s.R, &r.orientation.R)) } else { (rpy, Vector3::zeros()) };
        let unwrapped = self.unwrapper.unwrap(&rpy);
        let row = &mut self.row;
        row[0] = r.t;
        row[1..4].copy_from_slice(s.p.as_slice());
        row[4..7].copy_from_slice(r.position.p.as_slice());
        row[7..10].copy_from_slice(s.pd.as_slice());
        row[10..13].copy_from_slice(r.position.v.as_slice());
        row[13..16].copy_from_slice(rpy.as_slice());
        row[16..19].copy_from_slice(rpy_des.as_slice());
        row[19] = unwrapped.x;
        row[20..23].copy_from_slice(eo.as_slice());
        row[23..23 + n].copy_from_slice(self.state.q.as_slice());
        row[23 + n..23 + 2 * n].copy_from_slice(self.state.v.as_slice());
        row[23 + 2 * n..23 + 3 * n].copy_from_slice(tau.as_slice());
    }

    /// Runs to the configured duration, or until the arm diverges (a
    /// non-finite value, a singular matrix, a joint faster than
    /// [`DIVERGED_JOINT_SPEED`]); `progress(step, total)` is called every
    /// 500 steps.
    pub fn run(&mut self, log: &mut LogBuffer, mut progress: impl FnMut(usize, usize)) -> RunOutcome {
        let total = self.session.config.steps();
        let mut done = 0;
        for k in 0..total {
            if let Err(e) = self.step(log) {
                self.diverged = Some(format!("step {k} (t = {:.3} s): {e}", self.state.t));
                break;
            }
            done = k + 1;
            if self.state.v.iter().any(|x| x.abs() > DIVERGED_JOINT_SPEED) {
                self.diverged = Some(format!("step {k} (t = {:.3} s): joint speed above {DIVERGED_JOINT_SPEED} rad/s", self.state.t));
                break;
            }
            if done % 500 == 0 {
                progress(done, total);
            }
        }
        RunOutcome { steps: done, diverged: self.diverged.clone(), limits: self.limit_metrics() }
    }
}

/// Builds and runs a preset with overrides; returns the experiment (for its
/// final state), its log and how it ended.
pub fn run_preset(name: &str, sets: &[String], model: Model) -> Result<(Experiment, LogBuffer, RunOutcome)> {
    let mut cfg = ExperimentConfig::preset(name)?;
    for s in sets {
        cfg.set(s)?;
    }
    let mut exp = Experiment::new(model, cfg)?;
    let mut log = exp.new_log()?;
    let outcome = exp.run(&mut log, |_, _| {});
    if log.is_empty() {
        return Err(Error::InvalidInput(format!("exercise {name} produced no step: {:?}", outcome.diverged)));
    }
    Ok((exp, log, outcome))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_node_step_refuses_a_non_finite_state_and_goes_on() {
        let model = crate::model::load_model(None).unwrap();
        let cfg = ExperimentConfig::preset("2.1").unwrap();
        let mut a = Experiment::new(model.clone(), cfg.clone()).unwrap();
        let mut b = Experiment::new(model, cfg).unwrap();
        for _ in 0..100 {
            a.advance().unwrap();
            assert_eq!(b.try_advance().unwrap(), StepOutcome::Stepped);
        }
        assert_eq!(a.state, b.state, "a good step is the runner's step, bit for bit");
        // A force no arm could take: within a few steps q̈ overflows; that
        // step is refused, the state kept and the clock moved on.
        b.sim.set_constant_force([0.0, 0.0, 1e308]).unwrap();
        let mut refused = 0;
        for _ in 0..200 {
            let before = b.state.clone();
            match b.try_advance() {
                Ok(StepOutcome::Stepped) => {}
                Ok(StepOutcome::Refused(_)) | Err(_) => {
                    refused += 1;
                    assert_eq!((&b.state.q, &b.state.v), (&before.q, &before.v));
                    assert_eq!(b.state.t, before.t + b.sim.config.dt);
                }
            }
            assert!(b.state.q.iter().chain(b.state.v.iter()).all(|x| x.is_finite()), "the state stays finite");
        }
        assert!(refused > 0, "no step was refused");
        assert!(b.advance().is_err(), "the runner's step stops where a node's is refused");
    }

    #[test]
    fn advancing_without_a_log_follows_the_logged_run_exactly() {
        let model = crate::model::load_model(None).unwrap();
        let cfg = ExperimentConfig::preset("2.3").unwrap();
        let mut a = Experiment::new(model.clone(), cfg.clone()).unwrap();
        let mut b = Experiment::new(model, cfg.clone()).unwrap();
        let mut log = a.new_log().unwrap();
        for _ in 0..1200 {
            a.step(&mut log).unwrap();
            b.advance().unwrap();
        }
        assert_eq!(a.state, b.state);
        // A gain change keeps a force set live; a force change replaces it.
        b.sim.set_constant_force([0.0, 0.0, -50.0]).unwrap();
        let mut c = cfg.clone();
        c.set_value("kx", "2000").unwrap();
        b.reconfigure(c.clone()).unwrap();
        assert_eq!(b.sim.config.ext_force, [0.0, 0.0, -50.0]);
        c.set_value("ext_force", "1,2,3").unwrap();
        b.reconfigure(c).unwrap();
        assert_eq!(b.sim.config.ext_force, [1.0, 2.0, 3.0]);
        let mut bad = cfg;
        bad.set_value("controller", "cartesian_pd").unwrap();
        bad.set_value("kq", "1,2").unwrap();
        assert!(b.reconfigure(bad).is_err());
        assert_eq!(b.session.controller_name(), "cartesian_id_simplified");
    }
}
