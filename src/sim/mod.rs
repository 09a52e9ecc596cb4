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
mod setup;

pub use impedance::JointImpedance;
pub use setup::{parse_bool, SimSetup, Watchdog, SIM_SETTINGS};

use nalgebra::{DVector, Matrix6xX, Vector3};
use serde::{Deserialize, Serialize};

use crate::algorithms::{aba, compute_frame_jacobian, forward_kinematics, frame_placement, generalized_gravity, ReferenceFrame};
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
    /// compensation plus joint damping, τ = g(q) − `damping`·q̇, into `out`.
    /// The arm then comes to rest where it is instead of falling.
    pub fn hold_torque(&mut self, model: &Model, state: &SimState, damping: f64, out: &mut [f64]) -> Result<()> {
        if out.len() != model.nv || state.v.len() != model.nv {
            return Err(Error::SizeMismatch { what: "hold torque", got: out.len().min(state.v.len()), expected: model.nv });
        }
        generalized_gravity(model, &mut self.data, state.q.as_slice())?;
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.data.g[i] - damping * state.v[i];
        }
        Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::LAB_Q0;

    fn ur5() -> (Model, Simulator) {
        let model = crate::cli::load_model(None).unwrap();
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
}
