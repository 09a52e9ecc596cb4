//! Runs an exercise in-process: the controller closes the loop on the
//! simulator at dt, every step is logged (values at the start of the step),
//! and the run stops early if the arm diverges.

use nalgebra::{DVector, Vector3};

use super::config::ExperimentConfig;
use super::log::{lab_log_header, LogBuffer};
use crate::control::{Controller, TaskReference, TaskState};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::orientation::{orientation_error, rot2eul, Unwrapper};
use crate::sim::{SimState, Simulator};
use crate::trajectory::{AngularSample, OrientationReference, PositionReference};

/// Joint speed beyond which a run counts as diverged (rad/s).
pub const DIVERGED_JOINT_SPEED: f64 = 1e3;

/// A built exercise: model, controller, references, simulator and state.
pub struct Experiment {
    /// The configuration it was built from.
    pub config: ExperimentConfig,
    /// The robot.
    pub model: Model,
    /// The controlled frame's state, updated every tick.
    pub task: TaskState,
    /// The control law.
    pub controller: Box<dyn Controller>,
    /// Position reference.
    pub position: Box<dyn PositionReference>,
    /// Orientation reference.
    pub orientation: Box<dyn OrientationReference>,
    /// The simulator workspace.
    pub sim: Simulator,
    /// The simulated state.
    pub state: SimState,
    unwrapper: Unwrapper,
    tau: DVector<f64>,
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
}

impl Experiment {
    /// Builds the exercise for `model`; checks the whole configuration.
    pub fn new(model: Model, config: ExperimentConfig) -> Result<Self> {
        config.validate(model.nv)?;
        let frame = model.frame_id(&config.frame)?;
        let mut task = TaskState::new(&model, frame);
        let zero = vec![0.0; model.nv];
        task.update(&model, &config.q0, &zero)?;
        let position = config.position.build(task.p)?;
        let orientation = config.orientation.build(task.R)?;
        let mut controller = config.controller.build(&model, &config.q0)?;
        controller.start(&model, &task)?;
        let sim = Simulator::new(&model, frame, config.sim.clone())?;
        let state = SimState::at_rest(&config.q0);
        let n = model.nv;
        let width = lab_log_header(n).len();
        Ok(Self {
            unwrapper: Unwrapper::default(),
            tau: DVector::zeros(n),
            row: vec![0.0; width],
            diverged: None,
            config,
            model,
            task,
            controller,
            position,
            orientation,
            sim,
            state,
        })
    }

    /// An empty log with room for the whole run.
    pub fn new_log(&self) -> Result<LogBuffer> {
        LogBuffer::with_capacity(&lab_log_header(self.model.nv), self.config.steps() + 1)
    }

    /// The reference at time t.
    pub fn reference(&self, t: f64) -> TaskReference {
        TaskReference { t, position: self.position.sample(t), orientation: self.orientation.sample(t) }
    }

    /// One control tick and one simulation step; appends the row of the
    /// step's start to `log`. Allocation-free.
    pub fn step(&mut self, log: &mut LogBuffer) -> Result<()> {
        let t = self.state.t;
        self.task.update(&self.model, self.state.q.as_slice(), self.state.v.as_slice())?;
        let r = self.reference(t);
        self.controller.compute(&self.model, &self.task, &r, self.tau.as_mut_slice())?;
        self.fill_row(&r);
        log.push_row(&self.row)?;
        self.sim.step(&self.model, &mut self.state, self.tau.as_slice())?;
        Ok(())
    }

    fn fill_row(&mut self, r: &TaskReference) {
        let s = &self.task;
        let n = self.model.nv;
        let rpy = rot2eul(&s.R);
        let six_d = self.config.controller.kind.is_6d();
        let (rpy_des, eo) = if six_d {
            (r.orientation.rpy, orientation_error(&s.R, &r.orientation.R))
        } else {
            (rpy, Vector3::zeros())
        };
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
        row[23 + 2 * n..23 + 3 * n].copy_from_slice(self.tau.as_slice());
    }

    /// Runs to the configured duration, or until the arm diverges (a
    /// non-finite value, a singular matrix, a joint faster than
    /// [`DIVERGED_JOINT_SPEED`]); `progress(step, total)` is called every
    /// 500 steps.
    pub fn run(&mut self, log: &mut LogBuffer, mut progress: impl FnMut(usize, usize)) -> RunOutcome {
        let total = self.config.steps();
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
        RunOutcome { steps: done, diverged: self.diverged.clone() }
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

/// The angular reference of a position-only exercise, for code that wants
/// one anyway.
pub fn hold(R: nalgebra::Matrix3<f64>) -> AngularSample {
    AngularSample::at_rest(R, rot2eul(&R))
}
