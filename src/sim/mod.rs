//! The simulated arm: forward dynamics by ABA and the lab's semi-implicit
//! integrator, with an external force on the controlled frame and optional
//! torque limits.
//!
//! As in Drake, the simulator does not own the state: [`Simulator::step`]
//! advances a [`SimState`] the caller holds. One step with dt:
//!
//! * τ = τ_cmd (clamped to the URDF effort limits if enabled)
//!   + J_linᵀ F_ext (when t > t_force, strictly)
//! * q̈ = M⁻¹(τ − h(q, q̇)) (ABA)
//! * q̇ ← q̇ + q̈ dt;  q ← q + q̇ dt + ½ dt² q̈ (with the updated q̇)
//! * t ← t + dt

mod impedance;

pub use impedance::JointImpedance;

use nalgebra::{DVector, Matrix6xX, Vector3};
use serde::{Deserialize, Serialize};

use crate::algorithms::{aba, compute_frame_jacobian, ReferenceFrame};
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
    /// Clamp commanded torques to the URDF effort limits.
    pub torque_limits: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self { dt: 1e-3, ext_force: [0.0; 3], ext_force_start: 1.0, torque_limits: false }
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
        Ok(())
    }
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
}

impl Simulator {
    /// A simulator for `model`, applying external forces at `frame`.
    pub fn new(model: &Model, frame: FrameId, config: SimConfig) -> Result<Self> {
        config.validate()?;
        if frame >= model.frames.len() {
            return Err(Error::UnknownFrame { name: format!("#{frame}") });
        }
        let n = model.nv;
        Ok(Self {
            config,
            frame,
            data: Data::new(model),
            J: Matrix6xX::zeros(n),
            tau: DVector::zeros(n),
            applied: DVector::zeros(n),
            ddq: DVector::zeros(n),
        })
    }

    /// The external force active at time `t`.
    pub fn external_force(&self, t: f64) -> Vector3<f64> {
        if t > self.config.ext_force_start {
            Vector3::from(self.config.ext_force)
        } else {
            Vector3::zeros()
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

    /// Advances `state` by one step under the commanded torques `tau_cmd`.
    /// A non-finite command or state is refused and the state is unchanged.
    pub fn step(&mut self, model: &Model, state: &mut SimState, tau_cmd: &[f64]) -> Result<()> {
        model.check_vector("commanded torque", tau_cmd)?;
        let n = model.nv;
        for i in 0..n {
            let mut t = tau_cmd[i];
            if self.config.torque_limits {
                let lim = model.limits.effort[i];
                if lim.is_finite() && lim > 0.0 {
                    t = t.clamp(-lim, lim);
                }
            }
            self.applied[i] = t;
            self.tau[i] = t;
        }
        let f = self.external_force(state.t);
        if f != Vector3::zeros() {
            compute_frame_jacobian(model, &mut self.data, state.q.as_slice(), self.frame, ReferenceFrame::LocalWorldAligned, &mut self.J)?;
            self.tau.gemv_tr(1.0, &self.J.fixed_rows::<3>(0), &f, 1.0);
        }
        aba(model, &mut self.data, state.q.as_slice(), state.v.as_slice(), self.tau.as_slice())?;
        self.ddq.copy_from(&self.data.ddq);
        if self.ddq.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what: "joint acceleration".into() });
        }
        let dt = self.config.dt;
        for i in 0..n {
            let a = self.ddq[i];
            state.v[i] += a * dt;
            state.q[i] += state.v[i] * dt + 0.5 * dt * dt * a;
        }
        state.t += dt;
        Ok(())
    }
}
