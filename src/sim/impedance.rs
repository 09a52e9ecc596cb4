//! The joint impedance of locosim's ros_impedance_controller, which the
//! simulated arm applies to a `/command` message:
//! τ = τ_ffwd + Kp(q_des − q) + Kd(q̇_des − q̇), per joint. Gains 0 make a
//! pure torque command.

use nalgebra::DVector;

use crate::error::{Error, Result};

/// Per-joint PD around a commanded joint state, plus feed-forward.
#[derive(Debug, Clone, PartialEq)]
pub struct JointImpedance {
    /// Stiffness per joint (N·m/rad).
    pub kp: DVector<f64>,
    /// Damping per joint (N·m·s/rad).
    pub kd: DVector<f64>,
}

impl JointImpedance {
    /// Zero gains: torque pass-through.
    pub fn zero(n: usize) -> Self {
        Self { kp: DVector::zeros(n), kd: DVector::zeros(n) }
    }

    /// From per-joint gains (finite, ≥ 0).
    pub fn new(kp: &[f64], kd: &[f64]) -> Result<Self> {
        if kp.len() != kd.len() {
            return Err(Error::SizeMismatch { what: "kd", got: kd.len(), expected: kp.len() });
        }
        if kp.iter().chain(kd).any(|g| !g.is_finite() || *g < 0.0) {
            return Err(Error::Config(format!("impedance gains must be finite and >= 0 (kp {kp:?}, kd {kd:?})")));
        }
        Ok(Self { kp: DVector::from_column_slice(kp), kd: DVector::from_column_slice(kd) })
    }

    /// τ into `out`.
    pub fn torque(&self, q: &[f64], v: &[f64], q_des: &[f64], v_des: &[f64], tau_ffwd: &[f64], out: &mut [f64]) {
        for i in 0..out.len() {
            out[i] = tau_ffwd[i] + self.kp[i] * (q_des[i] - q[i]) + self.kd[i] * (v_des[i] - v[i]);
        }
    }
}
